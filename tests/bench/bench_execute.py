"""`python tests/bench/bench_execute.py OUT.json`: how long executing an episode takes, per scenario
and strategy (plan + refine at every action + simulate), and what sg_refine costs per action in
the receding-horizon loop; medians of repeated runs, greedy and refined side by side.

Uses the models in models/ ($SUBGOAL_MODELS); when they are missing, small models fitted to 80
babbled episodes per action (said so in the notes: times of the refinement depend on the trees)."""

from __future__ import annotations

import json
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from subgoal.run.execute import execute_chain
from subgoal.run.scenarios import ACTION_TYPES, build, default_models_dir, load_models, sim_world

RUNS = 3
SCENARIOS = ("soccer", "kitchen1", "kitchen2", "arm_W")


def _small_models(directory: Path) -> None:
    from subgoal.core.catalogue import action_type
    from subgoal.learn import ModelTreeRegressor
    from subgoal.sim.babble import babble
    for world, types in ACTION_TYPES.items():
        for t in types:
            rows = [r for r in babble(world, t, 80, seed=3) if r.success]
            X = np.array([action_type(t).features(np.array(r.params)) for r in rows])
            y = np.array([r.duration for r in rows])
            m = ModelTreeRegressor(min_samples_leaf=8).fit(X, y)
            (directory / f"{world}-{t}.sgmt").write_bytes(m.to_table(name=t, clamp=True))


def main(argv: list[str]) -> int:
    if len(argv) != 1:
        print("usage: python tests/bench/bench_execute.py OUT.json", file=sys.stderr)
        return 2
    metrics: dict[str, object] = {}
    notes: dict[str, str] = {}
    tmp = None
    directory = default_models_dir()
    try:
        load_models("soccer", directory)
        load_models("kitchen", directory)
        load_models("arm2", directory)
        source = str(directory)
    except FileNotFoundError:
        tmp = tempfile.TemporaryDirectory()
        directory = Path(tmp.name)
        _small_models(directory)
        source = "SMALL models from 80 babbled episodes per action (models/ incomplete)"
    for sc_name in SCENARIOS:
        models = load_models(sim_world(sc_name), directory)
        for strategy in ("greedy", "refined"):
            walls, refine_ms = [], []
            for _ in range(RUNS):
                t0 = time.perf_counter()
                r = execute_chain(build(sc_name, 0, 0, models), strategy, seed=1)
                walls.append(time.perf_counter() - t0)
                refine_ms += [1e3 * s.refine_seconds for s in r.steps]
            key = f"{sc_name}_{strategy}"
            metrics[f"episode_wall_s_{key}"] = round(statistics.median(walls), 4)
            metrics[f"refine_ms_per_action_{key}"] = round(statistics.median(refine_ms), 4)
            metrics[f"simulated_s_{key}"] = round(r.total_time, 3)
            notes[f"episode_wall_s_{key}"] = (f"s, median of {RUNS}: plan + refine + simulate "
                                              f"episode 0 ({len(r.steps)} actions)")
            notes[f"refine_ms_per_action_{key}"] = ("ms, median of the executive's report call "
                                                    "(bind + re-refine, default budget)")
            notes[f"simulated_s_{key}"] = f"s, executed duration of the sequence; models: {source}"
    metrics["_notes"] = notes
    Path(argv[0]).write_text(json.dumps(metrics, indent=1) + "\n")
    if tmp is not None:
        tmp.cleanup()
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

"""`python tests/bench/bench_models.py OUT.json [--all]` (make bench): model accuracy, babbling
throughput, rebuilding the committed models, and their jumps at leaf boundaries.

model_mae_<world>_<action>: test MAE (s) of each model on its Table I test set (n/3 episodes,
fresh seed; model trained on the n training episodes), recomputed from the committed sidecars
and the babble data (reused from build/models-data or rebabbled), next to the paper's value
(paper_mae_<...>). babble_eps_<world>_<action>_w1 / _w2: episodes per wall second of
`subgoal babble` into a CSV file (features, flush) with 1 and 2 worker processes, median of 3,
side by side in the same run.

models_rebuild_identical: 1 if `subgoal learn` (the rounds of `make models`, fresh data in a
temporary directory) writes every rebuilt model's table and sidecar byte for byte as committed,
else 0 (models_rebuild_differing lists them). By default only REBUILD_DEFAULT, the cheapest
(16 s); --all rebuilds all six (325 s on 2 cores, too slow for `make bench`).
models_rebuild_checked lists what was rebuilt.

learn_max_jump_s_<world>_<action> / learn_median_jump_s_<...>: the largest and the median jump
of the prediction where the committed table changes leaf, along JUMP_LINES random lines through
its training box (subgoal.learn.jumps: every split crossing found exactly, bracketed to 1e-9 of
the line); learn_max_jump_s: the largest over the models."""

from __future__ import annotations

import json
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

from subgoal.core.tables import ModelTable
from subgoal.learn.action_models import LearnConfig, learn
from subgoal.learn.jumps import boundary_jumps
from subgoal.learn.specs import MODEL_SPECS, PAPER_TABLE1
from subgoal.paths import build_dir, models_dir
from subgoal.reports.table1 import table1
from subgoal.sim.babble import babble_to_csv

THROUGHPUT = (("soccer", "dribble_ball", 400), ("kitchen", "goto_pose_arm", 300))
REBUILD_DEFAULT = ("arm2-reach",)
JUMP_LINES, JUMP_SEED = 200, 0


def rebuild(keys: list[str]) -> tuple[list[str], float]:
    """Relearn `keys` as `make models` does (fresh data, 2 workers) into a temporary directory;
    the ones whose .sgmt or .json differ from the committed files, and the wall time."""
    differing = []
    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory() as tmp:
        for key in keys:
            spec = next(s for s in MODEL_SPECS if s.key == key)
            learn(spec.world, spec.action, spec.seed, LearnConfig(workers=2), Path(tmp) / "m",
                  Path(tmp) / "d", None, progress=False, fresh=True, log=lambda s: None)
            if any((Path(tmp) / "m" / f"{key}{ext}").read_bytes()
                   != (models_dir() / f"{key}{ext}").read_bytes() for ext in (".sgmt", ".json")):
                differing.append(key)
    return differing, time.perf_counter() - t0


def throughput(world: str, action: str, n: int, workers: int) -> tuple[float, float]:
    """Median episodes per wall second and median CPU cores busy (own + children's CPU time
    per wall second: below `workers` when other processes hold the cores)."""
    rates, cores = [], []
    for rep in range(3):
        with tempfile.TemporaryDirectory() as tmp:
            c0, t0 = os.times(), time.perf_counter()
            babble_to_csv(Path(tmp) / "b.csv", world, action, n, seed=900 + rep,
                          processes=workers, progress=False)
            wall, c1 = time.perf_counter() - t0, os.times()
            rates.append(n / wall)
            cpu = (c1.user - c0.user) + (c1.children_user - c0.children_user) + \
                (c1.system - c0.system) + (c1.children_system - c0.children_system)
            cores.append(cpu / wall)
    return statistics.median(rates), statistics.median(cores)


def main(argv: list[str]) -> int:
    full = "--all" in argv
    argv = [a for a in argv if a != "--all"]
    out: dict[str, object] = {}
    notes: dict[str, str] = {}
    rows = table1(models_dir(), build_dir() / "models-data", LearnConfig(), progress=False)
    for r in rows:
        key = r.model.replace("/", "_")
        out[f"model_mae_{key}"] = round(r.test_mae, 4)
        out[f"paper_mae_{key}"] = r.paper_mae
        notes[f"model_mae_{key}"] = (f"goal <= {r.paper_mae} s (paper {r.paper_robot} "
                                     f"{r.paper_action}); s, n={r.n}, test n/3={r.n_test}; "
                                     f"{'met' if r.met else 'NOT met'}")
    for world, action, n in THROUGHPUT:
        w1, c1 = throughput(world, action, n, 1)
        w2, c2 = throughput(world, action, n, 2)
        out[f"babble_eps_{world}_{action}_w1"] = round(w1, 1)
        out[f"babble_eps_{world}_{action}_w2"] = round(w2, 1)
        out[f"babble_cores_busy_{world}_{action}_w2"] = round(c2, 2)
        notes[f"babble_eps_{world}_{action}_w2"] = (
            f"episodes/s, 2 processes, {n} episodes into CSV, median of 3; speed-up over 1 "
            f"process {w2 / w1:.2f}x (goal ~2x when both cores are free)")
        notes[f"babble_cores_busy_{world}_{action}_w2"] = (
            f"CPU s per wall s of the 2-process run (1 process: {c1:.2f}); below 2 means other "
            f"load held a core, not that babbling serialises")
    keys = [s.key for s in MODEL_SPECS] if full else list(REBUILD_DEFAULT)
    differing, rebuild_s = rebuild(keys)
    out["models_rebuild_identical"] = int(not differing)
    out["models_rebuild_checked"] = keys
    out["models_rebuild_differing"] = differing
    out["models_rebuild_s"] = round(rebuild_s, 1)
    notes["models_rebuild_identical"] = (
        f"goal 1: `subgoal learn` with fresh data rebuilt {', '.join(keys)} byte for byte "
        f"(table and sidecar){'' if full else '; the cheapest only, --all rebuilds all six'}")
    worst = 0.0
    for spec in MODEL_SPECS:
        j = boundary_jumps(ModelTable.load(models_dir() / f"{spec.key}.sgmt"), JUMP_LINES,
                           JUMP_SEED)
        key = f"{spec.world}_{spec.action}"
        out[f"learn_max_jump_s_{key}"] = round(j.max, 4)
        out[f"learn_median_jump_s_{key}"] = round(j.median, 4)
        notes[f"learn_max_jump_s_{key}"] = (
            f"s, largest prediction jump at a leaf change along {JUMP_LINES} random lines "
            f"through the training box ({j.jumps.size} leaf changes of {j.crossings} split "
            f"crossings); median {j.median:.4f} s")
        worst = max(worst, j.max)
    out["learn_max_jump_s"] = round(worst, 4)
    out["_notes"] = notes
    Path(argv[0]).parent.mkdir(parents=True, exist_ok=True)
    with open(argv[0], "w") as f:
        json.dump(out, f, indent=1)
    print(json.dumps(out, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

"""Running the episodes of Table II: each episode under the default, greedy and refined
strategies (the same world seed and noise draws for all three), and optionally its executed
oracle (subgoal.run.oracle), in parallel processes, as picklable Outcome records."""

from __future__ import annotations

import math
import multiprocessing as mp
from dataclasses import dataclass, field
from typing import Any, Sequence

from tqdm import tqdm

STRATS = ("greedy", "refined", "default")
GROUPS: dict[str, tuple[str, ...]] = {
    "soccer": ("soccer",), "kitchen1": ("kitchen1",), "kitchen2": ("kitchen2",),
    "manipulation": ("arm_F", "arm_W", "arm_A", "arm_M"),
}



def parse_groups(text: str) -> tuple[str, ...]:
    """--scenarios of the reports: comma-separated rows of Table II, named as the scenarios
    (subgoal.sim.episodes.SCENARIOS) where a row is one scenario, and `manipulation` for the
    row of the four letters; empty: all rows."""
    if not text.strip():
        return tuple(GROUPS)
    names = [n.strip() for n in text.split(",")]
    for n in names:
        owner = next((g for g, members in GROUPS.items() if n in members and n != g), None)
        if owner is not None:
            raise ValueError(f"--scenarios: {n} is part of the {owner} row (all of "
                             f"{', '.join(GROUPS[owner])}): name {owner}")
        if n not in GROUPS:
            raise ValueError(f"--scenarios: unknown row {n!r}: expected "
                             f"{', '.join(GROUPS)}")
    return tuple(names)


@dataclass
class Outcome:
    """One episode under one strategy, or its oracle (strategy "oracle")."""
    scenario: str
    k: int
    seed: int
    strategy: str
    success: bool
    failure: str
    time: float
    predicted: float = math.nan
    transition_speeds: list[float] = field(default_factory=list)
    jerk: float = math.nan
    refine_ms: float = math.nan
    waypoint_miss: float = math.nan
    x: list[float] = field(default_factory=list)   # the free values it ran
    runs: int = 0                                  # oracle: executed candidates
    source: str = ""                               # oracle: where its best came from


_MODELS: dict[str, Any] = {}


def _work(job: tuple[str, int, int, str, int, bool]) -> list[Outcome]:
    from subgoal.run.execute import execute_chain, used_values
    from subgoal.run.oracle import oracle
    from subgoal.run.scenarios import build, load_models, sim_world
    scenario, k, seed, models_dir, budget, with_oracle = job
    world = sim_world(scenario)
    key = f"{world}:{models_dir}"
    if key not in _MODELS:
        _MODELS[key] = load_models(world, models_dir)
    sc = build(scenario, k, seed, _MODELS[key])  # the executive never changes the chain
    out, runs = [], {}
    for strategy in STRATS:
        r = execute_chain(sc, strategy, budget=budget, seed=1 + k, trajectory=True)
        runs[strategy] = r
        out.append(Outcome(scenario, k, seed, strategy, r.success, r.failure, r.total_time,
                           r.predicted_total, r.transition_speeds, r.jerk,
                           1e3 * sum(s.refine_seconds for s in r.steps), r.waypoint_miss,
                           [float(v) for v in used_values(sc, r)]))
    if with_oracle:
        best = oracle(sc, runs)
        out.append(Outcome(scenario, k, seed, "oracle", math.isfinite(best.time),
                           "none" if math.isfinite(best.time) else "every candidate failed",
                           best.time, x=[float(v) for v in best.x], runs=best.runs,
                           source=best.source))
    return out


def run_outcomes(jobs: Sequence[tuple[str, int, int, bool]], models_dir: str, budget: int,
                 processes: int, progress: bool = True, desc: str = "episodes") -> list[Outcome]:
    """jobs: (scenario, episode, seed, with oracle)."""
    work = [(sc, k, seed, models_dir, budget, orc) for sc, k, seed, orc in jobs]
    # the slow ones (oracles of long chains) first, so the processes finish together
    work.sort(key=lambda w: (not w[5], w[0] != "kitchen2"))
    out: list[Outcome] = []
    bar = tqdm(total=len(work), desc=desc, unit="ep", disable=not progress)
    if processes <= 1:
        for w in work:
            out += _work(w)
            bar.update(1)
    else:
        with mp.get_context("fork").Pool(processes) as pool:
            for part in pool.imap_unordered(_work, work, chunksize=1):
                out += part
                bar.update(1)
    bar.close()
    return out

"""The executed oracle of an episode: the best *executed* outcome over a dense set of values of
the chain's free parameters, with the same world seed and noise draws as the strategies' runs,
so that it tells how much there is to gain at all, and how much of it refinement takes.

    best = oracle(sc, seeds_from={"greedy": r_g, "refined": r_r, "default": r_d})
    best.time, best.x, best.runs

Every candidate runs the whole chain through the C executive at fixed values
(execute_chain(x=...): the measured state is bound as in any run, nothing is refined). The
candidates: the values the strategies' own runs sent (so the oracle is never worse than any of
them, and replaying them repeats their runs exactly); for a chain of two free parameters (the
soccer approach: heading and speed) a dense grid over both; then, from the best so far, a
coordinate pattern search over executed durations: each free parameter in turn moved by a step
in either direction, a move kept when the chain succeeds and is faster, the step halved after a
round without a move, until the run budget is spent or the step falls below 1/64 of the range.
A failed run is worse than every successful one."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Mapping

import numpy as np

from subgoal.run.execute import RunResult, execute_chain, used_values
from subgoal.run.scenarios import ScenarioChain

#: executed runs per episode of the pattern search, by the number of free parameters
RUNS_PER_FREE = 20
#: the dense grid of a two-parameter chain: headings (full circle) x speeds
GRID_ANGLES = 48
GRID_LEVELS = 4
MIN_STEP = 1.0 / 64.0


@dataclass
class OracleResult:
    time: float                  # s, the best executed duration (inf if every run failed)
    x: np.ndarray                # the values of the free ids it ran at
    source: str                  # "greedy", "refined", "default", "grid" or "search"
    runs: int                    # executed runs beyond the strategies' own
    tried: list[tuple[list[float], float]] = field(default_factory=list)


def _ranges(sc: ScenarioChain) -> list[tuple[float, float, bool]]:
    return [sc.chain.free_info(k)[1:4] for k in range(sc.chain.n_free)]


class _Runs:
    """Executes candidates (memoised) and keeps the best."""

    def __init__(self, sc: ScenarioChain, world_seed: int | None, budget: int) -> None:
        self.sc, self.world_seed, self.left = sc, world_seed, budget
        self.best = OracleResult(math.inf, np.zeros(sc.chain.n_free), "none", 0)
        self.seen: dict[tuple[float, ...], float] = {}

    def offer(self, x: np.ndarray, t: float, source: str) -> None:
        self.seen[tuple(np.round(x, 12))] = t
        if t < self.best.time - 1e-9:
            self.best.time, self.best.x, self.best.source = t, np.array(x, float), source

    def run(self, x: np.ndarray, source: str) -> float:
        key = tuple(np.round(x, 12))
        if key in self.seen:
            return self.seen[key]
        if self.left <= 0:
            return math.inf
        self.left -= 1
        self.best.runs += 1
        r = execute_chain(self.sc, "default", x=list(x), world_seed=self.world_seed,
                          trajectory=False)
        t = r.total_time if r.success else math.inf
        self.best.tried.append((list(map(float, x)), t))
        self.offer(x, t, source)
        return t


def _grid(runs: _Runs, ranges: list[tuple[float, float, bool]]) -> None:
    (lo0, hi0, ang0), (lo1, hi1, _) = ranges
    n0 = GRID_ANGLES if ang0 else GRID_LEVELS * 3
    a = np.linspace(lo0, hi0, n0, endpoint=not ang0)
    b = np.linspace(lo1, hi1, GRID_LEVELS)
    for u in a:
        for v in b:
            runs.run(np.array([u, v]), "grid")


def _pattern_search(runs: _Runs, ranges: list[tuple[float, float, bool]]) -> None:
    step = 0.25
    while step >= MIN_STEP and runs.left > 0:
        moved = False
        for k, (lo, hi, ang) in enumerate(ranges):
            for sign in (1.0, -1.0):
                x = runs.best.x.copy()
                v = x[k] + sign * step * (hi - lo)
                if ang and hi - lo >= 2 * math.pi - 1e-9:
                    v = lo + (v - lo) % (hi - lo)
                x[k] = min(max(v, lo), hi)
                before = runs.best.time
                runs.run(x, "search")
                moved |= runs.best.time < before
                if runs.left <= 0:
                    return
        if not moved:
            step /= 2


def oracle(sc: ScenarioChain, strategies: Mapping[str, RunResult],
           world_seed: int | None = None, budget: int | None = None) -> OracleResult:
    """The executed oracle of the episode (module doc). `strategies`: the runs of the same
    episode and world seed under the strategies (their values are the first candidates).
    `budget`: executed runs beyond those (default RUNS_PER_FREE per free parameter, plus the
    grid for two)."""
    n = sc.chain.n_free
    ranges = _ranges(sc)
    runs = _Runs(sc, world_seed, budget if budget is not None else RUNS_PER_FREE * max(1, n)
                 + (GRID_ANGLES * GRID_LEVELS if n == 2 else 0))
    for name, r in strategies.items():
        x = used_values(sc, r)
        if np.all(np.isfinite(x)):
            runs.offer(x, r.total_time if r.success else math.inf, name)
    if n == 0:
        return runs.best
    if n == 2:
        _grid(runs, ranges)
    if math.isfinite(runs.best.time):
        _pattern_search(runs, ranges)
    return runs.best

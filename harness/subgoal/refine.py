"""Subgoal refinement from Python: the onboard optimiser of libsubgoal (subgoal/refine.h).

    result = chain.refine(strategy="refined", budget=4000, seed=1)      # or refine(chain, ...)
    result.x, result.total, result.per_action, result.evaluations, result.certified

Strategies: "default" (fixed default values), "greedy" (each action's own free parameters
for that action alone, in order), "refined" (the sum over the current and the next `horizon`
actions; None = the whole rest of the chain). Modes: "default" (branch and bound when every
action is structured: direct<n> types, reach with bound way-points; iterated local search
otherwise), "ga" (the paper's GA), "exact" (branch and bound with a certificate, structured
actions only). docs/refine.md explains the methods and their guarantees.
"""

from __future__ import annotations

import json
import math
import re
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, Sequence

import numpy as np

from subgoal import _native
from subgoal._native import check, ffi
from subgoal.catalogue import ActionType, _from_c

if TYPE_CHECKING:
    from subgoal.chain import ActionChain

MODES = {"default": 0, "ga": 1, "exact": 2}
STRATEGIES = {"refined": 0, "greedy": 1, "default": 2}
HORIZON_ALL = 0xFFFFFFFF
SG_E_NOT_CONVERGED = 62


@dataclass
class RefineResult:
    """What sg_refine returned. `total` is the predicted cost of the actions from first_action
    on; `per_action` covers every action of the chain."""

    strategy: str
    mode: str
    x: np.ndarray
    total: float
    per_action: np.ndarray
    evaluations: int
    nodes: int
    objectives: int
    certified: bool
    lower_bound: float
    status: str


def _array(values: Sequence[float] | np.ndarray | None, n: int, what: str) -> Any:
    if values is None:
        return None
    arr = np.ascontiguousarray(values, dtype=np.float64)
    if arr.shape != (n,):
        raise ValueError(f"{what}: expected {n} values (one per free parameter), got {arr.shape}")
    return arr


def options(mode: str = "default", strategy: str = "refined", budget: int = 4000, seed: int = 1,
            horizon: int | None = None, first_action: int = 0, population: int = 32,
            stall: int = 24, max_depth: int = 128, tolerance: float = 1e-9,
            max_actions: int = 16, black_box: bool = False) -> Any:
    """A filled `sg_refine_options *` (without warm start and limits)."""
    if mode not in MODES:
        raise ValueError(f"unknown refine mode {mode!r}; modes: {', '.join(MODES)}")
    if strategy not in STRATEGIES:
        raise ValueError(f"unknown strategy {strategy!r}; strategies: {', '.join(STRATEGIES)}")
    o = ffi.new("sg_refine_options *")
    _native.lib().sg_refine_defaults(o)
    o.mode = MODES[mode]
    o.strategy = STRATEGIES[strategy]
    o.budget = int(budget)
    o.seed = int(seed) & 0xFFFFFFFF
    o.horizon = HORIZON_ALL if horizon is None else int(horizon)
    o.first_action = int(first_action)
    o.population = int(population)
    o.stall = int(stall)
    o.max_depth = int(max_depth)
    o.tolerance = float(tolerance)
    o.max_actions = int(max_actions)
    o.flags = 1 if black_box else 0  # SG_REFINE_FLAG_BLACK_BOX
    return o


class Refiner:
    """A reusable sg_refine call for one chain and one set of options: the workspace and the
    result buffers are allocated once (as firmware would), so repeated calls cost only the
    refinement itself. Used by the benchmark."""

    def __init__(self, chain: "ActionChain", **kw: Any) -> None:
        self.chain = chain
        self.mode = kw.get("mode", "default")
        self.strategy = kw.get("strategy", "refined")
        self.opts = options(**kw)
        self.n_free = chain.n_free
        n_act = len(chain.actions)
        L = _native.lib()
        max_actions = max(1, min(64, n_act))
        if self.opts.max_actions < max_actions:
            self.opts.max_actions = max_actions
        self.ws_bytes = int(L.sg_refine_workspace_size(self.n_free, self.opts))
        if self.ws_bytes == 0:
            raise ValueError("refine options out of range (population >= 4, max_actions <= 64, "
                             "tolerance >= 0)")
        self._ws = ffi.new("double[]", max(1, (self.ws_bytes + 7) // 8))
        self.x = np.zeros(max(1, self.n_free))
        self.per = np.zeros(max(1, n_act))
        self._res = ffi.new("sg_refine_result *")
        self._res.x = ffi.cast("double *", ffi.from_buffer(self.x))
        self._res.n_x = self.n_free
        self._res.per_action = ffi.cast("double *", ffi.from_buffer(self.per))
        self._res.n_per_action = n_act
        self._keep: list[Any] = []

    def set_arrays(self, x0: Any = None, lower: Any = None, upper: Any = None) -> None:
        self._keep = []
        for name, arr in (("x0", x0), ("lower", lower), ("upper", upper)):
            a = _array(arr, self.n_free, name)
            if a is None:
                setattr(self.opts, name, ffi.NULL)
            else:
                self._keep.append(a)
                setattr(self.opts, name, ffi.cast("double *", ffi.from_buffer(a)))

    def call(self) -> int:
        """One sg_refine call; returns the status code (no exception)."""
        return int(_native.lib().sg_refine(self.chain.c_chain, self.opts, self._ws, self.ws_bytes,
                                           self._res))

    def run(self) -> RefineResult:
        code = self.call()
        if code not in (0, SG_E_NOT_CONVERGED):
            check(code, f"refine ({self.strategy}, mode {self.mode})")
        r = self._res
        return RefineResult(
            strategy=self.strategy, mode=self.mode, x=self.x[: self.n_free].copy(),
            total=float(r.total), per_action=self.per[: len(self.chain.actions)].copy(),
            evaluations=int(r.evaluations), nodes=int(r.nodes), objectives=int(r.objectives),
            certified=bool(r.certified), lower_bound=float(r.lower_bound),
            status=_native.status_text(code)[0])


def refine(chain: "ActionChain", strategy: str = "refined", budget: int = 4000, seed: int = 1,
           horizon: int | None = None, mode: str = "default", first_action: int = 0,
           x0: Sequence[float] | np.ndarray | None = None,
           lower: Sequence[float] | np.ndarray | None = None,
           upper: Sequence[float] | np.ndarray | None = None, **kw: Any) -> RefineResult:
    """Refine the chain's free parameters with libsubgoal's sg_refine (the chain is not
    changed). Raises SubgoalError on errors; an exact run that ran out of budget returns with
    certified=False and status "SG_E_NOT_CONVERGED"."""
    r = Refiner(chain, mode=mode, strategy=strategy, budget=budget, seed=seed, horizon=horizon,
                first_action=first_action, **kw)
    r.set_arrays(x0, lower, upper)
    return r.run()


def commit(chain: "ActionChain", action: int, x: Sequence[float] | np.ndarray) -> np.ndarray:
    """Receding horizon: bind the free ids that action `action` reads to their values in x
    (sg_refine_commit) and return x without them. Rebind measured values with chain.bind."""
    xv = np.ascontiguousarray(x, dtype=np.float64).copy()
    if xv.shape != (chain.n_free,):
        raise ValueError(f"x: expected {chain.n_free} values, got {xv.shape}")
    n_out = ffi.new("size_t *")
    check(_native.lib().sg_refine_commit(chain.c_chain, action,
                                         ffi.cast("double *", ffi.from_buffer(xv)), xv.size,
                                         n_out), f"commit action {action + 1}")
    return xv[: n_out[0]].copy()


BENCH_BOUND = {1: 0.5, 2: 0.25, 3: 0.75}
BENCH_IDS = [[1, 11, 12, 13, 14], [14, 21, 22, 23, 2], [23, 31, 32, 33, 3]]


def _random_trees(rng: np.random.Generator, n_leaves: tuple[int, int], intercept: float,
                  coef_scale: float) -> list[Any]:
    from subgoal.model_format import random_tree
    return [random_tree(rng, 5, int(rng.integers(n_leaves[0], n_leaves[1] + 1)), (0.0, 1.0),
                        name="direct5", clamp=True, coef_scale=coef_scale, intercept=intercept)
            for _ in BENCH_IDS]


def random_problem(rng: np.random.Generator, n_leaves: tuple[int, int] = (16, 32),
                   intercept: float = 5.0, coef_scale: float = 1.0) -> "ActionChain":
    """A random refinement problem as in the benchmark: three direct5 actions over 10 free
    parameters in [0, 1] (consecutive actions share one: 4 + 3 + 3 free), each with a random
    model tree of 16..32 leaves (leaf models: intercept + N(0, coef_scale) slopes); the trees'
    clamp ranges are [0, 1]."""
    from subgoal.chain import ActionChain
    from subgoal.tables import ModelTable

    chain = ActionChain(max_actions=3, max_ids=16)
    for i, v in BENCH_BOUND.items():
        chain.bind(i, v)
    for i in sorted({i for a in BENCH_IDS for i in a} - set(BENCH_BOUND)):
        chain.set_free(i, 0.0, 1.0)
    for k, (a, tree) in enumerate(zip(BENCH_IDS, _random_trees(rng, n_leaves, intercept,
                                                               coef_scale))):
        chain.add("direct5", a, ModelTable(tree.to_bytes(), f"random tree {k + 1}"), f"a{k + 1}")
    return chain


def write_random_problem(rng: np.random.Generator, directory: str | Path, name: str = "problem",
                         **kw: Any) -> Path:
    """The same kind of problem as random_problem, written as a chain file with its model
    tables beside it (for `subgoal refine`). Returns the chain file's path."""
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    trees = _random_trees(rng, kw.get("n_leaves", (16, 32)), kw.get("intercept", 5.0),
                          kw.get("coef_scale", 1.0))
    params: dict[str, Any] = {str(i): {"value": v} for i, v in BENCH_BOUND.items()}
    for i in sorted({i for a in BENCH_IDS for i in a} - set(BENCH_BOUND)):
        params[str(i)] = {"range": [0.0, 1.0]}
    actions = []
    for k, (ids, tree) in enumerate(zip(BENCH_IDS, trees), 1):
        tree.write(directory / f"{name}-a{k}.sgmt")
        actions.append({"type": "direct5", "ids": ids, "model": f"{name}-a{k}.sgmt",
                        "label": f"a{k}"})
    path = directory / f"{name}.json"
    path.write_text(json.dumps({"params": params, "actions": actions}, indent=2) + "\n")
    return path


def relative_gap(value: float, reference: float) -> float:
    return (value - reference) / max(abs(reference), 1e-12) if math.isfinite(value) else math.inf

"""Subgoal refinement from Python: the onboard optimiser of libsubgoal (subgoal/refine.h).

    result = refine(chain, strategy="refined", seed=1)     # budget: sg_refine_defaults'
    result.x, result.total, result.per_action, result.evaluations, result.certified
    result.reverted                  # variables the acceptance rule set back (refine.h)

Strategies: "default" (fixed default values), "greedy" (each action's own free parameters
for that action alone, in order), "refined" (the sum over the current and the next `horizon`
actions; None = the whole rest of the chain). Modes: "default" (branch and bound when every
action is structured: direct<n> types, reach with bound way-points; iterated local search
otherwise), "ga" (the paper's GA), "exact" (branch and bound with a certificate, structured
actions only). docs/refine.md explains the methods and their guarantees. Every option left out
takes the value of libsubgoal's sg_refine_defaults (`defaults()`), the one definition of them;
the names and codes are the header's enumerators.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from typing import TYPE_CHECKING, Any, Sequence

import numpy as np

from subgoal.core import _native
from subgoal.core._native import check, ffi

if TYPE_CHECKING:
    from subgoal.core.chain import ActionChain

MODES = ("default", "ga", "exact")          # sg_refine_mode: SG_REFINE_<NAME>
STRATEGIES = ("refined", "greedy", "default")  # sg_refine_strategy: SG_STRATEGY_<NAME>


def _enum(prefix: str, name: str) -> int:
    return int(getattr(_native.lib(), f"{prefix}{name.upper()}"))


@dataclass(frozen=True)
class Defaults:
    """sg_refine_defaults() of libsubgoal: the options every caller starts from."""
    budget: int
    seed: int
    horizon: int
    population: int
    stall: int
    max_depth: int
    tolerance: float
    max_actions: int
    accept_fraction: float


@lru_cache(maxsize=None)
def defaults() -> Defaults:
    o = ffi.new("sg_refine_options *")
    _native.lib().sg_refine_defaults(o)
    return Defaults(int(o.budget), int(o.seed), int(o.horizon), int(o.population), int(o.stall),
                    int(o.max_depth), float(o.tolerance), int(o.max_actions),
                    float(o.accept_fraction))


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
    reverted: int = 0  # variables the acceptance rule set back to their start values


def _array(values: Sequence[float] | np.ndarray | None, n: int, what: str) -> Any:
    if values is None:
        return None
    arr = np.ascontiguousarray(values, dtype=np.float64)
    if arr.shape != (n,):
        raise ValueError(f"{what}: expected {n} values (one per free parameter), got {arr.shape}")
    return arr


def options(mode: str = "default", strategy: str = "refined", budget: int | None = None,
            seed: int | None = None, horizon: int | None = None, first_action: int = 0,
            population: int | None = None, stall: int | None = None,
            max_depth: int | None = None, tolerance: float | None = None,
            max_actions: int | None = None, black_box: bool = False,
            accept_fraction: float | None = None) -> Any:
    """A filled `sg_refine_options *` (without warm start and limits): sg_refine_defaults,
    then the options given. horizon None: the whole rest of the chain. accept_fraction: the
    acceptance rule's threshold as a fraction of the models' resolutions (0 turns it off)."""
    if mode not in MODES:
        raise ValueError(f"unknown refine mode {mode!r}; modes: {', '.join(MODES)}")
    if strategy not in STRATEGIES:
        raise ValueError(f"unknown strategy {strategy!r}; strategies: {', '.join(STRATEGIES)}")
    L = _native.lib()
    o = ffi.new("sg_refine_options *")
    L.sg_refine_defaults(o)
    o.mode = _enum("SG_REFINE_", mode)
    o.strategy = _enum("SG_STRATEGY_", strategy)
    o.horizon = L.SG_REFINE_HORIZON_ALL if horizon is None else int(horizon)
    o.first_action = int(first_action)
    for name, value in (("budget", budget), ("population", population), ("stall", stall),
                        ("max_depth", max_depth), ("max_actions", max_actions)):
        if value is not None:
            setattr(o, name, int(value))
    if seed is not None:
        o.seed = int(seed) & 0xFFFFFFFF
    if tolerance is not None:
        o.tolerance = float(tolerance)
    if accept_fraction is not None:
        o.accept_fraction = float(accept_fraction)
    o.flags = L.SG_REFINE_FLAG_BLACK_BOX if black_box else 0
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
                             "tolerance >= 0, accept_fraction >= 0)")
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
        if code not in (0, _native.lib().SG_E_NOT_CONVERGED):
            check(code, f"refine ({self.strategy}, mode {self.mode})")
        r = self._res
        return RefineResult(
            strategy=self.strategy, mode=self.mode, x=self.x[: self.n_free].copy(),
            total=float(r.total), per_action=self.per[: len(self.chain.actions)].copy(),
            evaluations=int(r.evaluations), nodes=int(r.nodes), objectives=int(r.objectives),
            certified=bool(r.certified), lower_bound=float(r.lower_bound),
            status=_native.status_text(code)[0], reverted=int(r.reverted))


def refine(chain: "ActionChain", strategy: str = "refined", budget: int | None = None,
           seed: int | None = None,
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

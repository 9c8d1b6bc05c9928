"""Property tests (hypothesis) of the branch and bound's reported lower bound (issue 18): on small
direct-type problems whose optimum a brute force over numpy's predictor finds (test_refine's
small_problem and brute_force: two direct2 actions over three free ids), for any budget,

  * the lower bound never exceeds the true optimum, and never the total it reports;
  * the total is never below the optimum;
  * a search stopped on its budget (not certified) reports a lower bound strictly below its
    total: it must not claim a zero gap it has not proved;
  * a certified search has the optimum, within the tolerance of its gap."""

from __future__ import annotations

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from hypothesis_settings import SLOW_PROPERTY
from subgoal.core.refine import defaults, refine
from test_refine import brute_force, small_problem


def check_bounds(seed: int, budget: int, mode: str = "exact") -> tuple[bool, float]:
    chain, trees = small_problem(np.random.default_rng(seed))
    best = brute_force(trees)
    r = refine(chain, mode=mode, budget=budget)
    scale = max(1.0, abs(best))
    assert r.lower_bound <= best + 1e-9 * scale, (seed, budget, r.lower_bound, best)
    assert r.lower_bound <= r.total + 1e-12 * scale
    assert r.total >= best - 1e-9 * scale, (seed, budget, r.total, best)
    if r.certified:
        assert r.status == "SG_OK"
        assert r.total - r.lower_bound <= defaults().tolerance * scale + 1e-12
        assert abs(r.total - best) <= defaults().tolerance * scale + 1e-9
    else:
        # exact mode says so in its status; the default mode returns its best point as usual
        assert r.status == ("SG_E_NOT_CONVERGED" if mode == "exact" else "SG_OK")
        assert r.lower_bound < r.total, (seed, budget, r.lower_bound, r.total)
    return r.certified, r.total - r.lower_bound


@SLOW_PROPERTY
@given(seed=st.integers(0, 2 ** 32 - 1),
       budget=st.one_of(st.integers(1, 40), st.integers(41, 400), st.just(20000)))
def test_lower_bound_is_sound_at_any_budget(seed: int, budget: int) -> None:
    check_bounds(seed, budget)


@SLOW_PROPERTY
@given(seed=st.integers(0, 2 ** 32 - 1), budget=st.integers(1, 400))
def test_default_mode_bound_is_sound(seed: int, budget: int) -> None:
    """The default mode on direct types runs the same branch and bound."""
    check_bounds(seed, budget, mode="default")


def test_searches_stopped_part_way_leave_a_gap() -> None:
    """Deterministic companion of the properties: small budgets stop every search part-way
    (not certified, a strictly positive gap), the full budget certifies every one."""
    stopped = [check_bounds(seed, 4) for seed in range(12)]
    assert all(not c and gap > 0 for c, gap in stopped)
    assert all(check_bounds(seed, 20000)[0] for seed in range(12))

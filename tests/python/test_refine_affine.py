"""Refinement through affine references over free ranges across 0 (issue 12): generated 10-D
problems (tests/python/refine_problems.py, affine_problem: angles in [-pi, pi] read as
theta / 2pi + 0.5, ranges [-0.5, 0.5] read as x + 0.5, so the trees' thresholds near 0.5 split
the boxes near x = 0, where a walk of nextafter steps from the inverse fell short). The
reference is the exact optimum by enumeration over numpy's predictor (affine_optimum), not the
C code: the default refinement must find it, certified, and its lower bound must hold."""

from __future__ import annotations

import numpy as np
import pytest

from refine_problems import affine_optimum, affine_problem
from subgoal.core.refine import refine

# seeds of the generator; problems 21, 27 and 34 of seed 1 made the old split give up after
# 2-4 evaluations with gaps of 2.5, 2.0 and 9.1
SEEDS = (1, 2, 3)
PER_SEED = 4


@pytest.mark.parametrize("seed", SEEDS)
def test_default_refine_finds_the_enumerated_optimum(seed: int) -> None:
    rng = np.random.default_rng(seed)
    for k in range(PER_SEED):
        chain, trees, kinds = affine_problem(rng)
        best = affine_optimum(trees, kinds)
        scale = max(1.0, abs(best))
        for mode in ("default", "exact"):
            r = refine(chain, mode=mode)
            assert r.certified and r.status == "SG_OK", (seed, k, mode, r.evaluations)
            assert abs(r.total - best) <= 1e-9 * scale, (seed, k, mode, r.total, best)
            assert r.lower_bound <= best + 1e-9 * scale
            lo, hi = chain.bounds().T
            assert np.all(r.x >= lo) and np.all(r.x <= hi)


def test_the_problems_that_failed() -> None:
    """Problems 21, 27 and 34 of seed 1, on which the old split failed: found and certified."""
    rng = np.random.default_rng(1)
    problems = [affine_problem(rng) for _ in range(35)]
    for k in (21, 27, 34):
        chain, trees, kinds = problems[k]
        best = affine_optimum(trees, kinds)
        r = refine(chain)
        assert r.certified and abs(r.total - best) <= 1e-9 * max(1.0, abs(best)), (k, r.total)
        assert r.evaluations > 4


def test_crossings_are_enumerated_on_both_sides() -> None:
    """The reference's own crossing (refine_problems._crossing) meets its definition at the
    hardest places: thresholds at and one ulp around 0.5 for x + 0.5 over [-0.5, 0.5]."""
    from refine_problems import _crossing
    for t in (0.5, np.nextafter(0.5, 1.0), np.nextafter(0.5, 0.0), 0.50003):
        c, n = _crossing(1.0, 0.5, -0.5, 0.5, float(t))
        assert c + 0.5 <= t < n + 0.5 and np.nextafter(c, 1.0) == n
    assert _crossing(1.0, 0.5, -0.5, 0.5, 2.0) == []

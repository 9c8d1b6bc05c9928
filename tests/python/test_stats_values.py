"""Edge cases of the paired statistics (subgoal.reports.stats) where the documented value comes
from the module's own guards, not from scipy: NaN without enough pairs, quietly."""

from __future__ import annotations

import math
import warnings

import pytest
from scipy.stats import ttest_rel

from subgoal.reports.stats import paired_p


@pytest.mark.parametrize("g, r", [([], []), ([2.0], [1.0]), ([1.0], [1.0]),
                                  ([2.0, 3.0], [2.0, 3.0])])
def test_paired_p_is_nan_without_two_pairs_or_any_difference(g: list[float],
                                                               r: list[float]) -> None:
    """Fewer than 2 pairs, or no difference at all: NaN, returned by the guard without scipy's
    division-by-zero RuntimeWarning (one pair has no variance to test)."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert math.isnan(paired_p(g, r))


def test_paired_p_with_two_pairs_is_scipys() -> None:
    """Two differing pairs are enough: scipy's two-sided paired t-test of refined against greedy."""
    g, r = [10.0, 12.0], [9.0, 10.5]
    assert paired_p(g, r) == pytest.approx(float(ttest_rel(r, g).pvalue), rel=1e-12)
    assert 0.0 < paired_p(g, r) < 1.0

"""The statistics of Table II, on paired executed times (one pair per episode): the improvement
of refined over greedy with a bootstrap confidence interval, the paired t-test, and how much of
what the executed oracle leaves to gain refinement takes.

    improvement(t_greedy, t_refined)                   1 - mean(t_refined) / mean(t_greedy)
    improvement_ci(t_greedy, t_refined)                95 % percentile bootstrap over episodes
    paired_p(t_greedy, t_refined)                      two-sided, scipy.stats.ttest_rel
    efficiency(t_greedy, t_refined, t_oracle)          (mean t_g - mean t_r) / (mean t_g - mean t_o)
"""

from __future__ import annotations

import math
from typing import Sequence

import numpy as np

BOOTSTRAP = 4000        # resamples of the confidence interval
BOOTSTRAP_SEED = 20261216


def _pair(a: Sequence[float], b: Sequence[float]) -> tuple[np.ndarray, np.ndarray]:
    x, y = np.asarray(a, float), np.asarray(b, float)
    if x.shape != y.shape or x.ndim != 1:
        raise ValueError(f"paired samples need equal lengths, got {x.shape} and {y.shape}")
    return x, y


def improvement(t_greedy: Sequence[float], t_refined: Sequence[float]) -> float:
    """1 - mean(t_refined) / mean(t_greedy) over the pairs (NaN without pairs)."""
    g, r = _pair(t_greedy, t_refined)
    return float(1.0 - r.mean() / g.mean()) if len(g) else math.nan


def improvement_ci(t_greedy: Sequence[float], t_refined: Sequence[float],
                   level: float = 0.95, resamples: int = BOOTSTRAP,
                   seed: int = BOOTSTRAP_SEED) -> tuple[float, float]:
    """The percentile bootstrap interval of improvement(): episodes resampled with their pairs
    (deterministic for a seed)."""
    g, r = _pair(t_greedy, t_refined)
    if len(g) < 2:
        return (math.nan, math.nan)
    rng = np.random.default_rng(seed)
    idx = rng.integers(0, len(g), size=(resamples, len(g)))
    values = 1.0 - r[idx].mean(axis=1) / g[idx].mean(axis=1)
    lo, hi = np.quantile(values, [(1 - level) / 2, (1 + level) / 2])
    return (float(lo), float(hi))


def paired_p(t_greedy: Sequence[float], t_refined: Sequence[float]) -> float:
    """Two-sided p-value of the paired t-test (NaN with fewer than 2 pairs or no difference)."""
    from scipy.stats import ttest_rel
    g, r = _pair(t_greedy, t_refined)
    if len(g) < 2 or np.all(g == r):
        return math.nan
    return float(ttest_rel(r, g).pvalue)


def efficiency(t_greedy: Sequence[float], t_refined: Sequence[float],
               t_oracle: Sequence[float]) -> float:
    """The share of the oracle's gain over greedy that refined takes: (mean t_g - mean t_r) /
    (mean t_g - mean t_o); NaN when the oracle is not faster than greedy on these episodes."""
    g, r = _pair(t_greedy, t_refined)
    _, o = _pair(t_greedy, t_oracle)
    if not len(g) or not o.mean() < g.mean():
        return math.nan
    return float((g.mean() - r.mean()) / (g.mean() - o.mean()))

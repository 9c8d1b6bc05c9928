"""The statistics of Table II on hand-made outcomes with known values: the improvement, its
bootstrap interval, the paired p-value against scipy.stats.ttest_rel, the efficiency, the
pairing of episodes across strategies and seeds, the failure counts and the verdict."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.stats import ttest_rel

from subgoal.reports import stats
from subgoal.reports.episodes import Outcome
from subgoal.reports.table2 import summarise


def test_improvement_and_efficiency_by_hand() -> None:
    g, r, o = [10.0, 12.0, 14.0], [9.0, 11.0, 13.0], [8.0, 10.0, 12.0]
    assert stats.improvement(g, r) == pytest.approx(1 - 11.0 / 12.0)
    # refined takes 1 s of the 2 s the oracle finds: half of it
    assert stats.efficiency(g, r, o) == pytest.approx(0.5)
    assert math.isnan(stats.efficiency(g, r, g))         # nothing to gain: undefined
    assert stats.efficiency(g, g, o) == 0.0
    assert stats.efficiency(g, o, o) == pytest.approx(1.0)
    with pytest.raises(ValueError):
        stats.improvement([1.0, 2.0], [1.0])


def test_paired_p_is_scipys_and_the_sign_matters() -> None:
    rng = np.random.default_rng(3)
    g = rng.uniform(9, 12, 40)
    r = g - rng.normal(0.2, 0.3, 40)
    assert stats.paired_p(g, r) == pytest.approx(ttest_rel(r, g).pvalue)
    assert stats.paired_p(g, r) == stats.paired_p(r, g)             # two-sided
    assert stats.improvement(g, r) > 0 > stats.improvement(r, g)
    assert math.isnan(stats.paired_p(g, g)) and math.isnan(stats.paired_p([1.0], [2.0]))


def test_bootstrap_interval_covers_and_is_deterministic() -> None:
    rng = np.random.default_rng(4)
    g = rng.uniform(9, 12, 60)
    r = g * (1 - rng.normal(0.05, 0.02, 60))
    lo, hi = stats.improvement_ci(g, r)
    assert lo < stats.improvement(g, r) < hi and 0.03 < lo < hi < 0.07
    assert stats.improvement_ci(g, r) == (lo, hi)
    assert stats.improvement_ci(g, r, seed=5) != (lo, hi)
    # a sample with no spread has a point interval
    assert stats.improvement_ci([10.0] * 5, [9.0] * 5) == pytest.approx((0.1, 0.1))


def _o(k: int, seed: int, strategy: str, t: float, ok: bool = True) -> Outcome:
    return Outcome("soccer", k, seed, strategy, ok, "none" if ok else "step 1 a: lost_ball", t)


def test_summarise_pairs_episodes_and_counts_failures() -> None:
    outs = []
    times = {  # (seed, k): default, greedy, refined, oracle
        (0, 0): (12.0, 10.0, 9.0, 8.5), (0, 1): (13.0, 11.0, 10.5, 10.0),
        (1, 0): (12.5, 10.5, 10.0, 9.0), (1, 1): (14.0, 12.0, 11.0, 11.0)}
    for (seed, k), (d, g, r, o) in times.items():
        outs += [_o(k, seed, "default", d), _o(k, seed, "greedy", g), _o(k, seed, "refined", r)]
        if seed == 0:
            outs.append(_o(k, seed, "oracle", o))
    # a fifth episode where greedy failed: counted, but not paired
    outs += [_o(2, 0, "default", 11.0), _o(2, 0, "greedy", 0.0, ok=False), _o(2, 0, "refined", 9.0)]
    row = summarise("soccer", outs)
    assert (row["n"], row["n_paired"], row["seeds"]) == (5, 4, [0, 1])
    g = [10.0, 11.0, 10.5, 12.0]
    r = [9.0, 10.5, 10.0, 11.0]
    assert row["t_greedy"] == pytest.approx(np.mean(g)) and row["t_refined"] == np.mean(r)
    assert row["improvement"] == pytest.approx(1 - np.mean(r) / np.mean(g))
    assert row["p_value"] == pytest.approx(ttest_rel(r, g).pvalue)
    assert row["failures_greedy"] == 1 and row["failures_refined"] == 0
    assert row["failure_reasons_greedy"] == {"lost_ball": 1}
    # the oracle and the efficiency over seed 0's paired episodes only
    assert row["n_oracle"] == 2 and row["t_oracle"] == pytest.approx(9.25)
    assert row["efficiency"] == pytest.approx((10.5 - 9.75) / (10.5 - 9.25))
    assert row["per_seed"]["1"]["p_value"] == pytest.approx(
        ttest_rel([10.0, 11.0], [10.5, 12.0]).pvalue)
    assert row["refined_faster"] == 4 and row["refined_slower"] == 0
    v = row["verdict"]
    assert v["meets_paper_improvement"] is (row["improvement"] >= 0.066)
    assert not v["p_below_goal_every_seed"]      # two pairs per seed cannot reach p < 0.01
    assert v["efficiency_meets_goal"] is False


def test_fig3_heading_gap_wraps_around_pi() -> None:
    from subgoal.reports.fig3 import heading_gap

    assert heading_gap(0.0, math.radians(40.0)) == pytest.approx(40.0)
    assert heading_gap(math.radians(170.0), math.radians(-170.0)) == pytest.approx(20.0)
    assert heading_gap(-math.pi, math.pi) == pytest.approx(0.0, abs=1e-9)
    assert heading_gap(0.0, math.pi) == pytest.approx(180.0)


def test_fig3_episode_is_the_first_whose_choices_differ(tmp_path) -> None:
    """The default episode of Figure 3 is computed: the first of the seed whose greedy and
    refined approach headings (sg_refine on the episode's chain, as the figure) differ by more
    than MIN_HEADING_GAP_DEG; every earlier episode differs by less."""
    from subgoal.core.refine import refine
    from subgoal.reports.fig3 import MIN_HEADING_GAP_DEG, figure3
    from subgoal.run.scenarios import build, load_models

    models = load_models("soccer")
    _, values = figure3(None, seed=1, out=tmp_path / "fig3.png")
    chosen = int(values["episode"])
    assert (tmp_path / "fig3.png").stat().st_size > 10_000
    gaps = []
    for k in range(chosen + 1):
        chain = build("soccer", k, 1, models).chain
        g = refine(chain, strategy="greedy", seed=1).x[0]
        r = refine(chain, strategy="refined", seed=1, horizon=1).x[0]
        d = abs(r - g) % (2 * math.pi)
        gaps.append(math.degrees(min(d, 2 * math.pi - d)))
    assert all(gap <= MIN_HEADING_GAP_DEG for gap in gaps[:-1]) and gaps[-1] > MIN_HEADING_GAP_DEG
    assert math.degrees(abs(values["refined_angle"] - values["greedy_angle"])) > 0
    _, fixed = figure3(0, seed=1, out=tmp_path / "fig3_0.png")  # --episode K: that episode
    assert fixed["episode"] == 0.0

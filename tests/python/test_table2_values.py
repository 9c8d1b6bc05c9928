"""Table II by value, beyond test_reports.py: every column of summarise() on hand-made outcomes
with known numbers (the smoothness, prediction and oracle columns, the default strategy's time,
the interval, per seed, per letter of manipulation, ties of refined and greedy), the verdict at
its thresholds and in each of its three wordings, and the bootstrap interval against the exact
bootstrap distribution (every resample enumerated)."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from scipy.stats import ttest_rel

from subgoal.reports import stats
from subgoal.reports.episodes import Outcome
from subgoal.reports.table2 import EFFICIENCY_GOAL, P_GOAL, PAPER, summarise, verdict


def out(k: int, seed: int, strategy: str, t: float, ok: bool = True, scenario: str = "soccer",
        **kw: object) -> Outcome:
    return Outcome(scenario, k, seed, strategy, ok, "none" if ok else "step 1 a: lost_ball", t,
                   **kw)  # type: ignore[arg-type]


# --- the bootstrap interval -------------------------------------------------------------------

def exact_bootstrap(g: list[float], r: list[float]) -> np.ndarray:
    """improvement() of every one of the n^n resamples (equally likely)."""
    g, r = np.asarray(g), np.asarray(r)
    idx = np.array(list(itertools.product(range(len(g)), repeat=len(g))))
    return 1.0 - r[idx].mean(axis=1) / g[idx].mean(axis=1)


@pytest.mark.parametrize("level", [0.95, 0.5, 0.8])
def test_interval_is_the_percentile_interval_of_the_bootstrap(level: float) -> None:
    g = [10.0, 12.0, 9.0, 11.0, 14.0]
    r = [9.0, 12.5, 8.0, 10.0, 13.0]
    values = exact_bootstrap(g, r)
    lo, hi = stats.improvement_ci(g, r, level=level)
    # the share of the exact bootstrap distribution below each end: (1 -+ level) / 2, within
    # the sampling error of 4000 resamples
    for end, q in ((lo, (1 - level) / 2), (hi, (1 + level) / 2)):
        a, b = float(np.mean(values < end - 1e-12)), float(np.mean(values <= end + 1e-12))
        assert a - 0.012 <= q <= b + 0.012, (level, end, q, a, b)
    assert lo < stats.improvement(g, r) < hi


def test_interval_resamples_every_episode_uniformly() -> None:
    """Three episodes of which only the first improves by 3 s: all three drawn from the first
    (probability 1/27 > 2.5 %) is the top of the interval, none of them (8/27) the bottom; and
    the mirror image for an episode that worsens."""
    assert stats.improvement_ci([10.0] * 3, [7.0, 10.0, 10.0]) == pytest.approx((0.0, 0.3))
    assert stats.improvement_ci([10.0] * 3, [10.0, 13.0, 10.0]) == pytest.approx((-0.3, 0.0))


def test_interval_needs_two_pairs_and_takes_the_documented_defaults() -> None:
    assert all(math.isnan(v) for v in stats.improvement_ci([10.0], [9.0]))
    assert all(math.isnan(v) for v in stats.improvement_ci([], []))
    lo, hi = stats.improvement_ci([10.0, 12.0], [9.0, 12.0])
    assert 0.0 <= lo < hi <= 0.1
    g, r = [10.0, 12.0, 9.0, 11.0], [9.0, 12.5, 8.0, 10.0]
    assert stats.BOOTSTRAP == 4000 and stats.BOOTSTRAP_SEED == 20261216
    assert stats.improvement_ci(g, r) == stats.improvement_ci(g, r, 0.95, 4000, 20261216)


# --- summarise: every column ------------------------------------------------------------------

def soccer_outcomes() -> list[Outcome]:
    """Two seeds, three paired episodes each; seed 0 with the oracle; one episode where the
    default failed, one where refined failed (unpaired), one with a NaN jerk."""
    o: list[Outcome] = []
    rows = {  # (seed, k): (default, greedy, refined, oracle)
        (0, 0): (12.0, 10.0, 9.0, 8.0), (0, 1): (13.0, 11.0, 11.5, 10.0),
        (0, 2): (None, 10.0, 10.0, 9.5), (1, 0): (12.5, 10.5, 10.0, None),
        (1, 1): (14.0, 12.0, 11.0, None), (1, 2): (11.0, 9.0, 8.0, None)}
    for (seed, k), (d, g, r, orc) in rows.items():
        base = 10 * seed + k
        o.append(out(k, seed, "default", d if d else 0.0, ok=d is not None,
                     transition_speeds=[0.0], jerk=1.0 + base, predicted=20.0 + base,
                     refine_ms=0.5))
        o.append(out(k, seed, "greedy", g, transition_speeds=[0.1, 0.3], jerk=2.0 + base,
                     predicted=g - 0.5, refine_ms=1.0 + base))
        o.append(out(k, seed, "refined", r, transition_speeds=[0.25],
                     jerk=math.nan if base == 1 else 3.0 + base, predicted=r - 0.25,
                     refine_ms=2.0 + base))
        if orc is not None:
            o.append(out(k, seed, "oracle", orc, runs=10 + k))
    o += [out(3, 1, "default", 12.0), out(3, 1, "greedy", 10.0),
          out(3, 1, "refined", 0.0, ok=False)]
    return o


def test_summarise_every_column_by_value() -> None:
    row = summarise("soccer", soccer_outcomes())
    keys = [(0, 0), (0, 1), (0, 2), (1, 0), (1, 1), (1, 2)]            # the paired episodes
    g = np.array([10.0, 11.0, 10.0, 10.5, 12.0, 9.0])
    r = np.array([9.0, 11.5, 10.0, 10.0, 11.0, 8.0])
    assert (row["n"], row["n_paired"], row["seeds"]) == (7, 6, [0, 1])
    assert row["t_greedy"] == pytest.approx(g.mean()) and row["t_refined"] == pytest.approx(r.mean())
    # the default over the paired episodes where it succeeded too (not (0, 2))
    assert row["t_default"] == pytest.approx(np.mean([12.0, 13.0, 12.5, 14.0, 11.0]))
    assert row["improvement"] == pytest.approx(1 - r.mean() / g.mean())
    assert row["improvement_ci"] == list(stats.improvement_ci(g, r))
    assert row["p_value"] == pytest.approx(ttest_rel(r, g).pvalue)
    for s, idx in (("0", [0, 1, 2]), ("1", [3, 4, 5])):
        ps = row["per_seed"][s]
        assert ps["n"] == 3
        assert ps["improvement"] == pytest.approx(1 - r[idx].mean() / g[idx].mean())
        assert ps["p_value"] == pytest.approx(ttest_rel(r[idx], g[idx]).pvalue)
    # one slower by 0.5 s, one tie, four faster
    assert (row["refined_faster"], row["refined_slower"]) == (4, 1)
    assert [row[f"failures_{s}"] for s in ("default", "greedy", "refined")] == [1, 0, 1]
    assert row["failure_reasons_refined"] == {"lost_ball": 1}
    # smoothness and predictions: means over the paired episodes
    assert row["transition_speed_greedy"] == pytest.approx(0.2)
    assert row["transition_speed_refined"] == pytest.approx(0.25)
    base = np.array([10 * s + k for s, k in keys], dtype=float)
    assert row["jerk_greedy"] == pytest.approx(np.mean(2.0 + base))
    assert row["jerk_refined"] == pytest.approx(np.mean(3.0 + base[base != 1]))   # NaN skipped
    assert row["jerk_default"] == pytest.approx(np.mean(1.0 + base))
    assert row["predicted_refined"] == pytest.approx(np.mean(r - 0.25))
    assert row["predicted_greedy"] == pytest.approx(np.mean(g - 0.5))
    assert row["refine_ms_refined"] == pytest.approx(np.mean(2.0 + base))
    assert row["refine_ms_default"] == pytest.approx(0.5)
    # the oracle over seed 0's three paired episodes
    assert row["n_oracle"] == 3 and row["t_oracle"] == pytest.approx(np.mean([8.0, 10.0, 9.5]))
    assert row["t_greedy_oracle_episodes"] == pytest.approx(np.mean(g[:3]))
    assert row["t_refined_oracle_episodes"] == pytest.approx(np.mean(r[:3]))
    assert row["oracle_gain"] == pytest.approx(1 - 27.5 / 31.0)
    assert row["efficiency"] == pytest.approx((31.0 - 30.5) / (31.0 - 27.5))
    assert row["oracle_runs"] == pytest.approx(11.0)
    assert row["paper"] == PAPER["soccer"] and row["verdict"] == verdict(row)


def test_ties_within_a_nanosecond_are_neither_faster_nor_slower() -> None:
    g = 10.0
    cases = [(g, 0, 0), (g - 1e-9, 0, 0), (g + 1e-9, 0, 0), (g - 3e-9, 1, 0), (g + 3e-9, 0, 1),
             (g - 0.5, 1, 0), (g + 0.5, 0, 1)]
    for r, faster, slower in cases:
        row = summarise("soccer", [out(0, 0, "default", 12.0), out(0, 0, "greedy", g),
                                   out(0, 0, "refined", r)])
        assert (row["refined_faster"], row["refined_slower"]) == (faster, slower), r


def test_failure_reasons_are_the_last_part_of_the_text() -> None:
    o = [out(0, 0, "default", 1.0), out(0, 0, "greedy", 1.0), out(0, 0, "refined", 1.0),
         out(1, 0, "default", 1.0), out(1, 0, "greedy", 1.0),
         Outcome("soccer", 1, 0, "refined", False, "step 2 dribbleBall: executive: timeout", 0.0),
         Outcome("soccer", 2, 0, "refined", False, "step 1 approachBall: timeout", 0.0),
         out(2, 0, "default", 1.0), out(2, 0, "greedy", 1.0)]
    row = summarise("soccer", o)
    assert row["failure_reasons_refined"] == {"timeout": 2} and row["failures_refined"] == 2
    assert row["failure_reasons_greedy"] == {} and row["n_paired"] == 1


def test_manipulation_per_letter() -> None:
    o: list[Outcome] = []
    for i, sc in enumerate(("arm_F", "arm_W", "arm_A", "arm_M")):
        for k in range(2):
            t = 5.0 + i + 0.25 * k
            o += [out(k, 0, "default", t + 1, scenario=sc, ok=k == 0, waypoint_miss=0.5),
                  out(k, 0, "greedy", t, scenario=sc, waypoint_miss=0.01 * (i + 1)),
                  out(k, 0, "refined", t - 0.1, scenario=sc, waypoint_miss=0.002 * (i + 1)),
                  out(k, 0, "oracle", t - 0.2 - k, scenario=sc, ok=k == 1)]
    row = summarise("manipulation", o)
    assert list(row["per_letter"]) == ["F", "W", "A", "M"]
    for i, letter in enumerate("FWAM"):
        v = row["per_letter"][letter]
        assert v["n"] == 2
        assert v["t_greedy"] == pytest.approx(5.125 + i)
        assert v["t_refined"] == pytest.approx(5.025 + i)
        assert v["t_default"] == pytest.approx(6.0 + i)          # k = 0 only
        assert v["t_oracle"] == pytest.approx(5.25 + i - 1.2)    # k = 1 only
    assert row["waypoint_miss_greedy"] == pytest.approx(0.025)
    assert row["waypoint_miss_refined"] == pytest.approx(0.005)
    assert row["waypoint_miss_default"] == pytest.approx(0.5)   # over the paired episodes
    assert "per_letter" not in summarise("soccer", soccer_outcomes())


# --- the verdict --------------------------------------------------------------------------------

def verdict_row(improvement: float, oracle_gain: float, efficiency: float,
                per_seed: dict[str, tuple[float, float]], paper: float = 0.066) -> dict:
    return {"paper": {"improvement": paper}, "improvement": improvement,
            "oracle_gain": oracle_gain, "efficiency": efficiency,
            "per_seed": {s: {"improvement": i, "p_value": p} for s, (i, p) in per_seed.items()}}


def test_verdict_thresholds() -> None:
    assert (P_GOAL, EFFICIENCY_GOAL) == (0.01, 0.9)
    seeds = {"0": (0.05, 0.001), "1": (0.07, 0.009)}
    v = verdict(verdict_row(0.066, 0.066, 0.9, seeds))
    assert v["p_below_goal_every_seed"] and v["efficiency_meets_goal"]
    assert v["meets_paper_improvement"] and v["oracle_leaves_paper_improvement"]
    # each flag just misses its goal
    assert not verdict(verdict_row(0.066, 0.066, 0.9, {**seeds, "1": (0.07, 0.01)}))[
        "p_below_goal_every_seed"]
    assert not verdict(verdict_row(0.066, 0.066, 0.9, {**seeds, "1": (0.0, 0.001)}))[
        "p_below_goal_every_seed"]                      # significant, but no improvement
    assert not verdict(verdict_row(0.066, 0.066, 0.9, {**seeds, "1": (-0.01, 0.001)}))[
        "p_below_goal_every_seed"]
    assert not verdict(verdict_row(0.066, 0.066, 0.9, {**seeds, "1": (0.07, math.nan)}))[
        "p_below_goal_every_seed"]
    assert not verdict(verdict_row(0.066, 0.066, 0.9, {}))["p_below_goal_every_seed"]
    assert verdict(verdict_row(0.066, 0.066, 0.9, {"0": (0.01, 0.5 * P_GOAL)}))[
        "p_below_goal_every_seed"]
    assert not verdict(verdict_row(0.066, 0.066, 0.9, {"0": (0.01, 0.5)}))[
        "p_below_goal_every_seed"]
    low = verdict(verdict_row(0.0659, 0.0659, 0.8999, seeds))
    assert not low["meets_paper_improvement"] and not low["efficiency_meets_goal"]
    assert low["oracle_leaves_paper_improvement"] is False
    assert verdict(verdict_row(0.0659, 0.07, 0.95, seeds))["efficiency_meets_goal"]
    assert verdict(verdict_row(0.0659, 0.07, math.nan, seeds))["efficiency_meets_goal"] is False
    assert verdict(verdict_row(0.0659, math.nan, 0.5, seeds))[
        "oracle_leaves_paper_improvement"] is None


def test_verdict_wording() -> None:
    seeds = {"0": (0.05, 0.001)}
    assert verdict(verdict_row(0.07, 0.08, 0.9, seeds))["text"] == "meets the paper's 6.6 %"
    assert verdict(verdict_row(0.05, 0.055, 0.9, seeds))["text"] == (
        "below the paper's 6.6 %, and so is the oracle's 5.5 %: this simulator leaves less to gain")
    assert verdict(verdict_row(0.05, 0.08, 0.9, seeds))["text"] == (
        "below the paper's 6.6 % although the oracle gains 8.0 %: refinement leaves gain on the "
        "table")
    assert verdict(verdict_row(0.05, math.nan, 0.9, seeds))["text"].startswith(
        "below the paper's 6.6 % although the oracle gains nan %")


def test_significant_seeds_give_the_verdict() -> None:
    """Thirty pairs per seed with a steady 5 % gain: p far below 0.01 on every seed."""
    rng = np.random.default_rng(5)
    o: list[Outcome] = []
    for seed in (0, 1):
        for k in range(30):
            g = float(rng.uniform(9.0, 11.0))
            o += [out(k, seed, "default", g + 1), out(k, seed, "greedy", g),
                  out(k, seed, "refined", g * 0.95 + float(rng.normal(0, 0.02)))]
    row = summarise("soccer", o)
    assert all(v["p_value"] < 1e-10 and v["improvement"] > 0.04 for v in row["per_seed"].values())
    assert row["verdict"]["p_below_goal_every_seed"]
    assert row["verdict"]["oracle_leaves_paper_improvement"] is None   # no oracle here

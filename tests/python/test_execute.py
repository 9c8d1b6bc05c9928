"""Planning from the simulator's episodes, execution with receding horizon, Table II structure."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from subgoal.core.catalogue import action_type
from subgoal.run.execute import execute_chain, squared_jerk
from subgoal.learn import ModelTreeRegressor
from subgoal.run.episode_belief import belief_from_episode
from subgoal.run.scenarios import ACTION_TYPES, ARM_WAYPOINT_SPEED, build, load_models
from subgoal.sim.babble import babble
from subgoal.sim.episodes import episode


@pytest.fixture(scope="module")
def models_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """Small models learned from a little babbling (real learner, real simulator)."""
    d = tmp_path_factory.mktemp("models")
    for world, types in ACTION_TYPES.items():
        for t in types:
            rows = [r for r in babble(world, t, 80, seed=3) if r.success]
            X = np.array([action_type(t).features(np.array(r.params)) for r in rows])
            y = np.array([r.duration for r in rows])
            m = ModelTreeRegressor(min_samples_leaf=8).fit(X, y)
            (d / f"{world}-{t}.sgmt").write_bytes(m.to_table(name=t, clamp=True))
    return d


SOCCER_0 = """\
1: approachBall(
  1:x=1.223, 2:y=3.348, 3:phi=-2.472, 4:v=0, 11:xg=2.49, 12:yg=-0.7247, 13:phig=[-3.142,3.142], 14:vg=[0,0.3]
)
2: dribbleBall(
  11:x=2.49, 12:y=-0.7247, 13:phi=[-3.142,3.142], 14:v=[0,0.3], 21:xg=4.5, 22:yg=0, 23:phig=0, 24:vg=0
)"""


def test_soccer_episode_listing() -> None:
    ep = episode("soccer", 0, 0)
    b = belief_from_episode(ep)
    assert (b.robot.x, b.robot.y, b.ball) == (ep.state.x, ep.state.y, ep.state.ball)
    sc = build("soccer", 0, 0)
    assert sc.chain.listing() == SOCCER_0
    assert sc.plan is not None and sc.plan.plan_text() == \
        "1: (approachBall startpose ballpos)\n2: (dribbleBall ballpos goalpose)"


def test_kitchen_episode_chain_matches_the_episode() -> None:
    ep = episode("kitchen1", 0, 0)
    sc = build("kitchen1", 0, 0)
    assert [a.label for a in sc.chain.actions] == ["goToPose", "grip", "goToPose", "put"]
    table_a, table_b = ep.state.tables
    inst = sc.instantiation
    assert inst is not None
    # goal x of the first drive = table A's -x edge minus the free distance d (id 17)
    assert sc.chain.actions[0].refs[4] == (17, -1.0, pytest.approx(table_a.x - table_a.sx / 2))
    # grip's and put's targets are the cup and the delivery spot in the world (world frame)
    (cup,) = ep.state.cups
    place = ep.goal["deliveries"][0]["place"]
    grip, put = sc.chain.actions[1], sc.chain.actions[3]
    assert [inst.params[r[0]].spec.value for r in grip.refs[3:5]] == [cup.x, cup.y]  # type: ignore[union-attr]
    assert [inst.params[r[0]].spec.value for r in put.refs[3:5]] == list(place)  # type: ignore[union-attr]
    # grip starts where the drive ends: the same references for x, y, phi
    assert grip.refs[:3] == sc.chain.actions[0].refs[4:7]
    assert inst.params[5].spec.value == ep.state.q[0]          # type: ignore[union-attr]
    lo, hi = inst.params[17].spec.lo, inst.params[17].spec.hi  # type: ignore[union-attr]
    assert 0.40 < lo < hi < 0.80


def test_two_cups_plan_has_eight_steps() -> None:
    sc = build("kitchen2", 1, 0)
    assert [a.label for a in sc.chain.actions] == ["goToPose", "grip", "goToPose", "put"] * 2


def test_letter_chain_frees_the_inner_way_point_velocities() -> None:
    ep = episode("arm_W", 2, 0)
    sc = build("arm_W", 2, 0)
    n = len(ep.goal["waypoints"])
    assert len(sc.chain.actions) == n - 1
    assert sc.chain.free_ids == [10 * i + j for i in range(1, n - 1) for j in (3, 4)]
    # way-point 1 of W: q1 +0.3, q2 -1.2 rad: speeds along the stroke, in proportion
    w = ARM_WAYPOINT_SPEED
    assert sc.chain.free_info(0)[1:3] == pytest.approx((0.0, w * 0.25))
    assert sc.chain.free_info(1)[1:3] == pytest.approx((-w, 0.0))
    assert np.all(sc.chain.default_x() == 0.0)
    p = sc.chain.action_params(0, sc.chain.default_x())
    assert list(p[:2]) == pytest.approx(ep.goal["waypoints"][0])
    assert list(p[6:8]) == pytest.approx(ep.goal["waypoints"][1])


def test_receding_horizon_binds_measured_states(models_dir: Path) -> None:
    m = load_models("soccer", models_dir)
    sc = build("soccer", 1, 0, m)
    r = execute_chain(sc, "refined", budget=300)
    assert r.success, r.failure
    end = r.steps[0].end
    assert end is not None
    # dribbleBall starts where approachBall ended (measured), not where the plan said; its start
    # speed is the measured one clamped into its free range [0, 0.3] (the precondition)
    assert r.steps[1].params[:3] == [end.x, end.y, end.phi]
    assert r.steps[1].params[3] == min(max(end.v, 0.0), 0.3)
    assert end.x != pytest.approx(sc.episode.goal["ball"][0], abs=1e-6)
    assert r.steps[1].refine_evaluations == 0        # nothing left free after the approach
    assert r.total_time == pytest.approx(sum(s.duration for s in r.steps))


def test_receding_horizon_kitchen_binds_the_table_distance(models_dir: Path) -> None:
    m = load_models("kitchen", models_dir)
    sc = build("kitchen1", 0, 0, m)
    r = execute_chain(sc, "greedy", budget=300)
    assert len(r.steps) >= 2
    end = r.steps[0].end
    assert end is not None
    table_a = sc.episode.state.tables[0]
    edge = table_a.x - table_a.sx / 2
    lo, hi = sc.chain.free_info(sc.chain.free_index(17))[1:3]
    # grip starts at the measured base pose: x through d = edge - x, clamped into d's range
    d = min(max(edge - end.x, lo), hi)
    assert r.steps[1].params[0] == pytest.approx(edge - d, abs=1e-12)
    assert r.steps[1].params[1:3] == pytest.approx([end.y, end.phi], abs=1e-12)
    assert r.steps[1].params[5:7] == [end.q[0], end.q[1]]     # the arm as measured


def test_strategies_share_the_episode(models_dir: Path) -> None:
    m = load_models("arm2", models_dir)
    d = execute_chain(build("arm_F", 0, 0, m), "default", budget=300)
    g = execute_chain(build("arm_F", 0, 0, m), "greedy", budget=300)
    assert d.start == g.start
    assert all(s.refine_evaluations == 0 for s in d.steps)
    assert any(s.refine_evaluations > 0 for s in g.steps)
    assert max(abs(v) for s in d.steps for v in s.params[8:10]) == 0.0   # zero at way-points


def test_squared_jerk_of_a_known_profile() -> None:
    t = np.arange(0.0, 4.0, 0.02)
    v = 0.5 * t ** 2          # jerk 1 m/s^3 along x
    j = squared_jerk({"t": t, "v": v, "phi": np.zeros_like(t)})
    assert j == pytest.approx(t[-1] - t[0], rel=0.02)
    assert math.isnan(squared_jerk({}))


def test_table2_runs_every_scenario_with_the_oracle(models_dir: Path, tmp_path: Path) -> None:
    """The whole pipeline on a tiny run: two seeds, the oracle on one, every key of the JSON
    the Table II issue names; the values themselves are tested in test_reports.py."""
    from subgoal.reports.table2 import reproduce
    rows, md, js = reproduce(episodes=2, per_letter=1, seeds=(0, 1), oracle_seeds=(0,),
                             models=str(models_dir), budget=100, processes=2, out_dir=tmp_path,
                             progress=False)
    data = json.loads(js.read_text())
    assert [r["scenario"] for r in data] == ["soccer", "kitchen1", "kitchen2", "manipulation"]
    for r in data:
        for key in ("scenario", "seeds", "n", "t_default", "t_greedy", "t_refined", "t_oracle",
                    "improvement", "improvement_ci", "p_value", "efficiency",
                    "failures_default", "failures_greedy", "failures_refined", "paper",
                    "verdict", "per_seed"):
            assert key in r, key
        assert r["seeds"] == [0, 1]
        assert r["n"] == (8 if r["scenario"] == "manipulation" else 4)
        assert 0 <= r["failures_refined"] <= r["n"]
        assert r["n_oracle"] <= r["n"] // 2          # the oracle ran on seed 0 only
        if r["n_oracle"]:                            # never slower than what it was offered
            assert r["t_oracle"] <= min(r["t_greedy_oracle_episodes"],
                                        r["t_refined_oracle_episodes"]) + 1e-9
    text = md.read_text()
    assert "| Kitchen (Sc. 2) |" in text and "Against the paper" in text and "9.8 / 9.1 s" in text


def test_fixed_values_repeat_a_run_and_the_oracle_is_never_worse(models_dir: Path) -> None:
    """Running the chain at the values a strategy's run sent repeats that run exactly (the
    executive keeps a start point under the default strategy); the oracle, offered those runs,
    is never slower than any of them and finds its best among executed candidates."""
    import math

    from subgoal.run.execute import used_values
    from subgoal.run.oracle import oracle
    for scenario, world in (("soccer", "soccer"), ("arm_F", "arm2")):
        sc = build(scenario, 1, 0, load_models(world, models_dir))
        runs = {s: execute_chain(sc, s, budget=300, trajectory=False)
                for s in ("default", "greedy", "refined")}
        for name, r in runs.items():
            again = execute_chain(sc, "default", x=list(used_values(sc, r)), trajectory=False)
            assert [s.duration for s in again.steps] == [s.duration for s in r.steps], name
            assert [s.params for s in again.steps] == [s.params for s in r.steps], name
        best = oracle(sc, runs, budget=30)
        assert best.time <= min(r.total_time for r in runs.values() if r.success) + 1e-12
        assert 0 < best.runs <= 30                 # the budget holds, grid included
        if best.source in ("grid", "search"):        # a candidate it ran itself: check it
            again = execute_chain(sc, "default", x=list(best.x), trajectory=False)
            assert math.isclose(again.total_time, best.time, abs_tol=1e-12)
    with pytest.raises(ValueError, match="default strategy"):
        execute_chain(sc, "greedy", x=[0.0] * sc.chain.n_free)

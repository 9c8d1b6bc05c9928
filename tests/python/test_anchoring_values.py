"""Anchoring (subgoal.planning.anchoring) at its thresholds and in its geometry, against the
module's documented contract: (robot-at ballpos) closer than AT_BALL_TOL, (stopped) below
STOPPED_TOL (strictly), way-points as points, and the goal pose in front of a goal."""

from __future__ import annotations

import math

import pytest

from subgoal.planning.anchoring import (AT_BALL_TOL, STOPPED_TOL, Anchoring, PlacePoint,
                                        anchor, goal_pose_facing)
from subgoal.planning.belief import KitchenBelief, Pose2D, RobotState, SoccerBelief, WayPoint
from subgoal.planning.examples import example_belief

GOAL = Pose2D(1.0, 3.0, 2.6)


def soccer(x: float, v: float) -> SoccerBelief:
    return SoccerBelief(RobotState(x, 0.0, 0.0, v), (0.0, 0.0), GOAL)


def test_at_the_ball_only_closer_than_the_tolerance() -> None:
    """AT_BALL_TOL is 0.05 m; exactly 0.05 m away, or 0.5 m away, the robot is at its start."""
    assert AT_BALL_TOL == 0.05
    assert ("robot-at", "ballpos") in anchor(soccer(0.049, 0.0)).init
    for x in (0.05, 0.5):
        init = anchor(soccer(x, 0.0)).init
        assert ("robot-at", "startpose") in init and ("robot-at", "ballpos") not in init


def test_stopped_only_below_the_tolerance() -> None:
    """(stopped) for a speed below STOPPED_TOL = 1e-3 m/s, not at it, in both worlds."""
    assert STOPPED_TOL == 1e-3
    assert ("stopped",) in anchor(soccer(1.0, 0.0009)).init
    assert ("stopped",) not in anchor(soccer(1.0, 0.001)).init
    b = example_belief("kitchen", 1)
    for v, stopped in ((0.0009, True), (0.001, False)):
        k = KitchenBelief(RobotState(b.robot.x, b.robot.y, b.robot.phi, v), b.arm, b.tables, b.cups,
                          b.deliveries, b.waypoints, b.connections)
        assert (("stopped",) in anchor(k).init) == stopped


def test_way_points_are_points_with_their_spelling() -> None:
    """A way-point stands for its (x, y), no heading; the problem spells it as the belief does."""
    b = example_belief("kitchen", 1)
    k = KitchenBelief(b.robot, b.arm, b.tables, b.cups, b.deliveries,
                      (WayPoint("Hall", (3.0, 2.5)), WayPoint("Door", (0.5, 4.0))), None)
    a = anchor(k)
    assert a.point("hall") == PlacePoint(3.0, 2.5, None)
    assert a.point("door") == PlacePoint(0.5, 4.0, None)
    assert a.display["hall"] == "Hall" and a.display["door"] == "Door"
    assert "(:objects cup1 - cup Door Hall start - place tableA tableB - table)" in a.problem_text()


def test_goal_pose_in_front_of_a_goal() -> None:
    """0.5 m from the goal centre (4.5, 2) towards (1.5, 6) (a 3-4-5 triangle): at (4.2, 2.4),
    facing the centre."""
    p = goal_pose_facing((4.5, 2.0), 0.5, (1.5, 6.0))
    assert (p.x, p.y) == pytest.approx((4.2, 2.4), abs=1e-12)
    assert p.phi == pytest.approx(math.atan2(-0.4, 0.3), abs=1e-12)
    q = goal_pose_facing((-1.0, 3.0), 2.0, (-1.0, 0.0))     # straight below it
    assert (q.x, q.y, q.phi) == pytest.approx((-1.0, 1.0, math.pi / 2), abs=1e-12)


def test_goal_pose_approached_from_the_centre_itself() -> None:
    """No direction to approach from: the pose is the centre (and heading atan2(0, 0) = 0)."""
    p = goal_pose_facing((4.5, 2.0), 0.5, (4.5, 2.0))
    assert (p.x, p.y, p.phi) == (4.5, 2.0, 0.0)



def test_symbols_of_the_wrong_kind() -> None:
    a = anchor(example_belief("kitchen", 1))
    with pytest.raises(TypeError, match="is a Table, not a point"):
        a.point("tablea")
    with pytest.raises(TypeError, match="is not a table"):
        a.table("hall")
    with pytest.raises(TypeError, match="is not a cup"):
        a.cup("tablea")


def test_attributes_of_points_and_of_other_symbols() -> None:
    """A point has x, y and phi and nothing else; a table or a cup has no point attributes."""
    a = anchor(example_belief("kitchen", 1))
    hall = a.point("hall")
    assert (a.attribute("hall", "x"), a.attribute("hall", "y")) == (hall.x, hall.y)
    assert a.attribute("hall", "phi") == hall.phi
    assert a.attribute("hall", "z") is None and a.attribute("hall", "values") is None
    assert a.attribute("tablea", "x") is None and a.attribute("tablea", "y") is None


def test_a_domain_without_belief_has_no_robot() -> None:
    """A user's domain anchors without a belief: its start comes from the bindings, and asking
    for the robot is a TypeError naming the world, also from start_values without a start."""
    a = Anchoring("shelves", None, {}, [], [], {}, start={"x": 1.5})
    assert a.start_values() == {"x": 1.5}
    with pytest.raises(TypeError, match=r"^the shelves anchoring has no belief state$"):
        a.robot
    with pytest.raises(TypeError, match=r"^the shelves anchoring has no belief state$"):
        Anchoring("shelves", None, {}, [], [], {}).start_values()

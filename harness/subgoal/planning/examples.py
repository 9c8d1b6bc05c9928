"""Belief states to plan from until the simulator's episode generators are merged.

`example_belief(world, scenario)` is a fixed, hand-made belief per scenario (soccer: the paper's
running example of section III-B; kitchen: two tables, one way-point, one or two cups).
`random_belief(world, scenario, episode, seed)` displaces that example at random, seeded by
(seed, episode), in the spirit of the paper's figure 5 (robot, tables and cups moved along their
"arrows"); it is this module's own generator, NOT the simulator's episode generator.
"""

from __future__ import annotations

import math

import numpy as np

from subgoal.planning.anchoring import goal_pose_facing
from subgoal.planning.belief import (Cup, Delivery, KitchenBelief, Pose2D, RobotState,
                                     SoccerBelief, Table, WayPoint)

SCENARIOS = {"soccer": (1,), "kitchen": (1, 2)}
SOCCER_GOAL_CENTRE = (4.5, 0.0)     # the opponent goal of the random soccer episodes
KITCHEN_REST_ARM = (1.2, -2.4)     # the simulator's rest posture (sim_default_state)


def _check(world: str, scenario: int) -> None:
    if world not in SCENARIOS:
        raise ValueError(f"unknown world {world!r} (one of {', '.join(SCENARIOS)})")
    if scenario not in SCENARIOS[world]:
        raise ValueError(f"world {world} has scenarios {', '.join(map(str, SCENARIOS[world]))}, "
                         f"not {scenario}")


def example_belief(world: str, scenario: int = 1) -> SoccerBelief | KitchenBelief:
    _check(world, scenario)
    if world == "soccer":
        return SoccerBelief(RobotState(0.0, 1.0, 0.0, 0.0), (3.0, 1.0), Pose2D(1.0, 3.0, 2.6))
    tables = (Table("tableA", (1.0, 3.5), (1.2, 0.6), "-y"),
              Table("tableB", (4.5, 1.0), (0.6, 1.2), "-x"))
    cups = [Cup("cup1", (1.2, 3.35), "tableA")]
    deliveries = [Delivery("cup1", "tableB", (4.4, 1.2))]
    if scenario == 2:
        cups.append(Cup("cup2", (0.7, 3.4), "tableA"))
        deliveries.append(Delivery("cup2", "tableB", (4.4, 0.8)))
    return KitchenBelief(
        robot=RobotState(0.5, 0.8, math.pi / 2, 0.0), arm=KITCHEN_REST_ARM, tables=tables,
        cups=tuple(cups), deliveries=tuple(deliveries),
        waypoints=(WayPoint("hall", (3.0, 2.5)),),
        connections=(("start", "tableA"), ("start", "hall"), ("tableA", "hall"),
                     ("hall", "tableB")))


def random_belief(world: str, scenario: int, episode: int,
                  seed: int = 0) -> SoccerBelief | KitchenBelief:
    """Episode `episode` of this module's seeded displacement of the example (see module doc)."""
    _check(world, scenario)
    if episode < 0:
        raise ValueError(f"episode must be >= 0, got {episode}")
    rng = np.random.default_rng([seed, episode, scenario, 7])
    if world == "soccer":
        while True:
            robot = RobotState(float(rng.uniform(-3, 3)), float(rng.uniform(-2, 2)),
                               float(rng.uniform(-math.pi, math.pi)), 0.0)
            ball = (float(rng.uniform(-3, 3)), float(rng.uniform(-2, 2)))
            if math.hypot(robot.x - ball[0], robot.y - ball[1]) > 1.0:
                break
        return SoccerBelief(robot, ball, goal_pose_facing(SOCCER_GOAL_CENTRE, 1.0, ball))
    ex = example_belief(world, scenario)
    assert isinstance(ex, KitchenBelief)
    ta, tb = ex.tables
    da, db = float(rng.uniform(-0.3, 0.3)), float(rng.uniform(-0.3, 0.3))
    ta = Table(ta.name, (ta.centre[0] + da, ta.centre[1]), ta.size, ta.access)   # along x
    tb = Table(tb.name, (tb.centre[0], tb.centre[1] + db), tb.size, tb.access)   # along y
    cups = []
    for c in ex.cups:
        cups.append(Cup(c.name, (c.position[0] + da + float(rng.uniform(-0.15, 0.15)),
                                 c.position[1]), c.table))
    deliveries = tuple(Delivery(d.cup, d.table, (d.position[0], d.position[1] + db))
                       for d in ex.deliveries)
    r = ex.robot
    robot = RobotState(r.x + float(rng.uniform(-0.3, 0.3)), r.y + float(rng.uniform(-0.3, 0.3)),
                       r.phi + float(rng.uniform(-0.5, 0.5)), 0.0)
    return KitchenBelief(robot, ex.arm, (ta, tb), tuple(cups), deliveries, ex.waypoints,
                         ex.connections)

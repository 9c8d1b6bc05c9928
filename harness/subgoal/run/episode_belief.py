"""The simulator's episodes as planning belief states (the one source of belief states).

    from subgoal.sim.episodes import episode
    from subgoal.run.episode_belief import belief_from_episode
    ep = episode("kitchen1", 3, seed=0)
    belief = belief_from_episode(ep)          # KitchenBelief, ready for plan_chain("kitchen", ...)

`belief_from_state(scenario, state, goal)` does the same for any simulator state (e.g. the state
measured before re-planning). The mapping:

soccer   robot (x, y, phi, |v|) = the state's ball-holding point, heading and speed; the ball;
         the goal pose of the episode (in front of the opponent goal, facing it).
kitchen  tables 0, 1 of the state become "tableA" (access edge and grip side as the goal says,
         e.g. "-x") and "tableB"; cup i becomes "cup<i+1>" on the table it stands on; each
         delivery of the goal becomes a Delivery of that cup to its table and place; the arm
         is the state's joint posture. The episodes have no way-points: every place is
         connected to every other (the robot drives straight between tables).
"""

from __future__ import annotations

from typing import Any, Mapping

from subgoal.planning.belief import (Cup, Delivery, KitchenBelief, Pose2D, RobotState,
                                     SoccerBelief, Table)
from subgoal.sim.episodes import Episode
from subgoal.sim.world import State

TABLE_NAMES = ("tableA", "tableB")


def cup_name(i: int) -> str:
    return f"cup{i + 1}"


def table_name(i: int) -> str:
    if not 0 <= i < len(TABLE_NAMES):
        raise ValueError(f"the kitchen belief knows tables 0 and 1, not {i}")
    return TABLE_NAMES[i]


def soccer_belief(state: State, goal: Mapping[str, Any]) -> SoccerBelief:
    if not state.ball_present:
        raise ValueError("soccer state without a ball: nothing to plan")
    gx, gy, gphi = (float(v) for v in goal["goal_pose"][:3])
    return SoccerBelief(RobotState(state.x, state.y, state.phi, abs(state.v)),
                        (state.ball[0], state.ball[1]), Pose2D(gx, gy, gphi))


def _table_of(state: State, x: float, y: float) -> int:
    for i, t in enumerate(state.tables):
        if abs(x - t.x) <= t.sx / 2 and abs(y - t.y) <= t.sy / 2:
            return i
    raise ValueError(f"cup at ({x:.3f}, {y:.3f}) stands on no table")


def kitchen_belief(state: State, goal: Mapping[str, Any]) -> KitchenBelief:
    if len(state.tables) != 2:
        raise ValueError(f"the kitchen scenarios have two tables, the state has "
                         f"{len(state.tables)}")
    access = {int(goal["grip_table"]): str(goal["grip_edge"]),
              int(goal["put_table"]): str(goal["put_edge"])}
    tables = tuple(Table(table_name(i), (t.x, t.y), (t.sx, t.sy), access.get(i, "-y"))
                   for i, t in enumerate(state.tables))
    cups = []
    for i, c in enumerate(state.cups):
        if i == state.held_cup:
            raise ValueError(f"cup {i} is in the gripper: plan from a state with the hand empty")
        cups.append(Cup(cup_name(i), (c.x, c.y), table_name(_table_of(state, c.x, c.y))))
    deliveries = tuple(Delivery(cup_name(int(d["cup"])), table_name(int(d["table"])),
                                (float(d["place"][0]), float(d["place"][1])))
                       for d in goal["deliveries"])
    return KitchenBelief(RobotState(state.x, state.y, state.phi, abs(state.v)),
                         (state.q[0], state.q[1]), tables, tuple(cups), deliveries)


def belief_from_state(scenario: str, state: State,
                      goal: Mapping[str, Any]) -> SoccerBelief | KitchenBelief:
    """The planning belief of a simulator state and an episode goal (episodes module doc)."""
    if scenario == "soccer":
        return soccer_belief(state, goal)
    if scenario in ("kitchen1", "kitchen2"):
        return kitchen_belief(state, goal)
    raise ValueError(f"scenario {scenario!r} is not planned (soccer, kitchen1, kitchen2; the "
                     f"arm letters need no planner)")


def belief_from_episode(ep: Episode) -> SoccerBelief | KitchenBelief:
    return belief_from_state(ep.scenario, ep.state, ep.goal)


def planning_world(scenario: str) -> str:
    """The planning world of a simulator scenario."""
    if scenario == "soccer":
        return "soccer"
    if scenario in ("kitchen1", "kitchen2"):
        return "kitchen"
    raise ValueError(f"scenario {scenario!r} has no planning domain")

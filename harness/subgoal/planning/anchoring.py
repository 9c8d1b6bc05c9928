"""Anchoring: from a continuous belief state to PDDL objects and facts, and back.

    anch = anchor(belief)                 # SoccerBelief or KitchenBelief
    anch.problem_text()                   # the PDDL problem for the planner
    anch.point("ballpos")                 # symbol -> coordinates (the map back)

As in the paper (section III-A) anchoring happens once, before planning; there is no tracking.

Soccer: objects startpose, ballpos, goalpose (type pose). Facts: (robot-at startpose), or
(robot-at ballpos) when the robot is within AT_BALL_TOL of the ball; (ball-at ballpos); (slow)
when the speed is at most SLOW_MAX; (stopped) when it is below STOPPED_TOL. Goal: ball and robot at
goalpose, robot oriented as goalpose, stopped.

Kitchen: objects start (the robot's start place) and the way-points (type place), the tables
(type table, a place), the cups. Facts: (at start), (connected a b) both ways for every edge of
the route graph (every pair if none is given), (on cup table), (hand-empty), (stopped) when the
base is standing. Goal: (on cup table) for every delivery.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Mapping, Union

from subgoal.planning.belief import (Cup, Delivery, KitchenBelief, Pose2D, RobotState,
                                     SoccerBelief, Table)
from subgoal.planning.strips import Fact, problem_text

SLOW_MAX = 0.3          # m/s: the speed dribbleBall can start with (paper III-B)
STOPPED_TOL = 1e-3      # m/s
AT_BALL_TOL = 0.05      # m: closer than this, the robot counts as at the ball

Belief = Union[SoccerBelief, KitchenBelief]


@dataclass(frozen=True)
class PlacePoint:
    """A symbol that stands for a point, with a heading when the symbol fixes one."""
    x: float
    y: float
    phi: float | None = None


@dataclass(frozen=True)
class ObjectAttributes:
    """A symbol of a user's domain: the numeric attributes its bindings file gives it (x, y, a
    shelf's face direction, an item's height)."""
    values: Mapping[str, float]


SymbolValue = Union[PlacePoint, Table, Cup, ObjectAttributes]


@dataclass
class Anchoring:
    world: str                          # "soccer", "kitchen" or a user's domain
    belief: Belief | None               # None for a user's domain (its bindings give the state)
    objects: dict[str, str]             # symbol (lower case) -> PDDL type
    init: list[Fact]
    goal: list[Fact]
    symbols: dict[str, SymbolValue]     # the map back: symbol -> continuous meaning
    display: dict[str, str] = field(default_factory=dict)  # symbol -> spelling of the belief
    start: dict[str, float] | None = None  # a user's domain: the start state, by variable

    @property
    def robot(self) -> RobotState:
        if self.belief is None:
            raise TypeError(f"the {self.world} anchoring has no belief state")
        return self.belief.robot

    def start_values(self) -> dict[str, float]:
        """The robot's state when the plan starts, by state variable (ids 1.. of the chain)."""
        if self.start is not None:
            return dict(self.start)
        r = self.robot
        vals = {"x": r.x, "y": r.y, "phi": r.phi, "v": r.v}
        if isinstance(self.belief, KitchenBelief):
            vals.update(q1=self.belief.arm[0], q2=self.belief.arm[1])
        return vals

    def attribute(self, symbol: str, name: str) -> float | None:
        """A numeric attribute of a symbol (a point's x, y, phi; a user object's attributes), or
        None if it has none of that name."""
        v = self.value(symbol)
        if isinstance(v, ObjectAttributes):
            return v.values.get(name)
        if isinstance(v, PlacePoint) and name in ("x", "y", "phi"):
            return getattr(v, name)
        return None

    def value(self, symbol: str) -> SymbolValue:
        try:
            return self.symbols[symbol.lower()]
        except KeyError:
            raise KeyError(f"anchoring has no symbol {symbol!r} "
                           f"(it has {', '.join(sorted(self.symbols))})") from None

    def point(self, symbol: str) -> PlacePoint:
        v = self.value(symbol)
        if not isinstance(v, PlacePoint):
            raise TypeError(f"symbol {symbol!r} is a {type(v).__name__}, not a point")
        return v

    def table(self, symbol: str) -> Table:
        v = self.value(symbol)
        if not isinstance(v, Table):
            raise TypeError(f"symbol {symbol!r} is not a table")
        return v

    def cup(self, symbol: str) -> Cup:
        v = self.value(symbol)
        if not isinstance(v, Cup):
            raise TypeError(f"symbol {symbol!r} is not a cup")
        return v

    def delivery(self, cup: str) -> Delivery | None:
        if not isinstance(self.belief, KitchenBelief):
            return None
        for d in self.belief.deliveries:
            if d.cup.lower() == cup.lower():
                return d
        return None

    def problem_text(self, name: str | None = None) -> str:
        objs = {self.display.get(o, o): t for o, t in sorted(self.objects.items())}
        d = self.display
        init = [tuple(d.get(x, x) for x in f) for f in self.init]
        goal = [tuple(d.get(x, x) for x in f) for f in self.goal]
        return problem_text(name or f"{self.world}-episode", self.world, objs, init, goal,
                            comment=f"Anchored from a {self.world} belief state by "
                                    f"subgoal.planning.anchoring.")


def anchor(belief: Belief) -> Anchoring:
    if isinstance(belief, SoccerBelief):
        return anchor_soccer(belief)
    if isinstance(belief, KitchenBelief):
        return anchor_kitchen(belief)
    raise TypeError(f"no anchoring for {type(belief).__name__}")


def anchor_soccer(b: SoccerBelief) -> Anchoring:
    r = b.robot
    symbols: dict[str, SymbolValue] = {
        "startpose": PlacePoint(r.x, r.y, r.phi),
        "ballpos": PlacePoint(b.ball[0], b.ball[1], None),
        "goalpose": PlacePoint(b.goal_pose.x, b.goal_pose.y, b.goal_pose.phi),
    }
    at_ball = math.hypot(r.x - b.ball[0], r.y - b.ball[1]) < AT_BALL_TOL
    init: list[Fact] = [("robot-at", "ballpos" if at_ball else "startpose"),
                        ("ball-at", "ballpos")]
    if r.v <= SLOW_MAX:
        init.append(("slow",))
    if r.v < STOPPED_TOL:
        init.append(("stopped",))
    goal: list[Fact] = [("robot-at", "goalpose"), ("ball-at", "goalpose"),
                        ("robot-oriented", "goalpose"), ("stopped",)]
    return Anchoring("soccer", b, {s: "pose" for s in symbols}, init, goal, symbols)


def anchor_kitchen(b: KitchenBelief) -> Anchoring:
    r = b.robot
    symbols: dict[str, SymbolValue] = {"start": PlacePoint(r.x, r.y, r.phi)}
    objects: dict[str, str] = {"start": "place"}
    display: dict[str, str] = {"start": "start"}
    for w in b.waypoints:
        symbols[w.name.lower()] = PlacePoint(w.position[0], w.position[1], None)
        objects[w.name.lower()] = "place"
        display[w.name.lower()] = w.name
    for t in b.tables:
        symbols[t.name.lower()] = t
        objects[t.name.lower()] = "table"
        display[t.name.lower()] = t.name
    for c in b.cups:
        symbols[c.name.lower()] = c
        objects[c.name.lower()] = "cup"
        display[c.name.lower()] = c.name
    places = sorted(n for n, t in objects.items() if t in ("place", "table"))
    if b.connections is None:
        edges = {(a, c) for a in places for c in places if a != c}
    else:
        edges = set()
        for p, q in b.connections:
            edges |= {(p.lower(), q.lower()), (q.lower(), p.lower())}
    init: list[Fact] = [("at", "start")]
    init += [("connected", a, c) for a, c in sorted(edges)]
    init += [("on", c.name.lower(), c.table.lower()) for c in sorted(b.cups, key=lambda c: c.name)]
    init.append(("hand-empty",))
    if r.v < STOPPED_TOL:
        init.append(("stopped",))
    goal: list[Fact] = [("on", d.cup.lower(), d.table.lower()) for d in b.deliveries]
    return Anchoring("kitchen", b, objects, init, goal, symbols, display)


def goal_pose_facing(goal_centre: tuple[float, float], distance: float,
                     approach_from: tuple[float, float]) -> Pose2D:
    """The pose `distance` in front of a goal, on the line towards `approach_from`, facing it."""
    dx, dy = approach_from[0] - goal_centre[0], approach_from[1] - goal_centre[1]
    n = math.hypot(dx, dy) or 1.0
    x, y = goal_centre[0] + distance * dx / n, goal_centre[1] + distance * dy / n
    return Pose2D(x, y, math.atan2(goal_centre[1] - y, goal_centre[0] - x))

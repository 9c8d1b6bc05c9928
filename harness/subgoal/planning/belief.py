"""Continuous belief states of the planning layer (what anchoring reads).

Deliberately small and flat, so a thin adapter can map the simulator's episode states onto
them. Units: metres, radians, m/s; world frame, x right, y up, headings counter-clockwise from +x.

- Soccer: the robot's pose and speed, the ball's position, and the pose in front of the goal where
  the robot should end up with the ball (its heading faces the goal).
- Kitchen: the base's pose and speed, the arm's two joint angles, axis-aligned tables (centre,
  size, and the edge the robot works from), cups on tables, where each cup must go, and optional
  way-points with the connections of the route graph.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

ACCESS_SIDES = ("+x", "-x", "+y", "-y")


def _finite(what: str, *xs: float) -> None:
    for x in xs:
        if not math.isfinite(x):
            raise ValueError(f"{what}: {x} is not a finite number")


@dataclass(frozen=True)
class RobotState:
    x: float
    y: float
    phi: float
    v: float = 0.0          # translational speed, >= 0

    def __post_init__(self) -> None:
        _finite("robot state", self.x, self.y, self.phi, self.v)
        if self.v < 0:
            raise ValueError(f"robot speed must be >= 0, got {self.v}")


@dataclass(frozen=True)
class Pose2D:
    x: float
    y: float
    phi: float

    def __post_init__(self) -> None:
        _finite("pose", self.x, self.y, self.phi)


@dataclass(frozen=True)
class SoccerBelief:
    robot: RobotState
    ball: tuple[float, float]
    goal_pose: Pose2D       # where to dribble the ball to: in front of the goal, facing it

    def __post_init__(self) -> None:
        _finite("ball position", *self.ball)


@dataclass(frozen=True)
class Table:
    name: str
    centre: tuple[float, float]
    size: tuple[float, float]   # extent along x and along y
    access: str = "-y"          # the edge the robot stands at: "+x", "-x", "+y" or "-y"

    def __post_init__(self) -> None:
        _finite(f"table {self.name}", *self.centre, *self.size)
        if min(self.size) <= 0:
            raise ValueError(f"table {self.name}: size must be positive, got {self.size}")
        if self.access not in ACCESS_SIDES:
            raise ValueError(f"table {self.name}: access side {self.access!r} is not one of "
                             f"{', '.join(ACCESS_SIDES)}")

    def contains(self, p: tuple[float, float], margin: float = 0.0) -> bool:
        return (abs(p[0] - self.centre[0]) <= self.size[0] / 2 - margin and
                abs(p[1] - self.centre[1]) <= self.size[1] / 2 - margin)


@dataclass(frozen=True)
class Cup:
    name: str
    position: tuple[float, float]
    table: str                  # the table it stands on


@dataclass(frozen=True)
class Delivery:
    cup: str
    table: str                  # where the cup must end up
    position: tuple[float, float]   # the spot on that table


@dataclass(frozen=True)
class WayPoint:
    name: str
    position: tuple[float, float]


@dataclass(frozen=True)
class KitchenBelief:
    robot: RobotState
    arm: tuple[float, float]            # joint angles q1 (shoulder), q2 (elbow)
    tables: tuple[Table, ...]
    cups: tuple[Cup, ...]
    deliveries: tuple[Delivery, ...]
    waypoints: tuple[WayPoint, ...] = ()
    # Undirected edges between places ("start", way-points, tables); None: every pair connected.
    connections: tuple[tuple[str, str], ...] | None = field(default=None)

    def __post_init__(self) -> None:
        _finite("arm joints", *self.arm)
        names = ["start"] + [t.name for t in self.tables] + [w.name for w in self.waypoints] + \
                [c.name for c in self.cups]
        dup = sorted({n for n in names if names.count(n) > 1})
        if dup:
            raise ValueError(f"kitchen belief: names used twice: {', '.join(dup)} "
                             f"('start' is the robot's start place)")
        for n in names:
            if not n or not (n[0].isalpha() and all(ch.isalnum() or ch in "-_" for ch in n)):
                raise ValueError(f"kitchen belief: {n!r} is not a valid PDDL name")
        tables = {t.name: t for t in self.tables}
        for c in self.cups:
            if c.table not in tables:
                raise ValueError(f"cup {c.name}: unknown table {c.table!r}")
            if not tables[c.table].contains(c.position):
                raise ValueError(f"cup {c.name} at {c.position} is not on table {c.table}")
        cups = {c.name for c in self.cups}
        for d in self.deliveries:
            if d.cup not in cups:
                raise ValueError(f"delivery of unknown cup {d.cup!r}")
            if d.table not in tables:
                raise ValueError(f"delivery of {d.cup}: unknown table {d.table!r}")
            if not tables[d.table].contains(d.position):
                raise ValueError(f"delivery of {d.cup}: {d.position} is not on table {d.table}")
        if self.connections is not None:
            places = {"start"} | set(tables) | {w.name for w in self.waypoints}
            for a, b in self.connections:
                for p in (a, b):
                    if p not in places:
                        raise ValueError(f"connection {a}-{b}: unknown place {p!r}")

    def table(self, name: str) -> Table:
        for t in self.tables:
            if t.name == name:
                return t
        raise KeyError(name)

    def cup(self, name: str) -> Cup:
        for c in self.cups:
            if c.name == name:
                return c
        raise KeyError(name)

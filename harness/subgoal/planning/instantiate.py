"""Instantiation: an abstract plan with its causal links becomes an executable action chain.

Section III-B of the paper. Each abstract operator maps to an executable action schema (a
catalogue action type and the settings it needs). The action's parameters are laid out by the
catalogue (subgoal/catalogue.h): a START parameter is the id of its state variable before the
step, a GOAL parameter the id after it, a SETTING comes from the schema. The robot's state after
step j lives in the parameter ids 10*j + slot (slots 1-4: x, y, phi, v; kitchen also 5-6: arm
q1, q2 and 7-8: d, s, the base's distance from a table edge and its position along it); the
start state is ids 1.. from the belief. Consecutive actions share ids: an action's start
parameters are the ids of the state its predecessor left.

Which end-state parameters are bound, and which are free in what range, follows from the links:
  * the effects that name the action's purpose (e.g. approachBall's (robot-at ?to)) always apply;
  * every other add effect applies only where a causal link (or the goal) consumes it, with its
    continuous meaning for that consumer (e.g. (slow) for dribbleBall: v in [0, 0.3]);
  * whatever no condition binds stays free in the action's own range (heading [-pi, pi],
    speed [0, vmax], arm posture within the joint limits).
Conditions on the same parameter intersect; a contradiction is an InstantiationError.

Some parameters are affine functions of a free id, which ActionChain supports as
(id, scale, offset) references: near a table the base's goal coordinates are edge + sign * d
and s, and so are grip's and put's start coordinates (their target point is in the world).
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Mapping, Union

import numpy as np

from subgoal.core._native import FLOAT_CONSTANTS
from subgoal.core.catalogue import action_type, user_type_object
from subgoal.core.chain import ActionChain
from subgoal.planning.anchoring import Anchoring, PlacePoint, SLOW_MAX
from subgoal.planning.belief import Table
from subgoal.planning.causal_links import CausalStructure
from subgoal.planning.strips import Fact, GroundStep, fact_str
from subgoal.core.tables import ModelTable

PI = math.pi

# Physical ranges, agreed with what the simulator implements (docs/sim.md; sim_ode/src/world.c).
SOCCER_VMAX = 2.0               # m/s, Pioneer-like robot (paper IV-A; sim: v <= 2 m/s)
DRIBBLE_VMAX = SLOW_MAX         # m/s, dribbling keeps the ball only when slow (paper III-B)
KITCHEN_VMAX = 0.9              # m/s, B21-like base (sim: base limit 0.9 m/s)
NEAR_TABLE = (0.40, 0.80)       # m, base centre to table edge for grip and put (paper IV-C)
# The base stops within 0.06 m of its goal (sim goal tolerance; measured up to ~0.065 m short)
# and grip/put accept 0.35-0.85 m measured, so a goal d within NAV_MARGIN of the precondition's
# ends could leave the base outside it: the free range of d is the precondition range shrunk
# by NAV_MARGIN on each side.
NAV_MARGIN = 0.03               # m
# grip/put measure d along the base's heading to the table: a base standing at the very end of
# the edge can miss the table with a small heading error, so its lateral position keeps this
# far inside the edge's extent.
EDGE_MARGIN = 0.10              # m
NEAR_TABLE_GOAL = (round(NEAR_TABLE[0] + NAV_MARGIN, 9), round(NEAR_TABLE[1] - NAV_MARGIN, 9))
LATERAL_REACH = 0.25            # m, |lateral offset| of a cup or spot from the base for grip/put
KITCHEN_Q1 = (-1.5, 1.5)        # rad, shoulder range the planner lets the arm use (sim: |q| <= 2.7)
KITCHEN_Q2 = (-2.6, 0.0)        # rad, elbow range (elbow-right solutions of sg_kitchen_arm_ik)
KITCHEN_REST = (1.2, -2.4)      # rad, the simulator's rest posture (sim_default_state: folded in)
# grip and put end with the arm where it worked: the IK posture over the cup or spot (the sim
# raises the wrist but does not retract the arm). That posture depends on the base placement
# (free d, s); the chain binds it as predicted for a base DEFAULT_TABLE_DISTANCE from the edge
# with the target straight ahead (the middle of the free ranges), and the executive binds the
# measured posture after the action.
DEFAULT_TABLE_DISTANCE = 0.60   # m
PUT_INSET = 0.20                # m, default put spot behind the access edge (no delivery spot)
# The kitchen arm's geometry, read from libsubgoal/include/subgoal/catalogue.h (SG_KITCHEN_*): the
# shoulder sits SHOULDER_X ahead of the base centre; two links.
KITCHEN_SHOULDER_X = FLOAT_CONSTANTS["SG_KITCHEN_SHOULDER_X"]
KITCHEN_LINK1 = FLOAT_CONSTANTS["SG_KITCHEN_LINK1"]
KITCHEN_LINK2 = FLOAT_CONSTANTS["SG_KITCHEN_LINK2"]
REACH_MARGIN = 0.02             # m, stay this far inside the arm's full stretch
# While the gripper holds a cup, the cup hangs below the wrist at the height of the base's top:
# the wrist must stay outside the base (radius 0.26 m, cup radius 0.04 m, 0.02 m margin) or the
# arm jams against it (the simulator's arm then never reaches its posture: a timeout). For every
# shoulder angle that holds when the wrist is at least HOLD_CLEARANCE + SHOULDER_X from the
# shoulder, i.e. |q2| <= KITCHEN_Q2_HOLDING (law of cosines).
KITCHEN_BASE_RADIUS = 0.26
HOLD_CLEARANCE = KITCHEN_BASE_RADIUS + 0.04 + 0.02
KITCHEN_Q2_HOLDING = math.acos(((HOLD_CLEARANCE + KITCHEN_SHOULDER_X) ** 2 - KITCHEN_LINK1 ** 2
                                - KITCHEN_LINK2 ** 2) / (2 * KITCHEN_LINK1 * KITCHEN_LINK2))



def arm_ik(forward: float, left: float) -> tuple[float, float]:
    """The kitchen arm's posture (q1, q2) for a target `forward` ahead of the base centre and
    `left` of its heading: sg_kitchen_arm_ik of libsubgoal (the simulator uses the same)."""
    from subgoal.core import _native
    q1, q2 = _native.ffi.new("double *"), _native.ffi.new("double *")
    _native.lib().sg_kitchen_arm_ik(float(forward), float(left), q1, q2)
    return float(q1[0]), float(q2[0])


SLOTS = {"x": 1, "y": 2, "phi": 3, "v": 4, "q1": 5, "q2": 6, "d": 7, "s": 8}
LOCAL_SLOT = 9                  # step-local constants (the target point of grip and put)


class InstantiationError(ValueError):
    """The plan cannot become an executable chain (contradicting conditions, missing meaning)."""


# --- parameter specifications ------------------------------------------------------------------

@dataclass(frozen=True)
class Bound:
    value: float


@dataclass(frozen=True)
class Free:
    lo: float
    hi: float
    angular: bool = False

    @property
    def full_circle(self) -> bool:
        return self.angular and self.hi - self.lo >= 2 * PI - 1e-12


@dataclass(frozen=True)
class Derived:
    """An affine function scale * var + offset of another state variable of the same step."""
    var: str
    scale: float
    offset: float


Spec = Union[Bound, Free, Derived]
Ref = tuple[int, float, float]



def _in_angular(v: float, f: Free) -> bool:
    if f.full_circle:
        return True
    t = f.lo + ((v - f.lo) % (2 * PI))
    return t <= f.hi + 1e-12


def intersect(a: Spec, b: Spec, what: str) -> Spec:
    """The parameter satisfying both a and b (InstantiationError if none)."""
    if isinstance(a, Derived) or isinstance(b, Derived):
        if a == b:
            return a
        raise InstantiationError(f"{what}: conditions disagree ({a} and {b})")
    if isinstance(a, Bound) and isinstance(b, Bound):
        if abs(a.value - b.value) <= 1e-9:
            return a
        raise InstantiationError(f"{what}: bound to both {a.value:g} and {b.value:g}")
    if isinstance(a, Free) and isinstance(b, Bound):
        a, b = b, a
    if isinstance(a, Bound):
        assert isinstance(b, Free)
        ok = _in_angular(a.value, b) if b.angular else b.lo - 1e-9 <= a.value <= b.hi + 1e-9
        if not ok:
            raise InstantiationError(f"{what}: value {a.value:g} is outside [{b.lo:g}, {b.hi:g}]")
        return a
    assert isinstance(a, Free) and isinstance(b, Free)
    if a.angular != b.angular:
        raise InstantiationError(f"{what}: an angular and a linear range")
    if a.angular:
        if a.full_circle:
            return b
        if b.full_circle or (a.lo, a.hi) == (b.lo, b.hi):
            return a
        raise InstantiationError(f"{what}: cannot intersect partial angular ranges {a} and {b}")
    lo, hi = max(a.lo, b.lo), min(a.hi, b.hi)
    if lo > hi + 1e-12:
        raise InstantiationError(f"{what}: ranges [{a.lo:g}, {a.hi:g}] and [{b.lo:g}, {b.hi:g}] "
                                 f"do not overlap")
    if hi - lo <= 1e-12:
        return Bound(lo)
    return Free(lo, hi)


# --- the meaning of conditions -----------------------------------------------------------------

@dataclass(frozen=True)
class Use:
    """A fact achieved by step `producer` and consumed by `consumer` (None: the goal)."""
    fact: Fact
    producer: int
    consumer: GroundStep | None


Meaning = Callable[[Use, Anchoring], dict[str, Spec]]


def _point_meaning(u: Use, a: Anchoring) -> dict[str, Spec]:
    p = a.point(u.fact[1])
    return {"x": Bound(p.x), "y": Bound(p.y)}


def _oriented_meaning(u: Use, a: Anchoring) -> dict[str, Spec]:
    p = a.point(u.fact[1])
    if p.phi is None:
        raise InstantiationError(f"{fact_str(u.fact)}: symbol {u.fact[1]} has no heading")
    return {"phi": Bound(p.phi)}


def _none(u: Use, a: Anchoring) -> dict[str, Spec]:
    return {}


SOCCER_MEANINGS: dict[str, Meaning] = {
    "robot-at": _point_meaning,
    "robot-oriented": _oriented_meaning,
    "slow": lambda u, a: {"v": Free(0.0, SLOW_MAX)},
    "stopped": lambda u, a: {"v": Bound(0.0)},
    "ball-at": _none,
}


@dataclass(frozen=True)
class Access:
    """The access edge of an axis-aligned table, seen by a base facing it."""
    axis: int           # 0: the edge's normal is along x; 1: along y
    sign: float         # +1: the robot stands on the + side
    edge: float         # the edge line's coordinate along `axis`
    lat_lo: float       # the edge's extent along the other axis
    lat_hi: float

    @classmethod
    def of(cls, t: Table) -> "Access":
        axis = 0 if t.access[1] == "x" else 1
        sign = 1.0 if t.access[0] == "+" else -1.0
        edge = t.centre[axis] + sign * t.size[axis] / 2
        o = 1 - axis
        return cls(axis, sign, edge, t.centre[o] - t.size[o] / 2, t.centre[o] + t.size[o] / 2)

    @property
    def heading(self) -> float:
        """Heading of a base facing the table (along minus the outward normal)."""
        return math.atan2(-self.sign, 0.0) if self.axis == 1 else (0.0 if self.sign < 0 else PI)

    def base(self) -> dict[str, Spec]:
        """Base coordinates as affine functions of d (distance) and s (lateral position)."""
        along = Derived("d", self.sign, self.edge)
        lateral = Derived("s", 1.0, 0.0)
        xy = (along, lateral) if self.axis == 0 else (lateral, along)
        return {"x": xy[0], "y": xy[1], "phi": Bound(self.heading)}

    def depth(self, p: tuple[float, float]) -> float:
        """How far the point p lies behind the edge (into the table)."""
        return -self.sign * (p[self.axis] - self.edge)

    def lateral_coordinate(self, p: tuple[float, float]) -> float:
        return p[1 - self.axis]


def put_spot(a: Anchoring, cup: str, table: str) -> tuple[float, float]:
    """Where put places `cup` on `table`: its delivery spot, else the middle of the access edge,
    PUT_INSET behind it."""
    d = a.delivery(cup)
    if d is not None and d.table.lower() == table.lower():
        return d.position
    t = a.table(table)
    acc = Access.of(t)
    p = [0.0, 0.0]
    p[acc.axis] = acc.edge - acc.sign * PUT_INSET
    p[1 - acc.axis] = t.centre[1 - acc.axis]
    return (p[0], p[1])


def _kitchen_at(u: Use, a: Anchoring) -> dict[str, Spec]:
    v = a.value(u.fact[1])
    if isinstance(v, PlacePoint):
        return {"x": Bound(v.x), "y": Bound(v.y)}
    assert isinstance(v, Table)
    acc = Access.of(v)
    specs: dict[str, Spec] = {"d": Free(*NEAR_TABLE_GOAL), "s": Free(acc.lat_lo + EDGE_MARGIN,
                                                                   acc.lat_hi - EDGE_MARGIN)}
    specs.update(acc.base())
    c = u.consumer
    if c is not None and c.action in ("grip", "put"):
        cup = c.args[0]
        target = a.cup(cup).position if c.action == "grip" else put_spot(a, cup, c.args[1])
        lat = acc.lateral_coordinate(target)
        near = Free(lat - LATERAL_REACH, lat + LATERAL_REACH)
        specs["s"] = intersect(specs["s"], near, f"lateral position at {u.fact[1]} for {c}")
        # the arm must reach the target from every base position the ranges allow
        reach = KITCHEN_LINK1 + KITCHEN_LINK2 - REACH_MARGIN
        d_hi = math.sqrt(reach ** 2 - LATERAL_REACH ** 2) + KITCHEN_SHOULDER_X - acc.depth(target)
        if d_hi < NEAR_TABLE_GOAL[0]:
            raise InstantiationError(
                f"{c}: the target {target} lies {acc.depth(target):.2f} m behind the edge of "
                f"{u.fact[1]}, beyond the arm's reach from {NEAR_TABLE_GOAL[0]:.2f} m")
        if d_hi < NEAR_TABLE_GOAL[1]:
            specs["d"] = intersect(specs["d"], Free(NEAR_TABLE_GOAL[0], d_hi),
                                   f"distance to {u.fact[1]} for {c} (arm reach)")
    return specs


KITCHEN_MEANINGS: dict[str, Meaning] = {
    "at": _kitchen_at,
    "stopped": lambda u, a: {"v": Bound(0.0)},
    "on": _none, "holding": _none, "hand-empty": _none, "connected": _none,
}


# --- executable action schemas -----------------------------------------------------------------

@dataclass
class StepContext:
    step: GroundStep
    anchoring: Anchoring
    cur: dict[str, Ref]          # state before the step
    end: dict[str, Ref]          # state after the step (the variables it writes)
    local: Callable[..., Ref]     # local(value, why=""): a bound step-local constant


Settings = Callable[[StepContext], Mapping[str, Ref]]


@dataclass(frozen=True)
class ExecutableSchema:
    operator: str                        # the PDDL operator (lower case)
    action_type: str                     # libsubgoal catalogue type
    label: str                           # name in listings (the paper's)
    writes: tuple[str, ...]              # state variables the step sets
    purpose: tuple[str, ...]             # effect predicates whose meaning always applies
    defaults: Mapping[str, Spec]         # ranges of written variables no condition binds
    settings: Settings | None = None     # the SETTING parameters of the action type

    def params(self, c: StepContext) -> list[Ref]:
        """The action's parameter references in the catalogue's layout, by role."""
        t = action_type(self.action_type)
        fixed = self.settings(c) if self.settings else {}
        refs: list[Ref] = []
        for p in t.params:
            source = c.cur if p.role == "start" else c.end if p.role == "goal" else fixed
            key = p.var or p.name       # a setting without a built-in variable: by its name
            if key not in source:
                when = {"start": "before", "goal": "after"}.get(p.role, "as a setting of")
                raise InstantiationError(f"step {c.step.index} {c.step}: {t.name} needs {key} "
                                         f"({p.name}) {when} the step, and nothing gives it")
            refs.append(source[key])
        return refs


def _arm_target_settings(c: StepContext) -> dict[str, Ref]:
    """grip and put: the target point in the world (the cup, or where it is put); the base must
    have been placed at the table by goToPose, whose goal then gives their start pose."""
    cup, table = c.step.args
    if "d" not in c.cur or "s" not in c.cur:
        raise InstantiationError(f"step {c.step.index} {c.step}: the base was not placed at a "
                                 f"table by goToPose, so its pose at the table is unknown")
    target = c.anchoring.cup(cup).position if c.step.action == "grip" else \
        put_spot(c.anchoring, cup, table)
    return {"tx": c.local(target[0]), "ty": c.local(target[1])}


_POSE_FREE = {"phi": Free(-PI, PI, True)}

SOCCER_SCHEMAS: dict[str, ExecutableSchema] = {
    "approachball": ExecutableSchema(
        "approachball", "goto_pose", "approachBall", ("x", "y", "phi", "v"), ("robot-at",),
        {**_POSE_FREE, "v": Free(0.0, SOCCER_VMAX)}),
    "dribbleball": ExecutableSchema(
        "dribbleball", "dribble_ball", "dribbleBall", ("x", "y", "phi", "v"), ("robot-at",),
        {**_POSE_FREE, "v": Free(0.0, DRIBBLE_VMAX)}),
}

KITCHEN_SCHEMAS: dict[str, ExecutableSchema] = {
    "gotopose": ExecutableSchema(
        "gotopose", "goto_pose_arm", "goToPose", ("x", "y", "phi", "v", "q1", "q2", "d", "s"),
        ("at",), {**_POSE_FREE, "v": Free(0.0, KITCHEN_VMAX), "q1": Free(*KITCHEN_Q1),
                  "q2": Free(*KITCHEN_Q2)}),
    "grip": ExecutableSchema(
        "grip", "grip", "grip", ("q1", "q2"), (), {}, _arm_target_settings),
    "put": ExecutableSchema(
        "put", "put", "put", ("q1", "q2"), (), {}, _arm_target_settings),
}


# A world's own rule for one step, after its conditions and before the action's ranges apply:
# (step, schema, anchoring, the step's specs and their reasons, the steps before it).
StepRule = Callable[[GroundStep, ExecutableSchema, Anchoring, dict[str, Spec],
                     dict[str, list[str]], list[GroundStep]], None]


def _kitchen_arm_rule(step: GroundStep, sch: ExecutableSchema, anchoring: Anchoring,
                      specs: dict[str, Spec], reasons: dict[str, list[str]],
                      before: list[GroundStep]) -> None:
    """grip and put end with the arm over their target; while a cup is held the elbow keeps it
    clear of the base."""
    j = step.index
    if sch.operator in ("grip", "put"):
        cup, table = step.args
        target = anchoring.cup(cup).position if step.action == "grip" else \
            put_spot(anchoring, cup, table)
        depth = Access.of(anchoring.table(table)).depth(target)
        posture = arm_ik(DEFAULT_TABLE_DISTANCE + depth, 0.0)
        for var, value in zip(("q1", "q2"), posture):
            specs[var] = Bound(value)
            reasons[var] = [f"arm over the target at the default placement "
                            f"({DEFAULT_TABLE_DISTANCE:g} m, straight ahead): predicted"]
    handled = [s.action for s in before if s.action in ("grip", "put")]
    holding = bool(handled) and handled[-1] == "grip"
    if holding and "q2" in sch.writes and "q2" not in specs and isinstance(
            sch.defaults.get("q2"), Free):
        specs["q2"] = intersect(sch.defaults["q2"], Free(-KITCHEN_Q2_HOLDING, 0.0),
                                f"step {j} {step}: q2 while holding a cup")
        reasons["q2"] = [f"free; holding a cup: |q2| <= {KITCHEN_Q2_HOLDING:.3g} keeps the "
                         f"cup clear of the base"]


@dataclass(frozen=True)
class WorldSchemas:
    """Everything instantiation knows of a world: the built-in worlds below, and a user's
    domain read from its bindings file (subgoal.planning.bindings) build the same structure."""
    state: tuple[str, ...]              # state variables of the start state (ids 1..)
    meanings: Mapping[str, Meaning]
    schemas: Mapping[str, ExecutableSchema]
    name: str = ""
    step_rule: StepRule | None = None   # the world's own rule (the kitchen arm's)
    source: str = ""                    # the bindings file of a user's domain (for errors)


WORLDS: dict[str, WorldSchemas] = {
    "soccer": WorldSchemas(("x", "y", "phi", "v"), SOCCER_MEANINGS, SOCCER_SCHEMAS, "soccer"),
    "kitchen": WorldSchemas(("x", "y", "phi", "v", "q1", "q2"), KITCHEN_MEANINGS, KITCHEN_SCHEMAS,
                            "kitchen", _kitchen_arm_rule),
}


# --- the instantiation -------------------------------------------------------------------------

@dataclass
class ParamInfo:
    """One parameter id of the chain: what it is and why."""
    id: int
    step: int                   # the step whose end state (or constant) it is; 0 = start
    var: str                    # state variable, or the action parameter of a constant
    spec: Spec                  # Bound or Free
    reasons: list[str] = field(default_factory=list)

    def __str__(self) -> str:
        s = self.spec
        val = f"= {s.value:.4g}" if isinstance(s, Bound) else \
            f"in [{s.lo:.4g}, {s.hi:.4g}]{' (angular)' if s.angular else ''}"  # type: ignore[union-attr]
        where = "start" if self.step == 0 else f"after step {self.step}"
        return f"{self.id:>4}: {self.var:<4} {where:<13} {val:<24} {'; '.join(self.reasons)}"


@dataclass
class Instantiation:
    chain: ActionChain
    params: dict[int, ParamInfo]
    action_types: list[str]     # catalogue type of each step
    # state_after[j]: state variable -> (id, scale, offset) after step j (0: the start state)
    state_after: list[dict[str, Ref]] = field(default_factory=list)

    def default_x(self) -> np.ndarray:
        """The default strategy's free values: libsubgoal's sg_chain_default_x, by the catalogue's
        default rules (speed 0 and heading 0 at way-points, the arm keeping its posture while the
        base drives, the middle of the range elsewhere: 0.6 m from a table edge and in line with
        the cup or spot handled there)."""
        return self.chain.default_x()

    def to_chain_dict(self, base: Path | None = None) -> dict[str, Any]:
        """The chain in the JSON structure ActionChain.from_dict reads (`subgoal cost`). Model
        tables loaded from files are referred to by path, relative to `base` if given."""
        params: dict[str, Any] = {}
        for p in sorted(self.params.values(), key=lambda p: p.id):
            if isinstance(p.spec, Bound):
                params[str(p.id)] = {"value": p.spec.value}
            elif isinstance(p.spec, Free):
                params[str(p.id)] = {"range": [p.spec.lo, p.spec.hi], "angular": p.spec.angular}
        actions = []
        objects = sorted({str(so) for so in (user_type_object(a.type.name)
                                             for a in self.chain.actions) if so is not None})
        for a in self.chain.actions:
            ids = [r[0] if (r[1], r[2]) == (1.0, 0.0) else list(r) for r in a.refs]
            entry: dict[str, Any] = {"type": a.type.name, "ids": ids, "label": a.label}
            src = a.model.source if a.model is not None else ""
            if src and Path(src).exists():
                entry["model"] = os.path.relpath(src, base) if base else str(Path(src).resolve())
            actions.append(entry)
        spec: dict[str, Any] = {"params": params, "actions": actions}
        if objects:                 # user action types: the shared objects that define them
            spec["types"] = [os.path.relpath(so, base) if base else so for so in objects]
        return spec

    def describe(self) -> str:
        kind = {True: "free", False: "bound"}
        lines = []
        for free in (True, False):
            rows = [p for p in sorted(self.params.values(), key=lambda p: p.id)
                    if isinstance(p.spec, Free) == free]
            lines.append(f"{kind[free]} parameters ({len(rows)}):")
            lines.extend(f"  {p}" for p in rows)
        return "\n".join(lines)


def instantiate(world: str | WorldSchemas, steps: list[GroundStep], links: CausalStructure,
                anchoring: Anchoring,
                models: Mapping[str, ModelTable | None] | None = None) -> Instantiation:
    """The executable chain of a plan, in a built-in world (by name) or a user's (its
    WorldSchemas, subgoal.planning.bindings). `models` maps catalogue action types to model
    tables (missing or None: no model yet; attach later with ActionChain.set_model)."""
    if isinstance(world, str):
        if world not in WORLDS:
            raise ValueError(f"no executable schemas for world {world!r} "
                             f"(known: {', '.join(WORLDS)})")
        ws = WORLDS[world]
    else:
        ws = world
    models = models or {}
    params: dict[int, ParamInfo] = {}
    cur: dict[str, Ref] = {}
    for var, value in anchoring.start_values().items():
        pid = SLOTS[var]
        params[pid] = ParamInfo(pid, 0, var, Bound(value), ["belief state"])
        cur[var] = (pid, 1.0, 0.0)

    # Links out of the initial state must agree with the belief (anchoring consistency).
    # A negated link (a negative precondition) has no continuous meaning: it binds nothing.
    for l in links.links_from(0):
        if l.negated:
            continue
        consumer = steps[l.consumer - 1] if l.consumer <= len(steps) else None
        meaning = _meaning(ws, l.fact)(Use(l.fact, 0, consumer), anchoring)
        for var, spec in meaning.items():
            if var in SLOTS and SLOTS[var] in params and not isinstance(spec, Derived):
                intersect(params[SLOTS[var]].spec, spec,
                          f"start {var} and {fact_str(l.fact)} of the initial state")

    planned: list[tuple[str, list[Ref], str]] = []
    history: list[dict[str, Ref]] = [dict(cur)]
    for step in steps:
        j = step.index
        if step.action not in ws.schemas:
            raise InstantiationError(f"step {j} {step}: no executable action for operator "
                                     f"{step.display} in world {ws.name}")
        sch = ws.schemas[step.action]
        specs: dict[str, Spec] = {}
        reasons: dict[str, list[str]] = {}

        def apply(meaning: dict[str, Spec], why: str) -> None:
            for var, spec in meaning.items():
                if var not in sch.writes:
                    continue
                specs[var] = intersect(specs[var], spec, f"step {j} {step}: {var}") \
                    if var in specs else spec
                reasons.setdefault(var, []).append(why)

        for f in sorted(step.add):
            if f[0] in sch.purpose:
                apply(_meaning(ws, f)(Use(f, j, None), anchoring), f"{fact_str(f, anchoring.display)} (purpose)")
        for l in links.links_from(j):
            if l.negated:
                continue
            consumer = steps[l.consumer - 1] if l.consumer <= len(steps) else None
            who = "goal" if consumer is None else f"step {l.consumer} {consumer.display}"
            apply(_meaning(ws, l.fact)(Use(l.fact, j, consumer), anchoring),
                  f"{fact_str(l.fact, anchoring.display)} for {who}")
        if ws.step_rule is not None:
            ws.step_rule(step, sch, anchoring, specs, reasons, steps[:j - 1])
        for var in sch.writes:
            if var in sch.defaults:
                d = sch.defaults[var]
                if var not in specs:
                    specs[var] = d
                    reasons[var] = ["free: no condition binds it" if isinstance(d, Free)
                                    else "set by the action"]
                elif not isinstance(specs[var], Derived):
                    specs[var] = intersect(specs[var], d, f"step {j} {step}: {var} (action range)")
        for var in ("x", "y"):
            if var in sch.writes and var not in specs:
                raise InstantiationError(f"step {j} {step}: no condition places the robot ({var})")

        end: dict[str, Ref] = {}
        for var in sch.writes:            # ids of this step's end state
            own = specs.get(var)
            if own is None or isinstance(own, Derived):
                continue
            pid = 10 * j + SLOTS[var]
            params[pid] = ParamInfo(pid, j, var, own, reasons.get(var, []))
            end[var] = (pid, 1.0, 0.0)
        for var in sch.writes:
            der = specs.get(var)
            if isinstance(der, Derived):
                if der.var not in end:
                    raise InstantiationError(f"step {j} {step}: {var} depends on {der.var}, "
                                             f"which no condition defines")
                base_id, s0, o0 = end[der.var]
                end[var] = (base_id, der.scale * s0, der.scale * o0 + der.offset)
        if "x" in sch.writes:             # the base moved: stale table coordinates go
            for var in ("d", "s"):
                cur.pop(var, None)
        locals_used = [0]

        def local(value: float, why: str = "", _j: int = j, _step: GroundStep = step) -> Ref:
            pid = 10 * _j + LOCAL_SLOT - locals_used[0]
            if pid in params or pid <= 10 * _j:
                raise InstantiationError(f"step {_j} {_step}: too many constants for the ids "
                                         f"{10 * _j + 1}..{10 * _j + LOCAL_SLOT} of the step")
            locals_used[0] += 1
            params[pid] = ParamInfo(pid, _j, "const", Bound(value),
                                    [why or f"geometry of {_step} (anchoring)"])
            return (pid, 1.0, 0.0)

        refs = sch.params(StepContext(step, anchoring, dict(cur), end, local))
        planned.append((sch.action_type, refs, sch.label))
        cur.update(end)
        history.append(dict(cur))

    chain = ActionChain(max_actions=max(1, len(planned)), max_ids=max(1, len(params)))
    for p in sorted(params.values(), key=lambda p: p.id):
        if isinstance(p.spec, Bound):
            chain.bind(p.id, p.spec.value)
        else:
            assert isinstance(p.spec, Free)
            chain.set_free(p.id, p.spec.lo, p.spec.hi, p.spec.angular)
    for atype, refs, label in planned:
        chain.add(atype, refs, models.get(atype), label=label)
    return Instantiation(chain, params, [t for t, _, _ in planned], history)


def _meaning(ws: WorldSchemas, f: Fact) -> Meaning:
    if f[0] not in ws.meanings:
        if ws.source:
            raise InstantiationError(f"{ws.source}: [predicates.{f[0]}]: no such table, but the "
                                     f"plan links {fact_str(f)}: give its continuous meaning "
                                     f"(an empty table if it has none)")
        raise InstantiationError(f"condition {fact_str(f)} has no continuous meaning "
                                 f"(known: {', '.join(sorted(ws.meanings))})")
    return ws.meanings[f[0]]

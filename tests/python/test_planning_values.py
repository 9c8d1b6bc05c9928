"""Values of the instantiation (subgoal.planning.instantiate) against independent references:
the documented ranges of docs/planning.md, the arm's forward kinematics (docs/actions.md: shoulder
0.20 m ahead of the base centre, links 0.50 and 0.45 m), hand-computed table geometry, and the
tolerances of `intersect` at their exact ends."""

from __future__ import annotations

import math

import numpy as np
import pytest

from subgoal.planning.anchoring import anchor
from subgoal.planning.belief import Cup, KitchenBelief, Pose2D, RobotState, SoccerBelief, Table
from subgoal.planning.causal_links import causal_links
from subgoal.planning.examples import example_belief
from subgoal.planning.instantiate import (KITCHEN_Q2_HOLDING, Access, Bound, Derived, Free,
                                          Instantiation, InstantiationError, arm_ik, instantiate,
                                          intersect, put_spot)
from subgoal.planning.planner import domain_path
from subgoal.planning.strips import Fact, parse_problem, read_domain

PI = math.pi
SHOULDER_X, LINK1, LINK2 = 0.20, 0.50, 0.45      # docs/actions.md


def wrist(q1: float, q2: float) -> tuple[float, float]:
    """Forward kinematics of the planar two-link arm in the base frame (x ahead, y left)."""
    return (SHOULDER_X + LINK1 * math.cos(q1) + LINK2 * math.cos(q1 + q2),
            LINK1 * math.sin(q1) + LINK2 * math.sin(q1 + q2))


def hand_plan(world: str, belief, plan: list[tuple[str, tuple[str, ...]]],
              goal: set[Fact] | None = None, init: set[Fact] | None = None) -> Instantiation:
    """Instantiate a plan given by hand (no planner run): steps grounded in the anchored
    problem, causal links from `init` / `goal` (default: the anchored problem's)."""
    a = anchor(belief)
    dom = read_domain(domain_path(world))
    prob = parse_problem(a.problem_text(), dom)
    steps = [dom.ground(name, args, prob, k) for k, (name, args) in enumerate(plan, 1)]
    cs = causal_links(steps, prob.init if init is None else init,
                      prob.goal if goal is None else goal)
    return instantiate(world, steps, cs, a)


KITCHEN_S1 = [("gotopose", ("start", "tablea")), ("grip", ("cup1", "tablea")),
              ("gotopose", ("tablea", "hall")), ("gotopose", ("hall", "tableb")),
              ("put", ("cup1", "tableb"))]


# --- the arm -----------------------------------------------------------------------------------

@pytest.mark.parametrize("target", [(0.75, 0.0), (0.6, 0.3), (0.9, -0.2), (0.3, 0.5),
                                    (1.0, 0.0)])
def test_arm_ik_reaches_the_target_elbow_right(target: tuple[float, float]) -> None:
    """sg_kitchen_arm_ik's posture puts the wrist on a reachable target (forward kinematics),
    with the elbow-right solution (q2 <= 0)."""
    q1, q2 = arm_ik(*target)
    assert wrist(q1, q2) == pytest.approx(target, abs=1e-9)
    assert -PI <= q2 <= 0.0


def test_holding_limit_keeps_the_cup_clear_of_the_base() -> None:
    """docs/planning.md: while a cup is held |q2| <= 1.99. At that bend the wrist (the cup below
    it) comes no closer to the base centre than base radius 0.26 + cup radius 0.04 + margin 0.02
    = 0.32 m, over every shoulder angle, and touches that circle for one of them; bending further
    comes closer."""
    assert KITCHEN_Q2_HOLDING == pytest.approx(1.99, abs=0.005)
    q1 = np.linspace(-PI, PI, 20001)

    def closest(q2: float) -> float:
        x = SHOULDER_X + LINK1 * np.cos(q1) + LINK2 * np.cos(q1 + q2)
        y = LINK1 * np.sin(q1) + LINK2 * np.sin(q1 + q2)
        return float(np.hypot(x, y).min())

    assert closest(-KITCHEN_Q2_HOLDING) == pytest.approx(0.32, abs=1e-6)
    assert closest(-KITCHEN_Q2_HOLDING - 0.05) < 0.32 - 1e-3


# --- where put puts a cup ----------------------------------------------------------------------

@pytest.mark.parametrize("access, spot", [("+x", (2.3, 2.0)), ("-x", (1.7, 2.0)),
                                          ("+y", (2.0, 2.2)), ("-y", (2.0, 1.8))])
def test_put_spot_without_a_delivery_is_behind_the_middle_of_the_edge(
        access: str, spot: tuple[float, float]) -> None:
    """A table 1.0 x 0.8 m centred at (2, 2): without a delivery spot on it, put places the cup
    0.20 m behind the middle of its access edge (x edges at 1.5 / 2.5, y edges at 1.6 / 2.4)."""
    b = example_belief("kitchen", 1)
    t = Table("side", (2.0, 2.0), (1.0, 0.8), access)
    a = anchor(type(b)(b.robot, b.arm, b.tables + (t,), b.cups, b.deliveries, b.waypoints, None))
    assert put_spot(a, "cup1", "side") == pytest.approx(spot, abs=1e-12)
    # tableA (centre (1, 3.5), 1.2 x 0.6, access -y: edge y = 3.2): cup1 is delivered elsewhere
    assert put_spot(a, "cup1", "tableA") == pytest.approx((1.0, 3.4), abs=1e-12)
    assert put_spot(a, "cup1", "tableB") == (4.4, 1.2)          # its delivery spot


# --- free ranges of an action that nothing consumes ----------------------------------------------

def test_an_approach_alone_leaves_heading_and_speed_free_in_the_action_range() -> None:
    """approachBall as the whole plan, its goal only (robot-at ballpos): nothing consumes (slow),
    so the speed after it is free in the approach's own range [0, 2] m/s (docs/planning.md; the
    simulator's limit) and the heading over the full circle."""
    a = anchor(example_belief("soccer"))
    dom = read_domain(domain_path("soccer"))
    prob = parse_problem(a.problem_text(), dom)
    step = dom.ground("approachball", ("startpose", "ballpos"), prob, 1)
    inst = instantiate("soccer", [step], causal_links([step], prob.init, {("robot-at", "ballpos")}),
                       a)
    free = {p.id: p.spec for p in inst.params.values() if isinstance(p.spec, Free)}
    assert free == {13: Free(-PI, PI, True), 14: Free(0.0, 2.0)}
    assert (inst.params[11].spec, inst.params[12].spec) == (Bound(3.0), Bound(1.0))


# --- intersect at its tolerances -----------------------------------------------------------------

def test_two_bounds_agree_within_a_nanometre() -> None:
    """Bound values 1e-9 apart are the same value (the tolerance's end included); 2e-9 apart
    they contradict."""
    assert intersect(Bound(0.0), Bound(1e-9), "v") == Bound(0.0)
    with pytest.raises(InstantiationError):
        intersect(Bound(0.0), Bound(2e-9), "v")


def test_a_bound_at_the_ends_of_a_linear_range() -> None:
    """[0, 1] accepts a value up to 1e-9 outside either end (exactly 1e-9 included), in either
    argument order; 3e-9 outside is a contradiction."""
    r = Free(0.0, 1.0)
    for v in (0.0, 1.0, -1e-9, 1.0 + 1e-9):
        assert intersect(Bound(v), r, "d") == Bound(v)
        assert intersect(r, Bound(v), "d") == Bound(v)
    for v in (-3e-9, 1.0 + 3e-9):
        with pytest.raises(InstantiationError):
            intersect(Bound(v), r, "d")


def test_a_bound_in_a_partial_angular_range() -> None:
    """An angle is in [0, 1] (angular) when it is, modulo 2 pi, at most 1e-12 beyond the upper
    end (the end itself and the tolerance's end included), and not 1e-6 beyond it."""
    r = Free(0.0, 1.0, True)
    for v in (0.0, 0.5, 1.0, 1.0 + 1e-12, 1.0 - 2 * PI, 0.5 + 2 * PI):
        assert intersect(Bound(v), r, "phi") == Bound(v)
    for v in (1.0 + 1e-6, 2.0, -0.5, PI):
        with pytest.raises(InstantiationError):
            intersect(Bound(v), r, "phi")


def test_which_angular_ranges_are_the_full_circle() -> None:
    """Ranges of width 2 pi (within 1e-12, its end included) are the full circle, containing every
    angle; wider than pi but narrower than 2 pi - 1e-12 they are not."""
    assert Free(-PI, PI, True).full_circle
    assert Free(0.0, 2 * PI - 1e-12, True).full_circle
    assert not Free(0.0, 2 * PI - 1e-9, True).full_circle
    assert not Free(0.0, 6.0, True).full_circle and not Free(0.0, 4.0, True).full_circle
    assert not Free(-PI, PI).full_circle                   # linear: no circle
    assert intersect(Bound(6.2), Free(0.0, 2 * PI - 1e-12, True), "phi") == Bound(6.2)
    with pytest.raises(InstantiationError):
        intersect(Bound(6.2), Free(0.0, 6.0, True), "phi")


def test_the_full_circle_imposes_nothing() -> None:
    """Intersecting with the full circle returns the other operand unchanged, whichever side it is
    on, even when that operand is another full circle (its own lo and hi kept: they decide the
    default strategy's midpoint)."""
    full, shifted, part = Free(-PI, PI, True), Free(0.0, 2 * PI, True), Free(0.0, 1.0, True)
    assert intersect(full, part, "phi") == part and intersect(part, full, "phi") == part
    assert intersect(full, shifted, "phi") == shifted
    assert intersect(shifted, full, "phi") == full


def test_derived_parameters_only_agree_with_themselves() -> None:
    """An affine reference (x = edge - d) equals only the same reference; against a bound value or
    a range it is a contradiction (InstantiationError), in either argument order."""
    d = Derived("d", -1.0, 4.2)
    assert intersect(d, Derived("d", -1.0, 4.2), "x") == d
    for other in (Bound(3.7), Free(0.0, 5.0), Free(-PI, PI, True), Derived("d", 1.0, 4.2)):
        with pytest.raises(InstantiationError):
            intersect(d, other, "x")
        with pytest.raises(InstantiationError):
            intersect(other, d, "x")


def test_touching_and_nearly_touching_linear_ranges() -> None:
    """Ranges that share only an end meet in that point (a Bound), also when they miss each other
    by exactly 1e-12; a range 1e-12 wide is a point; a wider gap is a contradiction."""
    assert intersect(Free(0.0, 1.0), Free(1.0, 2.0), "d") == Bound(1.0)
    assert intersect(Free(1.0, 2.0), Free(0.0, 1.0), "d") == Bound(1.0)
    assert intersect(Free(0.0, 1.0), Free(1.0 + 1e-12, 2.0), "d") == Bound(1.0 + 1e-12)
    assert intersect(Free(0.0, 1e-12), Free(0.0, 1.0), "d") == Bound(0.0)
    assert intersect(Free(0.0, 1e-9), Free(0.0, 1.0), "d") == Free(0.0, 1e-9)
    with pytest.raises(InstantiationError, match="do not overlap"):
        intersect(Free(0.0, 1.0), Free(1.0 + 1e-9, 2.0), "d")


# --- tables --------------------------------------------------------------------------------------

@pytest.mark.parametrize("access, axis, sign, edge, lat, heading", [
    ("+x", 0, 1.0, 2.5, (1.6, 2.4), PI), ("-x", 0, -1.0, 1.5, (1.6, 2.4), 0.0),
    ("+y", 1, 1.0, 2.4, (1.5, 2.5), -PI / 2), ("-y", 1, -1.0, 1.6, (1.5, 2.5), PI / 2)])
def test_access_edge_of_a_table(access: str, axis: int, sign: float, edge: float,
                                lat: tuple[float, float], heading: float) -> None:
    """A table 1.0 x 0.8 m centred at (2, 2) spans x in [1.5, 2.5], y in [1.6, 2.4]: its access
    edge is the side named, its extent along that side the table's other span, and a base facing
    it looks along minus the outward normal."""
    acc = Access.of(Table("t", (2.0, 2.0), (1.0, 0.8), access))
    assert (acc.axis, acc.sign) == (axis, sign)
    assert (acc.edge, acc.lat_lo, acc.lat_hi) == pytest.approx((edge, *lat), abs=1e-12)
    assert acc.heading == pytest.approx(heading, abs=1e-12)


def test_base_range_along_a_table_edge() -> None:
    """goToPose to table A (x in [0.4, 1.6], edge y = 3.2) with nothing to do there: d free in
    [0.43, 0.77], s over the edge's extent kept 0.10 m inside its ends: [0.5, 1.5]."""
    inst = hand_plan("kitchen", example_belief("kitchen", 1), KITCHEN_S1[:1],
                     goal={("at", "tablea")})
    assert (inst.params[17].spec, inst.params[18].spec) == (Free(0.43, 0.77), Free(0.5, 1.5))


@pytest.mark.parametrize("cup_x, s_range", [(0.5, (0.5, 0.75)), (1.5, (1.25, 1.5))])
def test_a_cup_near_the_end_of_the_edge(cup_x: float, s_range: tuple[float, float]) -> None:
    """A cup 0.1 m from either end of table A's edge: s within 0.25 m of the cup and 0.10 m
    inside the edge's ends, so the end margin cuts the lateral range."""
    b = example_belief("kitchen", 1)
    b = KitchenBelief(b.robot, b.arm, b.tables, (Cup("cup1", (cup_x, 3.35), "tableA"),),
                      b.deliveries, b.waypoints, b.connections)
    inst = hand_plan("kitchen", b, KITCHEN_S1[:2], goal={("holding", "cup1")})
    assert inst.params[18].spec == pytest.approx(Free(*s_range), abs=1e-12)


# --- the instantiation: listing, chain file, state after each step --------------------------------

def test_describe_an_approach_alone() -> None:
    """The listing of free and bound parameters: start state from the belief, the approach's end
    at the ball (its purpose and the goal's condition), heading and speed free."""
    a_plan = [("approachball", ("startpose", "ballpos"))]
    inst = hand_plan("soccer", example_belief("soccer"), a_plan,
                     goal={("robot-at", "ballpos"), ("ball-at", "ballpos")})   # the ball's: init
    reasons = "(robot-at ballpos) (purpose); (robot-at ballpos) for goal"
    assert inst.describe().splitlines() == [
        "free parameters (2):",
        "    13: phi  after step 1  in [-3.142, 3.142] (angular) free: no condition binds it",
        "    14: v    after step 1  in [0, 2]                free: no condition binds it",
        "bound parameters (6):",
        "     1: x    start         = 0                      belief state",
        "     2: y    start         = 1                      belief state",
        "     3: phi  start         = 0                      belief state",
        "     4: v    start         = 0                      belief state",
        f"    11: x    after step 1  = 3                      {reasons}",
        f"    12: y    after step 1  = 1                      {reasons}"]


def test_kitchen_reasons_chain_file_and_states() -> None:
    """Kitchen scenario 1 planned by hand: why the arm postures are what they are; the chain
    file writes plain ids for identity references and [id, scale, offset] for the base's affine
    coordinates at a table; d and s are part of the state only while the base stands at a table."""
    inst = hand_plan("kitchen", example_belief("kitchen", 1), KITCHEN_S1)
    predicted = ["arm over the target at the default placement (0.6 m, straight ahead): predicted"]
    assert inst.params[25].reasons == predicted and inst.params[56].reasons == predicted
    holding = ["free; holding a cup: |q2| <= 1.99 keeps the cup clear of the base"]
    assert inst.params[36].reasons == holding and inst.params[46].reasons == holding
    assert inst.params[16].reasons == ["free: no condition binds it"]
    at_a = [-1.0, 3.2]
    assert [x["ids"] for x in inst.to_chain_dict()["actions"]] == [
        [1, 2, 3, 4, 18, [17, *at_a], 13, 14, 5, 6, 15, 16],
        [18, [17, *at_a], 13, 29, 28, 15, 16],
        [18, [17, *at_a], 13, 14, 31, 32, 33, 34, 25, 26, 35, 36],
        [31, 32, 33, 34, [47, -1.0, 4.2], 48, 43, 44, 35, 36, 45, 46],
        [[47, -1.0, 4.2], 48, 43, 59, 58, 45, 46]]
    at_table = [("d" in s and "s" in s) for s in inst.state_after]
    assert at_table == [False, True, True, False, True, True]
    assert inst.state_after[1]["x"] == (18, 1.0, 0.0) and inst.state_after[1]["y"] == (17, -1.0, 3.2)


def test_initial_conditions_must_agree_with_the_belief() -> None:
    """(slow) holding initially (as the plan's problem says) against a belief of 0.5 m/s: the
    dribble's start speed contradicts it; at 0.2 m/s the same plan instantiates."""
    b = SoccerBelief(RobotState(3.0, 1.0, 0.5, 0.5), (3.0, 1.0), Pose2D(1.0, 3.0, 2.6))
    a = anchor(b)
    assert ("slow",) not in a.init
    init = set(a.init) | {("slow",)}
    with pytest.raises(InstantiationError, match=r"start v and \(slow\) of the initial state"):
        hand_plan("soccer", b, [("dribbleball", ("ballpos", "goalpose"))], init=init)
    slow = SoccerBelief(RobotState(3.0, 1.0, 0.5, 0.2), (3.0, 1.0), Pose2D(1.0, 3.0, 2.6))
    ok = hand_plan("soccer", slow, [("dribbleball", ("ballpos", "goalpose"))])
    assert ok.action_types == ["dribble_ball"]


def test_a_plan_that_starts_at_a_table() -> None:
    """The robot starts at table A facing it (the belief's heading pi/2 is table A's), holding
    cup1: (at tableA) of the initial state means, for its consumer (the drive away), only that
    heading; the affine x, y and the table coordinates d, s are no condition on the start state."""
    b = example_belief("kitchen", 1)
    a = anchor(b)
    init = (set(a.init) - {("at", "start"), ("on", "cup1", "tablea"), ("hand-empty",)}) | {
        ("at", "tablea"), ("holding", "cup1")}
    inst = hand_plan("kitchen", b, KITCHEN_S1[2:], init=init)
    assert inst.action_types == ["goto_pose_arm", "goto_pose_arm", "put"]
    assert [inst.params[k].spec for k in (11, 12)] == [Bound(3.0), Bound(2.5)]   # the hall


def test_the_arm_is_free_again_after_the_put() -> None:
    """Scenario 1 with a drive back to the hall after the put: |q2| is limited only between grip
    and put (steps 3 and 4), not before the grip (step 1) nor after the put (step 6)."""
    inst = hand_plan("kitchen", example_belief("kitchen", 1),
                     KITCHEN_S1 + [("gotopose", ("tableb", "hall"))])
    limited = Free(-KITCHEN_Q2_HOLDING, 0.0)
    assert [inst.params[k].spec for k in (16, 36, 46, 66)] == [
        Free(-2.6, 0.0), limited, limited, Free(-2.6, 0.0)]
    assert inst.params[66].reasons == ["free: no condition binds it"]


def test_the_empty_plan_is_a_chain_of_no_actions() -> None:
    """The goal holds already: no action, the start state bound, a chain with room for one
    action and exactly the start state's ids."""
    inst = hand_plan("soccer", example_belief("soccer"), [], goal={("robot-at", "startpose")})
    assert inst.action_types == [] and sorted(inst.params) == [1, 2, 3, 4]
    assert (inst.chain.max_actions, inst.chain.max_ids) == (1, 4)
    assert len(inst.state_after) == 1
    one = hand_plan("soccer", example_belief("soccer"), [("approachball", ("startpose", "ballpos"))],
                    goal={("robot-at", "ballpos")})
    assert (one.chain.max_actions, one.chain.max_ids) == (1, 8)
    assert len(one.state_after) == 2 and one.state_after[1]["v"] == (14, 1.0, 0.0)


def test_angular_ranges_that_cannot_be_intersected() -> None:
    """Two equal partial angular ranges are that range; different partial ones, or an angular
    against a linear range, are refused (no angular intersection beyond the full circle)."""
    part = Free(0.0, 1.0, True)
    assert intersect(part, Free(0.0, 1.0, True), "phi") == part
    with pytest.raises(InstantiationError, match="cannot intersect partial angular ranges"):
        intersect(part, Free(0.0, 2.0, True), "phi")
    with pytest.raises(InstantiationError, match="an angular and a linear range"):
        intersect(part, Free(0.0, 1.0), "phi")


def test_errors_of_the_instantiation() -> None:
    """An unknown world, a heading asked of a symbol that has none (the ball's position), a
    condition no meaning table knows."""
    a = anchor(example_belief("soccer"))
    with pytest.raises(ValueError, match="no executable schemas for world 'mars'"):
        instantiate("mars", [], causal_links([], set(), set()), a)
    from subgoal.planning.instantiate import SOCCER_MEANINGS, Use
    with pytest.raises(InstantiationError, match="has no heading"):
        SOCCER_MEANINGS["robot-oriented"](Use(("robot-oriented", "ballpos"), 1, None), a)
    with pytest.raises(InstantiationError, match="has no continuous meaning"):
        instantiate("soccer", [], causal_links([], {("flying",)}, {("flying",)}), a)

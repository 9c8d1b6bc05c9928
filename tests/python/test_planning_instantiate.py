"""Free parameters and the executable chain, against hand-derived expectations."""

from __future__ import annotations

import dataclasses
import math
import os

import numpy as np
import pytest

from subgoal.core.catalogue import action_type
from subgoal.cli import main
from random_trees import random_tree
from subgoal.paths import REPO, build_dir
from subgoal.planning import plan_bindings, plan_chain
from subgoal.planning.anchoring import anchor
from subgoal.planning.belief import (Cup, Delivery, KitchenBelief, Pose2D, RobotState,
                                     SoccerBelief, Table)
from subgoal.planning.bindings import load_bindings
from subgoal.planning.causal_links import causal_links
from subgoal.planning.examples import example_belief, random_belief
from subgoal.planning.instantiate import (KITCHEN_Q2_HOLDING, KITCHEN_REST, WORLDS, arm_ik, Bound,
                                          ExecutableSchema, Free, InstantiationError,
                                          WorldSchemas, instantiate, intersect)
from paper_chain import soccer_example_chain
from subgoal.core.tables import ModelTable

PI = math.pi


def free_table(chain) -> dict[int, tuple[float, float, bool]]:
    return {i: (round(lo, 9), round(hi, 9), ang)
            for i, lo, hi, ang in (chain.free_info(k) for k in range(chain.n_free))}


def test_soccer_chain_is_the_papers_listing() -> None:
    """Section III-B: 13:phig=[-PI,PI], 14:vtrag=[0,0.3] free, everything else bound."""
    r = plan_chain("soccer", example_belief("soccer"))
    paper = soccer_example_chain(None, None)
    assert r.chain.listing() == paper.listing()
    assert free_table(r.chain) == {13: (round(-PI, 9), round(PI, 9), True), 14: (0.0, 0.3, False)}
    assert [a.type.name for a in r.chain.actions] == ["goto_pose", "dribble_ball"]
    assert [a.refs for a in r.chain.actions] == [a.refs for a in paper.actions]


def test_soccer_start_at_the_ball_binds_the_dribble_start() -> None:
    b = SoccerBelief(RobotState(3.0, 1.0, 0.5, 0.2), (3.0, 1.0), Pose2D(1.0, 3.0, 2.6))
    r = plan_chain("soccer", b)
    assert [a.label for a in r.chain.actions] == ["dribbleBall"]
    assert r.chain.n_free == 0
    assert list(r.chain.action_params(0)) == pytest.approx([3, 1, 0.5, 0.2, 1, 3, 2.6, 0])


def test_kitchen_scenario1_free_parameters() -> None:
    r = plan_chain("kitchen", example_belief("kitchen", 1))
    c = r.chain
    q1, q2 = (-1.5, 1.5, False), (-2.6, 0.0, False)
    q2_holding = (round(-KITCHEN_Q2_HOLDING, 9), 0.0, False)   # the cup must clear the base
    # tableA: access edge y = 3.2, cup1 at x = 1.2; tableB: edge x = 4.2, spot at y = 1.2
    assert free_table(c) == {
        15: q1, 16: q2, 17: (0.43, 0.77, False), 18: (0.95, 1.45, False),    # goto tableA
        33: (round(-PI, 9), round(PI, 9), True), 34: (0.0, 0.9, False),    # way-point hall
        35: q1, 36: q2_holding,
        45: q1, 46: q2_holding, 47: (0.43, 0.77, False), 48: (0.95, 1.45, False)}    # goto tableB
    goto1, grip, goto2, goto3, put = c.actions
    assert goto1.refs[4:8] == [(18, 1.0, 0.0), (17, -1.0, 3.2), (13, 1.0, 0.0), (14, 1.0, 0.0)]
    # grip starts at goto 1's goal pose; its target is cup1 in the world (1.2, 3.35)
    assert grip.refs == goto1.refs[4:7] + [(29, 1.0, 0.0), (28, 1.0, 0.0), (15, 1.0, 0.0),
                                          (16, 1.0, 0.0)]
    assert goto2.refs[:4] == goto1.refs[4:8]             # leaves from where goto 1 ended
    assert goto2.refs[8:10] == [(25, 1.0, 0.0), (26, 1.0, 0.0)]   # arm as grip left it
    assert goto3.refs[4:8] == [(47, -1.0, 4.2), (48, 1.0, 0.0), (43, 1.0, 0.0), (44, 1.0, 0.0)]
    assert put.refs[:3] == goto3.refs[4:7]
    p = r.instantiation.params
    assert p[13].spec == Bound(PI / 2) and p[43].spec == Bound(0.0)   # facing the tables
    assert p[14].spec == Bound(0.0) and p[44].spec == Bound(0.0)      # grip/put need stopped
    # grip leaves the arm over the cup (IK at the default placement: 0.6 m, straight ahead)
    q_grip = arm_ik(0.6 + 0.15, 0.0)
    assert (p[25].spec.value, p[26].spec.value) == pytest.approx(q_grip)  # type: ignore[union-attr]
    assert (p[29].spec, p[28].spec) == (Bound(1.2), Bound(3.35))   # cup1, world frame
    assert (p[59].spec, p[58].spec) == (Bound(4.4), Bound(1.2))    # the delivery spot
    assert "(stopped) for step 2 grip" in p[14].reasons
    x = c.default_x()
    goal = c.action_params(0, x)
    params = c.action_params(1, x)
    assert list(params[:3]) == list(goal[4:7])            # grip starts where goto 1 ends
    assert 3.2 - params[1] == pytest.approx(0.6)          # d = 0.6 m from the edge


def _pose_after(chain, action: int, x: np.ndarray) -> tuple[float, float, float]:
    p = chain.action_params(action, x)
    return float(p[4]), float(p[5]), float(p[6])


@pytest.mark.parametrize("sides", [("-y", "-x"), ("+y", "+x")])
def test_grip_and_put_reach_the_cup_and_the_spot(sides: tuple[str, str], rng) -> None:
    """Independent geometry: for any free values the arm target of grip (put), seen from the
    pose the preceding goToPose ends in, is the cup (the delivery spot), and d is the distance
    of the base from the access edge."""
    ta = Table("tA", (1.0, 3.5), (1.2, 0.6), sides[0])
    tb = Table("tB", (4.5, 1.0), (0.6, 1.2), sides[1])
    cup, spot = (1.2, 3.35), (4.4, 1.2)
    b = KitchenBelief(RobotState(0.5, 0.8, 0.3), (0.1, -2.0), (ta, tb), (Cup("c", cup, "tA"),),
                      (Delivery("c", "tB", spot),))
    r = plan_chain("kitchen", b)
    c = r.chain
    kinds = [a.type.name for a in c.actions]
    assert kinds == ["goto_pose_arm", "grip", "goto_pose_arm", "put"]
    lo, hi = c.bounds().T
    for _ in range(20):
        x = rng.uniform(lo, hi)
        for k, table, target in ((1, ta, cup), (3, tb, spot)):
            bx, by, bphi = _pose_after(c, k - 1, x)
            p = c.action_params(k, x)
            assert list(p[:3]) == [bx, by, bphi]               # starts where the drive ends
            assert tuple(p[3:5]) == target                     # the target, world frame
            # seen from the base: ahead of it, within the lateral reach
            ex, ey = target[0] - bx, target[1] - by
            fwd = math.cos(bphi) * ex + math.sin(bphi) * ey
            left = -math.sin(bphi) * ex + math.cos(bphi) * ey
            axis = 0 if table.access[1] == "x" else 1
            edge = table.centre[axis] + (1 if table.access[0] == "+" else -1) * table.size[axis] / 2
            d = abs((bx, by)[axis] - edge)
            assert 0.4 <= d <= 0.8 and abs(left) <= 0.25 + 1e-9 and fwd > d


def test_models_are_attached_and_costed(rng) -> None:
    types = ("goto_pose_arm", "grip", "put")
    models = {t: ModelTable(random_tree(rng, action_type(t).n_features, 6, (0.0, 2.0), name=t,
                                        intercept=3.0).to_bytes()) for t in types}
    r = plan_chain("kitchen", example_belief("kitchen", 1), models)
    r.chain.validate()
    x = r.chain.default_x()
    total, per = r.chain.cost(x)
    for k, a in enumerate(r.chain.actions):
        f = a.type.features(r.chain.action_params(k, x))
        assert per[k] == pytest.approx(float(models[a.type.name].predict(f)))
    assert total == pytest.approx(per.sum())


def test_random_episodes_instantiate() -> None:
    for world, sc, n_actions, n_free in (("soccer", 1, 2, 2), ("kitchen", 1, 5, 12),
                                         ("kitchen", 2, 11, 28)):
        for ep in range(4):
            b = random_belief(world, sc, ep, seed=1)
            assert b != example_belief(world, sc)
            r = plan_chain(world, b)
            assert len(r.chain.actions) == n_actions and r.chain.n_free == n_free
    assert random_belief("kitchen", 2, 3, 5) == random_belief("kitchen", 2, 3, 5)


def test_intersection_of_conditions() -> None:
    assert intersect(Free(0, 2), Free(0, 0.3), "v") == Free(0, 0.3)
    assert intersect(Free(0, 0.3), Bound(0.0), "v") == Bound(0.0)
    assert intersect(Free(-PI, PI, True), Free(2.5, 3.8, True), "phi") == Free(2.5, 3.8, True)
    assert intersect(Bound(-3.0), Free(2.5, 3.8, True), "phi") == Bound(-3.0)  # wraps
    with pytest.raises(InstantiationError, match="value 0 is outside"):
        intersect(Bound(0.0), Free(2.5, 3.8, True), "phi")
    with pytest.raises(InstantiationError, match="do not overlap"):
        intersect(Free(0.4, 0.8), Free(0.9, 1.0), "d")
    with pytest.raises(InstantiationError, match="bound to both 1 and 2"):
        intersect(Bound(1.0), Bound(2.0), "x")


def test_contradicting_belief_is_an_error() -> None:
    """A cup beyond lateral reach of every base position at its table cannot be gripped."""
    t = Table("tA", (1.0, 3.5), (1.2, 0.6), "-y")
    b = KitchenBelief(RobotState(0, 0, 0), (0, -2.4), (t, Table("tB", (4, 1), (1, 1))),
                      (Cup("c", (1.2, 3.35), "tA"),), (Delivery("c", "tB", (4.0, 1.0)),))
    ok = plan_chain("kitchen", b)
    assert ok.chain.n_free > 0
    with pytest.raises(ValueError, match="not on table"):
        KitchenBelief(RobotState(0, 0, 0), (0, -2.4), (t,), (Cup("c", (3.0, 3.35), "tA"),), ())
    with pytest.raises(ValueError, match="names used twice"):
        KitchenBelief(RobotState(0, 0, 0), (0, -2.4), (t, t), (), ())
    with pytest.raises(TypeError):
        anchor(object())  # type: ignore[arg-type]


def test_cli_prints_the_listing(capsys) -> None:
    assert main(["plan", "--scenario", "kitchen2", "--example"]) == 0
    out = capsys.readouterr().out
    assert "built-in example belief of scenario kitchen2" in out
    assert "11: (put " in out and "11: put(" in out and "free parameters (28):" in out
    assert main(["plan", "--scenario", "soccer", "--episode", "4", "--seed", "2"]) == 0
    out = capsys.readouterr().out
    assert "simulator episode 4 of scenario soccer (seed 2)" in out and "14:vg=[0,0.3]" in out
    assert main(["plan", "--scenario", "kitchen2", "--episode", "1"]) == 0
    assert "8: (put cup1 tableB)" in capsys.readouterr().out
    assert main(["plan", "--scenario", "kitchen3"]) == 1
    assert capsys.readouterr().err == ("subgoal plan: error: --scenario kitchen3: planning knows "
                                       "the scenarios soccer, kitchen1, kitchen2\n")
    assert main(["plan", "--scenario", "arm_F"]) == 1      # a simulator scenario without a domain
    assert "--scenario arm_F: planning knows" in capsys.readouterr().err
    assert main(["plan"]) == 1
    assert "nothing to plan" in capsys.readouterr().err


def _reachable(x: float, y: float) -> bool:
    from subgoal.core import _native
    from subgoal.core._native import ffi
    q1, q2 = ffi.new("double *"), ffi.new("double *")
    return bool(_native.lib().sg_kitchen_arm_ik(x, y, q1, q2))


def test_deep_cup_shrinks_the_distance_range(rng) -> None:
    t = Table("tA", (1.0, 3.5), (1.2, 1.0), "-y")          # edge y = 3.0, cup 0.45 m behind it
    b = KitchenBelief(RobotState(0, 0, 0), (0, -2.4), (t, Table("tB", (4, 1), (1, 1))),
                      (Cup("c", (1.0, 3.45), "tA"),), (Delivery("c", "tB", (4.0, 0.7)),))
    r = plan_chain("kitchen", b)
    p = r.instantiation.params
    d_hi = math.sqrt(0.93 ** 2 - 0.25 ** 2) + 0.2 - 0.45
    assert p[17].spec == Free(pytest.approx(0.43), pytest.approx(d_hi))
    assert [a.label for a in r.chain.actions] == ["goToPose", "grip", "goToPose", "put"]
    assert "arm reach" not in " ".join(p[37].reasons) and p[37].spec == Free(0.43, 0.77)
    lo, hi = r.chain.bounds().T
    for x in [lo, hi] + [rng.uniform(lo, hi) for _ in range(20)]:
        bx, by, bphi, tx, ty = r.chain.action_params(1, x)[:5]
        ex, ey = tx - bx, ty - by
        assert _reachable(math.cos(bphi) * ex + math.sin(bphi) * ey,
                          -math.sin(bphi) * ex + math.cos(bphi) * ey)
    deeper = KitchenBelief(b.robot, b.arm, b.tables, (Cup("c", (1.0, 3.8), "tA"),), b.deliveries)
    with pytest.raises(InstantiationError, match="beyond the arm's reach"):
        plan_chain("kitchen", deeper)


def test_anchoring_facts() -> None:
    def facts(v: float) -> list:
        return anchor(SoccerBelief(RobotState(0, 1, 0, v), (3, 1), Pose2D(1, 3, 2.6))).init
    assert facts(0.0) == [("robot-at", "startpose"), ("ball-at", "ballpos"), ("slow",),
                          ("stopped",)]
    assert facts(0.3) == [("robot-at", "startpose"), ("ball-at", "ballpos"), ("slow",)]
    assert facts(0.31) == [("robot-at", "startpose"), ("ball-at", "ballpos")]
    a = anchor(SoccerBelief(RobotState(0, 1, 0), (3, 1), Pose2D(1, 3, 2.6)))
    assert (a.point("goalpose").x, a.point("goalpose").phi) == (1, 2.6)
    assert a.point("ballpos").phi is None
    t = Table("tA", (1.0, 3.5), (1.2, 0.6))
    k = anchor(KitchenBelief(RobotState(0, 0, 0, 0.5), (0, 0), (t, Table("tB", (4, 1), (1, 1))),
                             (Cup("Mug", (1.0, 3.4), "tA"),), (Delivery("Mug", "tB", (4, 1)),)))
    assert ("stopped",) not in k.init and ("hand-empty",) in k.init
    assert [f for f in k.init if f[0] == "connected"] == [
        ("connected", a_, b_) for a_ in ("start", "ta", "tb") for b_ in ("start", "ta", "tb")
        if a_ != b_]
    assert k.goal == [("on", "mug", "tb")] and k.cup("MUG").position == (1.0, 3.4)
    assert "(on Mug tA)" in k.problem_text()
    with pytest.raises(KeyError, match="no symbol 'sofa'"):
        k.value("sofa")


def test_cli_with_models_and_chain_file(tmp_path, rng, capsys) -> None:
    for t in ("goto_pose", "dribble_ball"):
        tree = random_tree(rng, action_type(t).n_features, 5, (0.0, 3.0), name=t, intercept=4.0)
        (tmp_path / f"soccer-{t}.sgmt").write_bytes(tree.to_bytes())
    out = tmp_path / "chain.json"
    assert main(["plan", "--scenario", "soccer", "--models", str(tmp_path),
                 "--chain-out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "predicted durations with the default strategy's free values" in text
    total = float(text.split("  total ")[1].split()[0])
    x = ",".join(f"{v:.17g}" for v in (0.0, 0.0))   # the default strategy: heading 0, speed 0
    assert main(["cost", str(out), "--x", x]) == 0   # the chain file round-trips through `cost`
    assert float(capsys.readouterr().out.split("total ")[-1].split()[0]) == pytest.approx(total)
    spec = __import__("json").loads(out.read_text())
    assert spec["params"]["14"] == {"range": [0.0, 0.3], "angular": False}
    assert spec["actions"][0]["model"] == "soccer-goto_pose.sgmt"


def test_kitchen_chain_dict_round_trip() -> None:
    from subgoal.core.chain import ActionChain
    r = plan_chain("kitchen", example_belief("kitchen", 2))
    again = ActionChain.from_dict(r.instantiation.to_chain_dict())
    assert again.listing() == r.chain.listing()
    assert free_table(again) == free_table(r.chain)


def test_default_strategy_values() -> None:
    r = plan_chain("soccer", example_belief("soccer"))
    assert list(r.instantiation.default_x()) == [0.0, 0.0]    # heading 0, speed 0 (paper III-B)
    r = plan_chain("kitchen", example_belief("kitchen", 1))
    q_grip = arm_ik(0.6 + 0.15, 0.0)
    x = dict(zip(r.chain.free_ids, r.instantiation.default_x()))
    assert x == pytest.approx({
        15: KITCHEN_REST[0], 16: KITCHEN_REST[1],   # the arm keeps the belief's posture
        17: 0.6, 18: 1.2,             # 0.6 m from table A, aligned with cup1 (x = 1.2)
        33: 0.0, 34: 0.0,             # heading 0 and stopped at the way-point
        35: q_grip[0], 36: q_grip[1], 45: q_grip[0], 46: q_grip[1],   # as grip left it
        47: 0.6, 48: 1.2})            # 0.6 m from table B, aligned with the spot (y = 1.2)
    xv = r.instantiation.default_x()
    bx, by, bphi, tx, ty = r.chain.action_params(1, xv)[:5]
    assert -math.sin(bphi) * (tx - bx) + math.cos(bphi) * (ty - by) == pytest.approx(0.0)  # ahead


# --- step-local constants and the schema's errors, in a kitchen whose grip is replaced ---------

def _kitchen_with_grip(grip: ExecutableSchema, name: str = "kitchen-test") -> WorldSchemas:
    k = WORLDS["kitchen"]
    return WorldSchemas(k.state, k.meanings, {**k.schemas, "grip": grip}, name, k.step_rule)


def _scenario1():
    r = plan_chain("kitchen", example_belief("kitchen", 1))
    assert [str(s) for s in r.plan.steps][1] == "(grip cup1 tablea)"   # grip is step 2
    return r


def _grip_with_locals(n: int, writes: tuple[str, ...] = ()) -> ExecutableSchema:
    """grip whose settings take n step-local constants 1.0, 2.0, ... (the first with a reason)
    and give the first two as its target."""
    def settings(c) -> dict:
        refs = [c.local(1.0, "the first one")] + [c.local(float(k)) for k in range(2, n + 1)]
        return {"tx": refs[0], "ty": refs[1]}
    return ExecutableSchema("grip", "grip", "grip", writes, (), {}, settings)


def test_step_local_constants_fill_the_ids_of_their_step_downwards() -> None:
    """Step 2 writes nothing: its 9 local ids are 29 down to 21; a 10th would be 20, step 1's
    range, and is refused."""
    r = _scenario1()
    inst = instantiate(_kitchen_with_grip(_grip_with_locals(9)), r.plan.steps, r.links,
                       r.anchoring)
    ids = [i for i in inst.params if 20 < i < 30]
    assert sorted(ids) == list(range(21, 30))
    assert [inst.params[i].spec for i in range(29, 20, -1)] == [Bound(float(k))
                                                               for k in range(1, 10)]
    assert inst.params[29].reasons == ["the first one"]
    assert inst.params[28].reasons == ["geometry of (grip cup1 tablea) (anchoring)"]
    grip = inst.chain.actions[1]
    assert grip.refs[3:5] == [(29, 1.0, 0.0), (28, 1.0, 0.0)]      # tx, ty
    with pytest.raises(InstantiationError) as e:
        instantiate(_kitchen_with_grip(_grip_with_locals(10)), r.plan.steps, r.links, r.anchoring)
    assert str(e.value) == ("step 2 (grip cup1 tablea): too many constants for the ids 21..29 "
                            "of the step")


def test_step_local_constants_stop_at_the_steps_own_variables() -> None:
    """grip writing q1, q2 (ids 25, 26): locals 29, 28, 27 fit, a 4th would take 26."""
    r = _scenario1()
    inst = instantiate(_kitchen_with_grip(_grip_with_locals(3, ("q1", "q2"))), r.plan.steps,
                       r.links, r.anchoring)
    assert [inst.params[i].var for i in (25, 26, 27, 28, 29)] == ["q1", "q2", "const", "const",
                                                                  "const"]
    with pytest.raises(InstantiationError, match=r"^step 2 \(grip cup1 tablea\): too many "
                                                 r"constants for the ids 21\.\.29 of the step$"):
        instantiate(_kitchen_with_grip(_grip_with_locals(4, ("q1", "q2"))), r.plan.steps,
                    r.links, r.anchoring)


def test_a_setting_nothing_gives_and_an_operator_without_schema() -> None:
    r = _scenario1()
    no_target = ExecutableSchema("grip", "grip", "grip", (), (), {}, lambda c: {})
    with pytest.raises(InstantiationError) as e:
        instantiate(_kitchen_with_grip(no_target), r.plan.steps, r.links, r.anchoring)
    assert str(e.value) == ("step 2 (grip cup1 tablea): grip needs tx (tx) as a setting of the "
                            "step, and nothing gives it")
    k = WORLDS["kitchen"]
    no_grip = WorldSchemas(k.state, k.meanings,
                           {o: s for o, s in k.schemas.items() if o != "grip"}, "gripless")
    with pytest.raises(InstantiationError) as e:
        instantiate(no_grip, r.plan.steps, r.links, r.anchoring)
    assert str(e.value) == ("step 2 (grip cup1 tablea): no executable action for operator grip "
                            "in world gripless")


def test_a_negated_link_out_of_a_step_binds_nothing() -> None:
    """grip needing (not (at start)), which step 1 deletes: a negated link 1 -> 2 that has no
    continuous meaning (were it read as (at start), step 1 would end at the start point and at
    tablea at once). The chain is the one without it."""
    r = _scenario1()
    steps = list(r.plan.steps)
    steps[1] = dataclasses.replace(steps[1], pre_neg=frozenset({("at", "start")}))
    p = r.plan.problem
    links = causal_links(steps, p.init, p.goal, p.goal_neg)
    assert [(l.producer, l.consumer, l.fact) for l in links.links if l.negated] == [
        (1, 2, ("at", "start"))]
    inst = instantiate("kitchen", steps, links, r.anchoring)
    assert inst.chain.listing() == r.chain.listing()
    assert {i: q.spec for i, q in inst.params.items()} == \
        {i: q.spec for i, q in r.instantiation.params.items()}


def test_the_chain_dict_names_the_user_types_shared_object(tmp_path) -> None:
    """The warehouse's pick and drop come from its shared object: the chain file lists it by
    its resolved path, or relative to the file's folder."""
    so = (build_dir() / "examples" / "warehouse" / "libwarehouse_types.so").resolve()
    example = REPO / "examples" / "warehouse"
    text = (example / "bindings.toml").read_text()
    line = 'types = "../../build/examples/warehouse/libwarehouse_types.so"'
    assert line in text
    (tmp_path / "b.toml").write_text(text.replace(line, f'types = "{so}"'))
    r = plan_bindings(load_bindings(tmp_path / "b.toml", example / "domain.pddl",
                                    example / "problem.pddl"))
    d = r.instantiation.to_chain_dict()
    assert {a["type"] for a in d["actions"]} == {"goto_pose", "pick", "drop"}
    assert d["types"] == [str(so)]
    assert r.instantiation.to_chain_dict(tmp_path)["types"] == [os.path.relpath(so, tmp_path)]
    # a chain of built-in types only has no "types"
    assert "types" not in _scenario1().instantiation.to_chain_dict()

"""The ODE simulator through subgoal.sim: physics sanity, determinism, every failure reason,
reset after failure, chains from the current state, world-frame grip and put, decoding by the
catalogue's roles, episode generators and the CLI."""

from __future__ import annotations

import math

import numpy as np
import pytest

from subgoal.sim import Cup, SimError, SimParamError, World
from subgoal.sim.babble import BABBLE_ACTIONS, babble_one
from subgoal.sim.episodes import SCENARIOS, episode

REACH = [0, 0, 0, 0, 1, 1, 1, 0.5, 0, 0, 2, 2]


def at_table0(d: float, cx: float, cy: float, q1: float = 1.2, q2: float = -2.4) -> list[float]:
    """grip/put parameters (x, y, phi, tx, ty, q1, q2) of a base facing table 0's -x edge of the
    default kitchen at distance d on its centre line, the target cx behind the edge, cy left."""
    t = World.default_state("kitchen").tables[0]
    return [t.x - 0.5 * t.sx - d, t.y, 0.0, t.x - 0.5 * t.sx + cx, t.y + cy, q1, q2]


GRIP = at_table0(0.6, 0.2, 0.1)  # the cup of the default kitchen is at (1.75, 0.1)


def no_ball(w: World) -> World:
    s = w.state()
    s.ball_present = False
    w.set_state(s)
    return w


def test_reach_ends_at_target_and_follows_profile() -> None:
    r = World("arm2", seed=3).execute("reach", REACH, trajectory=True)
    assert r.success and r.failure == "none"
    assert r.final_state.q == pytest.approx((1.0, 0.5), abs=0.011)
    # the profile alone needs 1.5 s for joint 1; the PID follows within a few hundredths rad
    assert 1.5 <= r.duration < 2.0
    tr = r.trajectory
    assert tr is not None and np.max(np.abs(tr["q1"] - tr["ref1"])) < 0.05
    assert r.max_joint_speed[0] < 1.1  # cruise speed 1 rad/s respected


#: strokes of the letters (F with joint 1 still, W, A) and two others, from rest: q1, q2, q1g, q2g,
#: cruise speed, acceleration (both joints)
STROKES = [(-0.4, -0.3, -0.4, 0.3, 1.0, 2.0), (-0.6, 0.9, -0.3, -0.3, 1.0, 2.0),
           (-0.5, -0.3, 0.0, 0.9, 1.0, 2.0), (0.0, 0.0, 0.2, 0.1, 1.0, 2.0),
           (0.3, -0.2, -0.5, 0.6, 1.5, 3.0)]


def _reach(q1: float, q2: float, q1g: float, q2g: float, vc: float, acc: float,
           dq1g: float = 0.0, dq2g: float = 0.0, seed: int = 2):
    return World("arm2", seed=seed).execute(
        "reach", [q1, q2, 0, 0, vc, vc, q1g, q2g, dq1g, dq2g, acc, acc], trajectory=True,
        sample_period=0.0)


@pytest.mark.parametrize("stroke", STROKES)
def test_reach_to_rest_costs_only_the_braking(stroke: tuple[float, ...]) -> None:
    """Arriving at rest is not penalised by the profile generator (issue 15): the reference lands
    on the way-point at rest and never passes it, the goal test holds as soon as it is there,
    and stopping costs at most what braking the last w = 0.02 rad/s costs by the trapezoid
    (w/acc - w^2/(2 acc vc) <= w/acc) over arriving at w, plus one step of counting; arriving at
    w against the travel (overshoot and return) is not faster than stopping. The explicit
    profile overshot by 2-3 mrad and dithered back: 0.08-0.21 s more than arriving at 0.02."""
    q1, q2, q1g, q2g, vc, acc = stroke
    dt, w = 0.002, 0.02
    rest = _reach(*stroke)
    assert rest.success
    tr = rest.trajectory
    for j, (q, qg) in enumerate(((q1, q1g), (q2, q2g))):
        ref = tr[f"ref{j + 1}"]
        assert np.all(np.sign(qg - q or 1.0) * (ref - qg) <= 0.0), "the reference passed the target"
        assert ref[-1] == qg
    stopped = np.nonzero((tr["ref1"] == q1g) & (tr["ref2"] == q2g))[0]
    assert stopped.size and rest.duration <= tr["t"][stopped[0]] + 1e-9
    along = [0.0 if qg == q else math.copysign(w, qg - q) for q, qg in ((q1, q1g), (q2, q2g))]
    fly = _reach(*stroke, along[0], along[1])
    back = _reach(*stroke, -along[0], -along[1])
    assert fly.success and back.success
    assert fly.duration - dt - 1e-9 <= rest.duration <= fly.duration + w / acc + dt + 1e-9
    assert rest.duration <= back.duration + dt + 1e-9


def test_reach_profile_time_is_the_trapezoid_s() -> None:
    """A 0.5 rad reach at 1 rad/s and 2 rad/s^2 from rest to rest: 0.5 / 1 + 1 / 2 = 1.0 s (it
    took 1.092 s while the reference overshot and dithered); at 0.02 rad/s 0.9901 s by the
    trapezoid, counted at the end of the 2 ms step that contains the arrival: 0.992 s."""
    assert _reach(0.0, 0.0, 0.5, 0.0, 1.0, 2.0).duration == pytest.approx(1.0, abs=1e-9)
    assert _reach(0.0, 0.0, 0.5, 0.0, 1.0, 2.0, 0.02).duration == pytest.approx(0.992, abs=1e-9)


def test_reach_waypoint_speed_shortens_the_move() -> None:
    w = World("arm2", seed=1)
    stop = w.execute("reach", [0, 0, 0, 0, 1.5, 1.5, 1, 0.5, 0, 0, 3, 3]).duration
    fly = w.execute("reach", [0, 0, 0, 0, 1.5, 1.5, 1, 0.5, 1.0, 0.5, 3, 3]).duration
    assert fly < stop - 0.1


def test_goto_pose_respects_speed_limit_and_reaches_goal() -> None:
    r = no_ball(World("soccer", seed=2)).execute("goto_pose", [0, 0, 0, 0, 4, 1, 0.5, 0])
    assert r.success
    fs = r.final_state
    # the goal test runs on the noisy pose measurement (sigma 5 mm, 5 mrad)
    assert math.hypot(fs.x - 4, fs.y - 1) < 0.1 and abs(fs.phi - 0.5) < 0.22
    assert 1.5 < r.max_speed <= 2.0 * 1.05


def test_approach_angle_changes_duration() -> None:
    w = no_ball(World("soccer", seed=0))
    d = [w.execute("goto_pose", [0, 0, 0, 0, 3, 0, a, 0.2]).duration for a in (0.0, 1.5, 3.0)]
    assert d[0] < d[1] < d[2]


def test_determinism_bit_identical_and_seed_matters() -> None:
    p = [0, 0, 0, 0.2, 2, 1, 0.8, 0]
    a = World("soccer", seed=7).execute("dribble_ball", p, trajectory=True)
    b = World("soccer", seed=7).execute("dribble_ball", p, trajectory=True)
    c = World("soccer", seed=8).execute("dribble_ball", p)
    assert a.duration == b.duration and a.final_state == b.final_state
    assert np.array_equal(a.trajectory["x"], b.trajectory["x"])
    assert c.final_state.x != a.final_state.x  # noise is seeded, not absent


def test_dribbling_too_fast_loses_the_ball() -> None:
    p = [0, 0, 0, 0.2, 3, 2, 1.5, 0]
    assert World("soccer", seed=1).execute("dribble_ball", p).success
    fast = World("soccer", seed=1, dribble_v_max=2.0, dribble_acc=3.0, dribble_lat_acc=4.0,
                 dribble_omega_max=3.0)
    r = fast.execute("dribble_ball", p)
    assert not r.success and r.failure == "ball_lost"


def test_dribble_start_speed_precondition() -> None:
    with pytest.raises(SimParamError, match="0.3"):
        World("soccer").execute("dribble_ball", [0, 0, 0, 0.5, 2, 1, 0, 0])


def test_timeout() -> None:
    r = no_ball(World("soccer", time_limit=0.5)).execute("goto_pose", [0, 0, 0, 0, 4, 0, 0, 0])
    assert r.failure == "timeout" and r.duration == pytest.approx(0.5, abs=0.011)


def test_collision_with_table_then_reset() -> None:
    w = World("kitchen", seed=0)
    r = w.execute("goto_pose", [0, 0, 0, 0, 2.8, 0, 0, 0])  # table 0 is in the way
    assert r.failure == "collision"
    w.reset()
    assert w.execute("goto_pose", [0, 0, 0, 0, 1, -1, -1.57, 0]).success


def test_blowup_needs_reset() -> None:
    w = World("arm2", gain_scale=1e6, torque_scale=1e9)  # absurd gains, no saturation
    r = w.execute("reach", REACH)
    assert r.failure == "blowup"
    with pytest.raises(SimError, match="reset"):
        w.execute("reach", REACH)
    w.reset()
    assert w.state().q == (0.0, 0.0)


def test_joint_limit() -> None:
    # passing q2 = 1.5 rad at 2 rad/s leaves 0.1 rad (50 ms) to the stop at 1.6 rad: the joint
    # runs into it before both joints are through; the same move ending at rest succeeds
    r = World("arm2").execute("reach", [0, 1.0, 0, 1.5, 2, 2, 0.2, 1.5, 0, 2.0, 3, 3])
    assert r.failure == "joint_limit"
    r = World("arm2").execute("reach", [0, 1.0, 0, 1.5, 2, 2, 0.2, 1.5, 0, 0.0, 3, 3])
    assert r.success


def test_kitchen_grip_goto_put_chain() -> None:
    w = World("kitchen", seed=4)
    r = w.execute("grip", GRIP)
    assert r.success and r.final_state.held_cup == 0 and r.final_state.cups[0].z > 0.9
    r = w.execute("goto_pose", [0, 0, 0, 0, -0.4, 1.4, 1.57, 0], from_current=True)
    assert r.success and r.final_state.held_cup == 0
    s = r.final_state
    # from the current state the start parameters (the planned pose here) are only checked:
    # the place point is in the world, 0.2 m beyond table B's -y edge (y = 2.1)
    r = w.execute("put", [-0.4, 1.4, 1.57, -0.4, 2.3, s.q[0], s.q[1]], from_current=True)
    assert r.success and r.final_state.held_cup == -1
    cup = r.final_state.cups[0]
    assert abs(cup.x + 0.4) < 0.03 and abs(cup.y - 2.3) < 0.03  # on table B, at the point
    assert abs(cup.z - 0.78) < 0.01


def test_put_ends_when_the_held_cup_stands_on_the_table() -> None:
    # grip attaches the cup where the fingers meet it: with twice the noise it hangs up to ~2 cm
    # off the nominal height, the lowering stalls on the table before the lift target, and put
    # must still finish (it used to wait for the stalled lift until its time limit: 2 of these
    # 14 puts timed out)
    outcomes = []
    for seed in range(16):
        w = World("kitchen", seed=seed, noise_scale=2.0)
        r = w.execute("grip", GRIP)
        if not r.success:
            continue
        r = w.execute("put", at_table0(0.6, 0.3, -0.1, 0, 0), from_current=True)
        outcomes.append((r.failure, r.final_state.held_cup))
    assert len(outcomes) >= 12
    assert all(o == ("none", -1) for o in outcomes), outcomes


def test_grip_vision_noise_does_not_depend_on_the_steps_before() -> None:
    # the cup's location error is the first draw of the vision stream whatever ran before the
    # grip, so the arm ends at the same posture (up to its control noise); with the per-step
    # noise stream idle time before the grip changed the posture by up to 0.045 rad
    qs = []
    for idle in (0.0, 0.37, 1.21):
        w = World("kitchen", seed=11)
        if idle:
            w.advance(idle)
        r = w.execute("grip", GRIP)
        assert r.success
        qs.append(np.array(r.final_state.q))
    assert all(np.abs(q - qs[0]).max() < 0.003 for q in qs)


def test_grip_failures() -> None:
    w = World("kitchen")
    with pytest.raises(SimParamError, match="0.40-0.80"):
        w.execute("grip", at_table0(0.9, 0.2, 0.0, 0, 0))
    with pytest.raises(SimParamError, match="faces no table"):
        w.execute("grip", [1.0, 0.0, math.pi, 1.8, 0.1, 0, 0])
    with pytest.raises(SimParamError, match="not on a table"):
        w.execute("grip", at_table0(0.6, 0.9, 0.0, 0, 0))  # beyond the table's far edge
    w.execute("goto_pose", [0, 0, 0, 0, 1.0, 0, 0, 0])  # 0.6 m before table 0, cup at y = 0.1
    r = w.execute("grip", at_table0(0.6, 0.2, 0.5, 0, 0), from_current=True)  # no cup there
    assert r.failure == "unreachable"
    # from the current state the base must face a table 0.35-0.85 m away
    w.reset()
    w.execute("goto_pose", [0, 0, 0, 0, 0.5, 0, 0, 0])
    with pytest.raises(SimParamError, match="too near or too far"):
        w.execute("grip", GRIP, from_current=True)


def test_episodes_are_reproducible_and_loadable() -> None:
    for sc in SCENARIOS:
        e1, e2, e3 = episode(sc, 3, seed=1), episode(sc, 3, seed=1), episode(sc, 4, seed=1)
        assert e1.state == e2.state and e1.goal == e2.goal
        assert e1.state != e3.state
        w = World(e1.world)
        w.set_state(e1.state)
        assert w.state().x == pytest.approx(e1.state.x)
    e = episode("kitchen2", 0, seed=0)
    assert len(e.state.cups) == 2 and len(e.goal["deliveries"]) == 2


def test_cli_sim(tmp_path, capsys) -> None:
    from subgoal.cli import main as cli_main  # here: the other tests need only subgoal.sim

    png = tmp_path / "a.png"
    code = cli_main(["sim", "--world", "soccer", "--action", "goto_pose", "--no-ball",
                     "--params", "0,0,0,0,2,1,0,0", "--plot", str(png)])
    assert code == 0 and png.stat().st_size > 1000
    assert "success" in capsys.readouterr().out
    assert cli_main(["sim", "--world", "arm2", "--action", "goto_pose", "--params", "1"]) == 1


def _approach_then_dribble(phig: float, v: float) -> tuple[float, float]:
    """The paper's running example: approachBall to (3, 1), then dribble to (1, 3, 2.6)."""
    w = World("soccer", seed=1)
    s = w.state()
    s.x, s.y, s.phi, s.v, s.ball_present, s.ball = 0.0, 1.0, 0.0, 0.0, True, (3.0, 1.0)
    w.set_state(s)
    a = w.execute("goto_pose", [0, 1, 0, 0, 3, 1, phig, v], from_current=True)
    assert a.success
    fs = a.final_state
    assert math.hypot(fs.ball[0] - fs.x, fs.ball[1] - fs.y) < 0.06  # in possession
    d = w.execute("dribble_ball", [3, 1, phig, v, 1, 3, 2.6, 0], from_current=True)
    assert d.success
    return a.duration, d.duration


def test_approach_angle_and_speed_trade_off_in_the_chain() -> None:
    default = _approach_then_dribble(0.0, 0.0)  # free parameters at their defaults
    greedy = _approach_then_dribble(0.0, 0.3)   # the fastest approach on its own
    turned = _approach_then_dribble(0.6, 0.3)   # approach turned toward the dribble goal
    assert greedy[0] < turned[0] < default[0]
    assert sum(turned) < sum(default) - 0.5
    assert turned[1] < greedy[1]  # the dribble profits from the approach angle


def test_grasp_fails_when_the_cup_is_mislocated() -> None:
    # cup localisation noise of 3 cm (noise_scale 3) against 3 cm of finger play
    outcomes = {World("kitchen", seed=s, noise_scale=3.0).execute("grip", GRIP).failure
                for s in range(4)}
    assert "grasp" in outcomes
    exact = World("kitchen", seed=0, noise_scale=0.0)
    assert exact.execute("grip", GRIP).success


def test_stepwise_matches_execute() -> None:
    p = [0, 0, 0, 0, 2, 1, 0.5, 0]
    whole = no_ball(World("soccer", seed=5)).execute("goto_pose", p)
    w = no_ball(World("soccer", seed=5))
    w.begin("goto_pose", p)
    times = []
    while w.step(0.02):  # 50 Hz, as the LCM node publishes
        times.append(w.state().t)
    r = w.result()
    assert r.duration == whole.duration and r.final_state == whole.final_state
    assert np.allclose(np.diff(times), 0.02)


def test_idle_time_brakes_the_base_and_holds_the_arm() -> None:
    w = no_ball(World("soccer", seed=2))
    r = w.execute("goto_pose", [0, 0, 0, 0, 2, 0, 0, 1.0])
    assert r.success and r.final_state.v > 0.7
    w.advance(2.0)
    s = w.state()
    assert s.t == pytest.approx(r.final_state.t + 2.0, abs=1e-6)
    assert abs(s.v) < 0.02 and s.x > r.final_state.x + 0.15  # braked at <= 2 m/s^2
    arm = World("arm2", seed=0)
    arm.execute("reach", [0, 0, 0, 0, 1, 1, 0.5, 0.8, 0, 0, 2, 2])
    arm.advance(1.0)
    assert arm.state().q == pytest.approx((0.5, 0.8), abs=0.01)  # gravity does not pull it down


def test_interleaved_worlds_do_not_disturb_each_other() -> None:
    p = [0, 0, 0, 0.2, 2, 1, 0.8, 0]
    alone = World("soccer", seed=3).execute("dribble_ball", p)
    a, b = World("soccer", seed=3), World("soccer", seed=4)
    a.begin("dribble_ball", p)
    b.begin("dribble_ball", p)
    running = True
    while running:
        running = a.step(0.05)
        b.step(0.05)
    assert a.result().final_state == alone.final_state


@pytest.mark.parametrize("k, rel_heading", [(1, -1.0), (35, 0.1)])
def test_approach_ball_does_not_back_up_at_the_ball(k: int, rel_heading: float) -> None:
    """approachBall at 0.3 m/s with a curved approach (episode 1) or from facing away (35): the
    robot ends with the ball without backing up for a new run-up (it did at these settings
    before the axle goal followed the measured heading and the run-up rule checked the room left
    to speed up; +1.5-4 s)."""
    ep = episode("soccer", k, 0)
    s = ep.state
    bx, by = ep.goal["ball"]
    phig = math.atan2(by - s.y, bx - s.x) + rel_heading
    for seed in (1000, 1001, 1002):
        w = World("soccer", seed=seed)
        w.set_state(s)
        r = w.execute("goto_pose", [s.x, s.y, s.phi, 0.0, bx, by, phig, 0.3], from_current=True,
                      trajectory=True, sample_period=0.05)
        assert r.success, r.detail
        assert min(r.trajectory["v"]) > -0.05, (seed, min(r.trajectory["v"]))
        assert r.duration < 4.0, (seed, r.duration)


def test_grip_and_put_reach_world_targets_from_a_base_off_its_ideal_pose() -> None:
    """grip and put take the target in the world frame: a base a few cm and 0.1 rad off the
    ideal pose in front of the table (within the precondition) still grips the cup where it
    stands and puts it at the place point. The offsets exceed the gripper's 3 cm capture radius:
    a target taken relative to the ideal pose fails the grasp or misplaces the cup."""
    grip = [1.6 - 0.6 + 0.04, 0.05, 0.1, 1.80, -0.05, 1.2, -2.4]  # table 0's -x edge at x = 1.6
    put = [1.6 - 0.5 - 0.03, -0.06, -0.08, 1.85, 0.20, 0.3, -1.0]
    placed = []
    for seed in range(6):
        w = World("kitchen", seed=seed)
        r = w.execute("grip", grip)
        assert r.success, r.detail
        assert r.final_state.x == pytest.approx(grip[0], abs=0.005)
        cup = r.final_state.cups[r.final_state.held_cup]
        assert math.hypot(cup.x - 1.80, cup.y + 0.05) < 0.03  # lifted where it stood
        r = w.execute("put", put)
        assert r.success and r.final_state.held_cup == -1, r.detail
        cup = r.final_state.cups[0]
        placed.append(math.hypot(cup.x - 1.85, cup.y - 0.20))
        assert cup.z == pytest.approx(0.78, abs=0.01)
    assert max(placed) < 0.03  # the vision error of the grip (1 cm) stays in the hand
    # from the current state: the base stands 8 cm left of the pose the parameters claim; grip
    # takes the cup at the world target, not the one 8 cm beside it, and put places it there
    w = World("kitchen", seed=3, noise_scale=0.0)
    s = w.state()
    s.x, s.y, s.phi = 1.6 - 0.63, 0.08, -0.05
    s.cups = [Cup(1.75, 0.0, 0.78), Cup(1.75, 0.12, 0.78)]
    w.set_state(s)
    r = w.execute("grip", at_table0(0.6, 0.15, 0.0, *s.q), from_current=True)
    assert r.success and r.final_state.held_cup == 0
    r = w.execute("put", at_table0(0.6, 0.25, -0.15, *r.final_state.q), from_current=True)
    assert r.success
    cup = r.final_state.cups[0]
    assert math.hypot(cup.x - 1.85, cup.y + 0.15) < 0.015


#: durations and end states (x, q1) of babbled episodes 0-3 (seed 77) of every action, measured
#: with the simulator before it decoded parameters by the catalogue's roles (index-based, grip
#: and put in the table frame d, cx, cy, q1, q2 drawn from the same random numbers; arm2 since
#: re-measured with its fixed profile)
BEFORE_ROLES = {
    ("soccer", "goto_pose"): [(4.40999999999995, 2.033726401943505, 0.0), (4.319999999999952, -2.185638823682328, 0.0), (9.249999999999847, -0.2630272041195246, 0.0), (8.939999999999854, 0.9424218834061647, 0.0)],
    ("soccer", "dribble_ball"): [(5.199999999999934, 2.3245491721004248, 0.0), (8.119999999999827, 4.412863494194024, 0.0), (6.469999999999862, 4.4185857824652395, 0.0), (7.5499999999998835, 0.9494324858526255, 0.0)],
    # arm2: re-measured with the profile that lands on its way-point (issue 15; before it:
    # (1.9600000000000015, 0.0, 0.2903568464417914), (2.0779999999999927, 0.0, -0.11047875740467625),
    # (0.7700000000000006, 0.0, 0.13880066475596475), (1.7760000000000014, 0.0, 0.4735263077858427))
    ("arm2", "reach"): [(1.9560000000000015, 0.0, 0.2895793233881516), (2.0779999999999927, 0.0, -0.11001207987773211), (0.7700000000000006, 0.0, 0.13880156164447577), (1.7640000000000013, 0.0, 0.47317382381820305)],
    ("kitchen", "goto_pose"): [(7.109999999999893, -0.876628000658807, 1.2018144745197015), (6.569999999999904, -0.12676751896077681, 1.2009015175562796), (9.54999999999984, 1.1750383224846204, 1.1993180518811313), (4.329999999999952, 1.040340503076816, 1.2002930154941671)],
    ("kitchen", "goto_pose_arm"): [(7.109999999999893, -0.8766118450881824, 0.13383965097522044), (6.569999999999904, -0.12678467004732533, -1.072455497534922), (9.54999999999984, 1.1750382256795104, 0.3089349168648887), (4.329999999999952, 1.0403363467115616, 0.7482681924106371)],
    ("kitchen", "grip"): [(4.109999999999957, 0.9846702030429275, 0.9405858088671177), (5.469999999999928, 1.1905457759985798, 0.9063882385807203), (4.819999999999942, 1.1652048456866453, 0.31235866812904334), (4.42999999999995, 0.9829936283932598, 1.278163402262571)],
    ("kitchen", "put"): [(4.149999999999956, 0.9846725451994185, 0.9036817233041905), (5.409999999999929, 1.1905481350738176, 0.8928945424499721), (4.689999999999944, 1.1652058610068439, 0.3102887930914129), (4.4499999999999496, 0.9829952521425838, 1.2776493227003431)],
}


@pytest.mark.parametrize("world, action", [(w, a) for w, acts in BABBLE_ACTIONS.items()
                                           for a in acts])
def test_role_decoding_gives_the_results_of_index_decoding(world: str, action: str) -> None:
    w = World(world, seed=0)
    got = []
    for k in range(4):
        row = babble_one(w, action, k, 77)
        s = w.state()
        got.append((row.duration, s.x, s.q[0]))
    assert got == BEFORE_ROLES[(world, action)]  # bit for bit


def test_param_counts_are_the_catalogue_s() -> None:
    from subgoal.core.catalogue import action_type

    for world, actions in BABBLE_ACTIONS.items():
        for a in actions:
            assert World(world).n_params(a) == action_type(a).n_params
    with pytest.raises(SimParamError, match="does not exist"):
        World("arm2").n_params("grip")

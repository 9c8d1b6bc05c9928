"""The simulator's pose controller (sim_ode/src/ctrl.c, sim_pose_ctrl_step) through
subgoal.sim.world: goals behind the robot with a goal heading near +-pi, and goals ahead whose
line from the robot crosses +-pi, in both wheeled worlds.

There the bearing of the goal and the robot's heading sit on opposite sides of the +-pi cut, so
the steering error psi - phi is near +-2 pi unless it is wrapped: unwrapped, the robot turns the
long way round and orbits the goal (soccer takes about 18-20 s instead of about 3.4, the kitchen
base times out after 60 s; measured with the wrap dropped)."""

from __future__ import annotations

import math

import pytest

from subgoal.sim.world import World

PI = math.pi

CASES = {  # name: start pose (x, y, phi), goal (x, y, phi)
    "behind, heading pi": ((0.0, 0.0, 0.0), (-2.0, 0.0, PI)),
    "behind, heading just above -pi": ((0.0, 0.0, 0.0), (-2.0, 0.0, -PI + 0.02)),
    "behind, heading just below pi": ((0.0, 0.0, 0.0), (-2.0, 0.0, PI - 0.02)),
    "behind and left": ((0.0, 0.0, 0.0), (-2.0, 0.05, PI)),
    "behind and right": ((0.0, 0.0, 0.0), (-2.0, -0.05, -PI + 0.01)),
    "ahead across the cut, from pi-": ((0.0, 0.0, PI - 0.05), (-2.0, -0.1, -PI + 0.05)),
    "ahead across the cut, from -pi+": ((0.0, 0.0, -PI + 0.05), (-2.0, 0.1, PI - 0.05)),
}
# the simulator's goal tolerances are a few centimetres and a few degrees; these bounds leave
# room for them and catch an orbit by far
LIMIT_S = {"soccer": 5.0, "kitchen": 8.0}


@pytest.mark.parametrize("world", ["soccer", "kitchen"])
@pytest.mark.parametrize("case", list(CASES))
def test_drives_to_a_goal_across_the_pi_cut_the_short_way(world: str, case: str) -> None:
    (x, y, phi), (xg, yg, phig) = CASES[case]
    w = World(world, seed=1)
    w.set_state(World.default_state(world))
    params = [x, y, phi, 0.0, xg, yg, phig, 0.0]
    action = "goto_pose"
    if world == "kitchen":
        action, params = "goto_pose_arm", params + [0.0, 0.0, 0.0, 0.0]
    r = w.execute(action, params, trajectory=True)
    assert r.success, (r.failure, r.detail)
    assert r.duration < LIMIT_S[world], r.duration
    end = r.final_state
    assert math.hypot(end.x - xg, end.y - yg) < 0.1
    assert abs(math.remainder(end.phi - phig, 2 * PI)) < 0.15
    # the heading turns one way only: no full turn anywhere on the way
    turned = sum(abs(math.remainder(b - a, 2 * PI)) for a, b in
                 zip(r.trajectory["phi"], r.trajectory["phi"][1:]))
    assert turned < 1.5 * PI, turned

"""Writes a seed corpus of valid encoded messages for the fuzzer (python make_chain_request_seeds.py
DIR): chain requests over every built-in action type, with free ids, angular ranges, affine
references and one of 16 actions, plus one message of each other subgoal type."""

import sys
from pathlib import Path

from subgoal.core import lcm_io
from subgoal.core.chain import ActionChain
from subgoal.core.lcm_msgs import action_request_t, action_status_t, chain_result_t, robot_state_t


def soccer() -> ActionChain:
    c = ActionChain()
    for i, v in [(1, 0.0), (2, 1.0), (3, 0.0), (4, 0.0), (11, 3.0), (12, 1.0), (21, 1.0), (22, 3.0),
                 (23, 2.6), (24, 0.0)]:
        c.bind(i, v)
    c.set_free(13, 2.5, 3.8, angular=True)
    c.set_free(14, 0.0, 0.3)
    c.add("goto_pose", [1, 2, 3, 4, 11, 12, 13, 14])
    c.add("dribble_ball", [11, 12, 13, 14, (21, -1.0, 2.0), 22, 23, 24])
    return c


def kitchen() -> ActionChain:
    """goto_pose_arm to a table whose edge is x = 2 (goal x = 2 - d, d free), grip the cup at a
    world point from wherever the base stands, put it back a little to the left."""
    c = ActionChain()
    for i in range(1, 7):
        c.bind(i, 0.1 * i)
    c.set_free(20, 0.43, 0.77)
    c.set_free(12, -0.3, 0.3)
    c.bind(13, 0.0)
    c.bind(14, 0.0)
    c.set_free(9, -1.5, 1.5)
    c.set_free(10, -2.6, 0.0)
    c.bind(21, 2.2)
    c.bind(22, 0.1)
    c.bind(25, 0.1)
    c.bind(26, -1.5)
    x = (20, -1.0, 2.0)
    c.add("goto_pose_arm", [1, 2, 3, 4, x, 12, 13, 14, 5, 6, 9, 10])
    c.add("grip", [x, 12, 13, 21, 22, 9, 10])
    c.add("put", [x, 12, 13, 21, (22, 1.0, 0.05), 25, 26])
    return c


def reach_letters(n: int) -> ActionChain:
    c = ActionChain(max_actions=n, max_ids=16 * n)
    for i in range(4):
        c.bind(i, 0.0)
    for k in range(n):
        base = 10 * (k + 1)
        c.bind(base, 1.0)
        c.bind(base + 1, 1.0)
        c.bind(base + 2, 0.3 * k)
        c.bind(base + 3, -0.2 * k)
        c.set_free(base + 4, -0.5, 0.5)
        c.set_free(base + 5, -0.5, 0.5)
        c.bind(base + 6, 2.0)
        c.bind(base + 7, 2.0)
        prev = [0, 1, 2, 3] if k == 0 else [base - 8, base - 7, base - 6, base - 5]
        c.add("reach", prev[:2] + prev[2:] + [base, base + 1, base + 2, base + 3, base + 4, base + 5,
                                               base + 6, base + 7])
    return c


out = Path(sys.argv[1])
out.mkdir(parents=True, exist_ok=True)
seeds = {
    "soccer-refined": lcm_io.chain_request(soccer(), 1, eval_budget=500, seed=1),
    "soccer-default": lcm_io.chain_request(soccer(), 2, strategy="default", eval_budget=0),
    "kitchen-greedy": lcm_io.chain_request(kitchen(), 3, strategy="greedy", horizon=2,
                                           eval_budget=50, model_names=["", "grip_b21", ""]),
    "reach-16": lcm_io.chain_request(reach_letters(16), 4, eval_budget=2000, seed=-1),
    "reach-1": lcm_io.chain_request(reach_letters(1), 5, eval_budget=1),
}
# one valid message of each other type, so the fuzzer reaches their checks too
status = lcm_io.new_message(action_status_t)
status.status, status.step, status.duration = action_status_t.STATUS_FAILED, 3, 1.5
status.reason, status.reason_text = action_status_t.REASON_TIMEOUT, lcm_io.pack_text("too slow")
request = lcm_io.new_message(action_request_t)
request.n_steps, request.n_params, request.action_type = 2, 5, lcm_io.pack_name("grip")
state = lcm_io.new_message(robot_state_t)
state.n_joints, state.n_objects, state.object_name[0] = 2, 1, lcm_io.pack_name("cup")
result = lcm_io.new_message(chain_result_t)
result.status, result.n_steps, result.action_type[0] = (chain_result_t.STATUS_SUCCEEDED, 1,
                                                        lcm_io.pack_name("reach"))
seeds.update({"action-status": status, "action-request": request, "robot-state": state,
              "chain-result": result})
for name, msg in seeds.items():
    lcm_io.check(msg)
    (out / f"seed-{name}.lcm").write_bytes(msg.encode())
print(f"wrote {len(seeds)} seed messages to {out}")

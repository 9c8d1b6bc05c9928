"""LCM transport: the messages through the real lcm module (memq://), an LCM log written through
file:// and read back by `subgoal replay`, and (in the private network namespace) udpm:// traffic
recorded by lcm-logger and decoded again."""

from __future__ import annotations

import math
import os
import shutil
import signal
import subprocess
import time
from pathlib import Path
from typing import Any

import lcm
import pytest
from conftest import netns_only
from test_lcm_messages import soccer_chain

from subgoal.core import lcm_io
from subgoal.cli import main as cli_main
from subgoal.core.lcm_msgs import action_request_t, action_status_t, chain_result_t, robot_state_t

PREDICTED = [2.125, 3.5]
EXECUTED = [2.375, 3.25]


def episode(request_id: int = 42, fail_second: bool = False) -> list[tuple[str, bytes]]:
    """The traffic of one chain: request, per step an action request, statuses and a state, and
    the chain result; every message passes libsubgoal's checks."""
    chain = soccer_chain()
    req = lcm_io.chain_request(chain, request_id, eval_budget=300, seed=3)
    out: list[tuple[str, bytes]] = [(lcm_io.CHANNEL_CHAIN_REQUEST, req.encode())]
    res = lcm_io.new_message(chain_result_t)
    res.request_id, res.strategy, res.n_steps = request_id, req.strategy, 2
    res.status = chain_result_t.STATUS_SUCCEEDED
    types, step_status, params, n_params = list(res.action_type), [0] * 16, [[0.0] * 16] * 16, [0] * 16
    x = chain.default_x()
    for s in range(2):
        ar = lcm_io.new_message(action_request_t)
        ar.request_id, ar.step, ar.n_steps = request_id, s, 2
        ar.action_type = lcm_io.pack_name(chain.actions[s].type.name)
        p = list(chain.action_params(s, x))
        ar.n_params, ar.params = len(p), p + [0.0] * (16 - len(p))
        ar.predicted_duration = PREDICTED[s]
        out.append((lcm_io.CHANNEL_ACTION_REQUEST, ar.encode()))
        failed = fail_second and s == 1
        for status, dur in [(action_status_t.STATUS_ACCEPTED, 0.0), (action_status_t.STATUS_RUNNING, 1.0),
                            (action_status_t.STATUS_FAILED if failed else action_status_t.STATUS_SUCCEEDED,
                             EXECUTED[s])]:
            st = lcm_io.new_message(action_status_t)
            st.request_id, st.step, st.status, st.duration = request_id, s, status, dur
            if status == action_status_t.STATUS_FAILED:
                st.reason = action_status_t.REASON_LOST_BALL
                st.reason_text = lcm_io.pack_text("ball lost in the turn")
            out.append((lcm_io.CHANNEL_ACTION_STATUS, st.encode()))
        rs = lcm_io.new_message(robot_state_t)
        rs.request_id, rs.step, rs.x, rs.y = request_id, s, 3.0, 1.0
        out.append((lcm_io.CHANNEL_STATE, rs.encode()))
        types[s] = ar.action_type
        step_status[s] = chain_result_t.STEP_FAILED if failed else chain_result_t.STEP_SUCCEEDED
        params[s] = ar.params
        n_params[s] = ar.n_params
    res.action_type, res.step_status, res.params, res.n_params = types, step_status, params, n_params
    res.predicted_duration = PREDICTED + [0.0] * 14
    res.executed_duration = EXECUTED + [0.0] * 14
    res.evaluations = [300, 150] + [0] * 14
    res.predicted_total, res.executed_total = sum(PREDICTED), sum(EXECUTED)
    if fail_second:
        res.status, res.failed_step, res.error_text = (chain_result_t.STATUS_FAILED, 1,
                                                       lcm_io.pack_text("step 2 failed: lost_ball"))
    lcm_io.check(res)
    out.append((lcm_io.CHANNEL_CHAIN_RESULT, res.encode()))
    return out


def test_memq_roundtrip():
    lc = lcm.LCM("memq://")
    got: list[tuple[str, bytes]] = []
    subs = [lc.subscribe(ch, lambda c, d: got.append((c, d))) for ch in lcm_io.CHANNEL_TYPES]
    sent = episode()
    for ch, data in sent:
        lc.publish(ch, data)
    while lc.handle_timeout(50) > 0:
        pass
    assert got == sent
    for ch, data in got:
        msg = lcm_io.decode(ch, data)
        assert msg.request_id == 42
        assert msg.encode() == data
    for s in subs:
        lc.unsubscribe(s)


def write_log(path: Path, events: list[tuple[str, bytes]]) -> None:
    lc = lcm.LCM(f"file://{path}?mode=w")
    for ch, data in events:
        lc.publish(ch, data)
    del lc  # closes the log


def test_replay_file_log(tmp_path, capsys):
    log = tmp_path / "run.lcmlog"
    idle = lcm_io.new_message(robot_state_t)  # request_id 0: no chain running
    write_log(log, [(lcm_io.CHANNEL_STATE, idle.encode())] + episode(42)
              + episode(43, fail_second=True) + [("OTHER_CHANNEL", b"xyz")])
    assert cli_main(["replay", str(log)]) == 0
    out = capsys.readouterr().out
    assert ("26 events, 2 chain(s), 1 events on other channels, 1 robot states outside any chain"
            in out)
    assert "chain request 42: 2 actions" in out and "chain request 43: 2 actions" in out
    # the per-step table: predicted and executed durations of each step
    assert "   1  goto_pose            2.125      2.375 succeeded" in out
    assert "   2  dribble_ball         3.500      3.250 succeeded" in out
    assert "   2  dribble_ball         3.500      3.250 failed" in out
    assert "chain result 43: failed, strategy refined; failed step 2: step 2 failed: lost_ball" in out
    # the timeline of requests and statuses
    assert "SUBGOAL_ACTION_STATUS   request 43 step 2 failed (lost_ball: ball lost in the turn)" in out
    assert "SUBGOAL_ACTION_REQUEST  request 42 step 1/2 goto_pose predicted 2.125 s" in out
    assert cli_main(["replay", "--summary", str(log)]) == 0
    assert "SUBGOAL_ACTION_STATUS" not in capsys.readouterr().out


def test_replay_without_result_and_with_bad_events(tmp_path, capsys):
    events = episode(5)[:-1]  # no chain result
    bad = bytearray(events[2][1])
    bad[8 + 8 + 2 + 8 + 4 + 4] = 9  # status (after hash, utime, version, request, step, attempt)
    events.insert(3, (lcm_io.CHANNEL_ACTION_STATUS, bytes(bad)))
    events.insert(4, (lcm_io.CHANNEL_ACTION_STATUS, events[2][1][:20]))
    log = tmp_path / "partial.lcmlog"
    write_log(log, events)
    assert cli_main(["replay", str(log)]) == 0
    out = capsys.readouterr().out
    assert "2 rejected events" in out and "SG_E_MSG_DECODE" in out
    assert "SG_E_MSG_ENUM: message: unknown strategy, status or reason value" in out
    assert "(no chain result in the log; from the action requests and statuses)" in out
    assert "   1  goto_pose            2.125      2.375 succeeded" in out
    assert "      total                5.625      5.625" in out
    assert cli_main(["replay", "--strict", str(log)]) == 1
    assert cli_main(["replay", str(tmp_path / "missing.lcmlog")]) == 1
    (tmp_path / "junk.lcmlog").write_bytes(b"not a log at all")
    capsys.readouterr()
    assert cli_main(["replay", str(tmp_path / "junk.lcmlog")]) == 1
    assert "no LCM events in the file" in capsys.readouterr().err


@netns_only()
def test_udpm_recorded_by_lcm_logger(tmp_path):
    logger = shutil.which("lcm-logger")
    assert logger, "lcm-logger (liblcm-bin) is installed by make setup"
    url = "udpm://239.255.76.67:7671?ttl=0"
    log = tmp_path / "udpm.lcmlog"
    proc = subprocess.Popen([logger, f"--lcm-url={url}", "--flush-interval=20", "-q", str(log)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    try:
        lc = lcm.LCM(url)
        sent = episode(77)
        # the logger needs a moment to join the group: wait until a probe shows up in its log
        deadline = time.monotonic() + 10
        while time.monotonic() < deadline:
            lc.publish("PROBE", b"p")
            time.sleep(0.1)
            if log.exists() and log.stat().st_size > 0:
                break
        assert log.exists() and log.stat().st_size > 0, "lcm-logger recorded nothing"
        for ch, data in sent:
            lc.publish(ch, data)
            time.sleep(0.005)
        time.sleep(0.3)
    finally:
        proc.send_signal(signal.SIGINT)
        proc.wait(timeout=10)
    events = [(e.channel, e.data) for e in lcm.EventLog(str(log), "r") if e.channel != "PROBE"]
    assert events == sent
    for ch, data in events:
        assert lcm_io.decode(ch, data).request_id == 77

"""The sim_ode LCM node's side of the protocol (docs/lcm-loop.md, "The protocol"), driven by hand
over udpm:// in the private network namespace: copies of a request are answered RUNNING or with
the final status again (attempt echoed, the same end state), a step never runs twice, requests
that cannot start keep their one answer, other requests while one runs are refused, stale and
old requests are ignored, states carry increasing seq, SUBGOAL_SIM_STATE is acknowledged and
deduplicated, and the world is paused between actions. Only the node and the generated message
classes are used (no controller)."""

from __future__ import annotations

import itertools
import json
import signal
import subprocess
import time
from pathlib import Path
from typing import Any, Callable, Iterator

import lcm
import pytest
from conftest import netns_only

from subgoal.core.lcm_msgs import action_request_t, action_status_t, robot_state_t
from subgoal.paths import build_dir

pytestmark = [netns_only(), pytest.mark.timeout(60)]

SIM = build_dir() / "bin" / "sim_ode"
REQ, STATUS, STATE, SIM_STATE = ("SUBGOAL_ACTION_REQUEST", "SUBGOAL_ACTION_STATUS",
                                 "SUBGOAL_STATE", "SUBGOAL_SIM_STATE")
S = action_status_t
_ports = itertools.count(7790)


def now_utime() -> int:
    return int(time.time() * 1e6)


def name(text: str, n: int = 32) -> bytes:
    return text.encode().ljust(n, b"\0")


def text_of(field: bytes) -> str:
    return bytes(field).split(b"\0", 1)[0].decode()


def request(chain: int, step: int, action: str, params: list[float], attempt: int = 0,
            utime: int | None = None) -> bytes:
    m = action_request_t()
    m.utime = now_utime() if utime is None else utime
    m.format_version = action_request_t.FORMAT_VERSION
    m.request_id, m.step, m.attempt, m.n_steps = chain, step, attempt, 4
    m.action_type = name(action)
    m.n_params = len(params)
    m.params = [float(v) for v in params] + [0.0] * (16 - len(params))
    return m.encode()


def sim_state(request_id: int, x: float, y: float, phi: float, ball: tuple[float, float] | None,
              utime: int | None = None) -> bytes:
    m = robot_state_t()
    m.utime = now_utime() if utime is None else utime
    m.format_version = robot_state_t.FORMAT_VERSION
    m.request_id, m.step = request_id, -1
    m.x, m.y, m.phi = x, y, phi
    m.object_name = [name("")] * 8
    m.object_pos = [[0.0, 0.0, 0.0] for _ in range(8)]
    if ball is not None:
        m.n_objects = 1
        m.object_name[0] = name("ball")
        m.object_pos[0] = [ball[0], ball[1], 0.11]
    return m.encode()


class Node:
    """A sim_ode process and an LCM endpoint that records every status and state."""

    def __init__(self, tmp: Path, world: str = "soccer", *args: str) -> None:
        # a large receive buffer: the node publishes states at up to 5000 per second
        self.url = f"udpm://239.255.76.67:{next(_ports)}?ttl=0&recv_buf_size=2097152"
        self.log = tmp / "sim.jsonl"
        self.err = tmp / "sim.err"
        self.f = open(self.err, "w")
        self.p = subprocess.Popen([str(SIM), "--world", world, "--lcm-url", self.url, "--seed",
                                   "3", "--log", str(self.log), *args], stdout=subprocess.DEVNULL,
                                  stderr=self.f)
        self.lc = lcm.LCM(self.url)
        self.statuses: list[Any] = []
        self.states: list[Any] = []
        self.lc.subscribe(STATUS, lambda c, d: self.statuses.append(S.decode(d)))
        self.lc.subscribe(STATE, lambda c, d: self.states.append(robot_state_t.decode(d)))
        self.wait(lambda: self.states, 10)  # it publishes idle states: it is up

    def publish(self, channel: str, data: bytes) -> None:
        self.lc.publish(channel, data)

    def wait(self, cond: Callable[[], Any], timeout: float = 10.0) -> Any:
        end = time.monotonic() + timeout
        while True:
            got = cond()
            if got:
                return got
            assert self.p.poll() is None, self.err.read_text()
            assert time.monotonic() < end, "timed out"
            self.lc.handle_timeout(20)

    def pump(self, seconds: float) -> None:
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            self.lc.handle_timeout(10)

    def of(self, chain: int, step: int = 0) -> list[Any]:
        return [m for m in self.statuses if m.request_id == chain and m.step == step]

    def final(self, chain: int, step: int = 0) -> list[Any]:
        return [m for m in self.of(chain, step) if m.status in (S.STATUS_SUCCEEDED,
                                                               S.STATUS_FAILED)]

    def stop(self) -> str:
        self.p.send_signal(signal.SIGINT)
        assert self.p.wait(timeout=10) == 0
        self.f.close()
        return self.err.read_text()

    def lines(self) -> list[dict]:
        return [json.loads(s) for s in self.log.read_text().splitlines()]


@pytest.fixture
def node(tmp_path) -> Iterator[Node]:
    n = Node(tmp_path)
    yield n
    if n.p.poll() is None:
        n.p.kill()
        n.p.wait()


GOTO = [0, 0, 0, 0, 2.0, 0.5, 0.3, 0.0]  # about 2.5 s simulated (a few wall ms without pacing)


def no_ball(node: Node, request_id: int) -> None:
    node.publish(SIM_STATE, sim_state(request_id, -3.0, 0.0, 0.0, None))
    node.wait(lambda: [s for s in node.states if s.request_id == request_id and s.step == -1])


def test_copies_are_answered_never_run_twice(node: Node) -> None:
    no_ball(node, 5)
    node.publish(REQ, request(101, 0, "goto_pose", GOTO))
    for a in (1, 2, 0):  # copies while it runs (or just after): never a second run
        node.publish(REQ, request(101, 0, "goto_pose", GOTO, attempt=a))
    fin = node.wait(lambda: node.final(101))[0]
    assert fin.status == S.STATUS_SUCCEEDED and fin.attempt in (0, 1, 2)
    node.pump(0.1)
    node.publish(REQ, request(101, 0, "goto_pose", GOTO, attempt=7))
    again = node.wait(lambda: [m for m in node.final(101) if m.attempt == 7])[0]
    assert again.status == fin.status and again.duration == fin.duration
    assert again.state.seq == fin.state.seq and again.state.x == fin.state.x
    assert again.utime >= fin.utime
    answers = node.of(101)
    assert [m.status for m in answers[:2]] == [S.STATUS_ACCEPTED, S.STATUS_RUNNING]
    assert answers[0].attempt == 0
    # the copies that arrived while it ran were answered RUNNING with their own attempt
    running = {m.attempt for m in answers if m.status == S.STATUS_RUNNING}
    assert running <= {0, 1, 2}
    # the final status carries the last state published for the step: no state of the step
    # is newer, and the one with its seq (when it was not lost on the way) is the same state
    step_states = [s for s in node.states if s.request_id == 101 and s.step == 0]
    assert step_states and all(s.seq <= fin.state.seq for s in step_states)
    same = [s for s in step_states if s.seq == fin.state.seq]
    assert all(s.x == fin.state.x and s.utime == fin.state.utime for s in same)
    assert fin.state.request_id == 101 and fin.state.step == 0
    seqs = [s.seq for s in node.states]
    assert seqs == sorted(set(seqs)) and seqs[0] >= 1  # strictly increasing
    assert all(b.utime > a.utime for a, b in zip(node.states, node.states[1:]))
    err = node.stop()
    lines = node.lines()
    runs = [d for d in lines if d.get("chain") == 101]
    assert len(runs) == 1 and runs[0]["outcome"] == "succeeded"
    assert runs[0]["duration"] == fin.duration and runs[0]["seq"] == fin.state.seq
    assert runs[0]["state"]["x"] == fin.state.x and runs[0]["params"] == GOTO
    c = lines[-1]["counters"]
    assert c["started"] == 1 and c["done_copies"] >= 1 and c["sim_state_applied"] == 1
    assert "counters:" in err and "started=1" in err


def test_refusals_keep_their_one_answer_and_busy_is_not_recorded(node: Node) -> None:
    no_ball(node, 6)
    bad = [0, 0, 0, 0.9, 1, 1, 0, 0]  # dribbling must start at <= 0.3 m/s
    node.publish(REQ, request(201, 0, "dribble_ball", bad))
    fin = node.wait(lambda: node.final(201))[0]
    assert fin.status == S.STATUS_FAILED and fin.reason == S.REASON_INVALID_REQUEST
    assert "out of range" in text_of(fin.reason_text)
    assert fin.state.request_id == 201 and fin.state.step == 0
    node.publish(REQ, request(201, 0, "dribble_ball", bad, attempt=1))
    again = node.wait(lambda: [m for m in node.final(201) if m.attempt == 1])[0]
    assert again.state.seq == fin.state.seq and text_of(again.reason_text) == \
        text_of(fin.reason_text)
    # a long action, then a different request while it runs: refused as busy
    node.publish(REQ, request(202, 0, "goto_pose", [0, 0, 0, 0, 8.0, 3.0, 0, 0]))
    node.wait(lambda: [m for m in node.of(202) if m.status == S.STATUS_RUNNING])
    node.publish(REQ, request(203, 0, "goto_pose", GOTO))
    busy = node.wait(lambda: node.final(203))[0]
    assert busy.status == S.STATUS_FAILED and text_of(busy.reason_text).startswith(
        "busy with request 202 step 0")
    node.wait(lambda: node.final(202), 20)
    # 203 was not recorded as done: sent again, it runs now
    node.publish(REQ, request(203, 0, "goto_pose", GOTO, attempt=1))
    node.wait(lambda: [m for m in node.final(203) if m.status == S.STATUS_SUCCEEDED], 20)
    # an earlier step of the chain of the last request, and a stale request: ignored
    n_before = len(node.statuses)
    node.publish(REQ, request(203, 0, "goto_pose", GOTO, attempt=2))  # a copy: answered
    node.publish(REQ, request(202, 0, "goto_pose", GOTO, attempt=5))  # an earlier chain: old
    node.publish(REQ, request(204, 0, "goto_pose", GOTO, utime=1))    # stale
    node.pump(0.3)
    new = node.statuses[n_before:]
    assert {(m.request_id, m.attempt) for m in new} == {(203, 2)}
    node.stop()
    lines = node.lines()
    outcomes = [(d["chain"], d["outcome"]) for d in lines[:-1]]
    assert outcomes == [(201, "refused"), (203, "refused"), (202, "succeeded"),
                        (203, "succeeded")]
    c = lines[-1]["counters"]
    assert c["refused"] == 1 and c["busy"] == 1 and c["old"] == 1 and c["stale"] == 1
    assert c["started"] == 2


def test_sim_state_is_acknowledged_and_deduplicated_and_idle_is_paused(node: Node) -> None:
    node.publish(SIM_STATE, sim_state(77, -3.0, 1.0, 0.0, None))
    ack = node.wait(lambda: [s for s in node.states if s.request_id == 77])[0]
    assert ack.step == -1 and ack.x == pytest.approx(-3.0, abs=1e-6)
    # an action that ends at 1 m/s: paused afterwards, the robot does not brake or move on
    node.publish(REQ, request(301, 0, "goto_pose", [0, 0, 0, 0, -1.0, 1.0, 0.0, 1.0]))
    fin = node.wait(lambda: node.final(301))[0]
    assert fin.status == S.STATUS_SUCCEEDED and fin.state.v > 0.7
    node.pump(0.3)
    idle = [s for s in node.states if s.seq > fin.state.seq]
    assert len(idle) >= 5 and all(s.request_id == 0 and s.step == -1 for s in idle)
    assert all((s.x, s.v) == (fin.state.x, fin.state.v) for s in idle)
    # the same SIM_STATE again: acknowledged again, not applied (the robot stays where it is)
    node.publish(SIM_STATE, sim_state(77, -3.0, 1.0, 0.0, None))
    acks = node.wait(lambda: [s for s in node.states if s.request_id == 77][1:])
    assert acks[0].x == fin.state.x and acks[0].seq > ack.seq
    # a stale one is ignored (no acknowledgement); a new id is applied
    node.publish(SIM_STATE, sim_state(78, 0.0, 0.0, 0.0, None, utime=now_utime() - 60_000_000))
    node.publish(SIM_STATE, sim_state(79, 1.0, 2.0, 0.5, None))
    a79 = node.wait(lambda: [s for s in node.states if s.request_id == 79])[0]
    assert (a79.x, a79.y) == pytest.approx((1.0, 2.0), abs=1e-6)
    assert not [s for s in node.states if s.request_id == 78]
    node.stop()
    c = node.lines()[-1]["counters"]
    assert (c["sim_state_applied"], c["sim_state_repeated"], c["sim_state_stale"]) == (2, 1, 1)


def test_bad_bytes_are_answered_rate_limited_and_logged_rate_limited(node: Node) -> None:
    no_ball(node, 8)
    good = request(401, 0, "goto_pose", GOTO)
    node.publish(REQ, good[:30])  # truncated: answered under the id in its bytes
    node.wait(lambda: node.final(401))
    first = node.final(401)[0]
    assert text_of(first.reason_text).startswith("bad request: SG_E_MSG_DECODE")
    # its state is under no action: no controller takes it for the end of a step
    assert (first.state.request_id, first.state.step) == (0, -1)
    for _ in range(300):  # a flood (paced to fit the socket buffers): answers and logs limited
        node.publish(REQ, good[:30])
        node.lc.handle_timeout(1)
    node.pump(1.1)
    node.publish(REQ, good[:30])  # after a quiet second: logged, with the count held back
    node.pump(0.2)
    assert len(node.final(401)) <= 3 * 20  # 20 answers per second
    err = node.stop()
    assert err.count("bad request") <= 3 * 5  # 5 lines per second
    assert "similar suppressed)" in err
    c = node.lines()[-1]["counters"]
    assert c["malformed"] >= 100 and c["log_suppressed"] >= c["malformed"] - 3 * 5


def test_results_do_not_depend_on_the_time_between_requests(tmp_path) -> None:
    """The world is paused between actions: the same episode with a pause of 0 or 0.4 s of
    wall time (and retransmitted copies) before the second step gives bit-identical results."""
    results = []
    for i, pause in enumerate((0.0, 0.4)):
        d = tmp_path / str(i)
        d.mkdir()
        n = Node(d)
        try:
            n.publish(SIM_STATE, sim_state(91, -3.0, 0.0, 0.0, None))
            n.wait(lambda: [s for s in n.states if s.request_id == 91])
            n.publish(REQ, request(601, 0, "goto_pose", [0, 0, 0, 0, -1.0, 1.0, 0.5, 0.8]))
            a = n.wait(lambda: n.final(601, 0))[0]
            n.pump(pause)
            for attempt in range(3 if pause else 1):
                n.publish(REQ, request(601, 1, "goto_pose", [0, 0, 0, 0, 1.0, 2.0, 0.0, 0.0],
                                       attempt=attempt))
            b = n.wait(lambda: n.final(601, 1))[0]
            n.stop()
            results.append([(m.duration, m.state.x, m.state.y, m.state.phi, m.state.v)
                            for m in (a, b)])
            assert [d["step"] for d in n.lines()[:-1]] == [0, 1]  # each step ran once
        finally:
            if n.p.poll() is None:
                n.p.kill()
                n.p.wait()
    assert results[0] == results[1]
    assert results[0][0][4] > 0.5  # step 1 started at speed: nothing braked in between


def test_final_status_echoes_the_latest_attempt(tmp_path) -> None:
    """Copies that arrive while the step runs are answered RUNNING; the final status answers the
    latest of them (the host's newest attempt), not the first. Paced to the wall clock, so the
    2.5 s goto is surely still running when the copies come."""
    node = Node(tmp_path, "soccer", "--realtime")
    try:
        no_ball(node, 5)
        node.publish(REQ, request(111, 0, "goto_pose", GOTO))
        node.wait(lambda: [m for m in node.of(111) if m.status == S.STATUS_RUNNING])
        for a in (1, 2):
            node.publish(REQ, request(111, 0, "goto_pose", GOTO, attempt=a))
        fin = node.wait(lambda: node.final(111), timeout=15)[0]
        assert fin.status == S.STATUS_SUCCEEDED and fin.attempt == 2, (fin.status, fin.attempt)
        assert {m.attempt for m in node.of(111) if m.status == S.STATUS_RUNNING} >= {1, 2}
    finally:
        node.stop()


def test_collision_is_reported_as_collision(tmp_path) -> None:
    """The kitchen base driving into table 0 (its edge at x = 1.6 m) fails with REASON_COLLISION
    on the wire, the simulator's own failure named, not folded into OTHER."""
    node = Node(tmp_path, "kitchen")
    try:
        node.publish(REQ, request(121, 0, "goto_pose", [1.0, 0, 0, 0.3, 2.0, 0, 0, 0]))
        fin = node.wait(lambda: node.final(121))[0]
        assert fin.status == S.STATUS_FAILED and fin.reason == S.REASON_COLLISION, \
            (fin.status, fin.reason, text_of(fin.reason_text))
        assert "collided" in text_of(fin.reason_text)
    finally:
        node.stop()


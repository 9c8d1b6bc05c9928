"""The full loop over udpm:// in the private network namespace: the sim_ode node executes action
requests, sg_controller refines chains and sends their actions, `subgoal lcm-run` publishes an
episode and prints the result; lcm-logger records it and `subgoal replay` decodes the log. Then
fault injection: malformed, truncated, unknown-type and over-capacity requests, an executor that
never answers, a failing action, garbage on the status channel, a second chain while one runs;
after each the controller must still serve a good chain.

Models: small tables babbled and fitted here (subgoal.learn.quick: M5' on 150 episodes per
action), so the loop runs on valid learned tables of the right feature counts independently of
the committed models/ (random trees for the kitchen, where only the boundary matters)."""

from __future__ import annotations

import itertools
import os
import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import Iterator

import lcm
import pytest
from conftest import netns_only

from subgoal.core import lcm_io
from subgoal.run import lcm_run
from subgoal.cli import main as cli_main
from subgoal.core.lcm_msgs import action_status_t, chain_request_t, chain_result_t, robot_state_t
from subgoal.paths import REPO, build_dir

pytestmark = [netns_only(), pytest.mark.timeout(60)]

ROOT = REPO
SIM = build_dir() / "bin" / "sim_ode"
CONTROLLER = build_dir() / "bin" / "sg_controller"
_ports = itertools.count(7720)


def new_url() -> str:
    # a receive buffer larger than the default: a burst of 3-14 KB results and requests must not
    # overflow the test process socket (the loop survives loss, but these tests count answers)
    return f"udpm://239.255.76.67:{next(_ports)}?ttl=0&recv_buf_size=2097152"


class Proc:
    """A node process with its stderr in a file; stop() sends SIGINT and requires a clean exit."""

    running: list["Proc"] = []  # every node started and not yet stopped (see _cleanup)

    def __init__(self, args: list[str], log: Path, ready: str) -> None:
        self.log = log
        self.f = open(log, "w")
        self.p = subprocess.Popen(args, stdout=subprocess.DEVNULL, stderr=self.f)
        Proc.running.append(self)
        end = time.monotonic() + 10
        while ready not in self.text():
            if self.p.poll() is not None or time.monotonic() > end:
                self.kill()
                raise AssertionError(f"{args[0]} did not start: {self.text()}")
            time.sleep(0.02)

    def kill(self) -> None:
        if self.p.poll() is None:
            self.p.kill()
            self.p.wait()
        self.f.close()
        if self in Proc.running:
            Proc.running.remove(self)

    def text(self) -> str:
        return self.log.read_text()

    def stop(self, sig: int = signal.SIGINT) -> int:
        if self.p.poll() is None:
            self.p.send_signal(sig)
            try:
                self.p.wait(timeout=10)
            except subprocess.TimeoutExpired:
                self.kill()
                raise AssertionError(f"{self.p.args[0]} ignored signal {sig}")
        self.f.close()
        if self in Proc.running:
            Proc.running.remove(self)
        return self.p.returncode


@pytest.fixture(autouse=True)
def _cleanup() -> Iterator[None]:
    """Whatever a test leaves running (it failed half-way) is killed."""
    yield
    for proc in list(Proc.running):
        proc.kill()


def start_sim(tmp: Path, url: str, name: str = "sim") -> Proc:
    return Proc([str(SIM), "--world", "soccer", "--lcm-url", url, "--seed", "3"],
                tmp / f"{name}.err", "sim_ode: soccer world")


def start_controller(tmp: Path, url: str, models: Path, timeout: float = 5.0,
                     name: str = "ctl") -> Proc:
    return Proc([str(CONTROLLER), "--lcm-url", url, "--models", str(models), "--timeout",
                 str(timeout), "--stats", str(tmp / f"{name}.json")], tmp / f"{name}.err",
                "sg_controller: 2 models")


@pytest.fixture(scope="module")
def models(soccer_quick_models: Path) -> Path:
    return soccer_quick_models


@pytest.fixture(scope="module")
def runs() -> list[lcm_run.EpisodeRun]:
    return [lcm_run.prepare("soccer", k, seed=0) for k in range(2)]


@pytest.fixture
def loop(tmp_path, models) -> Iterator[tuple[str, Proc, Proc, lcm.LCM]]:
    url = new_url()
    sim = start_sim(tmp_path, url)
    ctl = start_controller(tmp_path, url, models)
    try:
        yield url, sim, ctl, lcm.LCM(url)
    finally:
        codes = ctl.stop(), sim.stop()
    assert codes == (0, 0), (ctl.text(), sim.text())
    assert "sg_controller: stopped" in ctl.text() and "sim_ode: stopped" in sim.text()


def send(lc: lcm.LCM, request_id: int, data: bytes, timeout: float = 10.0) -> chain_result_t:
    """Publish the bytes of a chain request and wait for its final result, sending the same
    bytes again every 0.3 s until one comes, as a host on a lossy network must (the controller
    answers every copy idempotently: docs/lcm-loop.md, "The protocol")."""
    waiter = lcm_run.ResultWaiter(lc, request_id)
    end = time.monotonic() + timeout
    try:
        while True:
            lc.publish(lcm_io.CHANNEL_CHAIN_REQUEST, data)
            try:
                return waiter.wait(min(0.3, max(0.01, end - time.monotonic())))
            except TimeoutError:
                if time.monotonic() >= end:
                    raise
    finally:
        waiter.close()


def serves(lc: lcm.LCM, run: lcm_run.EpisodeRun, request_id: int) -> chain_result_t:
    res = lcm_run.run_over_lcm(lc, run, request_id, eval_budget=300, timeout=20)
    assert res.status == chain_result_t.STATUS_SUCCEEDED, lcm_io.result_table(res)
    return res


# --- the full loop --------------------------------------------------------------------------------

def test_full_loop_logged_and_replayed(tmp_path, models, capsys):
    url = new_url()
    log = tmp_path / "loop.lcmlog"
    logger = Proc(["lcm-logger", f"--lcm-url={url}", "--flush-interval=20", str(log)],
                  tmp_path / "logger.out", "")
    sim = start_sim(tmp_path, url)
    ctl = start_controller(tmp_path, url, models)
    try:
        lc = lcm.LCM(url)
        end = time.monotonic() + 10  # the logger has joined once the sim's idle states show up
        while not (log.exists() and log.stat().st_size > 0):
            assert time.monotonic() < end, "lcm-logger recorded nothing"
            lc.handle_timeout(50)
        cli = subprocess.run([sys.executable, "-m", "subgoal.cli", "lcm-run",
                              "--scenario", "soccer", "--episode", "1", "--lcm-url", url,
                              "--request-id", "501", "--budget", "400", "--timeout", "30"],
                             capture_output=True, text=True, timeout=60,
                             env={**os.environ, "PYTHONPATH": str(ROOT / "harness")})
        time.sleep(0.2)
    finally:
        codes = ctl.stop(), sim.stop(), logger.stop()
    assert codes == (0, 0, 0)
    assert cli.returncode == 0, cli.stdout + cli.stderr + ctl.text() + sim.text()
    out = cli.stdout
    assert "1: (approachBall startpose ballpos)" in out and "2: (dribbleBall ballpos goalpose)" in out
    assert "chain result 501: succeeded, strategy refined" in out
    assert "chain 501 succeeded: 2 steps" in ctl.text()

    # the log: every event decodes, and it tells the same story as the printed result
    events = [(e.channel, lcm_io.decode(e.channel, e.data)) for e in lcm.EventLog(str(log), "r")
              if e.channel in lcm_io.CHANNEL_TYPES]
    results = [m for c, m in events if c == lcm_io.CHANNEL_CHAIN_RESULT and m.request_id == 501]
    final = [m for m in results if m.status != chain_result_t.STATUS_RUNNING]
    assert len(final) == 1 and len(results) >= 2  # progress while it ran, then one final result
    res = final[0]
    finals = {m.step: m for c, m in events if c == lcm_io.CHANNEL_ACTION_STATUS
              and m.request_id == 501 and m.status == action_status_t.STATUS_SUCCEEDED}
    assert sorted(finals) == [0, 1]
    for s in range(2):
        assert res.executed_duration[s] == finals[s].duration > 0.5
        assert res.step_status[s] == chain_result_t.STEP_SUCCEEDED
        assert res.predicted_duration[s] > 0
    assert res.executed_total == pytest.approx(finals[0].duration + finals[1].duration)
    # receding horizon: step 2 starts from the measured state at the end of step 1
    last = [m for c, m in events if c == lcm_io.CHANNEL_STATE and m.request_id == 501
            and m.step == 0][-1]
    assert res.params[1][:3] == pytest.approx([last.x, last.y, last.phi], abs=1e-9)
    assert res.params[1][3] == pytest.approx(min(max(last.v, 0.0), 0.3), abs=1e-9)
    # and the chain request's bound start is what step 1 was sent with
    req = [m for c, m in events if c == lcm_io.CHANNEL_CHAIN_REQUEST][0]
    bound = dict(zip(req.id[: req.n_ids], req.id_value[: req.n_ids]))
    assert req.request_id == 501
    assert res.params[0][:4] == pytest.approx([bound[1], bound[2], bound[3], bound[4]])
    # every state at 50 Hz of simulated time while the actions ran, none lost on the way
    for s in range(2):
        during = [m for c, m in events if c == lcm_io.CHANNEL_STATE and m.request_id == 501
                  and m.step == s]
        assert len(during) == pytest.approx(finals[s].duration * 50, abs=2)
    # the states were published between the actions too (idle: request 0)
    assert any(isinstance(m, robot_state_t) and m.request_id == 0 for _, m in events)

    png = tmp_path / "replay.png"
    assert cli_main(["replay", "--summary", "--plot", str(png), str(log)]) == 0
    text = capsys.readouterr().out
    assert f"figure: {png}" in text and png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "chain request 501: 2 actions" in text and "chain result 501: succeeded" in text
    p0, e0 = res.predicted_duration[0], res.executed_duration[0]
    assert f"   1  goto_pose      {p0:>11.3f} {e0:>10.3f} succeeded" in text


def test_strategies_and_clean_shutdown(loop, runs):
    url, sim, ctl, lc = loop
    results = {}
    for i, strategy in enumerate(("default", "greedy", "refined")):
        res = lcm_run.run_over_lcm(lc, runs[0], 600 + i, strategy=strategy, eval_budget=300,
                                   timeout=20)
        assert res.status == chain_result_t.STATUS_SUCCEEDED, lcm_io.result_table(res)
        assert res.strategy == lcm_io.STRATEGIES[strategy]
        results[strategy] = res
    # default: the approach ends at rest (speed default 0); refined chooses its own values
    assert results["default"].params[0][7] == 0.0
    assert results["default"].evaluations[0] <= 1
    assert results["refined"].evaluations[0] > 1
    # the first refinement's prediction of the whole chain is no worse than the default's
    assert results["refined"].predicted_total <= results["default"].predicted_total + 1e-9
    # SIGTERM stops the nodes as cleanly as SIGINT
    assert sim.stop(signal.SIGTERM) == 0 and ctl.stop(signal.SIGTERM) == 0


# --- faults ---------------------------------------------------------------------------------------

def _request(run: lcm_run.EpisodeRun, request_id: int) -> chain_request_t:
    return lcm_run.chain_request_of(run, request_id, eval_budget=300)


def test_malformed_truncated_unknown_and_over_capacity(loop, runs):
    url, sim, ctl, lc = loop
    # bytes that are no subgoal message: rejected under request id 0
    res = send(lc, 0, b"\x00garbage that is not a chain request")
    assert res.status == chain_result_t.STATUS_REJECTED
    assert lcm_io.unpack_name(res.error_text).startswith("SG_E_MSG_TYPE")
    # a truncated request still gets its answer under its own id
    good = _request(runs[0], 701).encode()
    res = send(lc, 701, good[:200])
    assert res.status == chain_result_t.STATUS_REJECTED
    assert lcm_io.unpack_name(res.error_text).startswith("SG_E_MSG_DECODE")
    # an unknown action type
    bad = _request(runs[0], 702)
    bad.action_type = [lcm_io.pack_name("fly_to_moon")] + list(bad.action_type[1:])
    res = send(lc, 702, bad.encode())
    assert res.status == chain_result_t.STATUS_REJECTED
    assert lcm_io.unpack_name(res.error_text) == "SG_E_UNKNOWN_ACTION action_type[0]"
    # more actions than the message can hold
    big = _request(runs[0], 703)
    big.n_actions = chain_request_t.MAX_ACTIONS + 1
    res = send(lc, 703, big.encode())
    assert res.status == chain_result_t.STATUS_REJECTED
    assert lcm_io.unpack_name(res.error_text).startswith("SG_E_MSG_CAPACITY n_actions")
    # a model that is not loaded
    nomodel = _request(runs[0], 704)
    nomodel.model_name = [lcm_io.pack_name("kitchen-goto_pose")] + list(nomodel.model_name[1:])
    res = send(lc, 704, nomodel.encode())
    assert res.status == chain_result_t.STATUS_REJECTED
    assert lcm_io.unpack_name(res.error_text).startswith("SG_E_NO_MODEL")
    # garbage on the status and state channels is ignored
    lc.publish(lcm_io.CHANNEL_ACTION_STATUS, b"\x01\x02\x03")
    lc.publish(lcm_io.CHANNEL_STATE, b"")
    serves(lc, runs[0], 705)
    text = ctl.text()
    for code in ("SG_E_MSG_TYPE", "SG_E_MSG_DECODE", "SG_E_UNKNOWN_ACTION", "SG_E_MSG_CAPACITY",
                 "SG_E_NO_MODEL"):
        assert code in text  # every rejection is logged with its reason
    assert "malformed action status ignored" in text


def test_failed_action(loop, runs):
    url, sim, ctl, lc = loop
    # a goal the executor refuses (beyond the 20 m field limit): the action fails, the chain too
    req = _request(runs[0], 801)
    k = list(req.id[: req.n_ids]).index(11)  # the approach's goal x
    values = list(req.id_value)
    values[k] = 35.0
    req.id_value = values
    res = send(lc, 801, req.encode())
    assert res.status == chain_result_t.STATUS_FAILED
    assert res.failed_step == 0 and res.step_status[0] == chain_result_t.STEP_FAILED
    assert res.step_status[1] == chain_result_t.STEP_NOT_RUN
    text = lcm_io.unpack_name(res.error_text)
    assert text.startswith("step 1 failed (reason 2)"), text  # REASON_INVALID_REQUEST
    assert "refused" in sim.text()
    serves(lc, runs[1], 802)


def test_executor_never_answers_then_busy_then_recovers(tmp_path, models, runs):
    url = new_url()
    ctl = start_controller(tmp_path, url, models, timeout=1.0)
    sim = None
    try:
        lc = lcm.LCM(url)
        waiter = lcm_run.ResultWaiter(lc, 901)
        lc.publish(lcm_io.CHANNEL_CHAIN_REQUEST, _request(runs[0], 901).encode())
        # a second chain while the first waits for its executor: rejected, the first goes on
        res = send(lc, 902, _request(runs[1], 902).encode(), timeout=5)
        assert res.status == chain_result_t.STATUS_REJECTED
        assert lcm_io.unpack_name(res.error_text).startswith("SG_E_CAPACITY")
        t0 = time.monotonic()
        res = waiter.wait(10)
        waiter.close()
        assert res.status == chain_result_t.STATUS_TIMEOUT
        assert 0.5 < time.monotonic() - t0 < 5
        assert lcm_io.unpack_name(res.error_text) == "no answer for step 1 within 1.0 s"
        assert res.step_status[0] == chain_result_t.STEP_NOT_RUN and res.n_params[0] == 8
        # the executor comes up: the same controller serves the next chain
        sim = start_sim(tmp_path, url)
        serves(lc, runs[0], 903)
        # the executor dies in the middle of a chain: timeout again, nothing crashes
        assert sim.stop(signal.SIGKILL) == -signal.SIGKILL
        res = send(lc, 904, _request(runs[0], 904).encode(), timeout=10)
        assert res.status == chain_result_t.STATUS_TIMEOUT
    finally:
        if sim is not None:
            sim.stop()
        assert ctl.stop() == 0, ctl.text()
    assert "timed out" in ctl.text()


def test_sim_node_rejects_bad_action_requests(tmp_path):
    url = new_url()
    sim = start_sim(tmp_path, url)
    try:
        lc = lcm.LCM(url)
        got: list[action_status_t] = []
        lc.subscribe(lcm_io.CHANNEL_ACTION_STATUS, lambda c, d: got.append(lcm_io.decode(c, d)))
        from subgoal.core.lcm_msgs import action_request_t

        ar = lcm_io.new_message(action_request_t)
        ar.utime = lcm_io.now_utime()
        ar.request_id, ar.step, ar.n_steps, ar.n_params = 55, 0, 1, 12
        ar.action_type = lcm_io.pack_name("reach")  # an arm action in the soccer world
        ar.params = [0.0, 0.0, 0.0, 0.0, 1.0, 1.0, 0.5, 0.5, 0.0, 0.0, 2.0, 2.0, 0, 0, 0, 0]
        lc.publish(lcm_io.CHANNEL_ACTION_REQUEST, ar.encode())
        lc.publish(lcm_io.CHANNEL_ACTION_REQUEST, ar.encode()[:30])  # truncated
        end = time.monotonic() + 5
        while len(got) < 2 and time.monotonic() < end:
            lc.handle_timeout(50)
        assert [(m.request_id, m.status, m.reason) for m in got] == [
            (55, action_status_t.STATUS_FAILED, action_status_t.REASON_INVALID_REQUEST)] * 2
        assert "world" in lcm_io.unpack_name(got[0].reason_text)
        assert lcm_io.unpack_name(got[1].reason_text).startswith("bad request: SG_E_MSG_DECODE")
    finally:
        assert sim.stop() == 0


def test_sim_node_realtime_paces_to_the_wall_clock(tmp_path):
    url = new_url()
    sim = Proc([str(SIM), "--world", "soccer", "--lcm-url", url, "--realtime"],
               tmp_path / "rt.err", "sim_ode: soccer world")
    try:
        lc = lcm.LCM(url)
        got: list[action_status_t] = []
        states: list[robot_state_t] = []
        lc.subscribe(lcm_io.CHANNEL_ACTION_STATUS, lambda c, d: got.append(lcm_io.decode(c, d)))
        lc.subscribe(lcm_io.CHANNEL_STATE, lambda c, d: states.append(lcm_io.decode(c, d)))
        from subgoal.core.lcm_msgs import action_request_t

        ar = lcm_io.new_message(action_request_t)
        ar.utime = lcm_io.now_utime()
        ar.request_id, ar.step, ar.n_steps, ar.n_params = 56, 0, 1, 8
        ar.action_type = lcm_io.pack_name("goto_pose")
        ar.params = [0.0, 0.0, 0.0, 0.0, 0.4, 0.0, 0.0, 0.0] + [0.0] * 8
        t0 = time.monotonic()
        lc.publish(lcm_io.CHANNEL_ACTION_REQUEST, ar.encode())
        end = t0 + 15
        while not any(m.status == action_status_t.STATUS_SUCCEEDED for m in got):
            assert time.monotonic() < end, [m.status for m in got]
            lc.handle_timeout(50)
        wall = time.monotonic() - t0
        final = got[-1]
        assert [m.status for m in got[:2]] == [action_status_t.STATUS_ACCEPTED,
                                               action_status_t.STATUS_RUNNING]
        assert final.duration > 0.3
        assert wall >= 0.9 * final.duration  # simulated time does not run ahead of the clock
        during = [s for s in states if s.request_id == 56]
        # 50 Hz of simulated time while the action runs, every one of them published
        assert len(during) == pytest.approx(final.duration * 50, abs=2)
        assert during[-1].x == pytest.approx(0.4, abs=0.1)
    finally:
        assert sim.stop() == 0


@pytest.fixture(scope="module")
def kitchen_models(tmp_path_factory) -> Path:
    """Random model trees of the kitchen types' feature counts (the loop needs valid tables; the
    values only steer the refinement)."""
    import numpy as np

    from random_trees import random_tree

    from subgoal.core.catalogue import action_type

    out = tmp_path_factory.mktemp("kitchen-models")
    rng = np.random.default_rng(4)
    for name in ("goto_pose", "goto_pose_arm", "grip", "put"):
        nf = action_type(name).n_features
        random_tree(rng, nf, 6, box=(0.0, 3.0), name=name, clamp=True, coef_scale=0.3,
                    intercept=4.0).write(out / f"kitchen-{name}.sgmt")
    return out


def test_kitchen_boundary_binds_measured_state_through_affine_refs(tmp_path, kitchen_models):
    url = new_url()
    sim = Proc([str(SIM), "--world", "kitchen", "--lcm-url", url], tmp_path / "ksim.err",
               "sim_ode: kitchen world")
    ctl = Proc([str(CONTROLLER), "--lcm-url", url, "--models", str(kitchen_models), "--timeout",
                "5"], tmp_path / "kctl.err", "sg_controller: 4 models")
    try:
        lc = lcm.LCM(url)
        # the end state of step 1 as the executor reports it: its final status carries the state
        # the action ended in, the one the controller binds (docs/lcm-loop.md). Not the last
        # state broadcast seen here: on a loaded machine this process can miss that datagram.
        ends: list[robot_state_t] = []
        lc.subscribe(lcm_io.CHANNEL_ACTION_STATUS, lambda c, d: ends.extend(
            m.state for m in [lcm_io.decode(c, d)] if m.request_id == 1001 and m.step == 0
            and m.status == action_status_t.STATUS_SUCCEEDED))
        run = lcm_run.prepare("kitchen1", 0, seed=0)
        req = lcm_run.chain_request_of(run, 1001, eval_budget=300)
        res = lcm_run.run_over_lcm(lc, run, 1001, eval_budget=300, timeout=30)
    finally:
        codes = ctl.stop(), sim.stop()
    assert codes == (0, 0)
    assert res.n_steps == 4 and res.step_status[0] == chain_result_t.STEP_SUCCEEDED, \
        lcm_io.result_table(res)
    assert ends, "no SUCCEEDED status of step 1 received"
    assert all(e.encode() == ends[0].encode() for e in ends)   # copies say the same
    last = ends[0]
    ids = {req.id[k]: k for k in range(req.n_ids)}

    def bound(a: int, j: int, measured: float) -> float:
        """The value parameter j of action a+1 must have: the measured value through action a's
        reference, clamped into the id's requested range when the request left it free."""
        i, s, o = req.param_id[a][j], req.param_scale[a][j], req.param_offset[a][j]
        v = (measured - o) / s
        k = ids[i]
        return min(max(v, req.id_lo[k]), req.id_hi[k]) if req.id_free[k] else v

    def param(a: int, j: int, value: float) -> float:
        return req.param_scale[a][j] * value + req.param_offset[a][j]

    # grip (step 2) starts at the measured pose: x through goto's xg = -d + edge (the free d
    # clamped into its range), y through yg = s, the heading as measured (bound), the arm through
    # q1g, q2g; its target stays the cup in the world
    grip = res.params[1]
    assert req.param_scale[0][4] == -1.0  # the goal x is an affine function of the free d
    for j_goto, j_grip, measured in ((4, 0, last.x), (5, 1, last.y), (6, 2, last.phi),
                                     (10, 5, last.q[0]), (11, 6, last.q[1])):
        assert req.param_id[0][j_goto] == req.param_id[1][j_grip]
        assert grip[j_grip] == pytest.approx(param(1, j_grip, bound(0, j_goto, measured)),
                                             abs=1e-9)
    assert list(grip[3:5]) == [run.episode.state.cups[0].x, run.episode.state.cups[0].y]
    # the measured pose really differs from the plan (else the test would prove nothing)
    assert abs(last.x - res.params[0][4]) > 1e-4


def _into_angular_range(v: float, lo: float, hi: float) -> float:
    """Reference: the representative of angle v in [lo, hi] (hi - lo < 2 pi), else the nearer end."""
    import math

    turn = 2 * math.pi
    v = lo + (v - lo) % turn
    if v <= hi:
        return v
    return hi if v - hi <= lo - (v - turn) else lo


def test_measured_angle_moved_into_a_range_across_pi(loop, runs):
    url, sim, ctl, lc = loop
    # the state step 0 ended in, as its final status carries it: the one the controller binds
    # (docs/lcm-loop.md). Not the last state broadcast seen here: the approach ends at speed,
    # so the robot moves on until the next request arrives, longer on a loaded machine.
    ends: list[robot_state_t] = []
    lc.subscribe(lcm_io.CHANNEL_ACTION_STATUS, lambda c, d: ends.extend(
        m.state for m in [lcm_io.decode(c, d)] if m.request_id == 1101 and m.step == 0
        and m.status == action_status_t.STATUS_SUCCEEDED))
    req = _request(runs[0], 1101)
    k = list(req.id[: req.n_ids]).index(13)  # approach heading = dribble start heading
    assert req.id_free[k] and req.id_angular[k]
    lo, hi = list(req.id_lo), list(req.id_hi)
    lo[k], hi[k] = 2.6, 3.8  # across +-pi
    req.id_lo, req.id_hi = lo, hi
    res = send(lc, 1101, req.encode(), timeout=20)
    assert res.step_status[0] == chain_result_t.STEP_SUCCEEDED, lcm_io.result_table(res)
    assert 2.6 <= res.params[0][6] <= 3.8  # the refined approach heading, within its range
    assert ends, "no SUCCEEDED status of step 0 received"
    last = ends[0]
    assert res.params[1][2] == pytest.approx(_into_angular_range(last.phi, 2.6, 3.8), abs=1e-9)
    assert 2.6 <= res.params[1][2] <= 3.8  # the measured heading as a value of the range

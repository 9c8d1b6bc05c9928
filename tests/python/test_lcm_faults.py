"""The LCM loop on a network that loses, duplicates, delays and reorders datagrams, and against
messages a real network or a bad executor can bring: one regression test per fault found by
driving the loop through a fault relay (docs/lcm-loop.md, "The protocol"). Every run is audited
against what the simulator really executed (chain_audit), and compared with the same episode
run over a clean network: the simulator is paused between actions, so a network fault may cost
time but can never change a result.

The first test shows that the in-process harness (subgoal.run.execute) and the LCM path send the
same action requests, byte for byte, for the same episode and seeds: both drive libsubgoal's
one executive with the same chain request."""

from __future__ import annotations

import json
import time
from pathlib import Path
from typing import Any, Iterator

import lcm
import pytest
from chain_audit import contradictions, outcome
from conftest import netns_only
from loop_fixture import CONTROLLER, FaultyLoop
from relay_fixture import Relay, udpm_url

from subgoal.core import lcm_io
from subgoal.run import lcm_run
from subgoal.run.execute import execute_chain
from subgoal.core.lcm_msgs import action_request_t, action_status_t, chain_result_t, robot_state_t
from subgoal.run.scenarios import build, load_models

pytestmark = [netns_only(), pytest.mark.timeout(120)]
R = chain_result_t
BUDGET = 300


@pytest.fixture(scope="module")
def models(soccer_quick_models: Path) -> Path:
    return soccer_quick_models


@pytest.fixture(scope="module")
def runs() -> list[lcm_run.EpisodeRun]:
    return [lcm_run.prepare("soccer", k, seed=0) for k in range(4)]


@pytest.fixture(scope="module")
def clean(tmp_path_factory: pytest.TempPathFactory, models: Path,
          runs: list[lcm_run.EpisodeRun]) -> dict[int, Any]:
    """The reference: every episode over a network without faults (request id 100 + k)."""
    out = {}
    with FaultyLoop(tmp_path_factory.mktemp("clean"), "soccer", models) as loop:
        for k, run in enumerate(runs):
            res = loop.run(run, 100 + k, eval_budget=BUDGET, timeout=30)
            assert res.status == R.STATUS_SUCCEEDED, lcm_io.result_table(res)
            out[k] = res
    assert not [w for r in out.values() for w in contradictions(r, loop.executed())]
    return out


@pytest.fixture(autouse=True)
def _cleanup() -> Iterator[None]:
    yield
    Relay.kill_all()


def _zero_utime(data: bytes) -> bytes:
    m = action_request_t.decode(data)
    m.utime = 0
    return m.encode()


def test_in_process_and_lcm_send_byte_identical_requests(tmp_path, models, runs):
    """The same episode, strategy and seeds: the action requests the controller sends over LCM
    equal those the in-process run gives its simulator, byte for byte (utime aside, and only
    first transmissions). The world seed is the node's rule: --seed plus the request id."""
    table = load_models("soccer", models)
    with FaultyLoop(tmp_path, "soccer", models) as loop:
        sent: list[bytes] = []
        sub = lcm.LCM(loop.exe_url)
        sub.subscribe(lcm_io.CHANNEL_ACTION_REQUEST, lambda c, d: sent.append(d))
        for k, strategy in ((0, "refined"), (1, "greedy"), (2, "default")):
            rid = 200 + k
            sent.clear()
            res = loop.run(runs[k], rid, strategy=strategy, eval_budget=BUDGET, timeout=30)
            assert res.status == R.STATUS_SUCCEEDED, lcm_io.result_table(res)
            while sub.handle_timeout(100):
                pass
            over_lcm = [_zero_utime(d) for d in sent
                        if action_request_t.decode(d).request_id == rid
                        and action_request_t.decode(d).attempt == 0]
            in_process: list[bytes] = []
            r = execute_chain(build("soccer", k, 0, table), strategy, budget=BUDGET, seed=1,
                              world_seed=loop.sim_seed + rid, request_id=rid,
                              requests=in_process, trajectory=False)
            assert r.success, r.failure
            assert len(over_lcm) == len(in_process) == 2
            assert over_lcm == in_process, (strategy, [action_request_t.decode(d).params
                                                       for d in over_lcm + in_process])
            # and both executed the same (the durations are differences of the world's clock,
            # which the long-lived node started earlier: equal up to its rounding)
            assert [s.duration for s in r.steps] == pytest.approx(list(res.executed_duration[:2]),
                                                                  abs=1e-9)


def _faulty_runs(tmp_path: Path, models: Path, runs: list[lcm_run.EpisodeRun], base: int,
                 **faults: Any) -> tuple[dict[int, Any], FaultyLoop]:
    got = {}
    with FaultyLoop(tmp_path, "soccer", models, seed=base, **faults) as loop:
        for k, run in enumerate(runs):
            got[k] = loop.run(run, 100 + k, eval_budget=BUDGET, timeout=60)
    return got, loop


def test_duplicated_datagrams_are_idempotent(tmp_path, models, runs, clean):
    """Every datagram on every channel arrives twice: every chain succeeds exactly as on a clean
    network, every step runs once, the host never sees a REJECTED or FAILED result (a copy of a
    running request is acknowledged, never failed; a copy of a chain request never rejected)."""
    got, loop = _faulty_runs(tmp_path, models, runs, 11, dup={"*": 1.0})
    for k, res in got.items():
        assert outcome(res) == outcome(clean[k]), lcm_io.result_table(res)
    assert not [w for r in got.values() for w in contradictions(r, loop.executed())]
    seen = [e for e in loop.executed() if e["outcome"] != "refused"]
    assert len(seen) == 2 * len(runs)                       # each step ran exactly once
    st = loop.controller_stats
    assert st["rejected"] == 0 and st["failed"] == 0 and st["chain_requests"]["copies"] > 0
    assert st["duplicate"] > 0 and loop.relay_stats["totals"]["duplicated"] > 0


def test_loss_delay_and_reordering_cost_time_not_results(tmp_path, models, runs, clean):
    """30 % of the datagrams on every channel lost, the rest delayed up to 3 ms and 20 % of them
    overtaken: every chain still ends with its result, the same as on a clean network."""
    got, loop = _faulty_runs(tmp_path, models, runs, 12, drop={"*": 0.3}, delay={"*": (0, 3)},
                             reorder={"*": 0.2})
    for k, res in got.items():
        assert outcome(res) == outcome(clean[k]), lcm_io.result_table(res)
    assert not [w for r in got.values() for w in contradictions(r, loop.executed())]
    st = loop.controller_stats
    assert st["retransmissions"] + st["queries"] > 0
    assert loop.relay_stats["totals"]["dropped"] > 0


# --- a controller and a hand-played executor: messages a bad network or executor can bring ---

class Executor:
    """This test as the executor on the controller's network: answers action requests with
    statuses it is told to send (a misbehaving executor is the fault under test)."""

    def __init__(self, url: str) -> None:
        self.lc = lcm.LCM(url)
        self.requests: list[action_request_t] = []
        self.lc.subscribe(lcm_io.CHANNEL_ACTION_REQUEST,
                          lambda c, d: self.requests.append(action_request_t.decode(d)))
        self.results: list[chain_result_t] = []
        self.lc.subscribe(lcm_io.CHANNEL_CHAIN_RESULT,
                          lambda c, d: self.results.append(chain_result_t.decode(d)))
        self.seq = 0

    def pump(self, seconds: float) -> None:
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            self.lc.handle_timeout(20)

    def wait_request(self, chain: int, step: int, timeout: float = 5.0) -> action_request_t:
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            for m in self.requests:
                if m.request_id == chain and m.step == step:
                    return m
            self.lc.handle_timeout(20)
        raise AssertionError(f"no request for step {step + 1}")

    def final_result(self, request_id: int, timeout: float = 10.0) -> chain_result_t:
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            for m in self.results:
                if m.request_id == request_id and m.status != R.STATUS_RUNNING:
                    return m
            self.lc.handle_timeout(20)
        raise AssertionError(f"no final result for chain {request_id}")

    def status(self, req: action_request_t, status: int, duration: float = 1.0,
               utime: int | None = None, seq: int | None = None) -> None:
        m = lcm_io.new_message(action_status_t)
        m.utime = lcm_io.now_utime() if utime is None else utime
        m.request_id, m.step, m.attempt, m.status, m.duration = (req.request_id, req.step,
                                                                 req.attempt, status, duration)
        if status == action_status_t.STATUS_FAILED:
            m.reason = action_status_t.REASON_OTHER
        self.seq += 1
        m.state.utime, m.state.request_id, m.state.step = m.utime, req.request_id, req.step
        m.state.seq = self.seq if seq is None else seq
        m.state.x, m.state.y, m.state.phi, m.state.v = req.params[4], req.params[5], \
            req.params[6], req.params[7]
        self.lc.publish(lcm_io.CHANNEL_ACTION_STATUS, m.encode())


@pytest.fixture
def controller(tmp_path: Path, models: Path) -> Iterator[tuple[Executor, Path, Path]]:
    from loop_fixture import _start, _stop

    url = udpm_url(7690 + (hash(tmp_path) % 50) * 2)
    err, stats = tmp_path / "ctl.err", tmp_path / "ctl.json"
    p = _start([str(CONTROLLER), "--lcm-url", url, "--models", str(models), "--world", "soccer",
                "--timeout", "1.0", "--stats", str(stats)], err, "models, chain")
    try:
        yield Executor(url), err, stats
    finally:
        _stop(p, "sg_controller", err)


def _publish_request(ex: Executor, run: lcm_run.EpisodeRun, rid: int,
                     utime: int | None = None, **kw: Any) -> None:
    req = lcm_run.chain_request_of(run, rid, eval_budget=BUDGET, **kw)
    if utime is not None:
        req.utime = utime
    ex.lc.publish(lcm_io.CHANNEL_CHAIN_REQUEST, req.encode())


def test_stale_and_forged_messages_are_rejected_by_name(controller, runs):
    ex, err, stats = controller
    # a chain request from an old log (utime 1): REJECTED for a named reason, nothing runs
    _publish_request(ex, runs[0], 301, utime=1)
    res = ex.final_result(301)
    assert res.status == R.STATUS_REJECTED
    assert lcm_io.unpack_name(res.error_text).startswith("SG_E_MSG_STALE")
    # a forged SUCCEEDED (utime 1) and a replayed old state for the running step: not taken;
    # the chain times out instead of binding them
    _publish_request(ex, runs[0], 302)
    req = ex.wait_request(302, 0)
    ex.status(req, action_status_t.STATUS_SUCCEEDED, 2.0, utime=1)
    old = lcm_io.new_message(robot_state_t)
    old.utime, old.request_id, old.step, old.seq = 1, 302, 0, 5
    ex.lc.publish(lcm_io.CHANNEL_STATE, old.encode())
    res = ex.final_result(302)
    assert res.status == R.STATUS_TIMEOUT and res.step_status[0] == R.STEP_NOT_RUN
    # a final status that echoes an attempt never sent is not taken either
    _publish_request(ex, runs[0], 303)
    req = ex.wait_request(303, 0)
    req.attempt = 99
    ex.status(req, action_status_t.STATUS_SUCCEEDED, 2.0)
    assert ex.final_result(303).status == R.STATUS_TIMEOUT
    ex.pump(0.2)
    text = err.read_text()
    assert "status ignored (stale)" in text and "state ignored (stale)" in text
    assert "status ignored (unsent)" in text


def test_nonfinite_sum_of_durations_is_a_named_failure(controller, runs):
    """Durations that each pass validation (1.7e308) add up to inf: the chain ends FAILED with
    SG_E_EXEC_NONFINITE_SUM, and its result is published (it used to be lost)."""
    ex, err, stats = controller
    _publish_request(ex, runs[0], 401)
    ex.status(ex.wait_request(401, 0), action_status_t.STATUS_SUCCEEDED, 1.7e308)
    ex.status(ex.wait_request(401, 1), action_status_t.STATUS_SUCCEEDED, 1.7e308)
    res = ex.final_result(401)
    assert res.status == R.STATUS_FAILED
    assert res.error_code == 103  # SG_E_EXEC_NONFINITE_SUM
    assert lcm_io.unpack_name(res.error_text).startswith("SG_E_EXEC_NONFINITE_SUM")
    assert res.executed_total == 1.7e308 and res.step_status[0] == R.STEP_SUCCEEDED


def test_garbage_flood_is_counted_not_logged_line_by_line(controller, runs):
    ex, err, stats = controller
    before = len(err.read_text())
    n, end = 0, time.monotonic() + 2.0
    while time.monotonic() < end:
        ex.lc.publish(lcm_io.CHANNEL_ACTION_STATUS, b"\x01\x02\x03 garbage")
        ex.lc.publish(lcm_io.CHANNEL_STATE, b"")
        n += 2
        if n % 200 == 0:
            time.sleep(0.001)
    grown = len(err.read_text()) - before
    assert n > 5000 and grown < 8000, (n, grown)   # a few lines per second, not one per message
    # the controller still serves a chain
    _publish_request(ex, runs[0], 501)
    for step in (0, 1):
        ex.status(ex.wait_request(501, step), action_status_t.STATUS_SUCCEEDED, 1.0)
    assert ex.final_result(501).status == R.STATUS_SUCCEEDED


def test_huge_angular_range_ends_quickly_with_a_clear_result(tmp_path, models, runs):
    """A free angular id whose range lies far from 0 ([1e13, 1e13 + 1]) used to hang the
    controller (it added 2 pi until it reached the range); now the chain ends in a moment."""
    with FaultyLoop(tmp_path, "soccer", models) as loop:
        req = lcm_run.chain_request_of(runs[0], 601, eval_budget=BUDGET)
        k = list(req.id[: req.n_ids]).index(13)       # the approach heading, free, angular
        lo, hi = list(req.id_lo), list(req.id_hi)
        lo[k], hi[k] = 1e13, 1e13 + 1
        req.id_lo, req.id_hi = lo, hi
        waiter = lcm_run.ResultWaiter(loop.lc, 601)
        t0 = time.monotonic()
        res = None
        while res is None and time.monotonic() - t0 < 10:
            req.utime = lcm_io.now_utime()
            loop.lc.publish(lcm_io.CHANNEL_CHAIN_REQUEST, req.encode())
            try:
                res = waiter.wait(0.5)
            except TimeoutError:
                pass
        waiter.close()
        assert res is not None and time.monotonic() - t0 < 10
        assert res.status in (R.STATUS_SUCCEEDED, R.STATUS_FAILED), lcm_io.result_table(res)
        assert 1e13 <= res.params[0][6] <= 1e13 + 1          # refined within the range
        if res.step_status[0] == R.STEP_SUCCEEDED:           # the measured heading bound into it
            assert 1e13 <= res.params[1][2] <= 1e13 + 1
    assert "sg_controller: stopped" in loop.ctl_err.read_text()

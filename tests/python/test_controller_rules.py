"""sg_controller's own rules, each checked by the answer or the counter that shows it (issue 18:
mutation testing found them untested): --max-budget is inclusive, request id 0 is reserved, a
request's age is judged in seconds, the ring of final results answers repeats of answered requests
(rejections too), a step nobody answers is retransmitted (not queried) with backoff and times out
after --timeout seconds, an acknowledged step that goes silent is queried, and ignored statuses and
states are counted by verdict and their log lines rate-limited under their own kind.

The executor is this test (a fake, as in test_lcm_faults.py): it answers the controller's action
requests itself, so every count is exact. Models: random trees of the soccer types' feature
counts (the values only steer refinement)."""

from __future__ import annotations

import itertools
import json
import time
from pathlib import Path
from typing import Any, Iterator

import lcm
import pytest
from conftest import netns_only
from loop_fixture import CONTROLLER, _start, _stop
from relay_fixture import udpm_url

from subgoal.core import lcm_io
from subgoal.core.lcm_msgs import action_request_t, action_status_t, chain_result_t, robot_state_t
from subgoal.run import lcm_run

pytestmark = [netns_only(), pytest.mark.timeout(60)]

R = chain_result_t
_ports = itertools.count(7960)


@pytest.fixture(scope="module")
def models(tmp_path_factory: pytest.TempPathFactory) -> Path:
    import numpy as np

    from random_trees import random_tree

    from subgoal.core.catalogue import action_type

    out = tmp_path_factory.mktemp("controller-models")
    rng = np.random.default_rng(18)
    for name in ("goto_pose", "dribble_ball"):
        random_tree(rng, action_type(name).n_features, 6, box=(0.0, 3.0), name=name, clamp=True,
                    coef_scale=0.3, intercept=3.0).write(out / f"soccer-{name}.sgmt")
    return out


@pytest.fixture(scope="module")
def run() -> lcm_run.EpisodeRun:
    return lcm_run.prepare("soccer", 0, seed=0)


class Controller:
    """sg_controller on its own network; this process plays the executor and the host."""

    def __init__(self, work: Path, models: Path, *args: str, world: str | None = "soccer") -> None:
        self.url = udpm_url(next(_ports))
        self.err, self.stats_path = work / "ctl.err", work / "ctl.json"
        self.p = _start([str(CONTROLLER), "--lcm-url", self.url, "--models", str(models),
                         *(["--world", world] if world else []), "--stats", str(self.stats_path),
                         *args], self.err, "models, chain")
        self.lc = lcm.LCM(self.url)
        self.requests: list[tuple[float, action_request_t]] = []
        self.results: list[chain_result_t] = []
        self.lc.subscribe(lcm_io.CHANNEL_ACTION_REQUEST, lambda c, d: self.requests.append(
            (time.monotonic(), action_request_t.decode(d))))
        self.lc.subscribe(lcm_io.CHANNEL_CHAIN_RESULT,
                          lambda c, d: self.results.append(chain_result_t.decode(d)))
        self.seq = 0

    def stop(self) -> dict[str, Any]:
        _stop(self.p, "sg_controller", self.err)
        return json.loads(self.stats_path.read_text())

    def pump(self, seconds: float) -> None:
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            self.lc.handle_timeout(10)

    def publish(self, run: lcm_run.EpisodeRun, rid: int, budget: int = 300,
                age_s: float = 0.0, models: list[str] | None = None) -> None:
        req = lcm_run.chain_request_of(run, rid, eval_budget=budget)
        req.utime = lcm_io.now_utime() - int(age_s * 1e6)
        if models is not None:      # name each action's model (stem or type name)
            req.model_name = [lcm_io.pack_name(n) for n in models] + list(
                req.model_name[len(models):])
        self.lc.publish(lcm_io.CHANNEL_CHAIN_REQUEST, req.encode())

    def final(self, rid: int, after: int = 0, timeout: float = 10.0) -> chain_result_t:
        """The first final (not RUNNING) result of rid among the results from index `after`."""
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            for m in self.results[after:]:
                if m.request_id == rid and m.status != R.STATUS_RUNNING:
                    return m
            self.lc.handle_timeout(10)
        raise AssertionError(f"no final result for chain {rid}: {self.err.read_text()[-1500:]}")

    def request(self, rid: int, step: int, attempt: int = 0,
                timeout: float = 5.0) -> tuple[float, action_request_t]:
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            for t, m in self.requests:
                if m.request_id == rid and m.step == step and m.attempt == attempt:
                    return t, m
            self.lc.handle_timeout(10)
        raise AssertionError(f"no attempt {attempt} of chain {rid} step {step + 1}")

    def status(self, req: action_request_t, status: int, duration: float = 1.0,
               utime: int | None = None) -> None:
        m = lcm_io.new_message(action_status_t)
        m.utime = lcm_io.now_utime() if utime is None else utime
        m.request_id, m.step, m.attempt, m.status, m.duration = (req.request_id, req.step,
                                                                 req.attempt, status, duration)
        self.seq += 1
        m.state.utime, m.state.request_id, m.state.step = m.utime, req.request_id, req.step
        m.state.seq = self.seq
        m.state.x, m.state.y, m.state.phi, m.state.v = req.params[4], req.params[5], \
            req.params[6], req.params[7]
        self.lc.publish(lcm_io.CHANNEL_ACTION_STATUS, m.encode())

    def state(self, utime: int | None = None) -> None:
        m = lcm_io.new_message(robot_state_t)
        self.seq += 1
        m.utime = lcm_io.now_utime() if utime is None else utime
        m.request_id, m.step, m.seq = 0, -1, self.seq
        self.lc.publish(lcm_io.CHANNEL_STATE, m.encode())


@pytest.fixture
def ctl(tmp_path: Path, models: Path) -> Iterator[Controller]:
    c = Controller(tmp_path, models, "--timeout", "1.0", "--max-budget", "300", "--retry-ms",
                   "100", "--query-ms", "300")
    try:
        yield c
    finally:
        if c.p.poll() is None:
            c.p.kill()
            c.p.wait()


def text(res: chain_result_t) -> str:
    return lcm_io.unpack_name(res.error_text)


def test_budget_limit_reserved_id_age_and_repeats(ctl: Controller, run) -> None:
    # one evaluation above --max-budget: rejected for that field
    ctl.publish(run, 11, budget=301)
    res = ctl.final(11)
    assert res.status == R.STATUS_REJECTED and text(res) == "SG_E_MSG_INVALID eval_budget"
    # request id 0 means "no chain": reserved, even in a request that decodes
    ctl.publish(run, 0)
    res = ctl.final(0)
    assert res.status == R.STATUS_REJECTED and text(res) == "SG_E_MSG_INVALID request_id"
    # exactly --max-budget, sent 2 s ago (within the default 10 s): accepted and run
    ctl.publish(run, 12, budget=300, age_s=2.0)
    for step in (0, 1):
        ctl.status(ctl.request(12, step)[1], action_status_t.STATUS_SUCCEEDED)
    res = ctl.final(12)
    assert res.status == R.STATUS_SUCCEEDED, text(res)
    # copies of both answered requests get their final results again, from the ring: nothing
    # is decoded or run again (the rejected one was remembered too)
    n, sent = len(ctl.results), len(ctl.requests)
    ctl.publish(run, 11, budget=301)
    ctl.publish(run, 12, budget=300)
    assert ctl.final(11, after=n).status == R.STATUS_REJECTED
    assert ctl.final(12, after=n).status == R.STATUS_SUCCEEDED
    ctl.pump(0.2)
    assert len(ctl.requests) == sent  # nothing sent for the copies
    # a late copy of the finished chain's last status is a duplicate: never taken again
    ctl.status(ctl.request(12, 1)[1], action_status_t.STATUS_SUCCEEDED)
    ctl.pump(0.2)
    st = ctl.stop()
    cr = st["chain_requests"]
    assert (cr["received"], cr["accepted"], cr["repeats"], cr["copies"]) == (5, 1, 2, 0), cr
    assert (st["chains"], st["succeeded"], st["rejected"]) == (1, 1, 2)
    assert (st["status"]["take"], st["status"]["duplicate"]) == (2, 1), st["status"]


def test_the_ring_remembers_the_last_8_answers_and_never_id_0(ctl: Controller, run) -> None:
    """Final results of the last 8 answered requests (libsubgoal/controller/controller.h: SGC_RING) answer
    their copies; answers under request id 0 (bytes without an id) take no place among them."""
    for rid in range(41, 50):               # 9 answers: 49 pushes out the oldest, 41
        ctl.publish(run, rid, budget=301)
        assert ctl.final(rid).status == R.STATUS_REJECTED
    n = len(ctl.results)
    ctl.publish(run, 41, budget=301)        # judged again (and remembered again, over 42)
    assert ctl.final(41, after=n).status == R.STATUS_REJECTED
    ctl.lc.publish(lcm_io.CHANNEL_CHAIN_REQUEST, b"\x00 not a chain request")
    assert text(ctl.final(0)).startswith("SG_E_MSG_TYPE")
    n = len(ctl.results)
    ctl.publish(run, 43, budget=301)        # now the oldest remembered: answered from the ring
    assert ctl.final(43, after=n).status == R.STATUS_REJECTED
    st = ctl.stop()
    cr = st["chain_requests"]
    assert (cr["received"], cr["repeats"], st["rejected"]) == (12, 1, 11), (cr, st["rejected"])


def test_models_are_found_by_stem_and_by_unambiguous_type_name(tmp_path: Path, models: Path,
                                                              run) -> None:
    """Without --world a request may name a model by its type name when only one table has
    that type; when two have it, the type name is refused (SG_E_NO_MODEL) and the stems work."""
    import shutil

    ctl = Controller(tmp_path, models, "--max-budget", "300", world=None)
    try:
        ctl.publish(run, 61, models=["goto_pose", "dribble_ball"])
        for step in (0, 1):
            ctl.status(ctl.request(61, step)[1], action_status_t.STATUS_SUCCEEDED)
        assert ctl.final(61).status == R.STATUS_SUCCEEDED, text(ctl.final(61))
    finally:
        ctl.stop()
    assert "ambiguous" not in ctl.err.read_text()
    two = tmp_path / "two"
    two.mkdir()
    for name in ("soccer-goto_pose", "soccer-dribble_ball"):
        shutil.copy(models / f"{name}.sgmt", two / f"{name}.sgmt")
    shutil.copy(models / "soccer-goto_pose.sgmt", two / "house-goto_pose.sgmt")
    (tmp_path / "b").mkdir()
    ctl = Controller(tmp_path / "b", two, "--max-budget", "300", world=None)
    try:
        ctl.publish(run, 62, models=["goto_pose", "dribble_ball"])
        res = ctl.final(62)
        assert res.status == R.STATUS_REJECTED and text(res).startswith("SG_E_NO_MODEL"), text(res)
        ctl.publish(run, 63, models=["house-goto_pose", "dribble_ball"])
        for step in (0, 1):
            ctl.status(ctl.request(63, step)[1], action_status_t.STATUS_SUCCEEDED)
        assert ctl.final(63).status == R.STATUS_SUCCEEDED, text(ctl.final(63))
    finally:
        ctl.stop()
    log = ctl.err.read_text()
    assert "type name goto_pose is ambiguous" in log and "dribble_ball is ambiguous" not in log


def test_unanswered_step_is_retransmitted_then_times_out(ctl: Controller, run) -> None:
    ctl.publish(run, 21)
    t0, first = ctl.request(21, 0)
    res = ctl.final(21)
    elapsed = time.monotonic() - t0
    assert res.status == R.STATUS_TIMEOUT and res.step_status[0] == R.STEP_NOT_RUN
    assert text(res) == "no answer for step 1 within 1.0 s"
    assert 0.9 < elapsed < 2.5, elapsed  # --timeout 1.0 is seconds
    # attempts 1, 2, 3 after 0.1, 0.3, 0.7 s (the backoff doubles from --retry-ms 100)
    times = {m.attempt: t - t0 for t, m in ctl.requests if m.request_id == 21}
    assert sorted(times)[:4] == [0, 1, 2, 3], times
    assert 0.07 < times[1] < 0.25 and 0.25 < times[2] < 0.5 and 0.6 < times[3] < 0.95, times
    # the executor answers after the chain timed out: a late duplicate, never taken
    ctl.status(first, action_status_t.STATUS_SUCCEEDED)
    ctl.pump(0.2)
    st = ctl.stop()
    assert (st["status"]["take"], st["status"]["duplicate"]) == (0, 1), st["status"]
    assert st["retransmissions"] == len(times) - 1 and st["queries"] == 0, st
    assert st["requests_sent"] == len(times)
    assert (st["chains"], st["timed_out"], st["failed"], st["succeeded"]) == (1, 1, 0, 0)


def test_acknowledged_then_silent_step_is_queried(ctl: Controller, run) -> None:
    ctl.publish(run, 31)
    t0, req = ctl.request(31, 0)
    ctl.status(req, action_status_t.STATUS_ACCEPTED, 0.0)
    # silent after the acknowledgement: the request goes out again as a query (not earlier
    # than --query-ms 300 after it), and the executor's answer to the query ends the step
    t1, again = ctl.request(31, 0, attempt=1)
    assert t1 - t0 > 0.25, t1 - t0
    ctl.status(again, action_status_t.STATUS_SUCCEEDED, 1.0)
    ctl.status(ctl.request(31, 1)[1], action_status_t.STATUS_SUCCEEDED, 1.0)
    assert ctl.final(31).status == R.STATUS_SUCCEEDED
    st = ctl.stop()
    assert st["queries"] >= 1 and st["retransmissions"] == 0, st
    assert st["status"]["take"] == 3 and st["state"]["take"] == 0, st["status"]


def test_ignored_messages_counted_by_verdict_and_rate_limited_by_kind(ctl: Controller) -> None:
    req = lcm_io.new_message(action_request_t)
    req.request_id, req.step, req.params = 999, 0, [0.0] * len(req.params)
    for _ in range(12):  # stale statuses, well within one second: 5 lines, 7 suppressed
        ctl.status(req, action_status_t.STATUS_SUCCEEDED, 1.0, utime=1)
    for _ in range(3):   # states between actions: another's, normal traffic, not "ignored"
        ctl.state()
    for _ in range(2):   # stale states
        ctl.state(utime=1)
    ctl.pump(0.3)
    st = ctl.stop()
    assert st["status"]["stale"] == 12 and st["status"]["take"] == 0, st["status"]
    assert (st["state"]["other"], st["state"]["stale"]) == (3, 2), st["state"]
    assert st["ignored"] == 12 + 2 and st["stale"] == 14
    assert st["suppressed_by_kind"] == {"status_stale": 7}, st["suppressed_by_kind"]
    log = ctl.err.read_text()
    assert log.count("action status ignored (stale)") == 5, log
    assert "sg_controller: 7 similar status_stale lines suppressed" in log  # at exit

"""One episode over LCM (`subgoal lcm-run`): the same chain request an in-process run gives the C
executive (subgoal.run.execute), sent to sg_controller, and the chain result back.

    run = prepare("soccer", 3, seed=0)             # plan the chain of episode 3
    res = run_over_lcm(lc, run, request_id=7, strategy="refined", timeout=60)

The episode is planned by subgoal.run.scenarios.build, the one adapter from a simulator episode to a
planning belief (subgoal.run.episode_belief), so an episode plans the same way in process and
over LCM. Before the chain request, the episode's world is published on SUBGOAL_SIM_STATE (a
robot_state_t on the sim_ode node's own channel) until the node acknowledges it.

The network may lose, duplicate, delay and reorder datagrams (docs/lcm-loop.md, "The protocol"):
the world and the chain request are sent again with a doubling backoff until they are
acknowledged (the node's state with our request id; a chain result of our id, RUNNING or final),
and the chain request again whenever no result came for a while (the controller answers a copy
with the result so far, or the final one again). Every transmission is stamped with the current
time (the receivers reject stale messages).
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any

from subgoal.core import lcm_io
from subgoal.errors import SubgoalError
from subgoal.run.execute import PAPER_HORIZON, chain_request_bytes
from subgoal.core.lcm_msgs import chain_request_t, chain_result_t, robot_state_t
from subgoal.run.scenarios import ScenarioChain, build
from subgoal.sim.episodes import SCENARIOS, Episode

CHANNEL_SIM_STATE = "SUBGOAL_SIM_STATE"
RETRY = 0.1          # s, first retransmission of an unacknowledged message
RETRY_MAX = 1.0      # s, the backoff doubles up to this
QUERY = 1.0          # s without any result of a running chain: send the request again


def sim_state_message(ep: Episode, request_id: int) -> robot_state_t:
    """The episode's world as the sim_ode node's SUBGOAL_SIM_STATE message."""
    s = ep.state
    m = lcm_io.new_message(robot_state_t)
    m.utime, m.request_id, m.seq = lcm_io.now_utime(), int(request_id), 1
    m.x, m.y, m.phi, m.v, m.omega = s.x, s.y, s.phi, s.v, s.omega
    q = [0.0] * 8
    dq = [0.0] * 8
    objects: list[tuple[str, tuple[float, float, float]]] = []
    if ep.world in ("arm2", "kitchen"):
        q[0], q[1], dq[0], dq[1] = s.q[0], s.q[1], s.dq[0], s.dq[1]
        m.n_joints = 2
    if ep.world == "kitchen":
        q[2], q[3] = s.lift, s.grip
        m.n_joints = 4
        objects += [(f"table{i}", (t.x, t.y, t.h)) for i, t in enumerate(s.tables)]
        objects += [(f"cup{i}", (c.x, c.y, c.z)) for i, c in enumerate(s.cups)]
    if ep.world == "soccer" and s.ball_present:
        objects.append(("ball", (s.ball[0], s.ball[1], 0.11)))
    m.q, m.dq = q, dq
    m.n_objects = len(objects)
    names = [lcm_io.pack_name(n) for n, _ in objects]
    m.object_name = names + [bytes(32)] * (8 - len(names))
    m.object_pos = [list(p) for _, p in objects] + [[0.0, 0.0, 0.0]] * (8 - len(objects))
    lcm_io.check(m)
    return m


# --- planning an episode -----------------------------------------------------------------------

@dataclass
class EpisodeRun:
    scenario: ScenarioChain

    @property
    def episode(self) -> Episode:
        return self.scenario.episode

    @property
    def plan_text(self) -> str:
        plan = self.scenario.plan
        return plan.plan_text() if plan is not None else "(no planner: a chain of reach actions)"


def prepare(scenario: str, k: int, seed: int = 0) -> EpisodeRun:
    """Plan episode k of a scenario into its chain (no models: the controller has them)."""
    if scenario not in SCENARIOS:
        raise ValueError(f"unknown scenario {scenario!r}: expected one of {', '.join(SCENARIOS)}")
    return EpisodeRun(build(scenario, k, seed, {}))


def chain_request_of(run: EpisodeRun, request_id: int, strategy: str = "refined",
                     horizon: int = PAPER_HORIZON, eval_budget: int | None = None,
                     seed: int = 1) -> chain_request_t:
    """The chain request (the in-process runs send the executive the same bytes)."""
    data = chain_request_bytes(run.scenario, strategy, request_id, eval_budget, seed, horizon,
                               utime=lcm_io.now_utime())
    return chain_request_t.decode(data)


# --- over LCM ----------------------------------------------------------------------------------

class _Backoff:
    """When to send again: now, then after RETRY, 2 RETRY, ... up to RETRY_MAX."""

    def __init__(self) -> None:
        self.next = 0.0
        self.wait = RETRY

    def due(self, now: float) -> bool:
        return now >= self.next

    def sent(self, now: float) -> None:
        self.next = now + self.wait
        self.wait = min(2 * self.wait, RETRY_MAX)

    def heard(self, now: float, quiet: float) -> None:
        """A sign of life: the next transmission only after `quiet` s of silence."""
        self.next = now + quiet
        self.wait = RETRY


class ResultWaiter:
    """Collects the chain results of one request id (subscribe before publishing the request):
    RUNNING ones are progress, the first other one is the final result."""

    def __init__(self, lc: Any, request_id: int) -> None:
        self.lc, self.request_id = lc, request_id
        self.results: list[chain_result_t] = []
        self.progress = 0
        self.heard = False
        self._sub = lc.subscribe(lcm_io.CHANNEL_CHAIN_RESULT, self._on_result)

    def _on_result(self, channel: str, data: bytes) -> None:
        try:
            msg = lcm_io.decode(channel, data)
        except SubgoalError:
            return
        if msg.request_id != self.request_id:
            return
        self.heard = True
        if msg.status == chain_result_t.STATUS_RUNNING:
            self.progress += 1
        else:
            self.results.append(msg)

    def wait(self, timeout: float) -> chain_result_t:
        """The first final result (no retransmissions); TimeoutError after `timeout` s."""
        end = time.monotonic() + timeout
        while not self.results:
            left = end - time.monotonic()
            if left <= 0:
                raise TimeoutError(f"no chain result for request {self.request_id} within "
                                   f"{timeout:g} s (are sg_controller and sim_ode running on "
                                   f"this URL?)")
            self.lc.handle_timeout(max(1, min(200, int(left * 1000))))
        return self.results[0]

    def close(self) -> None:
        self.lc.unsubscribe(self._sub)


def set_world(lc: Any, ep: Episode, request_id: int, timeout: float) -> None:
    """Publish the episode's world until the sim_ode node acknowledges it (its state with our
    request id and step -1); TimeoutError if it never does."""
    acked = []

    def on_state(channel: str, data: bytes) -> None:
        try:
            msg = lcm_io.decode(channel, data)
        except SubgoalError:
            return
        if msg.request_id == request_id and msg.step == -1:
            acked.append(msg)

    sub = lc.subscribe(lcm_io.CHANNEL_STATE, on_state)
    msg = sim_state_message(ep, request_id)
    backoff = _Backoff()
    end = time.monotonic() + timeout
    try:
        while not acked:
            now = time.monotonic()
            if now > end:
                raise TimeoutError(f"the sim_ode node did not acknowledge the world of request "
                                   f"{request_id} within {timeout:g} s (is it running on this "
                                   f"URL?)")
            if backoff.due(now):
                msg.utime = lcm_io.now_utime()
                lc.publish(CHANNEL_SIM_STATE, msg.encode())
                backoff.sent(now)
            lc.handle_timeout(max(1, int(1000 * min(backoff.next - now, 0.05))))
    finally:
        lc.unsubscribe(sub)


def run_over_lcm(lc: Any, run: EpisodeRun, request_id: int, strategy: str = "refined",
                 horizon: int = PAPER_HORIZON, eval_budget: int | None = None, seed: int = 1,
                 timeout: float = 120.0, set_world_first: bool = True,
                 silence: float = 30.0) -> chain_result_t:
    """Set the episode's world (unless set_world_first is False), send the chain request and
    return its final result, retransmitting as the module doc says. TimeoutError after
    `timeout` s in all, or after `silence` s without any result of the request."""
    end = time.monotonic() + timeout
    if set_world_first:
        set_world(lc, run.episode, request_id, timeout)
    req = chain_request_of(run, request_id, strategy, horizon, eval_budget, seed)
    waiter = ResultWaiter(lc, request_id)
    backoff = _Backoff()
    last_heard = time.monotonic()
    seen = 0
    try:
        while not waiter.results:
            now = time.monotonic()
            if waiter.progress != seen:
                seen, last_heard = waiter.progress, now
                backoff.heard(now, QUERY)
            if now > end or now - last_heard > silence:
                raise TimeoutError(f"no chain result for request {request_id} within "
                                   f"{min(timeout, silence):g} s (are sg_controller and sim_ode "
                                   f"running on this URL?)")
            if backoff.due(now):
                req.utime = lcm_io.now_utime()
                lc.publish(lcm_io.CHANNEL_CHAIN_REQUEST, req.encode())
                backoff.sent(now)
            lc.handle_timeout(max(1, int(1000 * min(max(backoff.next - now, 0.001), 0.05))))
        return waiter.results[0]
    finally:
        waiter.close()

"""One episode over LCM: the simulator's episode as a belief state, planned into a chain, sent as a
chain request; the chain result back (`subgoal lcm-run`).

    belief = episode_belief(ep)                    # adapter: sim episode -> planning belief
    run = prepare("soccer", 3, seed=0)             # plan the chain of episode 3
    res = run_over_lcm(lc, run, strategy="refined", timeout=60)

The adapter (`episode_belief`) is deliberately separate from the rest so that it can be swapped
for another one. Naming: tables are "table0", "table1" and cups "cup0".. in the simulator's order,
so the belief's symbols map back onto the simulator's objects. Before the chain request, the
episode's world is published on SUBGOAL_SIM_STATE (robot_state_t, the sim_ode node's own channel)
so the executor starts from the episode's state.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any

from subgoal import lcm_io
from subgoal.chain import ActionChain
from subgoal.errors import SubgoalError
from subgoal.lcm_msgs import chain_request_t, chain_result_t, robot_state_t
from subgoal.planning.belief import (Cup, Delivery, KitchenBelief, Pose2D, RobotState,
                                     SoccerBelief, Table)
from subgoal.sim.episodes import Episode, episode

CHANNEL_SIM_STATE = "SUBGOAL_SIM_STATE"
SCENARIOS = ("soccer", "kitchen1", "kitchen2")


# --- the adapter: simulator episode -> planning belief -----------------------------------------

def episode_belief(ep: Episode) -> SoccerBelief | KitchenBelief:
    """The belief state of a soccer or kitchen episode (arm episodes have no planning domain)."""
    s = ep.state
    robot = RobotState(s.x, s.y, s.phi, abs(s.v))
    if ep.world == "soccer":
        gx, gy, gphi, _ = ep.goal["goal_pose"]
        return SoccerBelief(robot, tuple(ep.goal["ball"]), Pose2D(gx, gy, gphi))
    if ep.world == "kitchen":
        edges = {0: ep.goal["grip_edge"], 1: ep.goal["put_edge"]}
        tables = tuple(Table(f"table{i}", (t.x, t.y), (t.sx, t.sy), edges.get(i, "-y"))
                       for i, t in enumerate(s.tables))
        cups = tuple(Cup(f"cup{i}", (c.x, c.y), f"table{ep.goal['grip_table']}")
                     for i, c in enumerate(s.cups))
        deliveries = tuple(Delivery(f"cup{d['cup']}", f"table{d['table']}", tuple(d["place"]))
                           for d in ep.goal["deliveries"])
        return KitchenBelief(robot=robot, arm=(s.q[0], s.q[1]), tables=tables, cups=cups,
                             deliveries=deliveries)
    raise ValueError(f"scenario {ep.scenario!r} (world {ep.world}) has no planning domain; "
                     f"lcm-run supports {', '.join(SCENARIOS)}")


def sim_state_message(ep: Episode, request_id: int) -> robot_state_t:
    """The episode's world as the sim_ode node's SUBGOAL_SIM_STATE message."""
    s = ep.state
    m = lcm_io.new_message(robot_state_t)
    m.utime, m.request_id = lcm_io.now_utime(), int(request_id)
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
    episode: Episode
    chain: ActionChain
    plan_text: str
    model_names: list[str]


def prepare(scenario: str, k: int, seed: int = 0) -> EpisodeRun:
    """Plan episode k of a scenario into an executable chain (models named <world>-<type>)."""
    from subgoal.planning import plan_chain

    if scenario not in SCENARIOS:
        raise ValueError(f"unknown scenario {scenario!r}: lcm-run supports {', '.join(SCENARIOS)}")
    ep = episode(scenario, k, seed)
    res = plan_chain(ep.world, episode_belief(ep))
    names = [f"{ep.world}-{a.type.name}" for a in res.chain.actions]
    return EpisodeRun(ep, res.chain, res.plan_text(), names)


def chain_request_of(run: EpisodeRun, request_id: int, strategy: str = "refined",
                     horizon: int = 0, eval_budget: int = 1000, seed: int = 0) -> chain_request_t:
    return lcm_io.chain_request(run.chain, request_id, strategy=strategy, horizon=horizon,
                                eval_budget=eval_budget, seed=seed, model_names=run.model_names)


# --- over LCM ----------------------------------------------------------------------------------

class ResultWaiter:
    """Collects the chain results of one request id (subscribe before publishing the request)."""

    def __init__(self, lc: Any, request_id: int) -> None:
        self.lc, self.request_id = lc, request_id
        self.results: list[chain_result_t] = []
        self._sub = lc.subscribe(lcm_io.CHANNEL_CHAIN_RESULT, self._on_result)

    def _on_result(self, channel: str, data: bytes) -> None:
        try:
            msg = lcm_io.decode(channel, data)
        except SubgoalError:
            return
        if msg.request_id == self.request_id:
            self.results.append(msg)

    def wait(self, timeout: float) -> chain_result_t:
        """The first result; TimeoutError after `timeout` s."""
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


def run_over_lcm(lc: Any, run: EpisodeRun, request_id: int, strategy: str = "refined",
                 horizon: int = 0, eval_budget: int = 1000, seed: int = 0,
                 timeout: float = 120.0, set_world: bool = True) -> chain_result_t:
    """Publishes the episode's world (SUBGOAL_SIM_STATE) and its chain request, and waits for the
    chain result."""
    req = chain_request_of(run, request_id, strategy, horizon, eval_budget, seed)
    if set_world:
        lc.publish(CHANNEL_SIM_STATE, sim_state_message(run.episode, request_id).encode())
        time.sleep(0.05)  # let the executor apply it before the first action request arrives
    waiter = ResultWaiter(lc, request_id)
    try:
        lc.publish(lcm_io.CHANNEL_CHAIN_REQUEST, req.encode())
        return waiter.wait(timeout)
    finally:
        waiter.close()

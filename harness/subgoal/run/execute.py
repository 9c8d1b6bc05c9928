"""Executing a scenario's chain in the simulator with receding horizon (paper section III-D),
through libsubgoal's C executive: the same code, fed the same chain request, that the onboard
controller runs (subgoal.core.executive, subgoal/executive.h).

    from subgoal.run.execute import run_episode
    r = run_episode("soccer", k=3, strategy="refined", models=models)
    r.total_time, r.success, [s.predicted for s in r.steps], [s.duration for s in r.steps]

The episode's chain becomes a chain request (subgoal.core.lcm_io.chain_request: strategy, horizon,
budget, seed; every action's model named <world>-<type>, as `subgoal lcm-run` names them). For
each action c the executive has chosen the free parameters (strategy "default": the
catalogue's default rules; "greedy": each action's own free parameters for that action alone;
"refined": the current and the next action, the paper's horizon); the action runs in the
simulator from the world's current state, and the executive binds the state it ended in by the
catalogue's roles and re-refines the rest. A failure (the simulator's, or a precondition it
refuses) ends the episode.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Mapping, Sequence

import numpy as np

from subgoal.core import lcm_io
from subgoal.core.executive import Executive, state_of_world
from subgoal.run.scenarios import ScenarioChain, build
from subgoal.sim.world import SimError, State, World
from subgoal.core.tables import ModelTable

STRATEGIES = ("default", "greedy", "refined")
PAPER_HORIZON = lcm_io.PAPER_HORIZON   # the current and the next action refined together
SAMPLE_PERIOD = 0.02            # s, trajectory samples for paths and smoothness
JERK_WINDOW = 0.2               # s, Savitzky-Golay window of the jerk estimate


@dataclass
class StepRecord:
    index: int                  # 1-based
    label: str
    action: str                 # simulator action
    params: list[float]
    predicted: float            # the model's duration of this action when it was started
    predicted_rest: float       # predicted duration of this and every later action then
    duration: float             # executed (simulated) duration
    success: bool
    failure: str
    detail: str
    end_speed: float            # base speed (m/s) or joint speed norm (rad/s) at the end
    refine_evaluations: int
    refine_seconds: float
    end: State | None = None    # the measured state after the action


@dataclass
class RunResult:
    scenario: str
    episode: int
    seed: int
    strategy: str
    steps: list[StepRecord]
    predicted_total: float      # the prediction of the whole chain before the first action
    success: bool
    failure: str                # "none", or "step N label: reason"
    total_time: float           # sum of executed durations (up to the failure)
    trajectory: dict[str, np.ndarray] = field(default_factory=dict)
    start: State | None = None
    end: State | None = None

    @property
    def transition_speeds(self) -> list[float]:
        """Speed at each transition between consecutive actions."""
        return [s.end_speed for s in self.steps[:-1]]

    @property
    def waypoint_miss(self) -> float:
        """Arm letters: mean over the inner way-points of the executed path's closest distance
        to it in joint space (rad); NaN for other scenarios."""
        if not self.scenario.startswith("arm_") or not self.trajectory:
            return math.nan
        from subgoal.sim.episodes import episode
        wps = episode(self.scenario, self.episode, self.seed).goal["waypoints"][1:-1]
        q = np.stack([self.trajectory["q1"], self.trajectory["q2"]], axis=1)
        return float(np.mean([np.min(np.hypot(*(q - np.array(w)).T)) for w in wps]))

    @property
    def jerk(self) -> float:
        return squared_jerk(self.trajectory, arm=self.scenario.startswith("arm_"))


def _speed(world: str, s: State) -> float:
    if world == "arm2":
        return math.hypot(*s.dq)
    return abs(s.v)


def model_names(sc: ScenarioChain) -> list[str]:
    """The model of every action as the request names it: <world>-<action type>."""
    return [f"{sc.world}-{a.type.name}" for a in sc.chain.actions]


def chain_request_bytes(sc: ScenarioChain, strategy: str, request_id: int, budget: int | None,
                        seed: int, horizon: int = PAPER_HORIZON, utime: int = 0) -> bytes:
    """The encoded chain request of an episode's chain: what `subgoal lcm-run` publishes
    (budget None: sg_refine_defaults')."""
    if strategy not in STRATEGIES:
        raise ValueError(f"unknown strategy {strategy!r}: expected one of {', '.join(STRATEGIES)}")
    return lcm_io.chain_request(sc.chain, request_id, strategy=strategy, horizon=horizon,
                                eval_budget=budget, seed=seed, utime=utime,
                                model_names=model_names(sc)).encode()


def execute_chain(sc: ScenarioChain, strategy: str, budget: int | None = None, seed: int = 1,
                  world_seed: int | None = None, trajectory: bool = True,
                  horizon: int = PAPER_HORIZON, request_id: int = 1,
                  requests: list[bytes] | None = None,
                  x: Sequence[float] | None = None) -> RunResult:
    """Execute the chain with receding horizon through the C executive (module doc). The
    chain itself is not changed (the executive builds its own from the request). `requests`,
    if given, receives every action request as the controller would encode it (attempt 0,
    utime 0). `x` (strategy "default" only): run exactly these values of the chain's free ids
    (ascending) instead of the default rules, the measured state bound as always (the executed
    oracle's candidates, subgoal.run.oracle)."""
    if x is not None and strategy != "default":
        raise ValueError("fixed values x run with the default strategy (no search)")
    ep = sc.episode
    models = {name: a.model for name, a in zip(model_names(sc), sc.chain.actions)
              if a.model is not None}
    t0 = time.perf_counter()
    ex = Executive(chain_request_bytes(sc, strategy, request_id, budget, seed, horizon), models,
                   x0=x)
    refine_secs = time.perf_counter() - t0
    world = World(sc.world, seed=ep.seed * 1_000_003 + ep.index + 17 if world_seed is None
                  else world_seed)
    world.set_state(ep.state)
    start = world.state()
    steps: list[StepRecord] = []
    samples: list[dict[str, np.ndarray]] = []
    t_offset = 0.0
    failure = "none"
    labels = [a.label for a in sc.chain.actions]
    while ex.ready:
        step = ex.current()
        if requests is not None:
            requests.append(ex.action_request_message())
        params = list(step.params)
        try:
            res = world.execute(step.action, params, from_current=True, trajectory=trajectory,
                                sample_period=SAMPLE_PERIOD)
            ok, why, detail, dur, end = res.success, res.failure, res.detail, res.duration, \
                res.final_state
            if trajectory and res.trajectory is not None:
                tr = dict(res.trajectory)
                tr["t"] = tr["t"] + t_offset
                tr["step"] = np.full(len(tr["t"]), step.index + 1.0)
                samples.append(tr)
        except SimError as exc:      # a precondition the simulator refuses
            ok, why, detail, dur, end = False, "precondition", str(exc), 0.0, world.state()
        t_offset += dur
        steps.append(StepRecord(step.index + 1, labels[step.index], step.action, params,
                                step.predicted, step.predicted_rest, dur, ok,
                                why if not ok else "none", detail if not ok else "",
                                _speed(sc.world, end), step.evaluations, refine_secs, end))
        t0 = time.perf_counter()
        ex.report(step.index, ok, dur, state_of_world(sc.world, end))
        refine_secs = time.perf_counter() - t0
        if not ok:
            failure = f"step {step.index + 1} {labels[step.index]}: {why}"
    summary = ex.summary()
    if failure == "none" and summary.end != "succeeded":
        k = summary.failed_step
        failure = f"step {k + 1} {labels[k] if 0 <= k < len(labels) else '?'}: " \
                  f"executive {summary.code_name}"
    traj = {k: np.concatenate([s[k] for s in samples]) for k in samples[0]} if samples else {}
    return RunResult(sc.scenario, ep.index, ep.seed, strategy, steps, summary.predicted_total,
                     failure == "none", failure, float(sum(s.duration for s in steps)), traj,
                     start, world.state())


def used_values(sc: ScenarioChain, r: RunResult) -> np.ndarray:
    """The value of each of the chain's free ids (ascending) that the run actually sent: read
    from the first action that refers to the id, through its reference (NaN if that action
    did not run). Running the chain again at these values (execute_chain(x=...)) repeats the
    run."""
    out = []
    for pid in sc.chain.free_ids:
        v = math.nan
        for a, action in enumerate(sc.chain.actions):
            hits = [j for j, (i, _, _) in enumerate(action.refs) if i == pid]
            if hits:
                if a < len(r.steps):
                    i, scale, offset = action.refs[hits[0]]
                    v = (r.steps[a].params[hits[0]] - offset) / scale
                break
        out.append(v)
    return np.array(out)


def run_episode(scenario: str, k: int, strategy: str, models: Mapping[str, ModelTable],
                seed: int = 0, budget: int | None = None, trajectory: bool = True) -> RunResult:
    """Build episode k of the scenario (planning it if it has a domain) and execute it."""
    sc = build(scenario, k, seed, models)
    return execute_chain(sc, strategy, budget=budget, seed=1 + k, trajectory=trajectory)


def squared_jerk(tr: Mapping[str, np.ndarray], arm: bool = False) -> float:
    """Integral of the squared jerk over the sequence: of the base's planar velocity
    (v cos phi, v sin phi) in (m/s^3)^2 s, or of the joint velocities in (rad/s^3)^2 s. The
    recorded velocities are resampled on a uniform grid and differentiated twice by a
    Savitzky-Golay filter (cubic, JERK_WINDOW) so that sensor noise does not dominate."""
    from scipy.signal import savgol_filter
    if not tr or len(tr.get("t", [])) < 8:
        return math.nan
    t = np.asarray(tr["t"])
    order = np.argsort(t, kind="stable")
    t = t[order]
    if arm:
        comps = [np.asarray(tr["dq1"])[order], np.asarray(tr["dq2"])[order]]
    else:
        v, phi = np.asarray(tr["v"])[order], np.asarray(tr["phi"])[order]
        comps = [v * np.cos(phi), v * np.sin(phi)]
    grid = np.arange(t[0], t[-1], SAMPLE_PERIOD)
    if len(grid) < 8:
        return math.nan
    win = max(5, int(round(JERK_WINDOW / SAMPLE_PERIOD)) | 1)
    total = np.zeros(len(grid))
    for comp in comps:
        u = np.interp(grid, t, comp)
        j = savgol_filter(u, win, 3, deriv=2, delta=SAMPLE_PERIOD)
        total += j ** 2
    return float(np.sum(total) * SAMPLE_PERIOD)

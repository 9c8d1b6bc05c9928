"""Executing a scenario's chain in the simulator with receding horizon (paper section III-D).

    from subgoal.execute import run_episode
    r = run_episode("soccer", k=3, strategy="refined", models=models)
    r.total_time, r.success, [s.predicted for s in r.steps], [s.duration for s in r.steps]

For each action c of the chain, from the state the world is in:
  1. choose the free parameters: "default" (Instantiation.default_x: speed 0 and heading 0 at
     way-points, ...), "greedy" (sg_refine, each action's own free parameters for that action
     alone) or "refined" (sg_refine, the current and the next action: horizon 1, the paper's);
  2. execute action c in the simulator from its current state (no pause between actions);
  3. commit action c's free values (sg_refine_commit) and bind the measured state after it into
     the chain; then go on with c + 1 (the rest is re-refined from the measured state).
A failure (the simulator's, or a precondition it refuses) ends the episode.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Mapping

import numpy as np

from subgoal.refine import commit
from subgoal.scenarios import ScenarioChain, build
from subgoal.sim.world import SimError, State, World
from subgoal.tables import ModelTable

STRATEGIES = ("default", "greedy", "refined")
SAMPLE_PERIOD = 0.02            # s, trajectory samples for paths and smoothness
JERK_WINDOW = 0.2               # s, Savitzky-Golay window of the jerk estimate
GRIP_D = (0.40, 0.80)           # grip/put parameter d the simulator accepts (it measures its own)
# start speeds the simulator's parameter check accepts; from the current state it uses the
# measured speed itself (dribble_ball: up to 0.3 m/s plus the approach's 0.2 m/s tolerance)
START_V_MAX = {"dribble_ball": 0.3, "soccer": 2.0, "kitchen": 0.9}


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


def choose(sc: ScenarioChain, strategy: str, c: int, x0: np.ndarray | None, budget: int,
           seed: int) -> tuple[np.ndarray, int]:
    """The free values for action c on (the whole current decision vector) and evaluations."""
    if strategy == "default" or sc.chain.n_free == 0:
        return sc.default_x(), 0
    r = sc.chain.refine(strategy=strategy, budget=budget, seed=seed, horizon=1, first_action=c,
                        x0=x0)
    return r.x, r.evaluations


def edge_distance(state: State) -> float:
    """Distance along the base's heading from its centre to the first table (as the simulator's
    grip and put measure it); -1 if the heading misses every table."""
    dx, dy = math.cos(state.phi), math.sin(state.phi)
    best = -1.0
    for t in state.tables:
        t_in, t_out = -math.inf, math.inf
        for o, d, lo, hi in ((state.x, dx, t.x - t.sx / 2, t.x + t.sx / 2),
                             (state.y, dy, t.y - t.sy / 2, t.y + t.sy / 2)):
            if abs(d) < 1e-12:
                if not lo <= o <= hi:
                    t_in, t_out = 1.0, 0.0
            else:
                a, b = sorted(((lo - o) / d, (hi - o) / d))
                t_in, t_out = max(t_in, a), min(t_out, b)
        if t_in <= t_out and t_in >= 0.0 and (best < 0.0 or t_in < best):
            best = t_in
    return best


def arm_target_in_base_frame(state: State, target: tuple[float, float]) -> tuple[float, float]:
    """grip/put's (cx, cy) for a target in the world seen from the measured base: depth beyond
    the measured edge distance along the heading, and offset to the left of the heading line.
    (The chain's values assume the base faces the table exactly; the base stops within 0.15 rad
    of its goal heading, which at a 1 m reach moves the target by up to 0.15 m.)"""
    c, s = math.cos(state.phi), math.sin(state.phi)
    ex, ey = target[0] - state.x, target[1] - state.y
    forward, left = c * ex + s * ey, -s * ex + c * ey
    return forward - edge_distance(state), left


def _sim_params(sc: ScenarioChain, c: int, x: np.ndarray,
                state: State | None = None) -> list[float]:
    p = [float(v) for v in sc.chain.action_params(c, x)]
    t = sc.chain.actions[c].type.name
    if t in ("goto_pose", "dribble_ball", "goto_pose_arm"):
        p[3] = min(max(p[3], 0.0), START_V_MAX.get(t, START_V_MAX[sc.world]))
    if t in ("grip", "put"):
        p[0] = min(max(p[0], GRIP_D[0]), GRIP_D[1])   # the simulator measures d itself
        target = sc.arm_target(c)
        if state is not None and target is not None and edge_distance(state) > 0.0:
            p[1], p[2] = arm_target_in_base_frame(state, target)
    return p


def _sim_action(type_name: str) -> str:
    return "goto_pose_arm" if type_name == "goto_pose_arm" else type_name


def execute_chain(sc: ScenarioChain, strategy: str, budget: int = 2000, seed: int = 1,
                  world_seed: int | None = None, trajectory: bool = True) -> RunResult:
    """Execute the chain with receding horizon (module doc). The chain is consumed (bound)."""
    if strategy not in STRATEGIES:
        raise ValueError(f"unknown strategy {strategy!r}: expected one of {', '.join(STRATEGIES)}")
    ep = sc.episode
    world = World(sc.world, seed=ep.seed * 1_000_003 + ep.index + 17 if world_seed is None
                  else world_seed)
    world.set_state(ep.state)
    start = world.state()
    chain = sc.chain
    steps: list[StepRecord] = []
    samples: list[dict[str, np.ndarray]] = []
    t_offset = 0.0
    x_prev: np.ndarray | None = None
    predicted_total = math.nan
    failure = "none"
    for c, action in enumerate(chain.actions):
        t0 = time.perf_counter()
        x, evals = choose(sc, strategy, c, x_prev, budget, seed + c)
        secs = time.perf_counter() - t0
        _, per = chain.cost(x)
        if c == 0:
            predicted_total = float(per.sum())
        params = _sim_params(sc, c, x, world.state())
        name = _sim_action(action.type.name)
        try:
            res = world.execute(name, params, from_current=True, trajectory=trajectory,
                                sample_period=SAMPLE_PERIOD)
            ok, why, detail, dur, end = res.success, res.failure, res.detail, res.duration, \
                res.final_state
            if trajectory and res.trajectory is not None:
                tr = dict(res.trajectory)
                tr["t"] = tr["t"] + t_offset
                tr["step"] = np.full(len(tr["t"]), c + 1.0)
                samples.append(tr)
        except SimError as exc:      # a precondition the simulator refuses
            ok, why, detail, dur, end = False, "precondition", str(exc), 0.0, world.state()
        t_offset += dur
        steps.append(StepRecord(c + 1, action.label, name, params, float(per[c]),
                                float(per[c:].sum()), dur, ok, why if not ok else "none",
                                detail if not ok else "", _speed(sc.world, end), evals, secs,
                                end))
        if not ok:
            failure = f"step {c + 1} {action.label}: {why}"
            break
        before = dict(zip(chain.free_ids, x))
        x_rest = commit(chain, c, x)
        after = set(chain.free_ids)
        sc.mark_bound({i: v for i, v in before.items() if i not in after},
                      f"chosen for step {c + 1}")
        sc.bind_measured(c + 1, end)
        x_prev = x_rest if x_rest.size else None
        sc.predict_arm_postures(x_rest)
    traj = {k: np.concatenate([s[k] for s in samples]) for k in samples[0]} if samples else {}
    return RunResult(sc.scenario, ep.index, ep.seed, strategy, steps, predicted_total,
                     failure == "none", failure, float(sum(s.duration for s in steps)), traj,
                     start, world.state())


def run_episode(scenario: str, k: int, strategy: str, models: Mapping[str, ModelTable],
                seed: int = 0, budget: int = 2000, trajectory: bool = True) -> RunResult:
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

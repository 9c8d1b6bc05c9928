"""The paper's scenarios as executable action chains, built from the simulator's episodes.

    from subgoal.scenarios import build, load_models
    models = load_models("soccer")                    # models/soccer-<action type>.sgmt
    sc = build("soccer", k=3, seed=0, models=models)  # plan (pyperplan), links, instantiation
    sc.chain.listing(), sc.default_x(), sc.bind_measured(1, world.state())

soccer, kitchen1, kitchen2: the episode's state becomes a belief (subgoal.planning.sim_belief),
which is anchored, planned and instantiated (subgoal.planning). arm_F, arm_W, arm_A, arm_M: no
planner (as in the paper): a chain of reach actions from way-point to way-point, the joint
velocities at the inner way-points free, the last way-point reached at rest, cruise speed and
acceleration as the episode says.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path
from typing import Mapping

import numpy as np

from subgoal.catalogue import action_type
from subgoal.chain import ActionChain
from subgoal.paths import models_dir
from subgoal.planning import PlanResult, plan_chain
from subgoal.planning.instantiate import Bound, Instantiation, arm_ik
from subgoal.planning.sim_belief import belief_from_episode, planning_world
from subgoal.sim.episodes import SCENARIOS, Episode, episode
from subgoal.sim.world import State
from subgoal.tables import ModelTable

__all__ = ["SCENARIOS", "ScenarioChain", "build", "load_models", "sim_world", "default_models_dir"]

#: the catalogue action types each simulator world's chains use (and need models for)
ACTION_TYPES: dict[str, tuple[str, ...]] = {
    "soccer": ("goto_pose", "dribble_ball"),
    "kitchen": ("goto_pose_arm", "grip", "put"),
    "arm2": ("reach",),
}

#: the joint speed at an inner way-point of a letter may be up to this fraction of the cruise
#: speed (the simulator accepts |dqg| <= vc and the reach model is babbled over that range) ...
#: The cap was set while the simulator's synchronised profile could not make a joint with a
#: short travel arrive late and fast (it arrived early and ran on: refined letters missed inner
#: way-points by up to ~0.3 rad at the full speed). With that fixed (docs/sim.md, arm2) the
#: letters pass their way-points within a few mrad even at 1.0, but between the way-points they
#: bulge further from their strokes (letter F's top bar 0.25 rad instead of 0.1 rad), and
#: refined is slower there (Table II 5.90 vs 5.76 s): kept at 0.6, docs/execution.md.
ARM_WAYPOINT_SPEED = 0.6
#: ... along the stroke that arrives there, each joint in proportion to its share of the
#: stroke (the path's direction at the way-point). A joint cannot reach a velocity beyond
#: sqrt(v0^2 + 2 acc travel) within its travel; disproportionate velocities would ask that of
#: the joint with the short travel.


def sim_world(scenario: str) -> str:
    if scenario == "soccer":
        return "soccer"
    if scenario in ("kitchen1", "kitchen2"):
        return "kitchen"
    if scenario.startswith("arm_"):
        return "arm2"
    raise ValueError(f"unknown scenario {scenario!r}: expected one of {', '.join(SCENARIOS)}")


def default_models_dir() -> Path:
    """$SUBGOAL_MODELS if set, else models/ of the repository."""
    env = os.environ.get("SUBGOAL_MODELS")
    return Path(env) if env else models_dir()


def load_models(world: str, directory: str | Path | None = None) -> dict[str, ModelTable]:
    """The model tables <world>-<action type>.sgmt a world's chains need (FileNotFoundError
    naming every missing file)."""
    if world not in ACTION_TYPES:
        raise ValueError(f"unknown world {world!r}: expected one of {', '.join(ACTION_TYPES)}")
    d = Path(directory) if directory is not None else default_models_dir()
    out: dict[str, ModelTable] = {}
    missing = []
    for t in ACTION_TYPES[world]:
        path = d / f"{world}-{t}.sgmt"
        if not path.exists():
            missing.append(str(path))
            continue
        table = ModelTable.load(path)
        if table.n_features != action_type(t).n_features:
            raise ValueError(f"{path}: {table.n_features} features, but action type {t} has "
                             f"{action_type(t).n_features}")
        out[t] = table
    if missing:
        raise FileNotFoundError(f"missing model table(s): {', '.join(missing)} (run `make models`, "
                                f"or pass --models DIR)")
    return out


@dataclass
class ScenarioChain:
    """An episode's executable chain and how to bind measured states into it."""

    scenario: str
    episode: Episode
    world: str                              # simulator world
    chain: ActionChain
    plan: PlanResult | None                 # None for the arm letters (no planner)
    # arm letters: the ids of the state at each way-point (q1, q2, dq1, dq2)
    arm_states: list[dict[str, int]] | None = None

    @property
    def instantiation(self) -> Instantiation | None:
        return self.plan.instantiation if self.plan is not None else None

    @property
    def labels(self) -> list[str]:
        return [a.label for a in self.chain.actions]

    def default_x(self) -> np.ndarray:
        """The default strategy's free values for the chain's current free ids."""
        if self.plan is not None:
            return self.plan.instantiation.default_x()
        return self.chain.default_x()   # the catalogue default: joint speed 0 at way-points

    def mark_bound(self, ids_values: Mapping[int, float], why: str) -> None:
        """Keep the instantiation's parameter table in step with ids bound in the chain."""
        inst = self.instantiation
        if inst is None:
            return
        for pid, v in ids_values.items():
            if pid in inst.params:
                inst.params[pid].spec = Bound(float(v))
                inst.params[pid].reasons = inst.params[pid].reasons + [why]

    def bind_measured(self, step: int, state: State) -> list[int]:
        """Receding horizon: bind the state measured after `step` (1-based) into the chain: the
        variables that step sets (base pose and speed, arm posture; arm: way-point joints and
        velocities). Returns the ids bound."""
        if self.arm_states is not None:
            ids = self.arm_states[step]
            values = {"q1": state.q[0], "q2": state.q[1], "dq1": state.dq[0], "dq2": state.dq[1]}
            for var, pid in ids.items():
                self.chain.bind(pid, float(values[var]))
            return sorted(ids.values())
        inst = self.plan.instantiation  # type: ignore[union-attr]
        measured = {"x": state.x, "y": state.y, "phi": state.phi, "v": abs(state.v),
                    "q1": state.q[0], "q2": state.q[1]}
        own = {var: value for var, value in measured.items()
               if var in inst.state_after[step]
               and inst.params[inst.state_after[step][var][0]].step == step}
        return inst.bind_state(step, own)

    def arm_target(self, c: int) -> tuple[float, float] | None:
        """Where grip/put action c works in the world (the cup, or the put spot), from the
        anchoring; None for other actions."""
        if self.plan is None:
            return None
        step = self.plan.plan.steps[c]
        if step.action not in ("grip", "put"):
            return None
        from subgoal.planning.instantiate import put_spot
        a = self.plan.anchoring
        cup, table = step.args
        return a.cup(cup).position if step.action == "grip" else put_spot(a, cup, table)

    def predict_arm_postures(self, x: np.ndarray) -> None:
        """Kitchen: a grip or put whose base placement is now bound ends with the arm at the IK
        posture over its target from there; bind that prediction as its end posture."""
        inst = self.instantiation
        if inst is None:
            return
        for c, a in enumerate(self.chain.actions):
            if a.type.name not in ("grip", "put"):
                continue
            if any(self.chain.free_index(r[0]) >= 0 for r in a.refs[:3]):
                continue
            d, cx, cy = self.chain.action_params(c, x)[:3]
            q = arm_ik(d + cx, cy)
            state = inst.state_after[c + 1]
            for var, value in zip(("q1", "q2"), q):
                pid, scale, offset = state[var]
                if inst.params[pid].step == c + 1 and isinstance(inst.params[pid].spec, Bound) \
                        and "measured" not in " ".join(inst.params[pid].reasons):
                    self.chain.bind(pid, (value - offset) / scale)
                    inst.params[pid].spec = Bound((value - offset) / scale)


def letter_chain(ep: Episode, reach: ModelTable | None) -> tuple[ActionChain, list[dict[str, int]]]:
    """The chain of reach actions that draws a letter: way-point i has ids 10 i + 1..4 (q1, q2,
    dq1, dq2); ids 5, 6 the cruise speeds and 7, 8 the accelerations (bound). The joint speeds
    at the inner way-points are free between 0 and ARM_WAYPOINT_SPEED * cruise speed * the
    joint's share of the arriving stroke, in the stroke's direction (a joint that does not move
    in that stroke arrives at rest); the arm starts and ends at rest."""
    wps = ep.goal["waypoints"]
    vc, acc = ep.goal["vc"], ep.goal["acc"]
    n = len(wps) - 1
    chain = ActionChain(max_actions=max(1, n), max_ids=8 + 4 * len(wps))
    states: list[dict[str, int]] = []
    for i, (q1, q2) in enumerate(wps):
        ids = {"q1": 10 * i + 1, "q2": 10 * i + 2, "dq1": 10 * i + 3, "dq2": 10 * i + 4}
        chain.bind(ids["q1"], q1)
        chain.bind(ids["q2"], q2)
        if 0 < i < n:
            delta = [wps[i][j] - wps[i - 1][j] for j in (0, 1)]
            big = max(abs(d) for d in delta)
        for j, var in enumerate(("dq1", "dq2")):
            if 0 < i < n:
                lim = ARM_WAYPOINT_SPEED * vc[j] * abs(delta[j]) / big if big > 0 else 0.0
                if lim < 1e-6:
                    chain.bind(ids[var], 0.0)
                elif delta[j] > 0:
                    chain.set_free(ids[var], 0.0, lim)
                else:
                    chain.set_free(ids[var], -lim, 0.0)
            else:
                chain.bind(ids[var], 0.0 if i == n else float(ep.state.dq[j]))
        states.append(ids)
    if ep.state.q != tuple(wps[0]):
        chain.bind(1, ep.state.q[0])
        chain.bind(2, ep.state.q[1])
    chain.bind(5, vc[0])
    chain.bind(6, vc[1])
    chain.bind(7, acc[0])
    chain.bind(8, acc[1])
    for i in range(n):
        a, b = states[i], states[i + 1]
        chain.add("reach", [a["q1"], a["q2"], a["dq1"], a["dq2"], 5, 6, b["q1"], b["q2"],
                            b["dq1"], b["dq2"], 7, 8], reach, label=f"reach{i + 1}")
    return chain, states


def build(scenario: str, k: int, seed: int = 0, models: Mapping[str, ModelTable] | None = None,
          time_limit: float = 30.0) -> ScenarioChain:
    """Episode k (of `seed`) of a scenario as an executable chain with models attached."""
    ep = episode(scenario, k, seed)
    world = sim_world(scenario)
    models = models or {}
    if world == "arm2":
        chain, states = letter_chain(ep, models.get("reach"))
        return ScenarioChain(scenario, ep, world, chain, None, states)
    result = plan_chain(planning_world(scenario), belief_from_episode(ep), models,
                        time_limit=time_limit)
    return ScenarioChain(scenario, ep, world, result.chain, result)

"""The paper's scenarios as executable action chains, built from the simulator's episodes.

    from subgoal.run.scenarios import build, load_models
    models = load_models("soccer")                    # models/soccer-<action type>.sgmt
    sc = build("soccer", k=3, seed=0, models=models)  # plan (pyperplan), links, instantiation
    sc.chain.listing(), sc.chain.default_x()

soccer, kitchen1, kitchen2: the episode's state becomes a belief (subgoal.run.episode_belief),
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

from subgoal.core.catalogue import action_type
from subgoal.core.chain import ActionChain
from subgoal.paths import models_dir
from subgoal.planning import PlanResult, plan_chain
from subgoal.planning.instantiate import Instantiation
from subgoal.run.episode_belief import belief_from_episode, planning_world
from subgoal.sim.episodes import SCENARIOS, Episode, episode
from subgoal.core.tables import ModelTable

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
    """An episode's executable chain (the executive binds measured states into it by the
    catalogue's roles: subgoal.run.execute)."""

    scenario: str
    episode: Episode
    world: str                              # simulator world
    chain: ActionChain
    plan: PlanResult | None                 # None for the arm letters (no planner)

    @property
    def instantiation(self) -> Instantiation | None:
        return self.plan.instantiation if self.plan is not None else None

    @property
    def labels(self) -> list[str]:
        return [a.label for a in self.chain.actions]

def letter_chain(ep: Episode, reach: ModelTable | None) -> ActionChain:
    """The chain of reach actions that draws a letter: way-point i has ids 10 i + 1..4 (q1, q2,
    dq1, dq2); ids 5, 6 the cruise speeds and 7, 8 the accelerations (bound). The joint speeds
    at the inner way-points are free between 0 and ARM_WAYPOINT_SPEED * cruise speed * the
    joint's share of the arriving stroke, in the stroke's direction (a joint that does not move
    in that stroke arrives at rest); the arm starts and ends at rest."""
    wps = ep.goal["waypoints"]
    vc, acc = ep.goal["vc"], ep.goal["acc"]
    n = len(wps) - 1
    chain = ActionChain(max_actions=max(1, n), max_ids=8 + 4 * len(wps))
    states: list[dict[str, int]] = []  # the ids of each way-point's state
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
    return chain

def build(scenario: str, k: int, seed: int = 0, models: Mapping[str, ModelTable] | None = None,
          time_limit: float = 30.0) -> ScenarioChain:
    """Episode k (of `seed`) of a scenario as an executable chain with models attached."""
    ep = episode(scenario, k, seed)
    world = sim_world(scenario)
    models = models or {}
    if world == "arm2":
        return ScenarioChain(scenario, ep, world, letter_chain(ep, models.get("reach")), None)
    result = plan_chain(planning_world(scenario), belief_from_episode(ep), models,
                        time_limit=time_limit)
    return ScenarioChain(scenario, ep, world, result.chain, result)

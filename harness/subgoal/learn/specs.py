"""Which models the experiments need, their fixed seeds and learner settings, and the paper's
Table I."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any


@dataclass(frozen=True)
class PaperRow:
    robot: str
    action: str          # the paper's name
    n: int
    duration: str        # h:mm of (real) data gathering
    mae: float           # s, on a test set of n/3 episodes


#: Table I of the paper ("Action model accuracy"); the real Pioneer rows have no simulated
#: counterpart here.
PAPER_TABLE1: dict[str, PaperRow] = {
    "pioneer_real_gotopose": PaperRow("Pioneer I (Real)", "goToPose", 290, "0:31", 0.31),
    "pioneer_real_dribbleball": PaperRow("Pioneer I (Real)", "dribbleBall", 202, "0:26", 0.43),
    "pioneer_sim_gotopose": PaperRow("Pioneer I (Simulated)", "goToPose", 750, "1:18", 0.21),
    "pioneer_sim_dribbleball": PaperRow("Pioneer I (Simulated)", "dribbleBall", 750, "1:32", 0.29),
    "b21_gotopose": PaperRow("B21", "goToPose", 2300, "5:45", 0.49),
    "b21_reach": PaperRow("B21", "reach", 2300, "1:38", 0.09),
    "powercube_reach": PaperRow("PowerCube", "reach", 1100, "0:53", 0.21),
}


#: The learner settings of every model `make models` builds, complete (every ModelTreeRegressor
#: parameter; test_models_reproducible checks the key set): pinned here rather than taken from
#: the learner's defaults, so that a change of a default (the learner's became k = 8, m = 1.5;
#: docs/learning.md) or a new parameter cannot change what `make models` rebuilds. The
#: smoothing constant is chosen per round from MODEL_SMOOTHING on the validation set.
MODEL_LEARNER: dict[str, Any] = {
    "min_samples_leaf": 4, "smoothing": True, "smoothing_constant": 15.0, "prune": True,
    "min_sd_fraction": 0.05, "max_depth": None, "ridge": 1e-8, "impurity_order": 2.0,
    "node_features": "all", "prune_multiplier": 1.0}

#: M5 smoothing constants tried on the validation set: 15 (M5's), 5 and 2. Unsmoothed trees
#: were as accurate as k = 2 on the soccer data but keep the grown tree's constant leaves (30 %
#: of the soccer leaves): flat regions where the model says a free parameter does not matter,
#: which subgoal refinement cannot optimise; smoothed leaves all inherit slopes from their
#: ancestors' models.
MODEL_SMOOTHING: tuple[float, ...] = (15.0, 5.0, 2.0)


@dataclass(frozen=True)
class ModelSpec:
    world: str
    action: str          # catalogue action type (the table's name field)
    seed: int            # training data seed; validation seed + 1, Table I test seed + 2
    robot: str           # the paper's robot
    label: str           # the paper's / planner's name of the action
    paper: str           # key into PAPER_TABLE1
    #: settings of this model that differ from MODEL_LEARNER
    learner: dict[str, Any] = field(default_factory=dict)

    @property
    def key(self) -> str:
        return f"{self.world}-{self.action}"


#: every model `make models` builds (the planner's action types: instantiate.py's schemas)
MODEL_SPECS: tuple[ModelSpec, ...] = (
    ModelSpec("soccer", "goto_pose", 101, "Pioneer I (Simulated)", "approachBall (goToPose)",
              "pioneer_sim_gotopose"),
    ModelSpec("soccer", "dribble_ball", 102, "Pioneer I (Simulated)", "dribbleBall",
              "pioneer_sim_dribbleball"),
    # learned when the split impurity's default was WEKA's order 5; kept, so that the committed
    # table (and the kitchen experiments) can be rebuilt byte for byte
    ModelSpec("kitchen", "goto_pose_arm", 103, "B21", "goToPose (arm moving while driving)",
              "b21_gotopose", learner={"impurity_order": 5.0}),
    ModelSpec("kitchen", "grip", 104, "B21", "grip (the B21 arm's reach)", "b21_reach"),
    ModelSpec("kitchen", "put", 105, "B21", "put (the B21 arm's reach)", "b21_reach"),
    ModelSpec("arm2", "reach", 106, "PowerCube", "reach", "powercube_reach"),
)


def spec_for(world: str, action: str) -> ModelSpec | None:
    for s in MODEL_SPECS:
        if (s.world, s.action) == (world, action):
            return s
    return None


def learner_candidates(world: str, action: str) -> tuple[dict[str, Any], ...]:
    """The complete learner settings `subgoal learn` tries for a model, one per smoothing
    constant: MODEL_LEARNER with the model's own settings (none for a model without a spec)."""
    spec = spec_for(world, action)
    base = {**MODEL_LEARNER, **(spec.learner if spec else {})}
    return tuple({**base, "smoothing_constant": k} for k in MODEL_SMOOTHING)

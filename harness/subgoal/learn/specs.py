"""Which models the experiments need, their fixed seeds, and the paper's Table I."""

from __future__ import annotations

from dataclasses import dataclass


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


@dataclass(frozen=True)
class ModelSpec:
    world: str
    action: str          # catalogue action type (the table's name field)
    seed: int            # training data seed; validation seed + 1, Table I test seed + 2
    robot: str           # the paper's robot
    label: str           # the paper's / planner's name of the action
    paper: str           # key into PAPER_TABLE1

    @property
    def key(self) -> str:
        return f"{self.world}-{self.action}"


#: every model `make models` builds (the planner's action types: instantiate.py's schemas)
MODEL_SPECS: tuple[ModelSpec, ...] = (
    ModelSpec("soccer", "goto_pose", 101, "Pioneer I (Simulated)", "approachBall (goToPose)",
              "pioneer_sim_gotopose"),
    ModelSpec("soccer", "dribble_ball", 102, "Pioneer I (Simulated)", "dribbleBall",
              "pioneer_sim_dribbleball"),
    ModelSpec("kitchen", "goto_pose_arm", 103, "B21", "goToPose (arm moving while driving)",
              "b21_gotopose"),
    ModelSpec("kitchen", "grip", 104, "B21", "grip (the B21 arm's reach)", "b21_reach"),
    ModelSpec("kitchen", "put", 105, "B21", "put (the B21 arm's reach)", "b21_reach"),
    ModelSpec("arm2", "reach", 106, "PowerCube", "reach", "powercube_reach"),
)


def spec_for(world: str, action: str) -> ModelSpec | None:
    for s in MODEL_SPECS:
        if (s.world, s.action) == (world, action):
            return s
    return None

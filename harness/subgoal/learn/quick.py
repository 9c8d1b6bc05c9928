"""Quick action models for loop tests and demos: a few hundred babbled episodes per action, fitted
with subgoal.learn's M5' learner on the C features, exported as <world>-<action>.sgmt.

These are real learned tables, but from few samples: they serve to exercise the LCM loop end to
end with valid models of the right feature counts, without depending on the committed models/.
The models of record come from `make models` (models/README.md).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from subgoal.core.catalogue import action_type
from subgoal.core.model_format import ModelTree
from subgoal.sim.babble import BABBLE_ACTIONS, babble


def fit_table(X: np.ndarray, y: np.ndarray, name: str, min_leaf: int = 8) -> ModelTree:
    """A model tree from features X and durations y: subgoal.learn's M5' learner, clamped to the
    training box."""
    from subgoal.learn import ModelTreeRegressor

    if len(y) < 2 * min_leaf:
        raise ValueError(f"{name}: {len(y)} samples are too few for a tree (need {2 * min_leaf})")
    return ModelTreeRegressor(min_samples_leaf=min_leaf).fit(X, y).to_model_tree(name, clamp=True)


def quick_model(world: str, action: str, n: int = 300, seed: int = 0,
                processes: int = 1) -> ModelTree:
    """Babble n episodes of an action and fit a small model tree to the successful ones."""
    rows = [r for r in babble(world, action, n, seed=seed, processes=processes) if r.success]
    at = action_type(action)
    X = at.features(np.array([r.params for r in rows]))
    y = np.array([r.duration for r in rows])
    return fit_table(X, y, action)


def write_quick_models(world: str, out: str | Path, n: int = 300, seed: int = 0,
                       processes: int = 1) -> list[Path]:
    """<out>/<world>-<action>.sgmt for every babbled action of a world."""
    if world not in BABBLE_ACTIONS:
        raise ValueError(f"unknown world {world!r}: one of {', '.join(BABBLE_ACTIONS)}")
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    paths = []
    for action in BABBLE_ACTIONS[world]:
        path = out / f"{world}-{action}.sgmt"
        quick_model(world, action, n, seed, processes).write(path)
        paths.append(path)
    return paths

"""Quick action models for loop tests and demos: a few hundred babbled episodes per action, a small
CART regression tree (scikit-learn) on the C features, a least-squares linear model in every leaf,
exported as an .sgmt table named <world>-<action>.sgmt.

These are real learned tables, but crude (no M5' pruning or smoothing, few samples): they serve
to exercise the LCM loop end to end with valid models of the right feature counts. The models of
record are learned by `subgoal.learn` (models/README.md).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from subgoal.catalogue import action_type
from subgoal.model_format import LEAF, ModelTree, Node
from subgoal.sim.babble import BABBLE_ACTIONS, babble


def fit_table(X: np.ndarray, y: np.ndarray, name: str, max_leaves: int = 8,
              min_leaf: int = 20, ridge: float = 1e-3) -> ModelTree:
    """A model tree from features X and durations y: CART splits, linear leaves, clamped to the
    range of X seen in training."""
    from sklearn.tree import DecisionTreeRegressor

    if len(y) < 2 * min_leaf:
        raise ValueError(f"{name}: {len(y)} samples are too few for a tree (need {2 * min_leaf})")
    cart = DecisionTreeRegressor(max_leaf_nodes=max_leaves, min_samples_leaf=min_leaf,
                                 random_state=0).fit(X, y)
    t = cart.tree_
    leaf_of = cart.apply(X)
    nodes: list[Node] = []
    rows: list[np.ndarray] = []

    def emit(i: int) -> int:
        index = len(nodes)
        if t.children_left[i] < 0:
            m = leaf_of == i
            A = np.hstack([np.ones((int(m.sum()), 1)), X[m]])
            # ridge-regularised least squares (few samples per leaf, correlated features)
            reg = ridge * np.eye(A.shape[1])
            reg[0, 0] = 0.0
            coef = np.linalg.solve(A.T @ A + reg * len(A), A.T @ y[m])
            nodes.append(Node(LEAF, 0.0, len(rows)))
            rows.append(coef)
            return index
        node = Node(int(t.feature[i]), float(t.threshold[i]))
        nodes.append(node)
        node.left = emit(int(t.children_left[i]))
        node.right = emit(int(t.children_right[i]))
        return index

    emit(0)
    clamp = np.stack([X.min(axis=0), X.max(axis=0)], axis=1)
    clamp[:, 1] = np.maximum(clamp[:, 1], clamp[:, 0] + 1e-9)
    return ModelTree(X.shape[1], nodes, np.array(rows), clamp, name)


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

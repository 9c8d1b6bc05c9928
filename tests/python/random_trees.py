"""Random model trees for the tests and benchmarks (not part of the package)."""

from __future__ import annotations

import numpy as np

from subgoal.core.model_format import LEAF, ModelTree, Node


def random_tree(rng: np.random.Generator, n_features: int, n_leaves: int, box: tuple[float, float]
                = (0.0, 1.0), name: str = "", clamp: bool = False, coef_scale: float = 1.0,
                intercept: float = 0.0, resolution: float = 0.0) -> ModelTree:
    """A random tree in preorder with exactly n_leaves leaves, splits inside `box`. For tests
    and benchmarks (resolution 0 by default: refinement's acceptance rule is then off)."""
    nodes: list[Node] = []
    leaf_rows = 0

    def grow(leaves: int, lo: np.ndarray, hi: np.ndarray) -> int:
        nonlocal leaf_rows
        index = len(nodes)
        if leaves == 1:
            nodes.append(Node(LEAF, 0.0, leaf_rows))
            leaf_rows += 1
            return index
        f = int(rng.integers(n_features))
        t = float(rng.uniform(lo[f] + 0.1 * (hi[f] - lo[f]), hi[f] - 0.1 * (hi[f] - lo[f])))
        node = Node(f, t)
        nodes.append(node)
        n_left = int(rng.integers(1, leaves))
        hl = hi.copy(); hl[f] = t
        lr = lo.copy(); lr[f] = t
        node.left = grow(n_left, lo, hl)
        node.right = grow(leaves - n_left, lr, hi)
        return index

    grow(n_leaves, np.full(n_features, box[0]), np.full(n_features, box[1]))
    coef = rng.normal(0.0, coef_scale, (n_leaves, n_features + 1))
    coef[:, 0] += intercept
    cl = np.tile(np.array(box, dtype=float), (n_features, 1)) if clamp else None
    return ModelTree(n_features, nodes, coef, cl, name, resolution=resolution)

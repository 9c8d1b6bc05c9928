"""How far a model table's prediction jumps where it changes leaf (issue 13, measurement only).

Along a straight line a + t (b - a), t in [0, 1], feature f crosses the threshold s of a split
on f only at t = (s - a_f) / (b_f - a_f), so every leaf change on the line is at one of these
crossings: they are computed exactly (no sampling can miss a thin leaf), and each is bracketed
by the two points 1e-9 of the line apart around it. Where the C runtime puts the two points in
different leaves, the jump is the difference of its predictions there (the slope's share over
1e-9 of the line is negligible). Lines run between two points drawn uniformly from the table's
clamp box, the training region."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from subgoal.core.model_format import LEAF, ModelTree
from subgoal.core.tables import ModelTable

#: the bracket around a crossing, as a fraction of the line
BRACKET = 1e-9


@dataclass
class Jumps:
    lines: int
    crossings: int          # split thresholds crossed by the lines (leaf changes or not)
    jumps: np.ndarray       # |prediction difference| at each leaf change, s

    @property
    def max(self) -> float:
        return float(self.jumps.max()) if self.jumps.size else 0.0

    @property
    def median(self) -> float:
        return float(np.median(self.jumps)) if self.jumps.size else 0.0


def _splits(tree: ModelTree) -> tuple[np.ndarray, np.ndarray]:
    inner = [nd for nd in tree.nodes if nd.feature != LEAF]
    return (np.array([nd.feature for nd in inner], dtype=np.int64),
            np.array([nd.threshold for nd in inner], dtype=np.float64))


def _crossings(feature: np.ndarray, threshold: np.ndarray, a: np.ndarray,
               b: np.ndarray) -> np.ndarray:
    """Sorted distinct t in (0, 1) where a + t (b - a) meets a split's threshold."""
    d = b - a
    moves = d[feature] != 0.0
    t = (threshold[moves] - a[feature[moves]]) / d[feature[moves]]
    return np.unique(t[(t > 0.0) & (t < 1.0)])


def _jumps(table: ModelTable, t: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    if t.size == 0:
        return np.empty(0)
    d = b - a
    below = a + np.clip(t - 0.5 * BRACKET, 0.0, 1.0)[:, None] * d
    above = a + np.clip(t + 0.5 * BRACKET, 0.0, 1.0)[:, None] * d
    leaf_below = np.array([table.leaf_of(x) for x in below])
    leaf_above = np.array([table.leaf_of(x) for x in above])
    change = leaf_below != leaf_above
    return np.abs(table.predict(above[change]) - table.predict(below[change]))


def line_jumps(table: ModelTable, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The prediction jumps at the leaf changes along the segment a -> b, in order."""
    a, b = np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64)
    feature, threshold = _splits(ModelTree.from_bytes(table.data))
    return _jumps(table, _crossings(feature, threshold, a, b), a, b)


def boundary_jumps(table: ModelTable, lines: int = 200, seed: int = 0) -> Jumps:
    """Jumps along `lines` random lines through the table's clamp box (its training region)."""
    tree = ModelTree.from_bytes(table.data)
    if tree.clamp is None:
        raise ValueError(f"{table.source}: no clamp box, so no training region to draw lines in")
    if lines < 1:
        raise ValueError(f"lines must be >= 1, got {lines}")
    lo, hi = tree.clamp[:, 0], tree.clamp[:, 1]
    feature, threshold = _splits(tree)
    rng = np.random.default_rng(seed)
    found: list[np.ndarray] = []
    crossings = 0
    for _ in range(lines):
        a, b = rng.uniform(lo, hi), rng.uniform(lo, hi)
        t = _crossings(feature, threshold, a, b)
        crossings += int(t.size)
        found.append(_jumps(table, t, a, b))
    return Jumps(lines, crossings, np.concatenate(found))

"""The leaf-boundary jump measurement (subgoal.learn.jumps): exact on hand-made tables, equal
to dense sampling with the Python reference evaluator where leaves are wide, and finding a
leaf thinner than any sampling step."""

from __future__ import annotations

import numpy as np
import pytest

from subgoal.core.model_format import LEAF, ModelTree, Node
from subgoal.core.tables import ModelTable
from subgoal.learn import ModelTreeRegressor
from subgoal.learn.jumps import BRACKET, boundary_jumps, line_jumps


def _table(nodes: list[Node], coef: list[list[float]], clamp: list[list[float]]) -> ModelTable:
    return ModelTable(ModelTree(len(clamp), nodes, np.array(coef, dtype=float),
                                np.array(clamp, dtype=float), "t").to_bytes())


def test_one_split_one_jump():
    # x <= 0.5: 1 + 2x (2 at the split); x > 0.5: 4 -> a jump of 2 at t = 0.5 of 0 -> 1
    t = _table([Node(0, 0.5, 1, 2), Node(LEAF, 0.0, 0), Node(LEAF, 0.0, 1)],
               [[1.0, 2.0], [4.0, 0.0]], [[0.0, 1.0]])
    j = line_jumps(t, np.array([0.0]), np.array([1.0]))
    assert j == pytest.approx([2.0], abs=4 * BRACKET)
    assert line_jumps(t, np.array([0.0]), np.array([0.4])).size == 0  # no split crossed
    assert line_jumps(t, np.array([1.0]), np.array([0.0])) == pytest.approx([2.0], abs=1e-8)
    # continuous at the split: crossed, but no jump worth the name
    c = _table([Node(0, 0.5, 1, 2), Node(LEAF, 0.0, 0), Node(LEAF, 0.0, 1)],
               [[1.0, 2.0], [1.5, 1.0]], [[0.0, 1.0]])
    assert line_jumps(c, np.array([0.0]), np.array([1.0])) == pytest.approx([0.0], abs=1e-8)


def test_a_thin_leaf_is_found_where_sampling_misses_it():
    # a leaf 1e-7 wide at x0 = 0.300003 (value 10) between two leaves of value 0; x1 is never split
    nodes = [Node(0, 0.300003, 1, 2), Node(LEAF, 0.0, 0), Node(0, 0.300003 + 1e-7, 3, 4),
             Node(LEAF, 0.0, 1), Node(LEAF, 0.0, 2)]
    t = _table(nodes, [[0, 0, 0], [10, 0, 0], [0, 0, 0]], [[0, 1], [0, 1]])
    a, b = np.array([0.0, 0.2]), np.array([1.0, 0.9])
    assert line_jumps(t, a, b) == pytest.approx([10.0, 10.0], abs=1e-6)
    grid = a + np.linspace(0, 1, 100001)[:, None] * (b - a)
    assert np.ptp(t.predict(grid)) == 0.0  # a step of 1e-5 never lands in it
    j = boundary_jumps(t, lines=50, seed=1)
    # each line that crosses x0 = 0.300003 enters and leaves the thin leaf
    assert j.jumps.size > 0 and j.jumps.size % 2 == 0
    assert j.jumps == pytest.approx(np.full(j.jumps.size, 10.0), abs=1e-6)


def test_equal_to_dense_sampling_on_a_fitted_tree():
    rng = np.random.default_rng(4)
    X = rng.uniform(0, 1, size=(400, 2))
    y = np.where(X[:, 0] > 0.5, 3 + X[:, 1], X[:, 1] * 2) + rng.normal(0, 0.05, 400)
    model = ModelTreeRegressor(min_samples_leaf=20).fit(X, y)
    table = ModelTable(model.to_table(clamp=True))
    tree = ModelTree.from_bytes(table.data)
    for seed in range(5):
        r = np.random.default_rng(seed)
        a, b = r.uniform(0, 1, 2), r.uniform(0, 1, 2)
        ours = line_jumps(table, a, b)
        # the reference: 2e5 + 1 points, leaves and predictions of the Python evaluator
        pts = a + np.linspace(0, 1, 200001)[:, None] * (b - a)
        leaf = tree.leaves_of(pts)
        pred = tree.predict(pts)
        k = np.flatnonzero(leaf[1:] != leaf[:-1])
        dense = np.abs(pred[k + 1] - pred[k])
        slope = np.max(np.abs(np.diff(pred)[leaf[1:] == leaf[:-1]]), initial=0.0)
        assert ours.size == dense.size, seed
        assert ours == pytest.approx(dense, abs=2 * slope + 1e-9), seed


def test_committed_model_measurement_is_deterministic():
    from subgoal.paths import models_dir

    table = ModelTable.load(models_dir() / "arm2-reach.sgmt")
    one, two = boundary_jumps(table, 20, seed=3), boundary_jumps(table, 20, seed=3)
    assert np.array_equal(one.jumps, two.jumps) and one.crossings >= one.jumps.size > 0
    assert one.max >= one.median > 0


def test_bad_input():
    t = ModelTable(ModelTree(1, [Node(LEAF, 0.0, 0)], np.array([[1.0, 0.0]])).to_bytes())
    with pytest.raises(ValueError, match="no clamp box"):
        boundary_jumps(t)
    c = _table([Node(LEAF, 0.0, 0)], [[1.0, 0.0]], [[0.0, 1.0]])
    with pytest.raises(ValueError, match="lines must be >= 1"):
        boundary_jumps(c, lines=0)
    assert boundary_jumps(c, lines=3).jumps.size == 0  # one leaf: nothing to cross

"""The M5' learner's values (issue 18): the vectorised grower, pruning and folded smoothing
against a naive reference written from the documented contract (docs/learning.md and the
docstrings of subgoal.learn.m5 / _grow), and hand-computed trees on data sets of a few rows:
split search at ties and between distinct values only, the minimum leaf size at its boundary,
min_sd, max_depth, the estimate (n + m v) / (n - v), smoothing (n p + k q) / (n + k)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import pytest
from hypothesis import given, strategies as st

from hypothesis_settings import SLOW_PROPERTY

from subgoal.core.model_format import LEAF
from subgoal.learn import ModelTreeRegressor, _shim, estimated_error
from subgoal.learn._grow import grow


# --- the naive reference -------------------------------------------------------------------

@dataclass
class RefNode:
    rows: np.ndarray  # sorted row indices
    parent: int
    depth: int
    feature: int = LEAF
    threshold: float = 0.0
    left: int = -1
    right: int = -1
    coef: np.ndarray | None = None
    n_params: int = 1
    abs_err: float = 0.0
    tested: set[int] = field(default_factory=set)


def ref_grow(X: np.ndarray, y: np.ndarray, m: int, min_sd: float, max_depth: int,
             order: float = 2.0) -> list[RefNode]:
    """Breadth-first, one node and one candidate at a time: split a node with >= 2 m rows,
    sd >= min_sd and depth < max_depth at the (feature, position) of the largest reduction of
    var^(1/order) between distinct values with >= m rows a side; scores within 1e-12 x the
    node's impurity of the best are ties (lowest feature, then lowest threshold)."""
    n, d = X.shape
    p = 1.0 / order
    nodes = [RefNode(np.arange(n), -1, 1)]
    level = [0]
    while level:
        nxt = []
        for i in level:
            nd = nodes[i]
            r = nd.rows
            nn = r.size
            imp_all = np.var(y[r]) ** p
            if not (nn >= 2 * m and np.std(y[r]) >= min_sd and nd.depth < max_depth):
                continue
            cands = []
            for f in range(d):
                o = r[np.argsort(X[r, f], kind="stable")]
                xs, ys = X[o, f], y[o]
                for k in range(m, nn - m + 1):
                    if xs[k - 1] < xs[k]:
                        s = imp_all - (k * np.var(ys[:k]) ** p + (nn - k) * np.var(ys[k:]) ** p) / nn
                        cands.append((s, f, k, o))
            if not cands:
                continue
            best = max(c[0] for c in cands)
            if not best > 1e-12 * imp_all:
                continue
            s, f, k, o = next(c for c in cands if c[0] >= best - 1e-12 * imp_all)
            lo, hi = X[o[k - 1], f], X[o[k], f]
            thr = 0.5 * (lo + hi)
            if not (lo <= thr < hi):
                thr = lo
            nd.feature, nd.threshold = f, float(thr)
            nd.left = len(nodes)
            nodes.append(RefNode(np.sort(o[:k]), i, nd.depth + 1))
            nd.right = len(nodes)
            nodes.append(RefNode(np.sort(o[k:]), i, nd.depth + 1))
            nxt += [nd.left, nd.right]
        level = nxt
    return nodes


def ref_fit(X: np.ndarray, y: np.ndarray, min_samples_leaf: int = 4, smoothing: bool = True,
            smoothing_constant: float = 8.0, prune: bool = True, min_sd_fraction: float = 0.05,
            max_depth: int = 64, ridge: float = 1e-8, impurity_order: float = 2.0,
            node_features: str = "all", prune_multiplier: float = 1.5
            ) -> tuple[list[RefNode], dict[int, np.ndarray]]:
    """The documented fit, node by node: grown leaves predict their mean; each inner node gets
    the shim's M5 model (on the features tested below it for "subtree"); bottom-up, a subtree
    goes when (n + m v)/(n - v) x mean |residual| of the node's model is no larger than the
    subtree's (+ a tie of (1e-9 + 100 ridge) x mean |y - mean y|); the leaves' models are then
    smoothed up the path. Returns the nodes and each reachable leaf's smoothed coefficients."""
    d = X.shape[1]
    nodes = ref_grow(X, y, min_samples_leaf, min_sd_fraction * float(np.std(y)), max_depth,
                     impurity_order)
    tie = (1e-9 + 100.0 * ridge) * float(np.mean(np.abs(y - y.mean())))
    for i in reversed(range(len(nodes))):
        nd = nodes[i]
        if nd.feature == LEAF:
            mean = float(np.mean(y[nd.rows]))
            nd.coef = np.r_[mean, np.zeros(d)]
            nd.n_params, nd.abs_err = 1, float(np.sum(np.abs(y[nd.rows] - mean)))
        else:
            nd.tested = nodes[nd.left].tested | nodes[nd.right].tested | {nd.feature}
            allowed = None
            if node_features == "subtree":
                allowed = np.array([j in nd.tested for j in range(d)])
            fit = _shim.m5_fit(X[nd.rows], y[nd.rows], allowed, ridge)
            nd.coef, nd.n_params, nd.abs_err = fit.coef, fit.n_params, fit.abs_err
    sub: dict[int, tuple[float, int]] = {}

    def subtree(i: int) -> tuple[float, int]:
        nd = nodes[i]
        if nd.feature == LEAF:
            return nd.abs_err, nd.n_params
        return sub[i]

    for i in reversed(range(len(nodes))):
        nd = nodes[i]
        if nd.feature == LEAF:
            continue
        (el, vl), (er, vr) = subtree(nd.left), subtree(nd.right)
        e, v = el + er, vl + vr + 1
        n = nd.rows.size
        own = (n + prune_multiplier * nd.n_params) / (n - nd.n_params) if n > nd.n_params else 10.0
        tree = (n + prune_multiplier * v) / (n - v) if n > v else 10.0
        if prune and own * nd.abs_err / n <= tree * e / n + tie:
            nd.feature, nd.left, nd.right = LEAF, -1, -1
        else:
            sub[i] = (e, v)
    leaf_coef = {}
    stack = [0]
    while stack:
        i = stack.pop()
        nd = nodes[i]
        if nd.feature != LEAF:
            stack += [nd.left, nd.right]
            continue
        c, cur = nd.coef.copy(), i
        while smoothing and smoothing_constant > 0 and nodes[cur].parent >= 0:
            par = nodes[nodes[cur].parent]
            nc = nodes[cur].rows.size
            c = (nc * c + smoothing_constant * par.coef) / (nc + smoothing_constant)
            cur = nodes[cur].parent
        leaf_coef[i] = c
    return nodes, leaf_coef


def ref_predict(nodes: list[RefNode], leaf_coef: dict[int, np.ndarray], X: np.ndarray) -> np.ndarray:
    out = []
    for x in X:
        i = 0
        while nodes[i].feature != LEAF:
            i = nodes[i].left if x[nodes[i].feature] <= nodes[i].threshold else nodes[i].right
        out.append(leaf_coef[i][0] + leaf_coef[i][1:] @ x)
    return np.array(out)


def same_grown_tree(nodes, ref: list[RefNode]) -> None:
    """grow() and ref_grow() give the same nodes in the same order."""
    assert len(nodes) == len(ref)
    for a, b in zip(nodes, ref):
        assert (a.feature, a.left, a.right, a.parent, a.depth) == \
            (b.feature, b.left, b.right, b.parent, b.depth)
        assert a.threshold == b.threshold
        assert np.array_equal(np.sort(a.rows), b.rows)


def data_set(seed: int, n: int, d: int, kind: str) -> tuple[np.ndarray, np.ndarray]:
    """Small data sets that exercise ties (rounded features, a duplicated feature, constant
    targets in parts) and piecewise-linear structure."""
    rng = np.random.default_rng(seed)
    if kind == "rounded":
        X = np.round(rng.uniform(0, 3, (n, d)), 0)
    else:
        X = rng.uniform(0, 10, (n, d))
    if kind == "duplicate":
        X[:, -1] = X[:, 0]
    if kind == "steps":
        y = np.where(X[:, 0] < 5, 1.0, 3.0) + np.where(X[:, 1] < 3, 0.0, 0.5)
    else:
        y = np.where(X[:, 0] <= 4, 1 + 2 * X[:, 1], 20 - X[:, 1] + 0.5 * X[:, -1])
        y = y + rng.normal(0, 0.3, n)
    return X, y


KINDS = ["smooth", "rounded", "duplicate", "steps"]


# --- the grower against the reference ------------------------------------------------------

@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("m,min_sd,max_depth,order", [
    (1, 0.0, 64, 2.0), (2, 0.0, 64, 2.0), (3, 0.3, 64, 2.0), (4, 0.0, 3, 2.0), (2, 0.0, 64, 5.0),
    (5, 0.0, 2, 3.0)])
def test_grow_matches_the_naive_reference(kind: str, m: int, min_sd: float, max_depth: int,
                                          order: float) -> None:
    """Every node (rows, split, children, depth) of the level-wise vectorised grower equals the
    one-node-at-a-time reference, on data with ties and duplicated features."""
    X, y = data_set(7 + m, 41, 3, kind)
    nodes = grow(X, y, m, min_sd, max_depth, order)
    same_grown_tree(nodes, ref_grow(X, y, m, min_sd, max_depth, order))
    for nd in nodes:  # each node lists its rows as the segment's feature-0 row (stable order)
        r = np.sort(nd.rows)
        assert np.array_equal(nd.rows, r[np.argsort(X[r, 0], kind="stable")])


def test_grow_keeps_rows_sorted_through_many_levels() -> None:
    """A deep tree (m = 1, one feature reversed against another): the stable partition keeps
    every level's rows sorted, so deep splits still equal the reference's."""
    rng = np.random.default_rng(3)
    X = np.column_stack([rng.permutation(60), 60 - np.arange(60.0), rng.uniform(0, 1, 60)])
    y = np.sin(X[:, 0] / 5.0) + 0.1 * X[:, 2]
    nodes = grow(X, y, 1, 0.0, 64)
    same_grown_tree(nodes, ref_grow(X, y, 1, 0.0, 64))
    assert max(nd.depth for nd in nodes) >= 6


# --- the whole fit against the reference ---------------------------------------------------

FIT_PARAMS = [
    {},
    {"min_samples_leaf": 2, "prune_multiplier": 0.0},
    {"min_samples_leaf": 3, "smoothing_constant": 15.0, "prune_multiplier": 1.0},
    {"smoothing": False},
    {"prune": False, "min_samples_leaf": 3},
    {"node_features": "subtree", "min_samples_leaf": 2, "prune_multiplier": 0.5},
    {"impurity_order": 5.0, "min_samples_leaf": 2, "prune_multiplier": 0.5},
    {"max_depth": 2, "min_samples_leaf": 2, "prune": False, "smoothing_constant": 3.0},
    {"min_sd_fraction": 0.5, "min_samples_leaf": 1, "prune": False},
    {"ridge": 1e-3, "min_samples_leaf": 2, "prune_multiplier": 0.5},
    {"smoothing_constant": 0.0, "min_samples_leaf": 2, "prune_multiplier": 0.5},
]


@pytest.mark.parametrize("kind", ["smooth", "steps", "rounded"])
@pytest.mark.parametrize("params", FIT_PARAMS, ids=lambda p: ",".join(f"{k}={v}" for k, v in p.items()) or "defaults")
def test_fit_matches_the_naive_reference(kind: str, params: dict) -> None:
    """Tree, pruning, smoothed leaf models and predictions equal the node-by-node reference;
    the flat table lists the reachable nodes in preorder with leaf rows in preorder."""
    X, y = data_set(11, 60, 3, kind)
    model = ModelTreeRegressor(**params).fit(X, y)
    ref_params = dict(params)
    nodes, leaf_coef = ref_fit(X, y, **ref_params)
    # the pruned tree: the reachable nodes of both, in preorder
    order, stack = [], [0]
    while stack:
        i = stack.pop()
        order.append(i)
        if nodes[i].feature != LEAF:
            stack += [nodes[i].right, nodes[i].left]
    flat = model.tree_.nodes
    assert len(flat) == len(order)
    leaf_rows = [i for i in order if nodes[i].feature == LEAF]
    for fn, i in zip(flat, order):
        assert fn.feature == nodes[i].feature
        if fn.feature != LEAF:
            assert fn.threshold == nodes[i].threshold
            assert order[fn.left] == nodes[i].left and order[fn.right] == nodes[i].right
        else:
            assert leaf_rows[fn.left] == i
            np.testing.assert_allclose(model.tree_.coefficients[fn.left], leaf_coef[i],
                                       rtol=1e-9, atol=1e-9)
    assert model.n_leaves_ == len(leaf_rows) == model.tree_.coefficients.shape[0]
    depth = max(nodes[i].depth for i in order)
    assert model.depth_ == depth
    # the unpruned node list keeps the grown tree's models and statistics
    for a, b in zip(model.nodes_, nodes):
        assert a.n == b.rows.size and a.n_params == b.n_params
        assert not a.is_leaf or (a.left, a.right) == (-1, -1)  # grown or pruned: no children
        assert a.abs_err == pytest.approx(b.abs_err, rel=1e-9, abs=1e-9)
        np.testing.assert_allclose(a.coef, b.coef, rtol=1e-9, atol=1e-9)
    for i, a in enumerate(model.nodes_):  # leaf_coef: the smoothed model of final leaves only
        if i in leaf_coef:
            np.testing.assert_allclose(a.leaf_coef, leaf_coef[i], rtol=1e-9, atol=1e-9)
        else:
            assert a.leaf_coef is None
    rng = np.random.default_rng(5)
    Xt = np.vstack([X, rng.uniform(-2, 12, (50, 3))])
    np.testing.assert_allclose(model.predict(Xt), ref_predict(nodes, leaf_coef, Xt),
                               rtol=1e-9, atol=1e-9)
    assert np.array_equal(model.apply(Xt), [leaf_rows.index(_leaf_of(nodes, x)) for x in Xt])


def _leaf_of(nodes: list[RefNode], x: np.ndarray) -> int:
    i = 0
    while nodes[i].feature != LEAF:
        i = nodes[i].left if x[nodes[i].feature] <= nodes[i].threshold else nodes[i].right
    return i


# --- hand-computed trees on a few rows -----------------------------------------------------

def one_feature(xs: list[float]) -> np.ndarray:
    return np.array(xs, dtype=float)[:, None]


def test_two_steps_split_in_the_middle_and_leaves_stay_pure() -> None:
    """y = 0 0 2 2 on x = 1..4: sd 1, the split at 2.5 leaves two constant sides (score 1);
    constant nodes are not split further even with min_sd = 0 (no positive reduction)."""
    X, y = one_feature([1, 2, 3, 4]), np.array([0.0, 0.0, 2.0, 2.0])
    nodes = grow(X, y, 1, 0.0, 64)
    assert len(nodes) == 3 and nodes[0].feature == 0 and nodes[0].threshold == 2.5
    assert (nodes[0].left, nodes[0].right) == (1, 2)
    assert sorted(nodes[1].rows) == [0, 1] and sorted(nodes[2].rows) == [2, 3]
    assert [nd.parent for nd in nodes] == [-1, 0, 0] and [nd.depth for nd in nodes] == [1, 2, 2]
    assert nodes[1].is_leaf and nodes[2].is_leaf and nodes[1].n == 2


@pytest.mark.parametrize("m,splits", [(1, True), (2, True), (3, False)])
def test_a_node_needs_two_min_leaf_rows(m: int, splits: bool) -> None:
    """4 rows split for m = 2 (4 >= 2 m, 2 rows a side), not for m = 3."""
    X, y = one_feature([1, 2, 3, 4]), np.array([0.0, 0.0, 2.0, 2.0])
    assert (len(grow(X, y, m, 0.0, 64)) == 3) is splits


def test_min_sd_is_a_lower_bound_inclusive() -> None:
    """The root's sd is exactly 1 (y = 0 0 2 2): min_sd = 1 still splits, the next double
    above does not; through the estimator, min_sd_fraction = 1 splits (sd >= 1 x global sd)."""
    X, y = one_feature([1, 2, 3, 4]), np.array([0.0, 0.0, 2.0, 2.0])
    assert len(grow(X, y, 1, 1.0, 64)) == 3
    assert len(grow(X, y, 1, float(np.nextafter(1.0, 2.0)), 64)) == 1
    model = ModelTreeRegressor(min_samples_leaf=1, min_sd_fraction=1.0, prune=False).fit(X, y)
    assert model.n_leaves_ == 2
    model = ModelTreeRegressor(min_samples_leaf=1, min_sd_fraction=1.01, prune=False).fit(X, y)
    assert model.n_leaves_ == 1


@pytest.mark.parametrize("max_depth,n_nodes", [(1, 1), (2, 3), (3, 7)])
def test_max_depth_counts_nodes_on_the_path(max_depth: int, n_nodes: int) -> None:
    """8 rows of y = 0 1 ... 7, m = 1: every level splits every node in halves until
    max_depth levels of nodes exist (the root is depth 1)."""
    X, y = one_feature(list(range(8))), np.arange(8.0)
    nodes = grow(X, y, 1, 0.0, max_depth)
    assert len(nodes) == n_nodes and max(nd.depth for nd in nodes) == max_depth
    model = ModelTreeRegressor(min_samples_leaf=1, prune=False, min_sd_fraction=0.0,
                               max_depth=max_depth).fit(X, y)
    assert model.depth_ == max_depth and model.n_leaves_ == (n_nodes + 1) // 2


@pytest.mark.parametrize("y,threshold", [([10.0, 0, 0, 0, 0], 2.5), ([0, 0, 0, 0, 10.0], 3.5)])
def test_min_leaf_rows_on_each_side(y: list[float], threshold: float) -> None:
    """5 rows, one outlier at an end: unconstrained the split isolates it; with m = 2 the
    best split keeps exactly 2 rows on the outlier's side (score 4 - 2 x 5 / 5 = 2 against
    4 - 3 x 4.71 / 5 for 3 rows)."""
    X = one_feature([1, 2, 3, 4, 5])
    nodes = grow(X, np.array(y), 2, 0.0, 64)
    assert nodes[0].threshold == threshold
    assert sorted([nodes[1].n, nodes[2].n]) == [2, 3]
    free = grow(X, np.array(y), 1, 0.0, 2)
    assert free[0].threshold == (1.5 if y[0] else 4.5)


def test_splits_only_between_distinct_values_and_ties_take_the_lowest_threshold() -> None:
    """x = 1 2 2 3, y = 0 0 5 5: the best cut (between the two 2s) is not allowed; the cuts at
    1.5 and 2.5 score the same (symmetric), the lower threshold wins."""
    X, y = one_feature([1, 2, 2, 3]), np.array([0.0, 0.0, 5.0, 5.0])
    nodes = grow(X, y, 1, 0.0, 2)
    assert nodes[0].threshold == 1.5 and sorted(nodes[1].rows) == [0]


def test_ties_between_features_take_the_lowest_feature() -> None:
    """Two identical feature columns score identically: feature 0 is chosen; reversed
    columns give the same split on feature 1 only if feature 0 is worse."""
    x = np.array([1.0, 2, 3, 4, 5, 6])
    y = np.array([0.0, 0, 0, 3, 3, 3])
    assert grow(np.column_stack([x, x]), y, 1, 0.0, 2)[0].feature == 0
    noise = np.array([3.0, 1, 2, 6, 4, 5])  # splits y worse than x
    assert grow(np.column_stack([np.array([2.0, 1, 3, 3, 1, 2]), x]), y, 1, 0.0, 2)[0].feature == 1
    assert grow(np.column_stack([x, noise]), y, 1, 0.0, 2)[0].feature in (0, 1)


def test_threshold_of_adjacent_doubles_is_the_lower_value() -> None:
    """Between two adjacent doubles the midpoint rounds to the upper one; the threshold is
    then the lower value, so x <= threshold still sends exactly the left rows left."""
    lo = float(np.nextafter(1.0, 2.0))
    hi = float(np.nextafter(lo, 2.0))
    assert 0.5 * (lo + hi) == hi
    nodes = grow(one_feature([lo, hi]), np.array([0.0, 1.0]), 1, 0.0, 64)
    assert nodes[0].threshold == lo
    plain = grow(one_feature([1.0, 2.0]), np.array([0.0, 1.0]), 1, 0.0, 64)
    assert plain[0].threshold == 1.5
    # the midpoint of -0.0 and the smallest subnormal rounds to +0.0, which is kept (sign bit
    # and all: it is what the table stores)
    zero = grow(one_feature([-0.0, 5e-324]), np.array([0.0, 1.0]), 1, 0.0, 64)[0].threshold
    assert zero == 0.0 and math.copysign(1.0, zero) == 1.0


def test_one_row_sides_have_zero_variance_despite_rounding() -> None:
    """A large offset on y makes the running sums round; a one-row side must still count as
    variance 0 (the noise floor), so the split isolating the outlier row wins exactly as in
    exact arithmetic."""
    X = one_feature([1, 2, 3, 4, 5, 6, 7])
    y = 1e8 + np.array([0.1, 0.2, 0.3, 0.2, 0.1, 0.2, 9.0])
    same_grown_tree(grow(X, y, 1, 0.0, 2), ref_grow(X, y, 1, 0.0, 2))


def test_smoothing_and_pruning_by_hand() -> None:
    """y = 0 0 2 2 on x = 1..4, m = 2, k = 2: the root's least-squares model is -1 + 0.8 x
    (|residuals| 0.2 0.6 0.6 0.2); the leaves predict 0 and 2, smoothed (2 p + 2 q) / 4:
    -0.5 + 0.4 x and 0.5 + 0.4 x. The subtree's estimate is 0 (exact leaves), the root model's
    (4 + 1.5 x 2) / 2 x 0.4 = 1.4, so nothing is pruned."""
    X, y = one_feature([1, 2, 3, 4]), np.array([0.0, 0.0, 2.0, 2.0])
    model = ModelTreeRegressor(min_samples_leaf=2, smoothing_constant=2.0).fit(X, y)
    assert model.n_leaves_ == 2 and model.depth_ == 2
    root = model.nodes_[0]
    np.testing.assert_allclose(root.coef, [-1.0, 0.8], atol=1e-6)
    assert root.n_params == 2 and root.abs_err == pytest.approx(1.6, abs=1e-6)
    np.testing.assert_allclose(model.tree_.coefficients, [[-0.5, 0.4], [0.5, 0.4]], atol=1e-6)
    np.testing.assert_allclose(model.predict(one_feature([1, 4, 10])), [-0.1, 2.1, 4.5], atol=1e-6)
    assert list(model.apply(one_feature([2.5, 2.6]))) == [0, 1]
    plain = ModelTreeRegressor(min_samples_leaf=2, smoothing=False).fit(X, y)
    np.testing.assert_allclose(plain.tree_.coefficients, [[0.0, 0.0], [2.0, 0.0]], atol=1e-12)
    k0 = ModelTreeRegressor(min_samples_leaf=2, smoothing_constant=0.0).fit(X, y)
    np.testing.assert_allclose(k0.tree_.coefficients, [[0.0, 0.0], [2.0, 0.0]], atol=1e-12)


def test_linear_data_prunes_to_the_exact_root_model() -> None:
    """y = 1 + 2 x exactly: the root's model has no residual, so its estimate (0) is no
    larger than any subtree's and the tree is one leaf with that model (smoothing has no
    ancestor to mix in)."""
    X = one_feature(list(range(1, 13)))
    y = 1.0 + 2.0 * X[:, 0]
    model = ModelTreeRegressor(min_samples_leaf=2).fit(X, y)
    assert model.n_leaves_ == 1 and model.depth_ == 1 and len(model.nodes_) > 1
    np.testing.assert_allclose(model.tree_.coefficients, [[1.0, 2.0]], atol=1e-6)
    unpruned = ModelTreeRegressor(min_samples_leaf=2, prune=False).fit(X, y)
    assert unpruned.n_leaves_ > 1


def test_estimated_error_values() -> None:
    """(n + m v) / (n - v) x sum / n, Quinlan's m = 1 by default; 10 x mean when n <= v."""
    assert estimated_error(10, 2, 5.0) == pytest.approx(12 / 8 * 0.5)
    assert estimated_error(10, 2, 5.0, 3.0) == pytest.approx(16 / 8 * 0.5)
    assert estimated_error(10, 2, 5.0, 0.0) == pytest.approx(10 / 8 * 0.5)
    assert estimated_error(3, 2, 6.0) == pytest.approx(5 / 1 * 2.0)
    assert estimated_error(2, 2, 6.0) == pytest.approx(10.0 * 3.0)
    assert estimated_error(1, 2, 6.0) == pytest.approx(10.0 * 6.0)
    assert estimated_error(0, 1, 0.0) == 0.0 and estimated_error(0, 1, 2.0) == 20.0


# --- the estimator: parameters, attributes, export ----------------------------------------

def test_default_parameters_are_the_documented_ones() -> None:
    """docs/learning.md's table: m 4, smoothing k 8, pruning m 1.5, min sd 0.05, order 2."""
    assert ModelTreeRegressor().get_params() == {
        "min_samples_leaf": 4, "smoothing": True, "smoothing_constant": 8.0, "prune": True,
        "min_sd_fraction": 0.05, "max_depth": None, "ridge": 1e-8, "impurity_order": 2.0,
        "node_features": "all", "prune_multiplier": 1.5}
    params = {"min_samples_leaf": 2, "smoothing": False, "smoothing_constant": 3.0,
              "prune": False, "min_sd_fraction": 0.2, "max_depth": 5, "ridge": 1e-4,
              "impurity_order": 3.0, "node_features": "subtree", "prune_multiplier": 0.5}
    assert ModelTreeRegressor(**params).get_params() == params


@pytest.mark.parametrize("params,ok", [
    ({"min_samples_leaf": 1}, True), ({"min_samples_leaf": 0}, False),
    ({"smoothing_constant": 0.0}, True), ({"smoothing_constant": -0.5}, False),
    ({"prune_multiplier": 0.0}, True), ({"prune_multiplier": -0.5}, False),
    ({"prune_multiplier": float("inf")}, False), ({"prune_multiplier": float("nan")}, False),
    ({"impurity_order": 1.0}, True), ({"impurity_order": 1.5}, True),
    ({"impurity_order": 0.99}, False), ({"impurity_order": float("nan")}, False),
    ({"node_features": "subtree"}, True), ({"node_features": "some"}, False),
    ({"max_depth": 1}, True), ({"max_depth": 64}, True), ({"max_depth": 0}, False),
    ({"max_depth": 65}, False),
])
def test_parameter_bounds(params: dict, ok: bool) -> None:
    """Each parameter's valid range at its boundary: the fit succeeds or raises ValueError
    naming the parameter."""
    X, y = one_feature([1, 2, 3, 4, 5, 6, 7, 8]), np.arange(8.0) ** 2
    est = ModelTreeRegressor(**params)
    if ok:
        assert est.fit(X, y) is est
    else:
        with pytest.raises(ValueError, match=next(iter(params))):
            est.fit(X, y)


def test_fitted_attributes() -> None:
    """n_features_in_, default feature names x0.., the training box per feature, and a
    length check of given names."""
    X = np.array([[1.0, -5.0], [3.0, 2.0], [2.0, 7.0], [0.5, 1.0]] * 3)
    y = X[:, 0] * 2
    model = ModelTreeRegressor().fit(X, y)
    assert model.n_features_in_ == 2 and model.feature_names_ == ["x0", "x1"]
    np.testing.assert_array_equal(model.box_, [[0.5, 3.0], [-5.0, 7.0]])
    assert ModelTreeRegressor().fit(X, y, feature_names=["a", "b"]).feature_names_ == ["a", "b"]
    with pytest.raises(ValueError, match="3 feature names for 2 features"):
        ModelTreeRegressor().fit(X, y, feature_names=["a", "b", "c"])
    assert model.to_model_tree().feature_names == ["x0", "x1"]


def test_refit_is_bit_identical() -> None:
    """Fitting twice (and a clone) gives the same table bytes: no state leaks between fits."""
    X, y = data_set(2, 80, 3, "smooth")
    a = ModelTreeRegressor().fit(X, y)
    first = a.to_table()
    a.fit(X[:40], y[:40])
    a.fit(X, y)
    assert a.to_table() == first == ModelTreeRegressor().fit(X, y).to_table()


def test_to_text_lists_the_tree_and_models() -> None:
    """The WEKA-style listing of the hand-computed two-leaf tree: split lines with the
    threshold, LMk leaves numbered from 1, each model's nonzero terms, leaves and depth."""
    X, y = one_feature([1, 2, 3, 4]), np.array([0.0, 0.0, 2.0, 2.0])
    plain = ModelTreeRegressor(min_samples_leaf=2, smoothing=False).fit(X, y, ["v"])
    assert plain.to_text() == ("M5' model tree\n\n"
                               "v <= 2.5 : LM1\nv >  2.5 : LM2\n\n"
                               "LM1: y = 0 \nLM2: y = 2 \n\n2 leaves, depth 2")
    smooth = ModelTreeRegressor(min_samples_leaf=2, smoothing_constant=2.0).fit(X, y, ["v"])
    text = smooth.to_text()
    assert text.startswith("M5' model tree (smoothed linear models)\n\n")
    assert "LM1: y = -0.5 +0.4 * v\nLM2: y = 0.5 +0.4 * v" in text
    deep = ModelTreeRegressor(min_samples_leaf=1, prune=False, smoothing=False,
                              max_depth=3).fit(one_feature(list(range(8))), np.arange(8.0))
    lines = deep.to_text().splitlines()
    assert lines[2:6] == ["x0 <= 3.5 : ", "|   x0 <= 1.5 : LM1", "|   x0 >  1.5 : LM2",
                          "x0 >  3.5 : "]
    assert lines[-1] == "4 leaves, depth 3"
    one = ModelTreeRegressor().fit(X, 1.0 + 2.0 * X[:, 0])
    assert one.to_text().splitlines()[2] == "LM1"
    X2 = np.array([[0.0, 0.0], [1, 0], [0, 1], [1, 1], [2, 1], [1, 2], [2, 2], [3, 1]])
    two = ModelTreeRegressor(min_samples_leaf=2).fit(X2, 1.0 + 2.0 * X2[:, 0] - 3.0 * X2[:, 1], ["a", "b"])
    assert "LM1: y = 1 +2 * a -3 * b\n" in two.to_text()
    only_a = ModelTreeRegressor(min_samples_leaf=2).fit(X2, 1.0 + 2.0 * X2[:, 0], ["a", "b"])
    assert only_a.tree_.coefficients[0, 2] == 0.0  # b eliminated: no term for it
    assert "LM1: y = 1 +2 * a\n" in only_a.to_text()


def test_export_and_save(tmp_path) -> None:
    """to_model_tree copies coefficients (clamp box only when asked, resolution as given);
    save writes the table and a sidecar of features, parameters, leaves and extra meta."""
    import json

    from subgoal.core.model_format import ModelTree
    from subgoal.core.tables import ModelTable

    X, y = data_set(2, 80, 3, "smooth")
    model = ModelTreeRegressor().fit(X, y, ["a", "b", "c"])
    t = model.to_model_tree()
    assert t.clamp is None and t.name == "" and t.resolution == 0.0
    t.coefficients[:] = 0.0
    assert np.any(model.tree_.coefficients != 0.0)
    c = model.to_model_tree("g", clamp=True, resolution=0.25)
    np.testing.assert_array_equal(c.clamp, model.box_)
    assert c.name == "g" and c.resolution == 0.25
    back = ModelTree.from_bytes(model.to_table())
    assert model.to_model_tree().nodes == back.nodes  # leaves: Node(LEAF, 0.0, row, 0)
    assert back.clamp is None and back.resolution == 0.0 and back.name == ""
    assert all(nd.threshold == 0.0 for nd in back.nodes if nd.feature == LEAF)
    ModelTable(model.to_table("g", True, 0.5))  # the C loader accepts it
    model.save(tmp_path / "m.sgmt", episodes=80)
    meta = json.loads((tmp_path / "m.json").read_text())
    import hashlib

    from subgoal.learn.provenance import LEARNER_VERSION

    assert meta == {"feature_names": ["a", "b", "c"], "clamp": False, "learner": "subgoal M5'",
                    "params": model.get_params(), "leaves": model.n_leaves_,
                    "resolution": 0.0, "episodes": 80, "learner_version": LEARNER_VERSION,
                    "table_sha256": hashlib.sha256(model.to_table()).hexdigest()}
    assert (tmp_path / "m.sgmt").read_bytes() == model.to_table()


def test_unfitted_model_refuses_to_predict() -> None:
    from sklearn.exceptions import NotFittedError

    est = ModelTreeRegressor()
    for call in (lambda: est.predict(np.zeros((1, 1))), lambda: est.apply(np.zeros((1, 1))),
                 lambda: est.predict([[np.nan]]), lambda: est.apply([[np.nan]]),
                 est.to_model_tree, est.to_text, est.to_table):
        with pytest.raises(NotFittedError):  # before looking at the input
            call()


def test_mae_and_learning_curve_values() -> None:
    """mae is the mean |prediction - y|; learning_curve fits on the first n rows."""
    from subgoal.learn.m5 import learning_curve, mae

    X, y = one_feature([1, 2, 3, 4]), np.array([0.0, 0.0, 2.0, 2.0])
    model = ModelTreeRegressor(min_samples_leaf=2, smoothing=False).fit(X, y)
    assert mae(model, X, y + np.array([1.0, -1.0, 0.5, 0.0])) == pytest.approx(0.625)
    Xl, yl = data_set(2, 80, 3, "smooth")
    curve = learning_curve(Xl, yl, Xl, yl, [20, 80])
    ref = ModelTreeRegressor().fit(Xl[:20], yl[:20])
    assert curve[0]["n"] == 20.0 and curve[0]["leaves"] == float(ref.n_leaves_)
    assert curve[0]["mae"] == mae(ref, Xl, yl) and 0.0 < curve[0]["fit_s"] < 60.0
    assert [c["n"] for c in curve] == [20.0, 80.0] and len(curve) == 2


def test_mirrored_feature_ties_despite_one_row_rounding() -> None:
    """Feature 1 is feature 0 reversed, so every split of one has a mirror split of the other
    with the same true score. The outlier row is last in feature 0's order (its one-row side is
    a difference of running sums, which rounds) and first in feature 1's (exact): only with the
    noise floor do the mirrored scores tie, and the tie goes to feature 0."""
    y = np.array([0.6, 0.3, 0.0, 0.0, 0.8, 0.9, 9.3])
    x = np.arange(7.0)
    nodes = grow(np.column_stack([x, 6.0 - x]), y, 1, 0.0, 2)
    assert (nodes[0].feature, nodes[0].threshold) == (0, 5.5)
    assert sorted(nodes[2].rows) == [6]


@pytest.mark.parametrize("scale", [2.0 ** -60, 2.0 ** 40])
def test_grown_tree_is_invariant_to_scaling_the_target_by_powers_of_two(scale: float) -> None:
    """Scaling y by a power of two scales every running sum exactly: the grown tree (splits,
    rows) must be the same, including where sides of one row or of equal values occur."""
    for kind in ("steps", "smooth", "rounded"):
        X, y = data_set(4, 40, 3, kind)
        a, b = grow(X, y, 1, 0.0, 64), grow(X, y * scale, 1, 0.0, 64)
        assert [(nd.feature, nd.threshold, nd.left) for nd in a] == \
            [(nd.feature, nd.threshold, nd.left) for nd in b]
        assert all(np.array_equal(p.rows, q.rows) for p, q in zip(a, b))


def test_input_layouts_and_dtypes_give_the_same_model() -> None:
    """Fortran-ordered X, integer y and float32 y are converted first: the table equals the
    one fitted on the C-ordered float64 arrays, bit for bit."""
    X, y = data_set(2, 80, 3, "smooth")
    y32 = y.astype(np.float32)
    ref = ModelTreeRegressor().fit(X, y32.astype(np.float64)).to_table()
    assert ModelTreeRegressor().fit(np.asfortranarray(X), y32).to_table() == ref
    yi = np.round(y * 10).astype(np.int64)
    assert ModelTreeRegressor().fit(X, yi).to_table() == \
        ModelTreeRegressor().fit(X, yi.astype(np.float64)).to_table()
    yo = np.array(y.tolist(), dtype=object)
    assert ModelTreeRegressor().fit(X, yo).to_table() == ModelTreeRegressor().fit(X, y).to_table()


def _step_data() -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(0)
    X = rng.uniform(0, 10, (24, 1))
    return X, np.where(X[:, 0] < 5, 0.0, 1.0) + rng.normal(0, 0.5, 24)


def test_pruning_decides_at_the_tie_boundary() -> None:
    """One split (max_depth 2): the subtree goes iff (n + m v)/(n - v) e/n <= (n + 3 m)/(n - 3)
    E/n + tie, tie = (1e-9 + 100 ridge) x mean |y - mean y|. The difference of the two estimates
    is linear in m, so m can be chosen to put it at c x tie: pruned for c = 0.5 and 0.995 and at
    exact equality, kept for c = 1.005 and 2."""
    X, y = _step_data()
    grown = ModelTreeRegressor(max_depth=2, prune=False, smoothing=False).fit(X, y)
    root, left, right = grown.nodes_[:3]
    n, v, e, E = root.n, root.n_params, root.abs_err, left.abs_err + right.abs_err
    tie = (1e-9 + 100.0 * 1e-8) * float(np.mean(np.abs(y - y.mean())))
    a = e / (n - v) - E / (n - 3)
    b = (v * e / (n - v) - 3 * E / (n - 3)) / n
    assert a > 0 > b and v < 3  # the subtree is better at m = 0, the node's model for large m

    def leaves(pm: float) -> int:
        return ModelTreeRegressor(max_depth=2, smoothing=False, prune_multiplier=pm).fit(X, y).n_leaves_

    for c, expect in ((0.5, 1), (0.995, 1), (1.005, 2), (2.0, 2)):
        assert leaves((c * tie - a) / b) == expect, c
    pm = (tie - a) / b
    for _ in range(4000):  # the next doubles until the two sides are equal in floating point
        if estimated_error(n, v, e, pm) == estimated_error(n, 3, E, pm) + tie:
            break
        pm = float(np.nextafter(pm, 0.0 if estimated_error(n, v, e, pm) < estimated_error(n, 3, E, pm) + tie else 2 * pm))
    else:
        pytest.skip("no exact tie found")
    assert leaves(pm) == 1


def test_smoothing_constant_zero_and_small() -> None:
    """k = 0 leaves the leaf models untouched, bit for bit (no (n p + 0 q) / n rounding); a
    small k = 0.5 still smooths: (3 p + 0.5 q) / 3.5 with the parent's model q."""
    X = one_feature([1, 2, 3, 4, 5, 6])
    y = np.array([0.1, 0.2, 0.4, 2.1, 2.3, 2.2])
    plain = ModelTreeRegressor(min_samples_leaf=3, smoothing=False).fit(X, y)
    assert plain.n_leaves_ == 2
    k0 = ModelTreeRegressor(min_samples_leaf=3, smoothing_constant=0.0).fit(X, y)
    assert np.array_equal(k0.tree_.coefficients, plain.tree_.coefficients)
    # a deeper tree, where n (p + 0 q) / n would round a mean of other row counts
    X7, y7 = one_feature([1, 2, 3, 4, 5, 6, 7]), np.array([2.4, 2.4, 1.5, 0.9, 0.2, 1.2, 1.2])
    params = {"min_samples_leaf": 2, "prune": False, "min_sd_fraction": 0.0}
    deep = ModelTreeRegressor(smoothing=False, **params).fit(X7, y7)
    assert deep.depth_ == 3 and np.array_equal(
        ModelTreeRegressor(smoothing_constant=0.0, **params).fit(X7, y7).tree_.coefficients,
        deep.tree_.coefficients)
    np.testing.assert_allclose(plain.tree_.coefficients, [[0.7 / 3, 0.0], [2.2, 0.0]], rtol=1e-15)
    half = ModelTreeRegressor(min_samples_leaf=3, smoothing_constant=0.5).fit(X, y)
    q = half.nodes_[0].coef
    np.testing.assert_allclose(half.tree_.coefficients,
                               [(3 * np.r_[np.mean(y[:3]), 0.0] + 0.5 * q) / 3.5,
                                (3 * np.r_[np.mean(y[3:]), 0.0] + 0.5 * q) / 3.5], rtol=1e-12)


def test_a_fresh_tree_node_is_a_leaf_without_a_model() -> None:
    """subgoal.learn.TreeNode (public) built from rows, parent and depth alone is a leaf with
    no children and no split, an intercept-only parameter count and no error yet."""
    from subgoal.learn import TreeNode

    nd = TreeNode(np.array([4, 1, 7]), -1, 1)
    assert nd.is_leaf and nd.n == 3 and nd.feature == LEAF
    assert (nd.threshold, nd.left, nd.right) == (0.0, -1, -1)
    assert (nd.n_params, nd.abs_err, nd.sub_err, nd.sub_params) == (1, 0.0, 0.0, 1)
    assert nd.tested is None and nd.coef is None and nd.leaf_coef is None
    assert not TreeNode(np.arange(2), 0, 2, feature=1).is_leaf


def _floor_case(ratio: float) -> tuple[np.ndarray, np.ndarray, float]:
    """5 rows in x order r0 r1 r4 r2 r3 with y = 0, d, -100, 0, 0: a split after 2 rows leaves
    {0, d} (sum of squared deviations d^2/2, set to `ratio` x eps x T, T the node's total)
    against {0, 0, -100}; after 3 rows {0, d, -100} against an exact pair {0, 0}. Returns X, y
    and d^2/2 / (eps T) as the running sums compute it."""
    eps = float(np.finfo(np.float64).eps)
    y = np.array([0.0, 0.0, 0.0, 0.0, -100.0])
    for _ in range(3):
        y[1] = np.sqrt(2.0 * ratio * eps * np.sum((y - y.mean()) ** 2))
    order = [0, 1, 4, 2, 3]
    dev = y[order] - np.add.reduceat(y[order], [0])[0] / 5
    c1, c2 = np.cumsum(dev), np.cumsum(dev * dev)
    return one_feature([0, 1, 3, 4, 2]), y, (c2[1] / 2 - (c1[1] / 2) ** 2) * 2 / (eps * c2[-1])


@pytest.mark.parametrize("ratio,threshold", [(15.5, 1.5), (16.5, 2.5)])
def test_noise_floor_is_16_eps_of_the_sums(ratio: float, threshold: float) -> None:
    """The grower's documented bound: a side whose sum of squared deviations is below 16 eps x
    (what was summed before it + its node's total) has variance 0. With {0, d} just below the
    bound the 2-row split wins (its side counts as pure); just above, the side's sd d/2 costs
    more than the 3-row split loses (exact arithmetic would pick that one too)."""
    X, y, measured = _floor_case(ratio)
    assert abs(measured - ratio) < 0.3  # the construction sits where intended
    nodes = grow(X, y, 2, 0.0, 2)
    assert (nodes[0].feature, nodes[0].threshold) == (0, threshold)
    if threshold == 2.5:
        same_grown_tree(nodes, ref_grow(X, y, 2, 0.0, 2))


def test_inputs_are_validated_like_a_scikit_learn_regressor() -> None:
    """NaN or infinite inputs and a wrong feature count raise ValueError before any fitting;
    lists are accepted by fit, predict and apply alike; a failed predict leaves the model as it
    was."""
    X, y = data_set(2, 40, 3, "smooth")
    for bad_X, bad_y in ((np.where(X > 9.5, np.nan, X), y), (X, np.where(y > 15, np.inf, y))):
        with pytest.raises(ValueError, match="NaN|infinity"):
            ModelTreeRegressor().fit(bad_X, bad_y)
    model = ModelTreeRegressor().fit(X.tolist(), y.tolist())
    assert model.to_table() == ModelTreeRegressor().fit(X, y).to_table()
    assert np.array_equal(model.apply(X.tolist()), model.apply(X))
    assert np.array_equal(model.predict(X.tolist()), model.predict(X))
    text = [[repr(v) for v in row] for row in X.tolist()]  # numbers as strings, as from a CSV
    assert ModelTreeRegressor().fit(text, y).to_table() == model.to_table()
    assert np.array_equal(model.predict(text), model.predict(X))
    assert np.array_equal(model.apply(text), model.apply(X))
    for call in (model.predict, model.apply):
        with pytest.raises(ValueError, match="X has 4 features, but ModelTreeRegressor is expecting 3"):
            call(np.zeros((2, 4)))
        with pytest.raises(ValueError, match="X has 2 features"):
            call(np.zeros((2, 2)))
    assert model.n_features_in_ == 3


def test_validation_fallback_for_older_scikit_learn(monkeypatch: pytest.MonkeyPatch) -> None:
    """pyproject allows scikit-learn >= 1.3; before 1.6 there is no validate_data and m5 falls
    back to the estimator's own _validate_data, passing everything through and returning its
    result. Loaded as a separate module so the real one is untouched."""
    import importlib.util

    import sklearn.utils.validation as validation
    from subgoal.learn import m5

    monkeypatch.delattr(validation, "validate_data")
    spec = importlib.util.spec_from_file_location("m5_old_sklearn", m5.__file__)
    old = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(old)

    class Stub:
        def _validate_data(self, *args, **kwargs):
            return ("checked", args, kwargs)

    assert old._validate_data(Stub(), 1, reset=False) == ("checked", (1,), {"reset": False})


@SLOW_PROPERTY
@given(st.integers(2, 16).flatmap(lambda n: st.tuples(
    st.lists(st.lists(st.integers(0, 4), min_size=3, max_size=3), min_size=n, max_size=n),
    st.lists(st.integers(0, 9), min_size=n, max_size=n))),
    st.integers(1, 3), st.sampled_from([2.0, 5.0]), st.integers(1, 5), st.integers(1, 3))
def test_grow_matches_the_reference_on_small_integer_data(data, m: int, order: float,
                                                          max_depth: int, d: int) -> None:
    """Small integer features and targets: many equal values and exactly tied splits, every
    size against m, every depth limit; the grower equals the one-node-at-a-time reference."""
    rows, ys = data
    X = np.array(rows, dtype=float)[:, :d]
    y = np.array(ys, dtype=float)
    same_grown_tree(grow(X, y, m, 0.0, max_depth, order), ref_grow(X, y, m, 0.0, max_depth, order))


def test_offset_target_keeps_first_row_sides_exact() -> None:
    """y = 1e8 + small values: the rounded segment mean leaves the centred deviations a sum of
    +6e-8, not 0 (an offset that would make the outlier's one-row side a variance > 0). The running sums of the first segment start from 0, so a one-row left side is
    still exactly pure, ties its mirror split (feature 1 = feature 0 reversed, one-row right
    side under the noise floor), and the tie goes to feature 0."""
    y = 1e8 + np.array([9.3, 0.1, 0.7, 0.3, 0.2, 0.6, 0.4])
    x = np.arange(7.0)
    assert np.cumsum(y - np.add.reduceat(y, [0])[0] / 7)[-1] > 0.0  # the premise
    nodes = grow(np.column_stack([x, 6.0 - x]), y, 1, 0.0, 2)
    assert (nodes[0].feature, nodes[0].threshold) == (0, 0.5)


@pytest.mark.parametrize("fraction,splits", [(0.5, True), (0.96, True), (0.977, False)])
def test_node_sd_is_the_centred_variance_of_the_running_sums(fraction: float, splits: bool) -> None:
    """y = 1e8 + (0, 1, 3) ulps: the mean rounds to 1e8 + 1 ulp, so the centred deviations
    (-1, 0, 2) ulps sum to t1 = 1 ulp. The node's variance is t2/n - (t1/n)^2 = 5/3 - 1/9 =
    14/9 ulp^2, sd 0.966 x np.std (sqrt(5/3) ulps): min_sd_fraction 0.96 still splits the root,
    0.977 does not."""
    u = float(np.spacing(1e8))
    y = 1e8 + u * np.array([0.0, 1.0, 3.0])
    dev = (y - np.add.reduceat(y, [0])[0] / 3) / u
    assert dev.tolist() == [-1.0, 0.0, 2.0] and float(np.std(y)) == pytest.approx(np.sqrt(5 / 3) * u)
    model = ModelTreeRegressor(min_samples_leaf=1, min_sd_fraction=fraction, prune=False)
    assert (model.fit(one_feature([0, 1, 2]), y).n_leaves_ > 1) is splits


def test_noise_floor_applies_to_the_sum_of_squares_of_a_right_side() -> None:
    """The mirror of test_noise_floor_is_16_eps_of_the_sums: {d, 0} is the right side of the
    split after 3 rows; its sum of squared deviations d^2/2 = 40 eps T is above the bound (a
    real variance, not rounding), so the split after 2 rows (an exact pair {0, 0} on the left)
    wins, as in exact arithmetic."""
    X, y, _ = _floor_case(40.0)
    X = one_feature([4, 3, 1, 0, 2])  # order r3 r2 r4 r1 r0
    nodes = grow(X, y, 2, 0.0, 2)
    assert (nodes[0].feature, nodes[0].threshold) == (0, 1.5)
    same_grown_tree(nodes, ref_grow(X, y, 2, 0.0, 2))

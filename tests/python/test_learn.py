"""The M5' learner: scikit-learn compatibility, the split search against brute force, exact
recovery of piecewise-linear functions, pruning, folded smoothing, and the C round trip."""

from __future__ import annotations

import numpy as np
import pytest
from sklearn.base import clone
from sklearn.model_selection import cross_val_score
from sklearn.utils.estimator_checks import check_estimator

from subgoal.learn import ModelTreeRegressor, _shim, fit_from_arrays, learning_curve
from subgoal.learn._grow import grow
from subgoal.core.model_format import LEAF
from subgoal.core.tables import ModelTable


def piecewise(rng: np.random.Generator, n: int, noise: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    X = rng.uniform(0.0, 10.0, (n, 3))
    y = np.where(X[:, 0] <= 4.0, 1.0 + 2.0 * X[:, 1], 30.0 - 3.0 * X[:, 1] + 0.5 * X[:, 2])
    return X, y + rng.normal(0.0, noise, n) if noise else y


def test_shim_wls_matches_numpy(rng):
    X = rng.normal(size=(300, 4)) * [1.0, 10.0, 0.1, 5.0] + [0.0, 100.0, -3.0, 0.0]
    y = X @ [1.0, -0.5, 4.0, 0.25] + 3.0 + rng.normal(0, 0.1, 300)
    w = rng.uniform(0.5, 2.0, 300)
    A = np.column_stack([np.ones(300), X]) * np.sqrt(w)[:, None]
    ref = np.linalg.lstsq(A, y * np.sqrt(w), rcond=None)[0]
    np.testing.assert_allclose(_shim.wls(X, y, w, ridge=0.0), ref, rtol=1e-9, atol=1e-9)
    fit = _shim.m5_fit(X, y)
    assert fit.n_params == 5 and fit.coef.shape == (5,)
    with pytest.raises(_shim.ShimError, match="NaN or infinite"):
        _shim.wls(np.array([[1.0], [np.nan]]), np.array([1.0, 2.0]))


@pytest.mark.filterwarnings("ignore::sklearn.exceptions.SkipTestWarning")
def test_sklearn_compatible(rng):
    check_estimator(ModelTreeRegressor())
    model = ModelTreeRegressor(min_samples_leaf=8, smoothing=False)
    assert model.get_params()["min_samples_leaf"] == 8
    model.set_params(min_samples_leaf=5)
    assert clone(model).get_params()["min_samples_leaf"] == 5
    X, y = piecewise(rng, 600, noise=0.1)
    scores = cross_val_score(model, X, y, cv=3, scoring="neg_mean_absolute_error")
    assert scores.shape == (3,) and np.all(-scores < 0.5)


def brute_force_split(X, y, m, order=2.0):
    n, d = X.shape
    best = (-np.inf, None, None)
    imp = y.var() ** (1.0 / order)
    for f in range(d):
        idx = np.argsort(X[:, f], kind="stable")
        xs, ys = X[idx, f], y[idx]
        for k in range(m, n - m + 1):
            if xs[k - 1] == xs[k]:
                continue
            s = imp - (k * ys[:k].var() ** (1 / order) + (n - k) * ys[k:].var() ** (1 / order)) / n
            if s > best[0] + 1e-12 * imp and s > 1e-12 * imp:
                best = (s, f, 0.5 * (xs[k - 1] + xs[k]))
    return best


@pytest.mark.parametrize("m,order", [(1, 2.0), (4, 2.0), (10, 2.0), (4, 5.0)])
def test_split_search_matches_brute_force(rng, m, order):
    """Every split of the level-wise vectorised grower is the best split of its node's rows."""
    X = np.round(rng.uniform(0, 5, (150, 3)), 1)  # ties in feature values
    y = np.sin(X[:, 0]) + X[:, 1] ** 2 * 0.1 + rng.normal(0, 0.05, 150)
    nodes = grow(X, y, m, 0.0, 64, order)
    inner = [nd for nd in nodes if not nd.is_leaf]
    assert len(inner) > 5
    for nd in nodes:
        if nd.is_leaf:
            assert nd.n < 2 * m or brute_force_split(X[nd.rows], y[nd.rows], m, order)[1] is None
            continue
        score, f, t = brute_force_split(X[nd.rows], y[nd.rows], m, order)
        assert (nd.feature, nd.threshold) == (f, pytest.approx(t))
        left, right = nodes[nd.left], nodes[nd.right]
        assert np.all(X[left.rows, f] <= nd.threshold) and np.all(X[right.rows, f] > nd.threshold)
        assert min(left.n, right.n) >= m and left.n + right.n == nd.n
    assert sorted(np.concatenate([nd.rows for nd in nodes if nd.is_leaf])) == list(range(150))


def test_recovers_piecewise_linear_exactly(rng):
    """Noise-free piecewise-linear data: every leaf model is exact, so the tree is exact on the
    training rows and on test rows away from the regime boundary x0 = 4 (between the training
    rows nearest to it a threshold can only be a guess)."""
    def f(X):
        return np.where(X[:, 0] <= 4.0, 1.0 + 2.0 * X[:, 0] + X[:, 1], 30.0 - 3.0 * X[:, 0] + X[:, 1])
    X = rng.uniform(0.0, 10.0, (800, 2))
    model = ModelTreeRegressor(smoothing=False).fit(X, f(X))
    np.testing.assert_allclose(model.predict(X), f(X), atol=1e-6)
    Xt = rng.uniform(0.0, 10.0, (400, 2))
    away = np.abs(Xt[:, 0] - 4.0) > 0.2
    np.testing.assert_allclose(model.predict(Xt[away]), f(Xt[away]), atol=1e-6)
    assert model.n_leaves_ <= 10
    leaf_models = {tuple(np.round(c, 6)) for c in model.tree_.coefficients}
    assert leaf_models == {(1.0, 2.0, 1.0), (30.0, -3.0, 1.0)}


def test_linear_data_prunes_to_one_leaf(rng):
    X = rng.uniform(0, 1, (500, 4))
    y = 2.0 + X @ [1.0, -2.0, 0.5, 0.0] + rng.normal(0, 0.01, 500)
    model = ModelTreeRegressor().fit(X, y)
    assert model.n_leaves_ == 1
    unpruned = ModelTreeRegressor(prune=False).fit(X, y)
    assert unpruned.n_leaves_ > 10


def test_min_samples_leaf_respected(rng):
    X, y = piecewise(rng, 300, noise=0.5)
    for m in (1, 4, 20):
        model = ModelTreeRegressor(min_samples_leaf=m, prune=False).fit(X, y)
        sizes = [nd.n for nd in model.nodes_ if nd.is_leaf]
        assert min(sizes) >= m
        assert sum(sizes) == 300


def test_smoothing_is_folded_exactly(rng):
    """The folded leaf coefficients give the recursive M5 smoothing of the path's models."""
    X, y = piecewise(rng, 600, noise=0.3)
    model = ModelTreeRegressor(smoothing=True, smoothing_constant=15.0).fit(X, y)
    nodes = model.nodes_
    Xt = rng.uniform(0, 10, (200, 3))

    def lin(c, x):
        return c[0] + c[1:] @ x

    for x in Xt:
        i, path = 0, [0]
        while not nodes[i].is_leaf:
            i = nodes[i].left if x[nodes[i].feature] <= nodes[i].threshold else nodes[i].right
            path.append(i)
        p = lin(nodes[path[-1]].coef, x)
        for child, parent in zip(path[::-1], path[-2::-1]):
            p = (nodes[child].n * p + 15.0 * lin(nodes[parent].coef, x)) / (nodes[child].n + 15.0)
        assert model.predict(x[None])[0] == pytest.approx(p, abs=1e-9)


@pytest.mark.parametrize("smoothing", [True, False])
def test_table_round_trip(rng, smoothing):
    X, y = piecewise(rng, 1500, noise=0.3)
    Xt = rng.uniform(-1.0, 11.0, (700, 3))  # partly outside the training box
    model = fit_from_arrays(X, y, ["a", "b", "c"], smoothing=smoothing)
    table = ModelTable(model.to_table(name="goto_pose"))
    assert table.name == "goto_pose" and table.n_leaves == model.n_leaves_
    for rows in (X, Xt):
        np.testing.assert_allclose(table.predict(rows), model.predict(rows), rtol=0, atol=1e-9)
        assert [table.leaf_of(r) for r in rows[:100]] == list(model.apply(rows[:100]))
    clamped = ModelTable(model.to_table(clamp=True))
    assert clamped.has_clamp
    inside = np.clip(Xt, model.box_[:, 0], model.box_[:, 1])
    np.testing.assert_allclose(clamped.predict(Xt), model.predict(inside), rtol=0, atol=1e-9)


def test_learning_curve(rng):
    X, y = piecewise(rng, 1200, noise=0.2)
    Xt, yt = piecewise(rng, 300, noise=0.2)
    curve = learning_curve(X, y, Xt, yt, [100, 1200])
    assert [c["n"] for c in curve] == [100, 1200]
    assert curve[1]["mae"] < curve[0]["mae"]


def test_bad_parameters(rng):
    X, y = piecewise(rng, 50)
    with pytest.raises(ValueError, match="min_samples_leaf"):
        ModelTreeRegressor(min_samples_leaf=0).fit(X, y)
    with pytest.raises(ValueError, match="max_depth"):
        ModelTreeRegressor(max_depth=65).fit(X, y)
    with pytest.raises(ValueError, match="feature names"):
        ModelTreeRegressor().fit(X, y, feature_names=["a"])
    with pytest.raises(ValueError, match="prune_multiplier"):
        ModelTreeRegressor(prune_multiplier=-1.0).fit(X, y)


def test_prune_multiplier_prunes_more(rng):
    """A larger multiplier charges each parameter more: the pruned tree can only shrink, and
    each tree is exactly what the estimate (n + m v) / (n - v) x mean |residual| decides."""
    from subgoal.learn import estimated_error

    X, y = piecewise(rng, 800, noise=0.8)
    leaves = [ModelTreeRegressor(prune_multiplier=m, smoothing=False).fit(X, y).n_leaves_
              for m in (0.0, 1.0, 1.5, 2.0, 4.0)]
    assert leaves == sorted(leaves, reverse=True) and leaves[0] > leaves[-1]
    assert estimated_error(100, 4, 50.0, 2.0) == pytest.approx((100 + 8) / 96 * 0.5)
    assert estimated_error(3, 4, 6.0, 2.0) == pytest.approx(10.0 * 2.0)


def test_depth_is_capped_for_tables(rng):
    X = np.arange(2000, dtype=float)[:, None]
    y = np.exp(X[:, 0] / 100.0)  # keeps splitting one side
    model = ModelTreeRegressor(min_samples_leaf=1, prune=False, min_sd_fraction=0.0,
                               max_depth=64).fit(X, y)
    assert model.depth_ <= 64
    ModelTable(model.to_table())  # the C loader accepts it


def test_save_writes_table_and_sidecar(rng, tmp_path):
    import json

    X, y = piecewise(rng, 300, noise=0.1)
    model = fit_from_arrays(X, y, ["a", "b", "c"])
    model.save(tmp_path / "m.sgmt", name="reach", clamp=True, episodes=300)
    table = ModelTable.load(tmp_path / "m.sgmt")
    assert table.name == "reach" and table.has_clamp
    meta = json.loads((tmp_path / "m.json").read_text())
    assert meta["feature_names"] == ["a", "b", "c"] and meta["episodes"] == 300
    assert meta["params"]["min_samples_leaf"] == 4
    assert sorted(p.name for p in tmp_path.iterdir()) == ["m.json", "m.sgmt"]
    # what rebuilds it: every parameter, the learner's version, the table's sha256
    import hashlib

    from subgoal.learn.provenance import LEARNER_VERSION

    assert meta["params"] == model.get_params() and meta["learner_version"] == LEARNER_VERSION
    assert meta["table_sha256"] == hashlib.sha256((tmp_path / "m.sgmt").read_bytes()).hexdigest()
    again = ModelTreeRegressor(**meta["params"]).fit(X, y, feature_names=["a", "b", "c"])
    assert again.to_table("reach", clamp=True) == (tmp_path / "m.sgmt").read_bytes()

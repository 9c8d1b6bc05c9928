"""M5' model trees (Quinlan 1992, "Learning with continuous classes"; Wang & Witten 1997,
"Inducing model trees for continuous classes"), scikit-learn compatible.

Growing: a node is split on the feature and threshold that maximise the impurity reduction
I(T) - sum_i |T_i|/|T| I(T_i) with I = var^(1/order): order 2 (the default) is Quinlan's
standard-deviation reduction SDR, order 5 what WEKA's M5P implements; at least
`min_samples_leaf` rows on each side; a node is not split if it has fewer than 2 * min_samples_leaf rows or its target's standard
deviation is below `min_sd_fraction` of the whole training set's. The split search is vectorised:
every feature's rows are kept sorted (sorted once at the root, then partitioned stably), and all
candidate thresholds of all features are scored at once from cumulative sums.

Models: every internal node gets a linear model on all features (node_features="all", the
default) or, as in Quinlan's M5, on the features tested in its subtree ("subtree"); a leaf of the
grown tree predicts its mean. The models are fitted by least squares in the Eigen shim and simplified by
greedy attribute elimination under the estimated error (n + v) / (n - v) * mean |residual|.

Pruning: bottom-up, a subtree is replaced by its node's linear model when the model's estimated
error is no larger than the subtree's, (n + m v) / (n - v) * mean |residual of the subtree| with v
the subtree's parameter count (leaf parameters plus one per split) and m = prune_multiplier
(Quinlan's 1, WEKA's 2, 1.5 by default).

Smoothing: a leaf's prediction p is smoothed on the way up with each ancestor's model q,
p' = (n p + k q) / (n + k) (n = training rows below, k = smoothing_constant, 8 by default; M5 and
WEKA use 15, which smooths too much on our data, see docs/learning.md). Each step is a
linear combination of linear models, so it is folded into the leaf's coefficients: the exported
table stays one linear model per leaf, and predict() is exactly what the table computes.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from sklearn.base import BaseEstimator, RegressorMixin
from sklearn.utils.validation import check_is_fitted

try:  # scikit-learn >= 1.6
    from sklearn.utils.validation import validate_data as _validate_data
except ImportError:  # pragma: no cover - older scikit-learn
    def _validate_data(est, *args, **kwargs):  # type: ignore[no-untyped-def]
        return est._validate_data(*args, **kwargs)

from subgoal.core import _native
from subgoal.learn import _shim
from subgoal.learn._grow import TreeNode, grow
from subgoal.core.model_format import LEAF, ModelTree, Node



def estimated_error(n: int, v: int, abs_err_sum: float, multiplier: float = 1.0) -> float:
    """Quinlan's pessimistic error estimate: (n + multiplier v) / (n - v) * mean absolute
    residual (10 * mean when n <= v, as the shim). Quinlan's multiplier is 1, WEKA's 2."""
    factor = (n + multiplier * v) / (n - v) if n > v else 10.0
    return factor * abs_err_sum / max(n, 1)


class ModelTreeRegressor(RegressorMixin, BaseEstimator):
    """M5' model tree (see the module docstring).

    Parameters
    ----------
    min_samples_leaf : rows at least in every leaf of the grown tree (WEKA M5P's -M, default 4).
    smoothing : fold M5 smoothing (Quinlan's k = smoothing_constant) into the leaf models.
    smoothing_constant : k of the smoothing formula. Default 8, chosen on 20 data sets
        and confirmed on held-out ones (docs/learning.md); M5 and WEKA use 15.
    prune : prune by estimated error (otherwise keep the grown tree, constant leaves).
    prune_multiplier : m of the pruning estimate (n + m v) / (n - v) x mean |residual|: 1 is
        Quinlan's, 2 WEKA's (there on the RMSE); 1.5 (default) measured best on our data.
    min_sd_fraction : do not split nodes whose target sd is below this fraction of the global sd.
    max_depth : longest root-to-leaf path in nodes; capped at 64, the limit of .sgmt tables.
    ridge : relative ridge of the least-squares fits (stabilises collinear features).
    impurity_order : splits maximise the reduction of var^(1/impurity_order); 2 (default) is
        Quinlan's standard-deviation reduction, 5 is what WEKA's M5P implementation uses (Y.
        Wang's `Impurity` of order 5; much worse on our piecewise-linear data, see make bench).
    node_features : "all" (default): a node's linear model may use every feature, attribute
        elimination picks among them; "subtree": only features tested in the node's subtree,
        as in Quinlan 1992 and Wang & Witten 1997. "all" measured better on our data.

    Fitted attributes: `nodes_` (list of TreeNode), `n_features_in_`, `feature_names_`,
    `box_` ((n_features, 2) training min/max), `n_leaves_`, `depth_`, `tree_` (a ModelTree,
    the flat table this model predicts with).
    """

    def __init__(self, min_samples_leaf: int = 4, smoothing: bool = True,
                 smoothing_constant: float = 8.0, prune: bool = True,
                 min_sd_fraction: float = 0.05, max_depth: int | None = None,
                 ridge: float = 1e-8, impurity_order: float = 2.0,
                 node_features: str = "all", prune_multiplier: float = 1.5) -> None:
        self.min_samples_leaf = min_samples_leaf
        self.smoothing = smoothing
        self.smoothing_constant = smoothing_constant
        self.prune = prune
        self.min_sd_fraction = min_sd_fraction
        self.max_depth = max_depth
        self.ridge = ridge
        self.impurity_order = impurity_order
        self.node_features = node_features
        self.prune_multiplier = prune_multiplier

    # --- fitting ---------------------------------------------------------------------------
    def fit(self, X: np.ndarray, y: np.ndarray,
            feature_names: list[str] | None = None) -> "ModelTreeRegressor":
        X, y = _validate_data(self, X, y, dtype=np.float64, y_numeric=True)
        X = np.ascontiguousarray(X)
        y = np.ascontiguousarray(y, dtype=np.float64)
        n, d = X.shape
        if self.min_samples_leaf < 1:
            raise ValueError(f"min_samples_leaf must be >= 1, got {self.min_samples_leaf}")
        if self.smoothing_constant < 0:
            raise ValueError(f"smoothing_constant must be >= 0, got {self.smoothing_constant}")
        if not (np.isfinite(self.prune_multiplier) and self.prune_multiplier >= 0):
            raise ValueError(f"prune_multiplier must be >= 0, got {self.prune_multiplier}")
        if not self.impurity_order >= 1.0:
            raise ValueError(f"impurity_order must be >= 1, got {self.impurity_order}")
        if self.node_features not in ("all", "subtree"):
            raise ValueError(f"node_features must be 'all' or 'subtree', got "
                             f"{self.node_features!r}")
        if feature_names is not None and len(feature_names) != d:
            raise ValueError(f"{len(feature_names)} feature names for {d} features")
        limit = int(_native.lib().SG_MODEL_MAX_DEPTH)  # the longest root-to-leaf path, nodes
        max_depth = limit if self.max_depth is None else int(self.max_depth)
        if not 1 <= max_depth <= limit:
            raise ValueError(f"max_depth must be in 1..{limit}, got {self.max_depth}")
        self.n_features_in_ = d
        self.feature_names_ = list(feature_names) if feature_names is not None else \
            [f"x{i}" for i in range(d)]
        self.box_ = np.column_stack([X.min(axis=0), X.max(axis=0)])
        global_sd = float(np.std(y))
        nodes = grow(X, y, int(self.min_samples_leaf), self.min_sd_fraction * global_sd,
                     max_depth, float(self.impurity_order))
        self._fit_models_and_prune(nodes, X, y)
        self.nodes_ = nodes
        self._smooth(nodes)
        self.tree_ = self._flatten(nodes)
        self._compile_predict()
        return self

    def _fit_models_and_prune(self, nodes: list[TreeNode], X: np.ndarray, y: np.ndarray) -> None:
        d = X.shape[1]
        # Differences at rounding level (exact fits) are ties, and ties favour the smaller tree.
        tie = (1e-9 + 100.0 * self.ridge) * float(np.mean(np.abs(y - y.mean())))
        leaves = [nd for nd in nodes if nd.is_leaf]
        inner = [i for i, nd in enumerate(nodes) if not nd.is_leaf]
        # Leaves of the grown tree predict their mean: all at once.
        rows = np.concatenate([nd.rows for nd in leaves])
        sizes = np.array([nd.n for nd in leaves])
        starts = np.concatenate([[0], np.cumsum(sizes)[:-1]])
        means = np.add.reduceat(y[rows], starts) / sizes
        errs = np.add.reduceat(np.abs(y[rows] - np.repeat(means, sizes)), starts)
        for nd, mean, err in zip(leaves, means.tolist(), errs.tolist()):
            nd.coef = np.zeros(d + 1)
            nd.coef[0] = mean
            nd.n_params, nd.abs_err = 1, err
            nd.tested = np.zeros(d, dtype=bool)
        # Features tested below each inner node (children come after their parent).
        for i in reversed(inner):
            nd = nodes[i]
            nd.tested = nodes[nd.left].tested | nodes[nd.right].tested
            nd.tested[nd.feature] = True
        # Every inner node's linear model in one call of the shim.
        allowed = (np.array([nodes[i].tested for i in inner]) if self.node_features == "subtree"
                   else None)
        coef, n_params, abs_err = _shim.m5_fit_nodes(X, y, [nodes[i].rows for i in inner],
                                                     allowed, self.ridge)
        for q, i in enumerate(inner):
            nodes[i].coef = coef[q]
            nodes[i].n_params, nodes[i].abs_err = int(n_params[q]), float(abs_err[q])
        # Pruning, bottom-up.
        pm = float(self.prune_multiplier)
        for nd in nodes:
            nd.sub_err, nd.sub_params = nd.abs_err, nd.n_params
        for i in reversed(inner):
            nd = nodes[i]
            left, right = nodes[nd.left], nodes[nd.right]
            sub_err = left.sub_err + right.sub_err
            sub_params = left.sub_params + right.sub_params + 1
            if self.prune and (estimated_error(nd.n, nd.n_params, nd.abs_err, pm)
                               <= estimated_error(nd.n, sub_params, sub_err, pm) + tie):
                nd.feature, nd.left, nd.right = LEAF, -1, -1  # the subtree goes
            else:
                nd.sub_err, nd.sub_params = sub_err, sub_params

    def _smooth(self, nodes: list[TreeNode]) -> None:
        k = float(self.smoothing_constant)
        for node in self._reachable(nodes):
            if not node.is_leaf:
                continue
            coef = node.coef.copy()
            if self.smoothing and k > 0:
                cur = node
                while cur.parent >= 0:
                    parent = nodes[cur.parent]
                    coef = (cur.n * coef + k * parent.coef) / (cur.n + k)
                    cur = parent
            node.leaf_coef = coef

    @staticmethod
    def _reachable(nodes: list[TreeNode]) -> list[TreeNode]:
        out, stack = [], [0]
        while stack:
            node = nodes[stack.pop()]
            out.append(node)
            if not node.is_leaf:
                stack += [node.right, node.left]
        return out  # preorder

    def _flatten(self, nodes: list[TreeNode]) -> ModelTree:
        flat: list[Node] = []
        rows: list[np.ndarray] = []

        def emit(i: int) -> int:
            node = nodes[i]
            index = len(flat)
            if node.is_leaf:
                flat.append(Node(LEAF, 0.0, len(rows)))
                rows.append(node.leaf_coef)
                return index
            out = Node(node.feature, node.threshold)
            flat.append(out)
            out.left = emit(node.left)
            out.right = emit(node.right)
            return index

        emit(0)
        return ModelTree(self.n_features_in_, flat, np.array(rows), None, "",
                         list(self.feature_names_))

    def _compile_predict(self) -> None:
        t = self.tree_
        self._feat = np.array([nd.feature for nd in t.nodes], dtype=np.int64)
        self._thr = np.array([nd.threshold for nd in t.nodes], dtype=np.float64)
        self._left = np.array([nd.left if nd.feature != LEAF else 0 for nd in t.nodes], np.int64)
        self._right = np.array([nd.right for nd in t.nodes], dtype=np.int64)
        self._leaf_row = np.array([nd.left if nd.feature == LEAF else -1 for nd in t.nodes],
                                  dtype=np.int64)
        self.n_leaves_ = t.n_leaves
        depth = np.ones(len(t.nodes), dtype=np.int64)
        for i, nd in enumerate(t.nodes):
            if nd.feature != LEAF:
                depth[nd.left] = depth[nd.right] = depth[i] + 1
        self.depth_ = int(depth.max())

    # --- prediction ------------------------------------------------------------------------
    def apply(self, X: np.ndarray) -> np.ndarray:
        """Leaf row (0-based, as sg_model_leaf_of) of each input row."""
        check_is_fitted(self, "tree_")
        X = _validate_data(self, X, reset=False, dtype=np.float64)
        at = np.zeros(X.shape[0], dtype=np.int64)
        rows = np.arange(X.shape[0])
        for _ in range(self.depth_):
            f = self._feat[at]
            inner = f >= 0
            if not inner.any():
                break
            go_left = X[rows, np.maximum(f, 0)] <= self._thr[at]
            at = np.where(inner, np.where(go_left, self._left[at], self._right[at]), at)
        return self._leaf_row[at]

    def predict(self, X: np.ndarray) -> np.ndarray:
        check_is_fitted(self, "tree_")
        X = _validate_data(self, X, reset=False, dtype=np.float64)
        leaf = self.apply(X)
        coef = self.tree_.coefficients[leaf]
        return coef[:, 0] + np.einsum("ij,ij->i", coef[:, 1:], X)

    # --- export ----------------------------------------------------------------------------
    def to_model_tree(self, name: str = "", clamp: bool = False,
                      resolution: float = 0.0) -> ModelTree:
        """The model as a ModelTree; with clamp=True the table clamps every feature to the
        training box first (so predictions outside it extrapolate no further than its edge).
        `resolution` (seconds) goes into the table: the smallest difference of predictions
        the model can be trusted to resolve, e.g. its validation MAE (0: unknown)."""
        check_is_fitted(self, "tree_")
        t = self.tree_
        return ModelTree(t.n_features, t.nodes, t.coefficients.copy(),
                         self.box_.copy() if clamp else None, name, list(self.feature_names_),
                         resolution=float(resolution))

    def to_table(self, name: str = "", clamp: bool = False, resolution: float = 0.0) -> bytes:
        """The .sgmt bytes of this model (docs/model-format.md)."""
        return self.to_model_tree(name, clamp, resolution).to_bytes()

    def save(self, path: str | Path, name: str = "", clamp: bool = False,
             resolution: float = 0.0, **meta: object) -> None:
        """Write the table and its sidecar PATH.json (feature names, every parameter, the
        learner's version, the table's sha256, `meta`), each atomically."""
        from subgoal.learn.csvio import FEATURES_KEY, write_model
        from subgoal.learn.provenance import (LEARNER_VERSION, TABLE_DIGEST_KEY, VERSION_KEY,
                                              learner_params, sha256_hex)

        data = self.to_table(name, clamp, resolution)
        info: dict[str, object] = {FEATURES_KEY: list(self.feature_names_), "clamp": clamp,
                                   "learner": "subgoal M5'", VERSION_KEY: LEARNER_VERSION,
                                   "params": learner_params(self),
                                   "leaves": int(self.n_leaves_), "resolution": float(resolution),
                                   TABLE_DIGEST_KEY: sha256_hex(data)}
        info.update(meta)
        write_model(path, data, info)

    def to_text(self) -> str:
        """A readable listing in the style of WEKA's M5P output."""
        check_is_fitted(self, "tree_")
        names = self.feature_names_
        t = self.tree_
        lines: list[str] = []

        def walk(i: int, level: int) -> None:
            nd = t.nodes[i]
            if nd.feature == LEAF:
                lines[-1] += f"LM{nd.left + 1}"
                return
            for side, child, op in (("<=", nd.left, "<="), (">", nd.right, "> ")):
                lines.append("|   " * level + f"{names[nd.feature]} {op} {nd.threshold:.6g} : ")
                walk(child, level + 1)

        if t.nodes[0].feature == LEAF:
            lines.append("")
        walk(0, 0)
        out = ["M5' model tree" + (" (smoothed linear models)" if self.smoothing else ""), ""]
        out += lines + [""]
        for r, c in enumerate(t.coefficients):
            terms = [f"{c[j + 1]:+.6g} * {names[j]}" for j in range(t.n_features) if c[j + 1]]
            out.append(f"LM{r + 1}: y = {c[0]:.6g} " + " ".join(terms))
        out.append(f"\n{t.n_leaves} leaves, depth {self.depth_}")
        return "\n".join(out)


def fit_from_arrays(X: np.ndarray, y: np.ndarray, feature_names: list[str] | None = None,
                    **params: object) -> ModelTreeRegressor:
    """Fit an M5' tree on arrays: the entry point for babbling data and CSV tools."""
    return ModelTreeRegressor(**params).fit(X, y, feature_names=feature_names)  # type: ignore[arg-type]


def mae(model: ModelTreeRegressor, X: np.ndarray, y: np.ndarray) -> float:
    return float(np.mean(np.abs(model.predict(X) - np.asarray(y, dtype=float))))


def learning_curve(X: np.ndarray, y: np.ndarray, X_test: np.ndarray, y_test: np.ndarray,
                   sizes: list[int], **params: object) -> list[dict[str, float]]:
    """Test MAE of models fitted on the first n rows for each n in sizes (rows in their given
    order, e.g. babbling order), with fit time and leaf count."""
    import time

    out = []
    for n in sizes:
        t0 = time.perf_counter()
        model = fit_from_arrays(X[:n], y[:n], **params)
        fit_s = time.perf_counter() - t0
        out.append({"n": float(n), "mae": mae(model, X_test, y_test), "fit_s": fit_s,
                    "leaves": float(model.n_leaves_)})
    return out

"""Growing an M5' tree level by level, with every node of a level handled in one set of numpy
operations (no Python loop over nodes or candidate thresholds).

The rows of all nodes of a level are concatenated into one (features x rows) matrix S of row
indices: segment i holds node i's rows, and row f of the segment lists them sorted by feature f.
Cumulative sums along S give every candidate split of every feature of every node at once; a
split partitions each row of its segment stably, so the children's rows stay sorted without
sorting again."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from subgoal.core.model_format import LEAF


@dataclass
class TreeNode:
    """A node of the fitted tree (before flattening). `coef` is the node's own linear model
    (unsmoothed); for leaves of the final tree `leaf_coef` holds the smoothed one."""
    rows: np.ndarray
    parent: int
    depth: int
    feature: int = LEAF
    threshold: float = 0.0
    left: int = -1
    right: int = -1
    tested: np.ndarray | None = None  # features tested in the grown subtree
    coef: np.ndarray | None = None
    n_params: int = 1
    abs_err: float = 0.0  # sum |residual| of the node's own model
    sub_err: float = 0.0  # sum |residual| of the (pruned) subtree
    sub_params: int = 1
    leaf_coef: np.ndarray | None = None

    @property
    def n(self) -> int:
        return int(self.rows.size)

    @property
    def is_leaf(self) -> bool:
        return self.feature == LEAF


def _segment_starts(sizes: np.ndarray) -> np.ndarray:
    off = np.zeros(sizes.size + 1, dtype=np.int64)
    np.cumsum(sizes, out=off[1:])
    return off


def grow(X: np.ndarray, y: np.ndarray, min_leaf: int, min_sd: float, max_depth: int,
         order: float = 2.0) -> list[TreeNode]:
    """Grow the unpruned tree: split while a node has >= 2 min_leaf rows, its target sd is >=
    min_sd, it is above max_depth, and some split (between distinct feature values, >= min_leaf
    rows each side) reduces the impurity var^(1/order). Ties: lowest feature, then lowest
    threshold. Children always come after their parent in the returned list."""
    n, d = X.shape
    m = int(min_leaf)
    XT = np.ascontiguousarray(X.T)
    S = np.argsort(X, axis=0, kind="stable").T.copy()  # (d, n)
    nodes = [TreeNode(S[0].copy(), -1, 1)]
    ids = np.array([0])  # node id of each segment of the current level
    sizes = np.array([n])
    feat_rows = np.arange(d)[:, None]
    mask = np.zeros(n, dtype=bool)
    p = 1.0 / order
    depth = 1
    while ids.size:
        L = ids.size
        off = _segment_starts(sizes)
        N = int(off[-1])
        seg = np.repeat(np.arange(L), sizes)  # segment of each column
        pos = np.arange(N) - off[:-1][seg]  # position inside the segment
        ys = y[S]  # (d, N)
        mean = np.add.reduceat(ys[0], off[:-1]) / sizes
        ys -= mean[seg]
        c1 = np.cumsum(ys, axis=1)
        c2 = np.cumsum(ys * ys, axis=1)
        end = off[1:] - 1
        # per-segment running sums: subtract what came before the segment
        b1 = np.where(off[:-1] > 0, c1[0, off[:-1] - 1], 0.0)
        b2 = np.where(off[:-1] > 0, c2[0, off[:-1] - 1], 0.0)
        c1 -= b1[seg]
        c2 -= b2[seg]
        # Rounding error of the running sums is up to ~eps * (everything summed before them);
        # variances below that bound are zero (a one-row side), not noise for sqrt to amplify.
        noise = 16.0 * np.finfo(np.float64).eps * (b2[seg] + c2[0, end][seg] + 1e-300)
        t1, t2 = c1[0, end], c2[0, end]
        var_all = np.maximum(t2 / sizes - (t1 / sizes) ** 2, 0.0)
        splittable = (sizes >= 2 * m) & (np.sqrt(var_all) >= min_sd) & (depth < max_depth)
        k = (pos + 1).astype(np.float64)  # rows on the left when splitting after this column
        nr = sizes[seg] - k
        cand = splittable[seg] & (k >= m) & (nr >= m)
        # only between distinct values (the last column of a segment is never a candidate)
        xs = XT[feat_rows, S]
        distinct = np.zeros((d, N), dtype=bool)
        distinct[:, :-1] = xs[:, :-1] < xs[:, 1:]
        with np.errstate(divide="ignore", invalid="ignore"):
            var_l = c2 / k - (c1 / k) ** 2
            var_l = np.where(var_l * k > noise, var_l, 0.0)
            sr, s2r = t1[seg] - c1, t2[seg] - c2
            var_r = s2r / nr - (sr / nr) ** 2
            var_r = np.where(var_r * nr > noise, var_r, 0.0)
            if order == 2.0:
                imp_all, imp_l, imp_r = np.sqrt(var_all), np.sqrt(var_l), np.sqrt(var_r)
            else:
                imp_all, imp_l, imp_r = var_all ** p, var_l ** p, var_r ** p
            score = imp_all[seg] - (k * imp_l + nr * imp_r) / sizes[seg]
        score = np.where(cand & distinct, score, -np.inf)
        best_f = np.maximum.reduceat(score, off[:-1], axis=1)  # (d, L)
        best = best_f.max(axis=0)
        splits = best > 1e-12 * imp_all
        if not splits.any():
            break
        # scores within rounding of the best are ties: lowest feature, then lowest threshold
        floor = best - 1e-12 * imp_all
        f = np.argmax(best_f >= floor, axis=0)
        hit = score[f[seg], np.arange(N)] >= floor[seg]
        j = np.minimum.reduceat(np.where(hit, np.arange(N), N), off[:-1])  # first best column
        # thresholds: midpoint between the last left and the first right value
        sp = np.flatnonzero(splits)
        jj = j[sp]
        lo = xs[f[sp], jj]
        hi = xs[f[sp], jj + 1]
        thr = 0.5 * (lo + hi)
        thr = np.where((lo <= thr) & (thr < hi), thr, lo)  # adjacent doubles
        k_left = jj - off[sp] + 1
        # partition the splitting segments: keep their columns, then move left rows first
        keep = splits[seg]
        S = S[:, keep]
        sizes_s = sizes[sp]
        off_s = _segment_starts(sizes_s)
        Ns = int(off_s[-1])
        seg_s = np.repeat(np.arange(sp.size), sizes_s)
        pos_s = np.arange(Ns) - off_s[:-1][seg_s]
        left_cols = pos_s < k_left[seg_s]
        mask[S[f[sp][seg_s], np.arange(Ns)][left_cols]] = True
        go_left = mask[S]
        mask[:] = False
        cl = np.cumsum(go_left, axis=1)
        base = np.where(off_s[:-1] > 0, cl[0, off_s[:-1] - 1], 0)
        cl -= base[seg_s]
        left_rank = cl - 1
        right_rank = pos_s - cl
        dest = np.where(go_left, off_s[:-1][seg_s] + left_rank,
                        off_s[:-1][seg_s] + k_left[seg_s] + right_rank)
        S_new = np.empty_like(S)
        S_new[feat_rows, dest] = S
        S = S_new
        # bookkeeping: children of each splitting node, in order (left, right) per segment
        new_ids = np.empty(2 * sp.size, dtype=np.int64)
        new_sizes = np.empty(2 * sp.size, dtype=np.int64)
        for q, i in enumerate(sp):
            node = nodes[int(ids[i])]
            node.feature, node.threshold = int(f[i]), float(thr[q])
            a, kl, sz = int(off_s[q]), int(k_left[q]), int(sizes_s[q])
            node.left = len(nodes)
            nodes.append(TreeNode(S[0, a:a + kl].copy(), int(ids[i]), depth + 1))
            node.right = len(nodes)
            nodes.append(TreeNode(S[0, a + kl:a + sz].copy(), int(ids[i]), depth + 1))
            new_ids[2 * q], new_ids[2 * q + 1] = node.left, node.right
            new_sizes[2 * q], new_sizes[2 * q + 1] = kl, sz - kl
        ids, sizes = new_ids, new_sizes
        depth += 1
    return nodes

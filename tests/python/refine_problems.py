"""Random refinement problems of the benchmark and the tests (not part of the package): three
direct5 actions over 10 free parameters in [0, 1] with random model trees."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np
from random_trees import random_tree

from subgoal.core.chain import ActionChain
from subgoal.core.tables import ModelTable

BENCH_BOUND = {1: 0.5, 2: 0.25, 3: 0.75}
BENCH_IDS = [[1, 11, 12, 13, 14], [14, 21, 22, 23, 2], [23, 31, 32, 33, 3]]


def _random_trees(rng: np.random.Generator, n_leaves: tuple[int, int], intercept: float,
                  coef_scale: float) -> list[Any]:
    return [random_tree(rng, 5, int(rng.integers(n_leaves[0], n_leaves[1] + 1)), (0.0, 1.0),
                        name="direct5", clamp=True, coef_scale=coef_scale, intercept=intercept)
            for _ in BENCH_IDS]


def random_problem(rng: np.random.Generator, n_leaves: tuple[int, int] = (16, 32),
                   intercept: float = 5.0, coef_scale: float = 1.0) -> ActionChain:
    """A random refinement problem as in the benchmark: three direct5 actions over 10 free
    parameters in [0, 1] (consecutive actions share one: 4 + 3 + 3 free), each with a random
    model tree of 16..32 leaves (leaf models: intercept + N(0, coef_scale) slopes); the trees'
    clamp ranges are [0, 1]."""
    chain = ActionChain(max_actions=3, max_ids=16)
    for i, v in BENCH_BOUND.items():
        chain.bind(i, v)
    for i in sorted({i for a in BENCH_IDS for i in a} - set(BENCH_BOUND)):
        chain.set_free(i, 0.0, 1.0)
    for k, (a, tree) in enumerate(zip(BENCH_IDS, _random_trees(rng, n_leaves, intercept,
                                                               coef_scale))):
        chain.add("direct5", a, ModelTable(tree.to_bytes(), f"random tree {k + 1}"), f"a{k + 1}")
    return chain


def write_random_problem(rng: np.random.Generator, directory: str | Path, name: str = "problem",
                         **kw: Any) -> Path:
    """The same kind of problem as random_problem, written as a chain file with its model
    tables beside it (for `subgoal refine`). Returns the chain file's path."""
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    trees = _random_trees(rng, kw.get("n_leaves", (16, 32)), kw.get("intercept", 5.0),
                          kw.get("coef_scale", 1.0))
    params: dict[str, Any] = {str(i): {"value": v} for i, v in BENCH_BOUND.items()}
    for i in sorted({i for a in BENCH_IDS for i in a} - set(BENCH_BOUND)):
        params[str(i)] = {"range": [0.0, 1.0]}
    actions = []
    for k, (ids, tree) in enumerate(zip(BENCH_IDS, trees), 1):
        tree.write(directory / f"{name}-a{k}.sgmt")
        actions.append({"type": "direct5", "ids": ids, "model": f"{name}-a{k}.sgmt",
                        "label": f"a{k}"})
    path = directory / f"{name}.json"
    path.write_text(json.dumps({"params": params, "actions": actions}, indent=2) + "\n")
    return path


def relative_gap(value: float, reference: float) -> float:
    return (value - reference) / max(abs(reference), 1e-12) if math.isfinite(value) else math.inf


# --- affine references over ranges across 0 (issue 12) ---------------------------------------

# (lo, hi, angular, scale, offset): a free range across 0 and the affine reference that maps it
# onto the trees' [0, 1]; an angle over the full circle, or a symmetric range shifted by + 0.5
AFFINE_KINDS = ((-math.pi, math.pi, True, 1.0 / (2.0 * math.pi), 0.5),
                (-0.5, 0.5, False, 1.0, 0.5))


def _crossing(scale: float, offset: float, lo: float, hi: float, t: float) -> list[float]:
    """The doubles of [lo, hi] on both sides of where the rounded feature scale * x + offset
    (scale > 0) crosses t: the largest x with feature <= t and the next double, by bisection
    over the ordered bit patterns (the feature is monotone in x), checked on both neighbours."""
    def key(v: float) -> int:
        b = int(np.array(v, dtype=np.float64).view(np.int64))
        return b if b >= 0 else -(b & 0x7FFFFFFFFFFFFFFF)

    def val(k: int) -> float:
        b = k if k >= 0 else (-k) | -0x8000000000000000
        return float(np.array(b, dtype=np.int64).view(np.float64))

    def left(v: float) -> bool:
        return scale * v + offset <= t

    if not left(lo) or left(hi):
        return []
    a, b = key(lo), key(hi)  # left(val(a)), not left(val(b))
    while b - a > 1:
        m = (a + b) // 2
        a, b = (m, b) if left(val(m)) else (a, m)
    c, n = val(a), val(b)
    assert left(c) and not left(n) and math.nextafter(c, math.inf) in (n, 0.0)
    return [c, n]


def affine_problem(rng: np.random.Generator, n_leaves: tuple[int, int] = (16, 32)
                   ) -> tuple[ActionChain, list[Any], dict[int, tuple[float, float, bool, float,
                                                                       float]]]:
    """random_problem's chain with every free id over a range across 0 (an angle in
    [-pi, pi] read as theta / 2pi + 0.5, or [-0.5, 0.5] read as x + 0.5, drawn per id) and
    referenced through that affine map, so the trees' thresholds near 0.5 split near x = 0.
    Returns the chain, its trees and the kind of each free id."""
    trees = _random_trees(rng, n_leaves, 5.0, 1.0)
    free = sorted({i for a in BENCH_IDS for i in a} - set(BENCH_BOUND))
    kinds = {i: AFFINE_KINDS[int(rng.integers(len(AFFINE_KINDS)))] for i in free}
    chain = ActionChain(max_actions=3, max_ids=16)
    for i, v in BENCH_BOUND.items():
        chain.bind(i, v)
    for i in free:
        chain.set_free(i, kinds[i][0], kinds[i][1], angular=kinds[i][2])
    for k, (ids, tree) in enumerate(zip(BENCH_IDS, trees)):
        refs = [i if i in BENCH_BOUND else (i, kinds[i][3], kinds[i][4]) for i in ids]
        chain.add("direct5", refs, ModelTable(tree.to_bytes(), f"affine tree {k + 1}"), f"a{k + 1}")
    return chain, trees, kinds


def affine_optimum(trees: list[Any], kinds: dict[int, tuple[float, float, bool, float, float]]
                   ) -> float:
    """The exact optimum of an affine_problem by enumeration, with numpy's predictor: every
    tree is linear over each cell of its thresholds and clamp bounds, so the minimum lies on
    the grid of each free id's range ends and the doubles on both sides of every crossing
    (_crossing); the chain couples consecutive actions through one id each (14, 23), so the
    grid is enumerated per action for every value of the shared ids."""
    grid: dict[int, list[float]] = {}
    for i, (lo, hi, _, s, o) in kinds.items():
        cand = {lo, hi}
        for ids, tree in zip(BENCH_IDS, trees):
            for f, j in enumerate(ids):
                if j != i:
                    continue
                ts = [n.threshold for n in tree.nodes if n.feature == f]
                ts += list(tree.clamp[f]) if tree.clamp is not None else []
                for t in ts:
                    cand.update(_crossing(s, o, lo, hi, float(t)))
        grid[i] = sorted(cand)

    def action_min(k: int, shared: list[int]) -> np.ndarray:
        """Action k's least cost over its own ids' grid, for every grid value of the shared
        ids (one axis each, in the order given)."""
        ids = BENCH_IDS[k]
        order = shared + [i for i in ids if i not in BENCH_BOUND and i not in shared]
        mesh = np.meshgrid(*[np.array(grid[i]) for i in order], indexing="ij")
        cols = dict(zip(order, mesh))
        X = np.stack([np.full(mesh[0].shape, BENCH_BOUND[i]) if i in BENCH_BOUND else
                      kinds[i][3] * cols[i] + kinds[i][4] for i in ids], axis=-1)
        y = trees[k].predict(X.reshape(-1, len(ids))).reshape(mesh[0].shape)
        return y.reshape(y.shape[:len(shared)] + (-1,)).min(axis=-1)

    total = (action_min(0, [14])[:, None] + action_min(1, [14, 23]) +
             action_min(2, [23])[None, :])
    return float(total.min())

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

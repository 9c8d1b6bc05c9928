"""Subgoal refinement through the Python API and the CLI. The exact mode is checked against a
brute force over the numpy reference predictor (ModelTree.predict), not against the C code."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from subgoal.chain import ActionChain
from subgoal.cli import main
from subgoal.errors import SubgoalError
from subgoal.model_format import random_tree
from subgoal.refine import commit, random_problem, refine, write_random_problem
from subgoal.tables import ModelTable


def small_problem(rng: np.random.Generator):
    """Two direct2 actions over free ids 1, 2, 3 in [0, 1]: cost = T1(x1, x2) + T2(x2, x3)."""
    trees = [random_tree(rng, 2, int(rng.integers(5, 9)), (0.0, 1.0), clamp=True, intercept=4.0)
             for _ in range(2)]
    chain = ActionChain(max_actions=2, max_ids=4)
    for i in (1, 2, 3):
        chain.set_free(i, 0.0, 1.0)
    chain.add("direct2", [1, 2], ModelTable(trees[0].to_bytes()), "a1")
    chain.add("direct2", [2, 3], ModelTable(trees[1].to_bytes()), "a2")
    return chain, trees


def brute_force(trees) -> float:
    """Minimum over the grid of range ends and both sides of every threshold of the variable's
    features: the cost is linear inside each grid box, so the minimum is at a grid point."""
    uses = {0: [(0, 0)], 1: [(0, 1), (1, 0)], 2: [(1, 1)]}  # variable -> (tree, feature)
    grids = []
    for v in range(3):
        cand = {0.0, 1.0}
        for t, f in uses[v]:
            for node in trees[t].nodes:
                if node.feature == f and 0.0 <= node.threshold <= 1.0:
                    cand |= {node.threshold, float(np.nextafter(node.threshold, np.inf))}
        grids.append(sorted(c for c in cand if 0.0 <= c <= 1.0))
    X = np.array(list(itertools.product(*grids)))
    cost = trees[0].predict(X[:, [0, 1]]) + trees[1].predict(X[:, [1, 2]])
    return float(cost.min())


def test_exact_matches_numpy_brute_force() -> None:
    rng = np.random.default_rng(7)
    for _ in range(20):
        chain, trees = small_problem(rng)
        r = chain.refine(mode="exact", budget=20000)
        assert r.certified and r.status == "SG_OK"
        assert r.total == pytest.approx(brute_force(trees), abs=1e-9)
        assert r.lower_bound <= r.total + 1e-12


def test_bounds_determinism_and_defaults() -> None:
    chain = random_problem(np.random.default_rng(3))
    lo, hi = chain.bounds().T
    default_total = chain.cost()[0]
    for mode in ("default", "ga", "exact"):
        a = chain.refine(mode=mode, budget=800, seed=5)
        b = chain.refine(mode=mode, budget=800, seed=5)
        assert np.array_equal(a.x, b.x) and a.evaluations == b.evaluations
        assert np.all(a.x >= lo) and np.all(a.x <= hi)
        assert a.evaluations <= 800
        assert a.total <= default_total
        assert a.total == pytest.approx(chain.cost(a.x)[0], abs=1e-12)
        assert a.per_action.sum() == pytest.approx(a.total, abs=1e-9)
    bb = chain.refine(budget=800, seed=5, black_box=True)
    assert np.all(bb.x >= lo) and np.all(bb.x <= hi) and bb.total <= default_total


def test_ga_improves_on_default() -> None:
    chain = random_problem(np.random.default_rng(11))
    r = chain.refine(mode="ga", budget=2000)
    assert r.total < chain.cost()[0] - 1.0


def test_strategies_and_receding_horizon() -> None:
    chain = random_problem(np.random.default_rng(5))
    d = chain.refine(strategy="default")
    g = chain.refine(strategy="greedy", mode="exact")
    r = chain.refine(strategy="refined", mode="exact")
    h1 = chain.refine(strategy="refined", mode="exact", horizon=1)
    assert d.evaluations == 0 and np.array_equal(d.x, chain.default_x())
    assert g.objectives == 3 and h1.objectives == 3 and r.objectives == 1
    assert r.total <= min(g.total, h1.total, d.total) + 1e-12
    # receding horizon with the plan's own values as "measurements": the optimum of the rest
    # is the rest of the plan, so the predicted totals agree step by step
    plan = r
    x = plan.x
    for c in range(3):
        step = chain.refine(mode="exact", first_action=c, x0=x)
        assert step.total == pytest.approx(plan.per_action[c:].sum(), abs=1e-9)
        x = commit(chain, c, step.x)
    assert chain.n_free == 0 and x.size == 0


def test_errors() -> None:
    chain = random_problem(np.random.default_rng(1))
    with pytest.raises(SubgoalError, match="SG_E_BUDGET"):
        chain.refine(budget=0)
    with pytest.raises(SubgoalError, match="SG_E_INFEASIBLE"):
        chain.refine(lower=np.full(10, 0.6), upper=np.full(10, 0.4))
    with pytest.raises(SubgoalError, match="SG_E_NONFINITE_INPUT"):
        chain.refine(x0=np.full(10, math.nan))
    with pytest.raises(ValueError, match="unknown strategy"):
        chain.refine(strategy="lazy")
    with pytest.raises(ValueError, match="expected 10 values"):
        chain.refine(x0=[0.5])
    r = chain.refine(mode="exact", budget=3)
    assert r.status == "SG_E_NOT_CONVERGED" and not r.certified
    # limits narrow the search
    r = chain.refine(lower=np.full(10, 0.2), upper=np.full(10, 0.3))
    assert np.all(r.x >= 0.2) and np.all(r.x <= 0.3)
    # exact refinement needs direct types
    soccer = ActionChain()
    for i, v in ((1, 0.0), (2, 1.0), (3, 0.0), (4, 0.0), (11, 3.0), (12, 1.0)):
        soccer.bind(i, v)
    soccer.set_free(13, -math.pi, math.pi, angular=True)
    soccer.set_free(14, 0.0, 0.3)
    tree = random_tree(np.random.default_rng(2), 5, 8, (0.0, 3.2), intercept=3.0)
    soccer.add("goto_pose", [1, 2, 3, 4, 11, 12, 13, 14], ModelTable(tree.to_bytes()))
    with pytest.raises(SubgoalError, match="SG_E_STRUCTURE"):
        soccer.refine(mode="exact")
    r = soccer.refine(budget=500)
    assert -math.pi <= r.x[0] <= math.pi and 0.0 <= r.x[1] <= 0.3
    assert r.total <= soccer.cost()[0]


def test_cli_refine(tmp_path, capsys) -> None:
    path = write_random_problem(np.random.default_rng(4), tmp_path)
    out_json = tmp_path / "out.json"
    assert main(["refine", str(path), "--mode", "exact", "--json", str(out_json)]) == 0
    text = capsys.readouterr().out
    for word in ("default", "greedy", "refined", "chosen free values", "certified"):
        assert word in text
    import json
    data = json.loads(out_json.read_text())
    assert data["refined"]["total"] <= data["greedy"]["total"] + 1e-12
    assert data["refined"]["total"] <= data["default"]["total"] + 1e-12
    assert len(data["refined"]["x"]) == 10
    assert main(["refine", str(tmp_path / "missing.json")]) == 1
    assert "error" in capsys.readouterr().err

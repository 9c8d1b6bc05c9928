"""Subgoal refinement through the Python API and the CLI. The exact mode is checked against a
brute force over the numpy reference predictor (ModelTree.predict), not against the C code."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from subgoal.core.chain import ActionChain
from subgoal.cli import main
from subgoal.errors import SubgoalError
from random_trees import random_tree
from refine_problems import random_problem, write_random_problem
from subgoal.core.refine import commit, refine
from subgoal.core.tables import ModelTable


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
        r = refine(chain, mode="exact", budget=20000)
        assert r.certified and r.status == "SG_OK"
        assert r.total == pytest.approx(brute_force(trees), abs=1e-9)
        assert r.lower_bound <= r.total + 1e-12


def test_bounds_determinism_and_defaults() -> None:
    chain = random_problem(np.random.default_rng(3))
    lo, hi = chain.bounds().T
    default_total = chain.cost()[0]
    for mode in ("default", "ga", "exact"):
        a = refine(chain, mode=mode, budget=800, seed=5)
        b = refine(chain, mode=mode, budget=800, seed=5)
        assert np.array_equal(a.x, b.x) and a.evaluations == b.evaluations
        assert np.all(a.x >= lo) and np.all(a.x <= hi)
        assert a.evaluations <= 800
        assert a.total <= default_total
        assert a.total == pytest.approx(chain.cost(a.x)[0], abs=1e-12)
        assert a.per_action.sum() == pytest.approx(a.total, abs=1e-9)
    bb = refine(chain, budget=800, seed=5, black_box=True)
    assert np.all(bb.x >= lo) and np.all(bb.x <= hi) and bb.total <= default_total


def test_ga_improves_on_default() -> None:
    chain = random_problem(np.random.default_rng(11))
    r = refine(chain, mode="ga", budget=2000)
    assert r.total < chain.cost()[0] - 1.0


def test_strategies_and_receding_horizon() -> None:
    chain = random_problem(np.random.default_rng(5))
    d = refine(chain, strategy="default")
    g = refine(chain, strategy="greedy", mode="exact")
    r = refine(chain, strategy="refined", mode="exact")
    h1 = refine(chain, strategy="refined", mode="exact", horizon=1)
    assert d.evaluations == 0 and np.array_equal(d.x, chain.default_x())
    assert g.objectives == 3 and h1.objectives == 3 and r.objectives == 1
    assert r.total <= min(g.total, h1.total, d.total) + 1e-12
    # receding horizon with the plan's own values as "measurements": the optimum of the rest
    # is the rest of the plan, so the predicted totals agree step by step
    plan = r
    x = plan.x
    for c in range(3):
        step = refine(chain, mode="exact", first_action=c, x0=x)
        assert step.total == pytest.approx(plan.per_action[c:].sum(), abs=1e-9)
        x = commit(chain, c, step.x)
    assert chain.n_free == 0 and x.size == 0


def test_errors() -> None:
    chain = random_problem(np.random.default_rng(1))
    with pytest.raises(SubgoalError, match="SG_E_BUDGET"):
        refine(chain, budget=0)
    with pytest.raises(SubgoalError, match="SG_E_INFEASIBLE"):
        refine(chain, lower=np.full(10, 0.6), upper=np.full(10, 0.4))
    with pytest.raises(SubgoalError, match="SG_E_NONFINITE_INPUT"):
        refine(chain, x0=np.full(10, math.nan))
    with pytest.raises(ValueError, match="unknown strategy"):
        refine(chain, strategy="lazy")
    with pytest.raises(ValueError, match="expected 10 values"):
        refine(chain, x0=[0.5])
    r = refine(chain, mode="exact", budget=3)
    assert r.status == "SG_E_NOT_CONVERGED" and not r.certified
    # limits narrow the search
    r = refine(chain, lower=np.full(10, 0.2), upper=np.full(10, 0.3))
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
        refine(soccer, mode="exact")
    r = refine(soccer, budget=500)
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


def test_random_configurations_hold_the_guarantees() -> None:
    """Random budgets, modes, strategies, limits and warm starts: x within the (limited)
    bounds, evaluations within the budget, never worse than the start point, and no method
    below a certified optimum."""
    rng = np.random.default_rng(99)
    for trial in range(40):
        chain = random_problem(rng, n_leaves=(4, 12))
        lower = rng.uniform(0.0, 0.5, 10) if trial % 2 else None
        upper = rng.uniform(0.5, 1.0, 10) if trial % 3 else None
        x0 = rng.uniform(-0.5, 1.5, 10) if trial % 4 == 0 else None
        lo = np.maximum(0.0, lower) if lower is not None else np.zeros(10)
        hi = np.minimum(1.0, upper) if upper is not None else np.ones(10)
        start = np.clip(x0 if x0 is not None else chain.default_x(), lo, hi)
        budget = int(rng.integers(1, 400))
        totals = {}
        for mode in ("default", "ga", "exact"):
            strategy = ("refined", "greedy")[trial % 2]
            r = refine(chain, mode=mode, strategy=strategy, budget=budget, seed=trial,
                             lower=lower, upper=upper, x0=x0)
            assert np.all(r.x >= lo) and np.all(r.x <= hi), (trial, mode)
            assert r.evaluations <= budget
            if strategy == "refined":
                assert r.total <= chain.cost(start)[0] + 1e-12
                totals[mode] = r
        if "exact" in totals and totals["exact"].certified:
            best = totals["exact"].total
            assert all(t.total >= best - 1e-9 * abs(best) for t in totals.values())


def reach_features(P: np.ndarray) -> np.ndarray:
    """numpy reference of the reach feature map (docs/actions.md), rows of 12 parameters."""
    out = []
    for j in range(2):
        d = P[:, 6 + j] - P[:, j]
        s = np.where(d < 0.0, -1.0, 1.0)
        out += [np.abs(d), s * P[:, 2 + j], s * P[:, 8 + j], np.abs(P[:, 4 + j]),
                np.abs(P[:, 10 + j])]
    return np.stack(out, axis=1)


def test_exact_on_reach_chain_matches_brute_force() -> None:
    """Manipulation: three reach actions through four bound way-points; free: the joint
    velocities at the two inner way-points and one cruise speed. Their features are affine in
    the free parameters, so the branch and bound applies and must match a brute force over the
    grid of thresholds (numpy features and numpy trees)."""
    rng = np.random.default_rng(21)
    for trial in range(6):
        chain = ActionChain(max_actions=3, max_ids=64)
        q = rng.uniform(-1.5, 1.5, (4, 2))
        for k in range(4):
            chain.bind(10 * k + 1, q[k, 0])
            chain.bind(10 * k + 2, q[k, 1])
            for j in (3, 4):
                if k in (0, 3):
                    chain.bind(10 * k + j, 0.0)
                else:
                    chain.set_free(10 * k + j, -1.0, 1.0)
        for k in range(3):
            chain.bind(100 + 2 * k, 1.0)
            chain.bind(101 + 2 * k, 1.2)
        chain.set_free(102, 0.5, 2.0)  # action 2's cruise speed of joint 1
        chain.bind(200, 2.0)
        chain.bind(201, 3.0)
        trees = []
        for k in range(3):
            tree = random_tree(rng, 10, int(rng.integers(8, 17)), (-1.0, 2.0), intercept=4.0,
                               coef_scale=0.5)
            trees.append(tree)
            ids = [10 * k + 1, 10 * k + 2, 10 * k + 3, 10 * k + 4, 100 + 2 * k, 101 + 2 * k,
                   10 * (k + 1) + 1, 10 * (k + 1) + 2, 10 * (k + 1) + 3, 10 * (k + 1) + 4,
                   200, 201]
            chain.add("reach", ids, ModelTable(tree.to_bytes()), f"r{k + 1}")
        r = refine(chain, mode="exact", budget=200_000, max_depth=1024)
        assert r.certified and r.status == "SG_OK"
        # the grid: range ends and both sides of every threshold of the features that read
        # each variable, mapped back to the variable (feature = sign * x)
        free = chain.free_ids  # 13, 14, 23, 24, 102
        feature_of = {2: 1, 3: 6, 8: 2, 9: 7, 4: 3, 5: 8, 10: 4, 11: 9}  # param col -> feature
        cands: dict[int, set[float]] = {i: set(chain.free_info(chain.free_index(i))[1:3])
                                        for i in free}
        for k, tree in enumerate(trees):
            p0 = chain.action_params(k, chain.default_x())
            for col, (i, _, _) in enumerate(chain.actions[k].refs):
                if i not in free:
                    continue
                f = feature_of[col]
                joint = 0 if col in (2, 8, 4, 10) else 1
                sign = -1.0 if (p0[6 + joint] - p0[joint] < 0 and col in (2, 3, 8, 9)) else 1.0
                for node in tree.nodes:
                    if node.feature == f:
                        v = sign * node.threshold
                        cands[i] |= {v, float(np.nextafter(v, np.inf)),
                                     float(np.nextafter(v, -np.inf))}
        grids = []
        for i in free:
            _, lo, hi, _ = chain.free_info(chain.free_index(i))
            grids.append(sorted(c for c in cands[i] if lo <= c <= hi))
        assert np.prod([len(g) for g in grids]) < 2_000_000
        X = np.array(list(itertools.product(*grids)))
        total = np.zeros(len(X))
        for k, tree in enumerate(trees):
            P = np.stack([chain.action_params(k, X[0])] * len(X))
            for col, name in enumerate(chain.actions[k].type.param_names):
                i = chain.actions[k].refs[col][0]
                if i in free:
                    P[:, col] = X[:, free.index(i)]
            total += tree.predict(reach_features(P))
        assert r.total == pytest.approx(float(total.min()), abs=1e-9), trial
        assert refine(chain, budget=4000).certified  # DEFAULT uses the branch and bound too
        assert not refine(chain, budget=4000, black_box=True).certified


# --- the acceptance rule (issue 15: no chasing noise) ----------------------------------------

def _rule_problem(rng: np.random.Generator, resolution: float) -> ActionChain:
    """random_problem's shape (three direct5 actions, 10 free in [0, 1]) with tables of the
    given resolution (format version 2)."""
    from refine_problems import BENCH_BOUND, BENCH_IDS
    chain = ActionChain(max_actions=3, max_ids=16)
    for i, v in BENCH_BOUND.items():
        chain.bind(i, v)
    for i in sorted({i for a in BENCH_IDS for i in a} - set(BENCH_BOUND)):
        chain.set_free(i, 0.0, 1.0)
    for k, ids in enumerate(BENCH_IDS):
        tree = random_tree(rng, 5, int(rng.integers(8, 17)), (0.0, 1.0), clamp=True,
                           intercept=5.0, resolution=resolution)
        chain.add("direct5", ids, ModelTable(tree.to_bytes()), f"a{k + 1}")
    return chain


def test_acceptance_rule_matches_its_definition() -> None:
    """The rule replayed in Python from the certified optimum x* (the same with and without
    the rule: the branch and bound finishes far inside the budget): each variable away from its
    start value, in decision-vector order, goes back when the point then costs at most
    f* + thr; then the whole start point when it does. The C result equals the replay bit for
    bit, costs at most f* + thr and never more than the start."""
    from subgoal.core.refine import defaults
    assert defaults().accept_fraction == 0.1
    rng = np.random.default_rng(15)
    moved = reverted = whole = 0
    for trial in range(60):
        frac = (0.1, 0.3, 1.0)[trial % 3]
        chain = _rule_problem(rng, float(rng.uniform(0.2, 2.0)))
        thr = frac * sum(a.model.resolution for a in chain.actions)
        opt = refine(chain, mode="exact", accept_fraction=0.0)
        r = refine(chain, mode="exact", accept_fraction=frac)
        assert opt.certified and r.certified and opt.reverted == 0
        s, fb = chain.default_x(), opt.total
        x = opt.x.copy()
        for k in range(chain.n_free):
            if x[k] != s[k]:
                t = x.copy()
                t[k] = s[k]
                if chain.cost(t)[0] - fb <= thr:
                    x = t
        if np.any(x != s) and chain.cost(s)[0] - fb <= thr:
            x, whole = s.copy(), whole + 1
        assert np.array_equal(r.x, x), trial
        assert r.total == chain.cost(x)[0] <= fb + thr and r.total <= chain.cost(s)[0]
        assert r.reverted == int(np.sum(x != opt.x))
        assert r.lower_bound <= fb
        moved += int(np.any(opt.x != s))
        reverted += int(r.reverted > 0)
    # the rule bites, but not always (the whole start point taken after no single revert: the
    # C test test_rule_whole_start)
    assert moved == 60 and 10 <= reverted < 60 and whole < reverted


def _arm_goal_index(chain: ActionChain, action: int) -> list[int]:
    """Decision-vector indices of a goto_pose_arm action's arm goal posture (q1g, q2g)."""
    a = chain.actions[action]
    names = a.type.param_names
    return [chain.free_index(a.refs[names.index(n)][0]) for n in ("q1g", "q2g")]


def test_kitchen_greedy_keeps_the_arm_still_and_refined_still_moves_it() -> None:
    """The committed kitchen models (format version 2, resolution = validation MAE): the drive
    model is nearly flat in the arm's goal posture, so the old rule (accept_fraction 0) had
    greedy stretch the arm while driving for a gain far below the model's resolution; with the
    rule greedy keeps the default's HOLD (the start posture). Refined still moves it, because
    the grip after the drive gains more than the threshold."""
    from subgoal.run.scenarios import build, load_models

    models = load_models("kitchen")
    assert all(m.resolution > 0 for m in models.values())
    sc = build("kitchen1", 0, 0, models)
    chain = sc.chain
    drives = [k for k, a in enumerate(chain.actions) if a.type.name == "goto_pose_arm"]
    arm = _arm_goal_index(chain, drives[0])
    start = chain.default_x()
    thr_drive = 0.1 * models["goto_pose_arm"].resolution
    old = refine(chain, strategy="greedy", accept_fraction=0.0)
    new = refine(chain, strategy="greedy")
    # the old rule stretched the arm for less than the resolution: putting the arm goal back
    # costs the drive less than the threshold
    assert np.max(np.abs(old.x[arm] - start[arm])) > 0.5
    back = old.x.copy()
    back[arm] = start[arm]
    gain = chain.cost_range(drives[0], 1, back) - chain.cost_range(drives[0], 1, old.x)
    assert abs(gain) < thr_drive
    for d in drives:  # with the rule: the default's HOLD, exactly
        idx = _arm_goal_index(chain, d)
        assert np.array_equal(new.x[idx], start[idx])
    assert new.reverted > 0 and new.total < old.total  # greedy is no longer slower for it
    # refined (window: the whole rest) still moves the arm while driving, for a gain above its
    # threshold (0.1 x the summed resolutions of the four models)
    ref = refine(chain, strategy="refined")
    thr = 0.1 * sum(a.model.resolution for a in chain.actions)
    assert np.max(np.abs(ref.x[arm] - start[arm])) > 0.5
    back = ref.x.copy()
    back[arm] = start[arm]
    assert chain.cost(back)[0] - ref.total > thr
    assert ref.total < new.total

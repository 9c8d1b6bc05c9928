"""Import of WEKA M5P models: tables made from the text WEKA 3.8.7 printed reproduce the
predictions WEKA printed (fixtures made by tests/fixtures/weka/make_fixtures.sh)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from subgoal.learn.csvio import read_csv
from subgoal.learn.weka import WekaFormatError, parse_m5p
from subgoal.core.tables import ModelTable

FIX = Path(__file__).resolve().parents[1] / "fixtures" / "weka"


def weka_predictions(path: Path) -> np.ndarray:
    lines = path.read_text().splitlines()
    start = next(i for i, ln in enumerate(lines) if ln.startswith("inst#,actual,predicted"))
    rows = [ln.split(",") for ln in lines[start + 1:] if ln.strip()]
    assert [int(r[0]) for r in rows] == list(range(1, len(rows) + 1))
    return np.array([float(r[2]) for r in rows])


@pytest.mark.parametrize("name,variant", [("synthetic", ""), ("goto_pose_like", ""),
                                          ("synthetic", "U"), ("synthetic", "R")])
def test_imported_table_reproduces_weka(name, variant):
    """Default options, -U (unsmoothed) and -R (regression tree, constant leaves)."""
    train = read_csv(FIX / f"{name}_train.csv")
    test = read_csv(FIX / f"{name}_test.csv")
    stem = f"{name}_{variant}" if variant else name
    model = parse_m5p((FIX / f"{stem}_m5p.txt").read_text(), name, train.names)
    assert model.target == train.names[-1] and model.feature_names == train.names[:-1]
    assert model.smoothed == (variant != "U") and model.pruned
    table = ModelTable(model.tree.to_bytes())
    X, y = test.data[:, :-1], test.data[:, -1]
    ours, weka = table.predict(X), weka_predictions(FIX / f"{stem}_weka_pred.csv")
    assert len(weka) == len(X)
    # WEKA prints thresholds to 3 decimals: rows that close to a threshold may take the other
    # branch in WEKA (which compares against the unrounded float). Leave them out, count them.
    near = np.zeros(len(X), dtype=bool)
    for node in model.tree.nodes:
        if node.feature >= 0:
            near |= np.abs(X[:, node.feature] - node.threshold) <= 5e-4 + 1e-6
    assert near.mean() < 0.05
    # Coefficients are printed to 4 decimals (each off by <= 5e-5), predictions to 9.
    tol = 5e-5 * (1.0 + np.abs(X).sum(axis=1)) + 1e-9
    diff = np.abs(ours - weka)
    assert np.all(diff[~near] <= tol[~near]), f"worst excess {np.max(diff[~near] - tol[~near])}"
    if variant == "R":
        assert np.all(model.tree.coefficients[:, 1:] == 0.0)
    if variant in ("", "U"):
        results = json.loads((FIX / "weka_results.json").read_text())["datasets"][name]
        assert results["rules"] == model.tree.n_leaves
        key = "test_mae" if not variant else "test_mae_unsmoothed"
        assert np.mean(np.abs(weka - y)) == pytest.approx(results[key], abs=1e-6)


def test_single_leaf_and_run_information():
    text = """=== Run information ===

Scheme:       weka.classifiers.trees.M5P -M 4.0
Relation:     r
Instances:    10
Attributes:   3
              a
              b
              t
Test mode:    evaluate on training data

M5 pruned model tree:
(using smoothed linear models)
LM1 (10/12.5%)

LM num: 1
t = 
\t2.5 * b 
\t- 1.25

Number of Rules : 1
"""
    model = parse_m5p(text, "one.txt")
    assert model.feature_names == ["a", "b"] and model.target == "t"
    table = ModelTable(model.tree.to_bytes())
    assert table.predict(np.array([7.0, 2.0])) == pytest.approx(3.75)


@pytest.mark.parametrize("mutate,message", [
    (lambda t: t.replace("M5 pruned model tree:", "J48 pruned tree"), "not WEKA M5P output"),
    (lambda t: t.replace("LM num: 1\n", "LM num: 999\n", 1), "LM1 is used in the tree but not"),
    (lambda t: t.replace("LM num: 2\n", "LM num: 7\n", 1), r"m.txt:\d+: LM7 defined twice"),
    (lambda t: t.replace("|   x1 >  5.1 :", "|   x1 >  5.2 :", 1), r":\d+: expected 'x1 > 5.1"),
    (lambda t: t.replace("* x2", "* zz", 1), "LM1 uses attribute 'zz'"),
    (lambda t: t.replace("+ 0.9988 * x2", "+ O.9988 * x2", 1), r":\d+: expected a term"),
    (lambda t: t[:t.index("LM num: 1")], "no 'LM num:' leaf models"),
])
def test_bad_weka_text(mutate, message):
    text = (FIX / "synthetic_m5p.txt").read_text()
    with pytest.raises(WekaFormatError, match=message):
        parse_m5p(mutate(text), "m.txt", ["x0", "x1", "x2", "x3", "x4", "y"])


def test_feature_order_required():
    with pytest.raises(WekaFormatError, match="does not list the attributes"):
        parse_m5p((FIX / "synthetic_m5p.txt").read_text(), "m.txt")

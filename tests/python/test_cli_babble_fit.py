"""`subgoal babble` then `subgoal fit-tree` on its file, as a user runs them (issue 16): the
features picked by --features patterns, the text column ignored with a note, failed episodes
dropped and counted, the sidecar MODEL.json that `predict` reads; checked against the CSV read
independently with the csv module and the learner fitted directly on those rows."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np
import pytest

from subgoal.cli import main
from subgoal.core.catalogue import action_type
from subgoal.core.tables import ModelTable
from subgoal.learn import ModelTreeRegressor
from subgoal.learn.csvio import read_csv


@pytest.fixture(scope="module")
def babbled(tmp_path_factory) -> Path:
    """60 reach episodes of seed 0: three of them fail (joint limits), the rest succeed."""
    out = tmp_path_factory.mktemp("babble") / "reach.csv"
    assert main(["babble", "--world", "arm2", "--action", "reach", "--episodes", "60",
                 "--workers", "1", "--quiet", "--out", str(out)]) == 0
    return out


def rows_of(path: Path) -> tuple[list[str], list[list[str]]]:
    with open(path, newline="") as f:
        r = list(csv.reader(f))
    return r[0], r[1:]


def test_babble_file_goes_straight_into_fit_tree(babbled: Path, tmp_path: Path, capsys) -> None:
    header, rows = rows_of(babbled)
    failed = [r for r in rows if r[header.index("failure")] != "none"]
    kept = [r for r in rows if r[header.index("failure")] == "none"]
    assert 0 < len(failed) < len(rows)  # the case this test is about
    capsys.readouterr()
    out = tmp_path / "reach.sgmt"
    assert main(["fit-tree", "--train", str(babbled), "--features", "f_*", "--target",
                 "duration", "--min-leaf", "2", "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert (f"note: {babbled}: dropped {len(failed)} failed episode(s) ('failure' is not "
            f"'none'; --keep-failed keeps them)") in text
    features = [f"f_{n}" for n in action_type("reach").feature_names]
    assert f"{len(features)} features ({', '.join(features)})" in text
    meta = json.loads((tmp_path / "reach.json").read_text())
    assert meta["feature_names"] == features and meta["target"] == "duration"
    assert meta["rows"] == len(kept) and meta["dropped_failed"] == len(failed)
    # the same learner fitted directly on the rows and columns picked by hand
    X = np.array([[float(r[header.index(f)]) for f in features] for r in kept])
    y = np.array([float(r[header.index("duration")]) for r in kept])
    direct = ModelTreeRegressor(min_samples_leaf=2).fit(X, y, feature_names=features)
    table = ModelTable.load(out)
    np.testing.assert_allclose(table.predict(X), direct.predict(X), rtol=0, atol=1e-9)
    # predict reads the sidecar and takes the features by name from the babble file itself
    pred = tmp_path / "pred.csv"
    assert main(["predict", "--model", str(out), "--input", str(babbled), "--out",
                 str(pred)]) == 0
    note = capsys.readouterr().out
    assert "column(s) k, q1, q2" in note and "failure are not features" in note
    all_X = np.array([[float(r[header.index(f)]) for f in features] for r in rows])
    np.testing.assert_array_equal(read_csv(pred).data[:, 0], table.predict(all_X))


def test_without_features_text_columns_are_ignored_with_a_note(babbled: Path, tmp_path: Path,
                                                               capsys) -> None:
    header, rows = rows_of(babbled)
    capsys.readouterr()
    out = tmp_path / "all.sgmt"
    assert main(["fit-tree", "--train", str(babbled), "--target", "duration", "--keep-failed",
                 "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert (f"note: {babbled}: column(s) failure are not numbers and not features: ignored "
            f"(--features picks the columns)") in text
    assert "dropped" not in text  # --keep-failed
    meta = json.loads((tmp_path / "all.json").read_text())
    assert meta["feature_names"] == [h for h in header if h not in ("duration", "failure")]
    assert meta["rows"] == len(rows) and meta["dropped_failed"] == 0


def test_feature_patterns_that_match_nothing_or_the_target(babbled: Path, tmp_path: Path,
                                                           capsys) -> None:
    header, _ = rows_of(babbled)
    out = str(tmp_path / "m.sgmt")
    assert main(["fit-tree", "--train", str(babbled), "--features", "g_*", "--target",
                 "duration", "--out", out]) == 1
    assert capsys.readouterr().err == (f"subgoal fit-tree: error: --features: 'g_*' matches no "
                                       f"column of {babbled} (columns: {', '.join(header)})\n")
    assert main(["fit-tree", "--train", str(babbled), "--features", "f_*,duration",
                 "--target", "duration", "--out", out]) == 1
    assert capsys.readouterr().err == ("subgoal fit-tree: error: --features: the target "
                                       "'duration' cannot be a feature\n")
    assert main(["fit-tree", "--train", str(babbled), "--features", "f_dist1,failure",
                 "--target", "duration", "--out", out]) == 1
    col = header.index("failure") + 1  # a chosen text column is an error naming its first cell
    assert capsys.readouterr().err == (f"subgoal fit-tree: error: {babbled}:2: column {col} "
                                       f"'failure': 'none' is not a number\n")
    assert list(tmp_path.iterdir()) == []


def test_a_committed_model_predicts_a_csv_with_its_target(tmp_path: Path, capsys) -> None:
    """models/<world>-<action>.json is the sidecar predict reads (one convention): a CSV with
    the feature columns by name plus the target column is accepted."""
    from subgoal.paths import models_dir

    model = models_dir() / "soccer-goto_pose.sgmt"
    names = list(action_type("goto_pose").feature_names)
    data = tmp_path / "in.csv"
    data.write_text(",".join(["duration"] + names[::-1]) + "\n"
                    + "7.5," + ",".join(str(0.1 * (k + 1)) for k in range(len(names))) + "\n")
    out = tmp_path / "p.csv"
    assert main(["predict", "--model", str(model), "--input", str(data), "--out", str(out)]) == 0
    x = np.array([[0.1 * (len(names) - k) for k in range(len(names))]])
    np.testing.assert_array_equal(read_csv(out).data[:, 0], ModelTable.load(model).predict(x))

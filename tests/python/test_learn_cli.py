"""subgoal fit-tree / predict / import-weka on files, including every bad-input error."""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

import numpy as np
import pytest

from subgoal.cli import main
from subgoal.learn.csvio import read_csv
from subgoal.learn.provenance import LEARNER_VERSION
from subgoal.core.tables import ModelTable

FIX = Path(__file__).resolve().parents[1] / "fixtures" / "weka"


def write(path: Path, text: str) -> Path:
    path.write_text(text)
    return path


def test_fit_and_predict(tmp_path, capsys):
    out = tmp_path / "m.sgmt"
    assert main(["fit-tree", "--train", str(FIX / "synthetic_train.csv"), "--target", "y",
                 "--out", str(out), "--name", "goto_pose"]) == 0
    assert "5 features (x0, x1, x2, x3, x4)" in capsys.readouterr().out
    meta = json.loads((tmp_path / "m.json").read_text())
    assert meta["feature_names"] == ["x0", "x1", "x2", "x3", "x4"] and meta["target"] == "y"
    assert ModelTable.load(out).name == "goto_pose"
    # Columns matched by name: shuffle them; the target column is ignored.
    test = read_csv(FIX / "synthetic_test.csv")
    order = [5, 3, 0, 4, 1, 2]
    shuffled = tmp_path / "t.csv"
    shuffled.write_text(",".join(test.names[k] for k in order) + "\n" + "".join(
        ",".join(repr(float(v)) for v in row[order]) + "\n" for row in test.data))
    pred_path = tmp_path / "p.csv"
    assert main(["predict", "--model", str(out), "--input", str(shuffled), "--out",
                 str(pred_path)]) == 0
    pred = read_csv(pred_path)
    assert pred.names == ["pred"] and len(pred.data) == 1000
    expect = ModelTable.load(out).predict(test.data[:, :5])
    np.testing.assert_array_equal(pred.data[:, 0], expect)
    # The test MAE against independent references on the same split: the noise floor (the MAE
    # of the generating function itself, tests/fixtures/weka/make_data.py: noise sd 0.3) and
    # WEKA 3.8.7's M5P with its default options (weka_results.json: 0.375). The learner must
    # leave at most 3/4 of WEKA's excess over the floor (it leaves about 2/3): a learner much
    # worse than M5P (no pruning, smoothing with k = 15, leaves of 30 rows) fails here.
    X = test.data[:, :5]
    truth = np.where(X[:, 0] < 5.0, 2.0 * X[:, 1] + X[:, 2], 20.0 - 3.0 * X[:, 1] + 0.5 * X[:, 3])
    truth = truth + np.where(X[:, 4] > 7.0, 4.0, 0.0)
    floor = np.mean(np.abs(truth - test.data[:, 5]))
    weka = json.loads((FIX / "weka_results.json").read_text())["datasets"]["synthetic"]["test_mae"]
    mae = np.mean(np.abs(expect - test.data[:, 5]))
    assert 0.2 < floor < mae <= floor + 0.75 * (weka - floor), (floor, mae, weka)


def test_options(tmp_path, capsys):
    out = tmp_path / "m.sgmt"
    assert main(["fit-tree", "--train", str(FIX / "goto_pose_like_train.csv"), "--target",
                 "duration", "--out", str(out), "--min-leaf", "30", "--no-smoothing",
                 "--clamp", "--test", str(FIX / "goto_pose_like_test.csv"), "--text",
                 "--plot", str(tmp_path / "fit.png")]) == 0
    assert (tmp_path / "fit.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    text = capsys.readouterr().out
    mae = float(text.split("test MAE ")[1].split()[0])
    assert 0.05 < mae < 0.2 and "LM1: y = " in text
    t = ModelTable.load(out)
    assert t.has_clamp and t.n_features == 5
    meta = json.loads((tmp_path / "m.json").read_text())
    assert meta["params"]["smoothing"] is False and meta["params"]["min_samples_leaf"] == 30


def test_smoothing_and_pruning_options(tmp_path, capsys):
    """--smoothing-constant and --prune-multiplier reach the learner: the table equals the
    Python model fitted with the same parameters, and they are recorded in the sidecar."""
    from subgoal.learn import ModelTreeRegressor

    train = read_csv(FIX / "goto_pose_like_train.csv")
    out = tmp_path / "m.sgmt"
    assert main(["fit-tree", "--train", str(FIX / "goto_pose_like_train.csv"), "--target",
                 "duration", "--out", str(out), "--smoothing-constant", "15",
                 "--prune-multiplier", "2"]) == 0
    model = ModelTreeRegressor(smoothing_constant=15.0, prune_multiplier=2.0).fit(
        train.data[:, :5], train.data[:, 5])
    assert out.read_bytes() == model.to_table()
    default = ModelTreeRegressor().fit(train.data[:, :5], train.data[:, 5])
    assert out.read_bytes() != default.to_table()
    meta = json.loads((tmp_path / "m.json").read_text())
    assert meta["params"]["smoothing_constant"] == 15.0
    assert meta["params"]["prune_multiplier"] == 2.0
    # the sidecar rebuilds the table: every parameter, the learner's version, the digests of
    # the fit's input (independently: hashlib over the file's numbers) and of the table
    assert set(meta["params"]) == set(ModelTreeRegressor().get_params())
    assert meta["learner_version"] == LEARNER_VERSION
    rebuilt = ModelTreeRegressor(**meta["params"]).fit(train.data[:, :5], train.data[:, 5])
    assert rebuilt.to_table() == out.read_bytes()
    assert meta["table_sha256"] == hashlib.sha256(out.read_bytes()).hexdigest()
    X = np.ascontiguousarray(train.data[:, :5], dtype="<f8")
    y = np.ascontiguousarray(train.data[:, 5], dtype="<f8")
    expect = hashlib.sha256(f"{X.shape[0]}x5\n".encode() + X.tobytes() + y.tobytes())
    assert meta["fit_sha256"] == expect.hexdigest()
    bad = tmp_path / "bad.sgmt"
    assert main(["fit-tree", "--train", str(FIX / "goto_pose_like_train.csv"), "--target",
                 "duration", "--out", str(bad), "--prune-multiplier", "-1"]) != 0
    assert "--prune-multiplier must be a number >= 0" in capsys.readouterr().err
    assert not bad.exists()


@pytest.mark.parametrize("content,target,message", [
    ("a,b,y\n1,2,3\n4,x,5\n", "y", r"bad.csv:3: column 2 'b': 'x' is not a number"),
    ("a,b,y\n1,2,3\n4,,5\n", "y", r"bad.csv:3: column 2 'b': empty cell"),
    ("a,b,y\n1,2,3\n4,nan,5\n", "y", r"bad.csv:3: column 2 'b': 'nan' is not a finite number"),
    ("a,b,y\n1,2,3\n4,5\n", "y", r"bad.csv:3: 2 cells, expected 3"),
    ("a,b,y\n1,2,3\n", "z", r"bad.csv: unknown column 'z' \(columns: a, b, y\)"),
    ("a,a,y\n1,2,3\n", "y", r"bad.csv:1: column name 'a' appears twice"),
    ("1,2,3\n4,5,6\n", "y", r"bad.csv:1: the first line must name the columns"),
    ("", "y", r"bad.csv: empty file"),
    ("a,b,y\n" + "1,2,3\n" * 20, "y", r"bad.csv: column 'y': the target is constant"),
    ("a,b,y\n" + "".join(f"{i},{i},{i}\n" for i in range(7)), "y",
     r"bad.csv: 7 data rows; a split needs at least 8"),
    ("y\n" + "".join(f"{i}\n" for i in range(20)), "y", r"no feature columns"),
])
def test_fit_tree_bad_input(tmp_path, capsys, content, target, message):
    bad = write(tmp_path / "bad.csv", content)
    out = tmp_path / "m.sgmt"
    assert main(["fit-tree", "--train", str(bad), "--target", target, "--out", str(out)]) == 1
    err = capsys.readouterr().err
    assert err.startswith("subgoal fit-tree: error: ")
    import re
    assert re.search(message, err), err
    assert list(tmp_path.iterdir()) == [bad]  # nothing written, no temporary left


def test_predict_bad_input(tmp_path, capsys):
    out = tmp_path / "m.sgmt"
    assert main(["fit-tree", "--train", str(FIX / "synthetic_train.csv"), "--target", "y",
                 "--out", str(out)]) == 0
    capsys.readouterr()
    bad = write(tmp_path / "in.csv", "x0,x1,x2,x3\n1,2,3,4\n")
    pred = tmp_path / "p.csv"
    assert main(["predict", "--model", str(out), "--input", str(bad), "--out", str(pred)]) == 1
    assert "missing feature column(s) 'x4'" in capsys.readouterr().err
    assert not pred.exists()
    # A column that is not a feature (the target, or babble's text columns) is ignored with a
    # note; the features are read by name.
    bad = write(tmp_path / "in.csv", "x0,x1,x2,x3,x4,w\n1,2,3,4,5,six\n")
    assert main(["predict", "--model", str(out), "--input", str(bad), "--out", str(pred)]) == 0
    assert f"note: {bad}: column(s) w are not features of {out}: ignored" in \
        capsys.readouterr().out
    assert read_csv(pred).data[:, 0].tolist() == \
        ModelTable.load(out).predict(np.array([[1.0, 2, 3, 4, 5]])).tolist()
    pred.unlink()
    # Without the sidecar the columns are taken in file order and must match in number.
    (tmp_path / "m.json").unlink()
    assert main(["predict", "--model", str(out), "--input", str(bad), "--out", str(pred)]) == 1
    assert "6 columns, but" in capsys.readouterr().err
    corrupt = write(tmp_path / "c.sgmt", "SGMT" + "x" * 100)
    assert main(["predict", "--model", str(corrupt), "--input", str(bad), "--out", str(pred)]) == 1
    assert "SG_E_MODEL" in capsys.readouterr().err and not pred.exists()


def test_resolution_option(tmp_path, capsys):
    """--resolution S goes into the table (format version 2) and its sidecar; without it the
    table says 0 (not known); a negative or non-finite value is refused before writing."""
    out = tmp_path / "m.sgmt"
    base = ["fit-tree", "--train", str(FIX / "synthetic_train.csv"), "--target", "y", "--out"]
    assert main(base + [str(out), "--resolution", "0.125"]) == 0
    assert ModelTable.load(out).resolution == 0.125
    assert json.loads((tmp_path / "m.json").read_text())["resolution"] == 0.125
    plain = tmp_path / "p.sgmt"
    assert main(base + [str(plain)]) == 0
    assert ModelTable.load(plain).resolution == 0.0
    assert out.read_bytes()[:4] == b"SGMT" and out.read_bytes()[64:72] != plain.read_bytes()[64:72]
    assert out.read_bytes()[72:] == plain.read_bytes()[72:]  # the same tree
    capsys.readouterr()
    for bad in ("-1", "nan", "inf"):
        assert main(base + [str(tmp_path / "b.sgmt"), "--resolution", bad]) == 1
        assert "--resolution must be a finite number of seconds >= 0" in capsys.readouterr().err
        assert not (tmp_path / "b.sgmt").exists()
    w = tmp_path / "w.sgmt"
    assert main(["import-weka", str(FIX / "goto_pose_like_m5p.txt"), "--out", str(w), "--data",
                 str(FIX / "goto_pose_like_train.csv"), "--resolution", "0.25"]) == 0
    assert ModelTable.load(w).resolution == 0.25


def test_import_weka(tmp_path, capsys):
    out = tmp_path / "w.sgmt"
    m5p = FIX / "goto_pose_like_m5p.txt"
    assert main(["import-weka", str(m5p), "--out", str(out), "--data",
                 str(FIX / "goto_pose_like_train.csv"), "--name", "goto_pose"]) == 0
    assert "target 'duration'" in capsys.readouterr().out
    assert ModelTable.load(out).n_features == 5
    assert main(["import-weka", str(m5p), "--out", str(tmp_path / "x.sgmt"), "--features",
                 "dist,angle_to_goal,goal_heading_rel,v"]) == 1
    assert "'vg'" in capsys.readouterr().err and not (tmp_path / "x.sgmt").exists()
    notm5p = write(tmp_path / "j48.txt", "J48 pruned tree\n------\n")
    assert main(["import-weka", str(notm5p), "--out", str(tmp_path / "x.sgmt"),
                 "--features", "a"]) == 1
    assert "j48.txt: not WEKA M5P output" in capsys.readouterr().err

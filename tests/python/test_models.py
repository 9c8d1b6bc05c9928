"""Babbling files, learning in rounds, the committed models and Table I (issue 5). Tiny budgets:
arm2 reach and soccer goto_pose episodes take milliseconds."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from subgoal.learn.action_models import LearnConfig, learn, read_sidecar
from subgoal.learn.specs import MODEL_SPECS
from subgoal.core.catalogue import action_type
from subgoal.cli import main
from subgoal.learn import ModelTreeRegressor
from subgoal.core.model_format import ModelTree
from subgoal.paths import models_dir
from subgoal.sim.babble import (BabbleFileError, babble, babble_to_csv, random_params,
                                read_babble_csv)
from subgoal.core.tables import ModelTable


def test_babble_resume_gives_the_uninterrupted_file(tmp_path):
    whole, parts = tmp_path / "whole.csv", tmp_path / "parts.csv"
    babble_to_csv(whole, "arm2", "reach", 30, seed=4, processes=1, progress=False)
    babble_to_csv(parts, "arm2", "reach", 11, seed=4, processes=1, progress=False)
    with open(parts, "a") as f:  # a crash in the middle of writing row 11
        f.write("11,0.25,-0.1")
    assert babble_to_csv(parts, "arm2", "reach", 30, seed=4, processes=2, progress=False) == 19
    assert parts.read_bytes() == whole.read_bytes()
    assert babble_to_csv(parts, "arm2", "reach", 30, seed=4, progress=False) == 0  # complete
    assert babble_to_csv(parts, "arm2", "reach", 20, seed=4, progress=False) == 0
    data = read_babble_csv(whole)
    assert list(data.k) == list(range(30))
    # rows equal the in-memory babbling of the same seed
    rows = babble("arm2", "reach", 30, seed=4)
    assert np.array_equal(data.params, np.array([r.params for r in rows]))
    assert np.array_equal(data.duration, np.array([r.duration for r in rows]))


def test_babble_cli_interrupt_by_row_count(tmp_path, capsys):
    out = tmp_path / "b.csv"
    args = ["babble", "--world", "soccer", "--action", "goto_pose", "--seed", "2", "--out",
            str(out), "--quiet", "--workers", "1"]
    assert main(args + ["--episodes", "6"]) == 0
    assert main(args + ["--episodes", "10"]) == 0
    assert "10 episodes (4 new)" in capsys.readouterr().out
    ref = tmp_path / "r.csv"
    assert main(args[:-3] + ["--out", str(ref), "--episodes", "10", "--quiet"]) == 0
    assert out.read_bytes() == ref.read_bytes()


@pytest.mark.parametrize("world,action", [("soccer", "goto_pose"), ("soccer", "dribble_ball"),
                                          ("kitchen", "goto_pose_arm"), ("kitchen", "grip"),
                                          ("kitchen", "put"), ("arm2", "reach")])
def test_rows_carry_the_c_features(tmp_path, world, action):
    path = tmp_path / "b.csv"
    babble_to_csv(path, world, action, 4, seed=1, progress=False)
    data = read_babble_csv(path)
    t = action_type(action)
    assert data.feature_names == list(t.feature_names)
    assert np.array_equal(data.features, t.features(data.params))  # repr round trip is exact
    assert all(f == "none" for f, ok in zip(data.failure, data.success) if ok)
    assert np.all(data.duration > 0)


def test_parameters_stay_in_the_operating_range():
    rng = np.random.default_rng(3)
    for _ in range(300):
        p = random_params("soccer", "goto_pose", rng)
        assert 0 <= p[7] <= 0.3 and 0 <= p[3] <= 0.5 and math.hypot(p[4] - p[0], p[5] - p[1]) >= 1
        p = random_params("soccer", "dribble_ball", rng)
        assert 0 <= p[3] <= 0.3 and 0 <= p[7] <= 0.3
        assert abs(action_type("dribble_ball").features(np.array(p))[2]) <= math.pi / 2 + 1e-12
        p = random_params("kitchen", "grip", rng)  # world frame, before table 0's -x edge (1.6)
        assert 0.4 <= 1.6 - p[0] <= 0.8 + 1e-12 and p[1] == 0.0 and p[2] == 0.0
        assert 0.08 <= p[3] - 1.6 <= 0.35 + 1e-12 and abs(p[4]) <= 0.3
        assert -1.5 <= p[5] <= 1.5 and -2.6 <= p[6] <= 0
        p = random_params("kitchen", "goto_pose_arm", rng)
        assert all(-1.5 <= q <= 1.5 for q in (p[8], p[10]))
        assert all(-2.6 <= q <= 0 for q in (p[9], p[11]))
        p = random_params("arm2", "reach", rng)
        assert abs(p[2]) <= p[4] and abs(p[8]) <= p[4] and abs(p[9]) <= p[5]


@pytest.mark.parametrize("action", ["grip", "put"])
def test_grip_put_sampler_draws_the_table_frame_numbers_of_version_3(action):
    """The world-frame grip/put sampler draws d, cx, cy, q1, q2 as version 3 did, in that order,
    and maps them onto table 0 with the simulator's old operations: the same episodes."""
    from subgoal.sim import World

    t = World.default_state("kitchen").tables[0]
    for seed in range(50):
        rng, old = np.random.default_rng(seed), np.random.default_rng(seed)
        p = random_params("kitchen", action, rng)
        u = old.uniform
        d, cx, cy, q1, q2 = u(0.40, 0.80), u(0.08, 0.35), u(-0.30, 0.30), u(-1.5, 1.5), u(-2.6, 0.0)
        assert p == [t.x - 0.5 * t.sx - d, t.y, 0.0, t.x - 0.5 * t.sx + cx, t.y + cy, q1, q2]
        assert rng.uniform() == old.uniform()  # nothing more drawn


def test_babble_bad_input(tmp_path):
    with pytest.raises(ValueError, match="no babbling for 'reach' in the soccer world"):
        babble_to_csv(tmp_path / "x.csv", "soccer", "reach", 3, progress=False)
    assert not (tmp_path / "x.csv").exists()
    path = tmp_path / "b.csv"
    babble_to_csv(path, "arm2", "reach", 3, seed=1, progress=False)
    with pytest.raises(BabbleFileError, match="differs in seed"):
        babble_to_csv(path, "arm2", "reach", 5, seed=2, progress=False)
    lines = path.read_text().splitlines(keepends=True)
    path.write_text(lines[0] + lines[2] + lines[1])
    with pytest.raises(BabbleFileError, match=r"b.csv:2: expected episode 0"):
        babble_to_csv(path, "arm2", "reach", 5, seed=1, progress=False)
    (tmp_path / "plain.csv").write_text("a,b\n1,2\n")
    with pytest.raises(BabbleFileError, match="no plain.csv.json"):
        babble_to_csv(tmp_path / "plain.csv", "arm2", "reach", 5, progress=False)
    with pytest.raises(ValueError, match="--workers"):
        babble_to_csv(tmp_path / "w.csv", "arm2", "reach", 5, processes=0, progress=False)
    assert main(["babble", "--world", "arm2", "--action", "grip", "--episodes", "2",
                 "--out", str(tmp_path / "g.csv"), "--quiet"]) == 1


TINY = LearnConfig(first_round=40, growth=2.0, min_rounds=1, max_rounds=2, n_val=20, workers=1)


def test_learn_tiny_budget_gives_a_valid_table(tmp_path):
    res = learn("arm2", "reach", 7, TINY, tmp_path / "models", tmp_path / "data",
                tmp_path / "plots", progress=False, log=lambda s: None)
    model_path = tmp_path / "models" / "arm2-reach.sgmt"
    table = ModelTable.load(model_path)
    assert table.name == "reach" and table.n_features == 10 and table.has_clamp
    side = read_sidecar(tmp_path / "models" / "arm2-reach.json")
    assert side["n_train"] == res.n_train in (40, 80) and side["n_test"] == round(res.n_train / 3)
    assert side["seed"] == 7 and side["test_mae"] == pytest.approx(res.test_mae)
    assert (tmp_path / "plots" / "arm2-reach.png").stat().st_size > 1000
    # the committed model is the fit on training + validation episodes: refit it and compare
    # the C evaluation of the written table with model.predict
    train = read_babble_csv(tmp_path / "data" / "arm2-reach" / "train.csv").head(res.n_train)
    val = read_babble_csv(tmp_path / "data" / "arm2-reach" / "val.csv")
    X = np.vstack([train.features[train.success], val.features[val.success]])
    y = np.concatenate([train.duration[train.success], val.duration[val.success]])
    params = {k: v for k, v in side["learner"].items() if k != "class"}
    model = ModelTreeRegressor(**params).fit(X, y)
    # its resolution is the validation MAE, exactly as the sidecar has it (issue 15)
    assert table.resolution == side["val_mae"] == pytest.approx(res.val_mae, rel=1e-9)
    assert table.resolution > 0
    assert table.data == model.to_table(name="reach", clamp=True, resolution=side["val_mae"])
    assert np.allclose(table.predict(X), model.predict(X), rtol=0, atol=1e-9)
    box = ModelTree.from_bytes(table.data).clamp
    assert np.array_equal(box, np.column_stack([X.min(axis=0), X.max(axis=0)]))
    # determinism: relearning with 2 workers gives the same bytes
    learn("arm2", "reach", 7, LearnConfig(**{**TINY.__dict__, "workers": 2}),
          tmp_path / "m2", tmp_path / "d2", None, progress=False, log=lambda s: None)
    assert (tmp_path / "m2" / "arm2-reach.sgmt").read_bytes() == model_path.read_bytes()
    assert (tmp_path / "m2" / "arm2-reach.json").read_text() == \
        (tmp_path / "models" / "arm2-reach.json").read_text()


def test_learn_bad_input(tmp_path):
    with pytest.raises(ValueError, match="min_rounds"):
        learn("arm2", "reach", 1, LearnConfig(min_rounds=3, max_rounds=2), tmp_path, tmp_path,
              None, progress=False)
    assert main(["learn", "--world", "arm2", "--action", "reach", "--out",
                 str(tmp_path / "x.sgmt")]) == 1
    with pytest.raises(ValueError, match="not JSON"):
        (tmp_path / "bad.json").write_text("{")
        read_sidecar(tmp_path / "bad.json")


def test_table1_structure_on_a_tiny_run(tmp_path, capsys):
    out = tmp_path / "report"
    args = ["reproduce", "table1", "--models", str(tmp_path / "m"), "--data",
            str(tmp_path / "d"), "--out-dir", str(out), "--only", "arm2-reach,soccer-goto_pose",
            "--first-round", "30", "--min-rounds", "1", "--max-rounds", "1", "--val", "15",
            "--workers", "1", "--quiet"]
    assert main(args) == 0
    doc = json.loads((out / "table1.json").read_text())
    rows = doc["rows"]
    assert [r["model"] for r in rows] == ["soccer/goto_pose", "arm2/reach"]
    for r in rows:
        assert r["n"] == 30 and r["n_test"] == 10 and r["paper_mae"] > 0
        assert r["test_mae"] > 0 and r["met"] == (r["test_mae"] <= r["paper_mae"])
        assert re_hmm(r["duration"])
    md = (out / "table1.md").read_text()
    assert "| PowerCube | reach (`arm2/reach`) | 30 |" in md
    # reusing the models just learned refits the same numbers from the same data
    assert main(args[:args.index("--first-round")] + ["--quiet"]) == 0
    again = json.loads((out / "table1.json").read_text())["rows"]
    assert [r["test_mae"] for r in again] == [r["test_mae"] for r in rows]
    assert all("reused" in r["source"] and "DIFFERENT" not in r["source"] for r in again)
    assert all("learned" in r["source"] and "DIFFERENT" not in r["source"] for r in rows)
    assert main(args[:args.index("--only")] + ["--only", "soccer-reach"]) == 1
    assert "unknown model(s) soccer-reach" in capsys.readouterr().err


def re_hmm(s: str) -> bool:
    h, m = s.split(":")
    return h.isdigit() and len(m) == 2 and m.isdigit()


def test_committed_models_are_valid():
    for spec in MODEL_SPECS:
        path = models_dir() / f"{spec.key}.sgmt"
        if not path.exists():
            pytest.fail(f"{path} missing: run `make models`")
        t = ModelTable.load(path)
        assert t.name == spec.action and t.has_clamp
        assert t.n_features == action_type(spec.action).n_features
        side = read_sidecar(models_dir() / f"{spec.key}.json")
        assert side["seed"] == spec.seed and side["n_train"] >= 250
        # format version 2: the resolution is the sidecar's validation MAE (issue 15)
        assert t.resolution == side["val_mae"] > 0 and side["table_bytes"] == len(t.data)
        # every leaf has a slope: refinement needs the durations to depend on the parameters
        slopes = ModelTree.from_bytes(t.data).coefficients[:, 1:]
        assert np.all(np.any(slopes != 0, axis=1)), f"{path}: constant leaves"


# Runs the babble CLI with a real SIGINT, sent to itself after a fixed number of rows: iter_babble
# is wrapped so that right after babble_to_csv has written and flushed the chunks holding the
# first INTERRUPT_AFTER episodes, the process signals itself. With 2 worker processes still
# babbling later chunks, the interrupt arrives at the same row on every machine (before, the
# test interrupted on a timer and skipped whenever 2 cores had finished first).
_INTERRUPTED_BABBLE = """
import os, signal, sys
import subgoal.sim.babble as babble
from subgoal.cli import main

limit = int(os.environ["INTERRUPT_AFTER"])
real = babble.iter_babble


def interrupted(*args, **kw):
    done = 0
    for part in real(*args, **kw):
        yield part                      # the caller writes and flushes it before asking again
        done += len(part)
        if done >= limit:
            os.kill(os.getpid(), signal.SIGINT)


babble.iter_babble = interrupted
sys.exit(main(sys.argv[1:]))
"""


def test_babble_sigint_keeps_finished_rows_and_resumes(tmp_path):
    import os
    import subprocess
    import sys

    out, ref = tmp_path / "i.csv", tmp_path / "ref.csv"
    n, after = 160, 40          # 5 chunks of 8 episodes, then the interrupt
    cmd = [sys.executable, "-c", _INTERRUPTED_BABBLE, "babble", "--world", "arm2", "--action",
           "reach", "--episodes", str(n), "--seed", "5", "--workers", "2", "--quiet", "--out",
           str(out)]
    proc = subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, timeout=120,
                          env={**os.environ, "INTERRUPT_AFTER": str(after)})
    err = proc.stderr.decode()
    assert proc.returncode == 130 and "babble: interrupted" in err, err
    kept = out.read_text()
    assert kept.endswith("\n") and kept.count("\n") - 1 == after   # header + the finished rows
    assert [int(line.split(",")[0]) for line in kept.splitlines()[1:]] == list(range(after))
    # resuming appends the rest; the file is the uninterrupted run's, byte for byte
    assert babble_to_csv(out, "arm2", "reach", n, seed=5, processes=1, progress=False) == n - after
    babble_to_csv(ref, "arm2", "reach", n, seed=5, processes=2, progress=False)
    assert out.read_bytes() == ref.read_bytes()
    assert out.read_text().startswith(kept)

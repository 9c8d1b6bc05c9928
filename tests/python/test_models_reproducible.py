"""The committed models can be rebuilt from what their sidecars record (issue 13).

Every committed table: its bytes hash to the sidecar's `table_sha256`, its sidecar records the
learner's complete parameter set (sklearn's get_params of ModelTreeRegressor, so a parameter
added to the learner cannot be left out again), the current learner version and the hash chain.
The cheapest model is rebuilt from babbling data regenerated from its recorded seeds: data
digests, fit digest and table bytes must all be the recorded ones. The learner's version is held
to its output by a fingerprint of fits on fixed data."""

from __future__ import annotations

import hashlib
import json
import re
import time
from pathlib import Path

import numpy as np
import pytest

from subgoal.core.catalogue import action_type
from subgoal.core.tables import ModelTable
from subgoal.learn import ModelTreeRegressor
from subgoal.learn.action_models import LearnConfig, learn, read_sidecar, table_resolution
from subgoal.learn.provenance import LEARNER_VERSION, csv_digest, fit_digest
from subgoal.learn.rebuild import rebuild_check
from subgoal.learn.specs import MODEL_LEARNER, MODEL_SPECS, learner_candidates
from subgoal.paths import models_dir
from subgoal.sim.babble import read_babble_csv

LEARNER_KEYS = set(ModelTreeRegressor().get_params())
HEX64 = re.compile(r"[0-9a-f]{64}")
KEYS = [s.key for s in MODEL_SPECS]

#: the cheapest committed model to rebuild from regenerated data (arm2 reach: its episodes
#: are the fastest to simulate; babbling its 9000 episodes and the fit take 11-16 s on 2 workers)
CHEAPEST = "arm2-reach"


def _sidecar(key: str) -> dict:
    return read_sidecar(models_dir() / f"{key}.json")


@pytest.mark.parametrize("key", KEYS)
def test_committed_table_is_what_its_sidecar_records(key):
    side = _sidecar(key)
    data = (models_dir() / f"{key}.sgmt").read_bytes()
    assert hashlib.sha256(data).hexdigest() == side["table_sha256"], \
        f"models/{key}.sgmt does not hash to its sidecar's table_sha256"
    assert side["table_bytes"] == len(data)
    assert side["learner_version"] == LEARNER_VERSION, \
        f"models/{key}: learner version {side['learner_version']}, the learner is " \
        f"{LEARNER_VERSION}: run `make models`"
    # every learner parameter, exactly the learner's set: no missing and no unknown key
    params = {k: v for k, v in side["learner"].items() if k != "class"}
    assert set(params) == LEARNER_KEYS
    # the winner is the last round's best candidate, and every candidate is complete
    cands = side["config"]["candidates"]
    assert all(set(c) == LEARNER_KEYS for c in cands)
    assert params == cands[side["rounds"][-1]["best"]]
    assert cands == [dict(c) for c in learner_candidates(side["world"], side["action"])], \
        f"models/{key}: learned with other settings than `make models` uses"
    # the feature layout is the catalogue's, the resolution the table's and the validation MAE
    assert side["feature_names"] == list(action_type(side["action"]).feature_names)
    table = ModelTable(data)
    assert table.resolution == side["resolution"] == table_resolution(side["val_mae"])
    assert table.has_clamp and side["clamp"] is True
    assert set(side["data_sha256"]) == {"train", "val", "test"}
    assert all(HEX64.fullmatch(h) for h in [*side["data_sha256"].values(), side["fit_sha256"]])
    assert (side["val_seed"], side["test_seed"]) == (side["seed"] + 1, side["seed"] + 2)


def test_make_models_settings_name_every_learner_parameter():
    assert set(MODEL_LEARNER) == LEARNER_KEYS
    for spec in MODEL_SPECS:
        assert set(spec.learner) <= LEARNER_KEYS, spec.key
        for c in learner_candidates(spec.world, spec.action):
            assert set(c) == LEARNER_KEYS
            ModelTreeRegressor(**c)  # valid settings
    # pinned, not the learner's defaults: the defaults differ (k = 8, m = 1.5)
    assert MODEL_LEARNER != ModelTreeRegressor().get_params()


def test_cheapest_model_rebuilds_from_regenerated_data(tmp_path):
    t0 = time.perf_counter()
    check = rebuild_check(CHEAPEST, models_dir(), tmp_path, workers=2)
    assert check.identical, "\n".join(check.differences)
    assert time.perf_counter() - t0 < 120  # the CI budget of this check
    # the data digests independently: hashlib over the header and the first n lines
    side = _sidecar(CHEAPEST)
    lines = (tmp_path / CHEAPEST / "train.csv").read_bytes().splitlines(keepends=True)
    assert hashlib.sha256(b"".join(lines[:side["n_train"] + 1])).hexdigest() == \
        side["data_sha256"]["train"]


def test_rebuild_check_names_what_differs(tmp_path):
    """A sidecar whose chain does not hold is reported link by link."""
    mdir = tmp_path / "m"
    mdir.mkdir()
    cfg = LearnConfig(first_round=30, min_rounds=1, max_rounds=1, n_val=15, workers=1)
    learn("arm2", "reach", 5, cfg, mdir, tmp_path / "d", None, progress=False,
          log=lambda s: None)
    assert rebuild_check("arm2-reach", mdir, tmp_path / "d2", workers=1).identical
    side_path = mdir / "arm2-reach.json"
    good = json.loads(side_path.read_text())
    bad = {**good, "learner": {**good["learner"], "ridge": 0.5}}
    side_path.write_text(json.dumps(bad))
    diff = rebuild_check("arm2-reach", mdir, tmp_path / "d2", workers=1).differences
    assert len(diff) == 2 and "differs from the recorded sha256" in diff[0]
    assert "not the refitted table" in diff[1]
    side_path.write_text(json.dumps({**good, "seed": 6, "val_seed": 7}))
    diff = rebuild_check("arm2-reach", mdir, tmp_path / "d3", workers=1).differences
    assert any("regenerated train data" in d for d in diff)
    assert any("fit's input differs" in d for d in diff)
    side_path.write_text(json.dumps({**good, "learner_version": "old"}))
    diff = rebuild_check("arm2-reach", mdir, tmp_path / "d2", workers=1).differences
    assert diff == [f"{side_path}: learned by learner version old, this is {LEARNER_VERSION} "
                    f"(run `make models`)"]
    side_path.write_text(json.dumps({k: v for k, v in good.items() if k != "fit_sha256"}))
    diff = rebuild_check("arm2-reach", mdir, tmp_path / "d2", workers=1).differences
    assert diff == [f"{side_path}: no 'fit_sha256' recorded (run `make models`)"]


def test_learn_records_the_chain(tmp_path):
    """subgoal learn's sidecar: digests of the data files' rows it used (checked against
    hashlib over the lines), of the fit input (the rows read back) and of the table."""
    cfg = LearnConfig(first_round=30, min_rounds=1, max_rounds=2, n_val=15, workers=1)
    learn("arm2", "reach", 9, cfg, tmp_path / "m", tmp_path / "d", None, progress=False,
          log=lambda s: None)
    side = read_sidecar(tmp_path / "m" / "arm2-reach.json")
    data = tmp_path / "d" / "arm2-reach"
    for name, n in (("train", side["n_train"]), ("val", side["n_val"]),
                    ("test", side["n_test"])):
        lines = (data / f"{name}.csv").read_bytes().splitlines(keepends=True)
        assert hashlib.sha256(b"".join(lines[:n + 1])).hexdigest() == side["data_sha256"][name]
    train = read_babble_csv(data / "train.csv").head(side["n_train"])
    val = read_babble_csv(data / "val.csv")
    ok, okv = train.success, val.success
    X = np.vstack([train.features[ok], val.features[okv]])
    y = np.concatenate([train.duration[ok], val.duration[okv]])
    assert side["fit_sha256"] == fit_digest(X, y)
    table = (tmp_path / "m" / "arm2-reach.sgmt").read_bytes()
    assert side["table_sha256"] == hashlib.sha256(table).hexdigest()
    assert side["learner_version"] == LEARNER_VERSION and side["clamp"] is True
    assert set(side["config"]["candidates"][0]) == LEARNER_KEYS


def test_csv_digest_covers_exactly_the_head(tmp_path):
    p = tmp_path / "a.csv"
    p.write_bytes(b"h\n1\n2\n3\n")
    assert csv_digest(p, 2) == hashlib.sha256(b"h\n1\n2\n").hexdigest()
    assert csv_digest(p, 0) == hashlib.sha256(b"h\n").hexdigest()
    assert csv_digest(p, 3) == hashlib.sha256(b"h\n1\n2\n3\n").hexdigest()
    with pytest.raises(ValueError, match="a.csv: 3 data lines, 4 needed"):
        csv_digest(p, 4)
    (tmp_path / "e.csv").write_bytes(b"")
    with pytest.raises(ValueError, match="0 data lines, 0 needed"):
        csv_digest(tmp_path / "e.csv", 0)


def test_fit_digest_is_bit_exact():
    X = np.arange(6.0).reshape(3, 2)
    y = np.array([0.5, 1.5, 2.5])
    ref = hashlib.sha256(b"3x2\n" + X.astype("<f8").tobytes() + y.astype("<f8").tobytes())
    assert fit_digest(X, y) == ref.hexdigest()
    assert fit_digest(np.asfortranarray(X), y) == ref.hexdigest()  # layout does not matter
    y2 = y.copy()
    y2[1] = np.nextafter(y2[1], 2.0)
    assert fit_digest(X, y2) != ref.hexdigest()  # one ulp does
    assert fit_digest(X.reshape(2, 3), y[:2]) != ref.hexdigest()  # nor the shape
    with pytest.raises(ValueError, match="fit_digest"):
        fit_digest(X, y[:2])


#: sha256 of the tables the learner writes for FINGERPRINT_SETTINGS on fixed data, per learner
#: version. When this test fails, the learner's output changed: bump LEARNER_VERSION in
#: harness/subgoal/learn/provenance.py, add its fingerprint here and run `make models` (the
#: committed sidecars then record the new version).
FINGERPRINTS = {
    "m5prime-1": "98565aa1e0946b8bbcf6064d2e5f1762f9b731426d6f9f5f5b01f50a75bc7fed",
}
FINGERPRINT_SETTINGS = [
    {}, MODEL_LEARNER, {**MODEL_LEARNER, "impurity_order": 5.0},
    {"node_features": "subtree"}, {"smoothing": False}, {"prune": False},
    {"min_samples_leaf": 10, "max_depth": 3, "ridge": 1e-3, "prune_multiplier": 2.0},
]


def _fingerprint() -> str:
    rng = np.random.default_rng(20261216)
    X = rng.uniform(-1.0, 1.0, size=(600, 4))
    y = np.where(X[:, 0] > 0.2, 2.0 * X[:, 1] + 1.0, -X[:, 2]) + 0.5 * np.abs(X[:, 3]) \
        + rng.uniform(-0.05, 0.05, size=600)
    h = hashlib.sha256()
    for p in FINGERPRINT_SETTINGS:
        h.update(ModelTreeRegressor(**p).fit(X, y).to_table(name="fp", clamp=True))
    return h.hexdigest()


def test_learner_version_names_its_output():
    assert LEARNER_VERSION in FINGERPRINTS, \
        f"no fingerprint for learner version {LEARNER_VERSION}: add {_fingerprint()!r}"
    assert _fingerprint() == FINGERPRINTS[LEARNER_VERSION], \
        "the learner's output changed: bump LEARNER_VERSION (subgoal/learn/provenance.py), " \
        "record the new fingerprint here and run `make models`"

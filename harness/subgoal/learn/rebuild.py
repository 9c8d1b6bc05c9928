"""Rebuilding a committed model from what its sidecar records (issue 13), link by link of the
hash chain of subgoal.learn.provenance: the babble files regenerated from the recorded seeds
and sizes must have the recorded digests, the arrays fitted the recorded fit digest, and the
learner with the recorded parameters (and version) the recorded table, byte for byte.

This is the cheap check: one fit with the recorded winning parameters, no rounds. `make models`
(subgoal.learn.action_models.learn) reruns the rounds as well; tests/bench/bench_models.py
compares what it writes with the committed files."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from subgoal.learn.action_models import (LearnConfig, data_files, ensure_data, fit,
                                         read_sidecar, table_resolution, xy)
from subgoal.learn.provenance import (LEARNER_VERSION, TABLE_DIGEST_KEY, VERSION_KEY,
                                      csv_digest, fit_digest, sha256_hex)


@dataclass
class RebuildCheck:
    key: str
    differences: list[str] = field(default_factory=list)  # empty: rebuilt byte for byte

    @property
    def identical(self) -> bool:
        return not self.differences


def rebuild_check(key: str, models_dir: Path, data_dir: Path, workers: int = 2,
                  progress: bool = False) -> RebuildCheck:
    """Regenerate the training and validation data of models_dir/<key>.sgmt into data_dir
    (existing files of the same run are continued), refit and compare every link."""
    from subgoal.sim.babble import sampler_version

    side_path = Path(models_dir) / f"{key}.json"
    side = read_sidecar(side_path)
    out = RebuildCheck(key)
    for k in (VERSION_KEY, TABLE_DIGEST_KEY, "data_sha256", "fit_sha256", "resolution"):
        if k not in side:
            out.differences.append(f"{side_path}: no {k!r} recorded (run `make models`)")
    if out.differences:
        return out
    if side[VERSION_KEY] != LEARNER_VERSION:
        out.differences.append(f"{side_path}: learned by learner version {side[VERSION_KEY]}, "
                               f"this is {LEARNER_VERSION} (run `make models`)")
    if side.get("sampler_version") != sampler_version(side["world"]):
        out.differences.append(f"{side_path}: babbling sampler version "
                               f"{side.get('sampler_version')}, this is "
                               f"{sampler_version(side['world'])} (run `make models`)")
    if out.differences:
        return out
    world, action, seed = side["world"], side["action"], int(side["seed"])
    cfg = LearnConfig(workers=workers)
    files = data_files(Path(data_dir), world, action)
    train = ensure_data(files["train"], world, action, int(side["n_train"]), seed, cfg,
                        progress, False)
    val = ensure_data(files["val"], world, action, int(side["n_val"]), int(side["val_seed"]),
                      cfg, progress, False)
    for name, n in (("train", side["n_train"]), ("val", side["n_val"])):
        got = csv_digest(files[name], int(n))
        if got != side["data_sha256"][name]:
            out.differences.append(f"{key}: the regenerated {name} data ({n} episodes) differ "
                                   f"from the recorded ones (sha256 {got[:12]}..., recorded "
                                   f"{side['data_sha256'][name][:12]}...)")
    X, y = xy(train)
    Xv, yv = xy(val)
    X_fit, y_fit = np.vstack([X, Xv]), np.concatenate([y, yv])
    if fit_digest(X_fit, y_fit) != side["fit_sha256"]:
        out.differences.append(f"{key}: the fit's input differs from the recorded one")
    params = {k: v for k, v in side["learner"].items() if k != "class"}
    model = fit(X_fit, y_fit, params, list(side["feature_names"]))
    resolution = table_resolution(side["val_mae"])
    if resolution != side["resolution"]:
        out.differences.append(f"{key}: resolution {side['resolution']} recorded, the "
                               f"validation MAE gives {resolution}")
    data = model.to_table(name=action, clamp=bool(side.get("clamp", True)),
                          resolution=side["resolution"])
    if sha256_hex(data) != side[TABLE_DIGEST_KEY]:
        out.differences.append(f"{key}: the refitted table ({len(data)} bytes, "
                               f"{model.n_leaves_} leaves) differs from the recorded sha256 "
                               f"(committed: {side['table_bytes']} bytes, {side['leaves']} "
                               f"leaves)")
    table_path = Path(models_dir) / f"{key}.sgmt"
    if table_path.read_bytes() != data:
        out.differences.append(f"{table_path}: not the refitted table")
    return out

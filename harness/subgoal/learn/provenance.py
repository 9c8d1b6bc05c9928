"""What a learned table was made from, so that it can be rebuilt and checked (issue 13).

A sidecar records a hash chain: the digest of every data file's rows that went into the model
(babble CSV text, `csv_digest`) -> the digest of the arrays the learner was fitted on
(`fit_digest`) -> the learner's version and all of its parameters (`learner_record`) -> the
digest of the table's bytes (`sha256_hex`). tests/python/test_models_reproducible.py checks
the chain of every committed model and rebuilds the cheapest ones from regenerated data.

LEARNER_VERSION names the learner's output: bump it whenever the table the learner writes for
the same data and parameters can change (split search, node models, pruning, smoothing,
export), or a parameter is added. The fingerprint test in test_models_reproducible.py fails
until it is bumped, and the committed models' sidecars then say they are stale until
`make models` rebuilds them."""

from __future__ import annotations

import hashlib
from pathlib import Path
from typing import Any

import numpy as np

LEARNER_VERSION = "m5prime-1"

#: sidecar keys of the chain (both `subgoal learn`'s sidecars and fit-tree's)
VERSION_KEY = "learner_version"
TABLE_DIGEST_KEY = "table_sha256"


def sha256_hex(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def fit_digest(X: np.ndarray, y: np.ndarray) -> str:
    """sha256 of the learner's input: shape, then X and y as little-endian float64, row-major
    (bit-exact: two fits on arrays of equal digest see the same numbers)."""
    X = np.ascontiguousarray(X, dtype="<f8")
    y = np.ascontiguousarray(y, dtype="<f8")
    if X.ndim != 2 or y.shape != (X.shape[0],):
        raise ValueError(f"fit_digest: X must be (rows, features) and y (rows,), got "
                         f"{X.shape} and {y.shape}")
    h = hashlib.sha256(f"{X.shape[0]}x{X.shape[1]}\n".encode())
    h.update(X.tobytes())
    h.update(y.tobytes())
    return h.hexdigest()


def csv_digest(path: str | Path, rows: int) -> str:
    """sha256 of the header line and the first `rows` data lines of a CSV file, as bytes (a
    babble file holding more episodes than a model used has the same digest for its head)."""
    path = Path(path)
    h = hashlib.sha256()
    lines = 0
    with open(path, "rb") as f:
        for line in f:
            if lines > rows:
                break
            h.update(line)
            lines += 1
    if lines < rows + 1:
        raise ValueError(f"{path}: {max(lines - 1, 0)} data lines, {rows} needed for its digest")
    return h.hexdigest()


def learner_params(model: Any) -> dict[str, Any]:
    """Every parameter of a fitted or unfitted ModelTreeRegressor (sklearn's get_params), as
    JSON values: the complete set, so a parameter added later cannot be left out."""
    params = dict(model.get_params(deep=False))
    for k, v in params.items():
        if not (v is None or isinstance(v, (bool, int, float, str))):
            raise TypeError(f"learner parameter {k}={v!r} is not a JSON scalar")
    return params

"""ModelTable: a model-tree table validated and evaluated by libsubgoal (the onboard code path)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from subgoal.core import _native
from subgoal.core._native import check, ffi


class ModelTable:
    """A validated .sgmt table. The bytes are kept alive as long as the object lives, because
    the C view points into them (as it would into ROM on a robot)."""

    def __init__(self, data: bytes, source: str = "<bytes>") -> None:
        self._data = bytes(data)
        self._buf = ffi.from_buffer(self._data)
        self._view = ffi.new("sg_model *")
        self.source = source
        check(_native.lib().sg_model_view(self._buf, len(self._data), self._view),
              f"model table {source}")

    @classmethod
    def load(cls, path: str | Path) -> "ModelTable":
        path = Path(path)
        return cls(path.read_bytes(), str(path))

    @property
    def c_view(self) -> Any:
        """The `sg_model *` for other C calls."""
        return self._view

    @property
    def data(self) -> bytes:
        return self._data

    @property
    def n_features(self) -> int:
        return int(self._view.n_features)

    @property
    def n_leaves(self) -> int:
        return int(self._view.n_leaves)

    @property
    def n_nodes(self) -> int:
        return int(self._view.n_nodes)

    @property
    def depth(self) -> int:
        return int(self._view.depth)

    @property
    def resolution(self) -> float:
        """Seconds the model can be trusted to resolve (the table's resolution; 0 for version-1
        tables): refinement accepts a change only when it gains more than a fraction of it."""
        return float(self._view.resolution)

    @property
    def name(self) -> str:
        return ffi.string(self._view.name).decode()

    @property
    def has_clamp(self) -> bool:
        return bool(self._view.flags & 1)

    def predict(self, X: np.ndarray) -> np.ndarray:
        """Predict rows of features with the C runtime (2-D in, 1-D out; 1-D in, scalar out)."""
        arr = np.ascontiguousarray(X, dtype=np.float64)
        single = arr.ndim == 1
        rows = arr.reshape(1, -1) if single else arr
        if rows.ndim != 2 or rows.shape[1] != self.n_features:
            raise ValueError(f"{self.source}: expected rows of {self.n_features} features, "
                             f"got shape {arr.shape}")
        out = np.empty(rows.shape[0], dtype=np.float64)
        done = ffi.new("size_t *")
        status = _native.lib().sg_model_predict_batch(
            self._view, ffi.cast("double *", ffi.from_buffer(rows)), rows.shape[0],
            rows.shape[1], ffi.cast("double *", ffi.from_buffer(out)), done)
        check(status, f"{self.source}: row {done[0]}")
        return out[0] if single else out

    def leaf_of(self, x: np.ndarray) -> int:
        row = np.ascontiguousarray(x, dtype=np.float64)
        leaf = ffi.new("uint32_t *")
        check(_native.lib().sg_model_leaf_of(self._view, ffi.cast("double *", ffi.from_buffer(row)),
                                             row.size, leaf), self.source)
        return int(leaf[0])

    def __repr__(self) -> str:
        return (f"ModelTable({self.source!r}, name={self.name!r}, features={self.n_features}, "
                f"leaves={self.n_leaves}, depth={self.depth}, resolution={self.resolution:g})")

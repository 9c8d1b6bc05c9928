"""The Eigen shim of the learner (build/lib/libsubgoal_shim.so, libsubgoal/shim): its calls with
their errors raised as ShimError. The declarations are generated from its header with the rest
(subgoal.core._native)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from subgoal.core._native import ffi
from subgoal.core._native import shim_lib as lib


class ShimError(RuntimeError):
    """A shim call failed; `code` is its sgs_status."""

    def __init__(self, code: int, message: str, context: str) -> None:
        self.code = code
        super().__init__(f"{context}: {message} (shim status {code})")


def version() -> str:
    return ffi.string(lib().sgs_version()).decode()


def _check(code: int, context: str) -> None:
    if code != 0:
        raise ShimError(code, ffi.string(lib().sgs_strerror(code)).decode(), context)


def _rows(X: np.ndarray) -> np.ndarray:
    X = np.ascontiguousarray(X, dtype=np.float64)
    if X.ndim != 2:
        raise ValueError(f"expected a 2-D array of rows, got shape {X.shape}")
    return X


def _dptr(a: np.ndarray | None) -> Any:
    return ffi.NULL if a is None else ffi.cast("double *", ffi.from_buffer(a))


def wls(X: np.ndarray, y: np.ndarray, w: np.ndarray | None = None, ridge: float = 1e-8) -> np.ndarray:
    """Weighted ridge least squares: coefficients (intercept first) of y ~ X."""
    X = _rows(X)
    y = np.ascontiguousarray(y, dtype=np.float64)
    wv = None if w is None else np.ascontiguousarray(w, dtype=np.float64)
    coef = np.empty(X.shape[1] + 1)
    _check(lib().sgs_wls(_dptr(X), X.shape[0], X.shape[1], X.shape[1], _dptr(y), _dptr(wv),
                         float(ridge), _dptr(coef)), "sgs_wls")
    return coef


@dataclass
class NodeModel:
    """The linear model of an M5' node: coefficients (intercept first, zeros for unused
    features), parameter count v (incl. intercept), sum of absolute residuals, estimated error."""
    coef: np.ndarray
    n_params: int
    abs_err: float
    est_err: float


def m5_fit(X: np.ndarray, y: np.ndarray, allowed: np.ndarray | None = None,
           ridge: float = 1e-8, w: np.ndarray | None = None) -> NodeModel:
    """Least squares on the allowed columns, then greedy attribute elimination by the
    (n + v) / (n - v) estimated error (see subgoal_shim.h)."""
    X = _rows(X)
    y = np.ascontiguousarray(y, dtype=np.float64)
    wv = None if w is None else np.ascontiguousarray(w, dtype=np.float64)
    coef = np.empty(X.shape[1] + 1)
    n_params = ffi.new("size_t *")
    err = ffi.new("double *")
    est = ffi.new("double *")
    if allowed is None:
        mask = ffi.NULL
    else:
        mask_arr = np.ascontiguousarray(allowed, dtype=np.uint8)
        mask = ffi.cast("unsigned char *", ffi.from_buffer(mask_arr))
    _check(lib().sgs_m5_fit(_dptr(X), X.shape[0], X.shape[1], X.shape[1], _dptr(y), _dptr(wv),
                            mask, float(ridge), _dptr(coef), n_params, err, est), "sgs_m5_fit")
    return NodeModel(coef, int(n_params[0]), float(err[0]), float(est[0]))


def m5_fit_nodes(X: np.ndarray, y: np.ndarray, rows: list[np.ndarray],
                 allowed: np.ndarray | None = None,
                 ridge: float = 1e-8) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """m5_fit for many row subsets of (X, y) in one call: returns coefficients (n_nodes, p + 1),
    parameter counts and sums of absolute residuals. `allowed`: (n_nodes, p) or None."""
    X = _rows(X)
    y = np.ascontiguousarray(y, dtype=np.float64)
    n_nodes, p = len(rows), X.shape[1]
    coef = np.empty((n_nodes, p + 1))
    n_params = np.empty(n_nodes, dtype=np.uintp)
    err = np.empty(n_nodes)
    if n_nodes == 0:
        return coef, n_params.astype(np.int64), err
    index = np.ascontiguousarray(np.concatenate(rows), dtype=np.uintp)
    offset = np.zeros(n_nodes + 1, dtype=np.uintp)
    np.cumsum([r.size for r in rows], out=offset[1:])
    mask = ffi.NULL
    if allowed is not None:
        mask_arr = np.ascontiguousarray(allowed, dtype=np.uint8)
        if mask_arr.shape != (n_nodes, p):
            raise ValueError(f"allowed must be ({n_nodes}, {p}), got {mask_arr.shape}")
        mask = ffi.cast("unsigned char *", ffi.from_buffer(mask_arr))
    failed = ffi.new("size_t *")
    code = lib().sgs_m5_fit_nodes(
        _dptr(X), X.shape[0], p, p, _dptr(y), ffi.cast("size_t *", ffi.from_buffer(index)),
        ffi.cast("size_t *", ffi.from_buffer(offset)), n_nodes, mask, float(ridge), _dptr(coef),
        ffi.cast("size_t *", ffi.from_buffer(n_params)), _dptr(err), failed)
    _check(code, f"sgs_m5_fit_nodes (node {failed[0]})")
    return coef, n_params.astype(np.int64), err

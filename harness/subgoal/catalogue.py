"""The action catalogue of libsubgoal seen from Python: types, layouts and the C feature maps."""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from typing import Any

import numpy as np

from subgoal import _native
from subgoal._native import check, ffi


@dataclass(frozen=True)
class ActionType:
    name: str
    param_names: tuple[str, ...]
    param_units: tuple[str, ...]
    param_defaults: tuple[float, ...]
    param_angular: tuple[bool, ...]
    feature_names: tuple[str, ...]
    c_type: Any  # const sg_action_type *

    @property
    def n_params(self) -> int:
        return len(self.param_names)

    @property
    def n_features(self) -> int:
        return len(self.feature_names)

    def param_index(self, name: str) -> int:
        try:
            return self.param_names.index(name)
        except ValueError:
            raise ValueError(f"action type {self.name!r} has no parameter {name!r} "
                             f"(it has {', '.join(self.param_names)})") from None

    def features(self, params: np.ndarray) -> np.ndarray:
        """The C feature map on one row (1-D) or many rows (2-D) of parameters."""
        P = np.ascontiguousarray(params, dtype=np.float64)
        single = P.ndim == 1
        P = P.reshape(1, -1) if single else P
        if P.shape[1] != self.n_params:
            raise ValueError(f"{self.name}: expected {self.n_params} parameters, got {P.shape[1]}")
        F = np.empty((P.shape[0], self.n_features))
        L = _native.lib()
        pp = ffi.cast("double *", ffi.from_buffer(P))
        fp = ffi.cast("double *", ffi.from_buffer(F))
        for r in range(P.shape[0]):
            check(L.sg_action_features(self.c_type, pp + r * self.n_params, self.n_params,
                                       fp + r * self.n_features, self.n_features),
                  f"{self.name} features of row {r}")
        return F[0] if single else F


def _strings(arr: Any, n: int) -> tuple[str, ...]:
    return tuple(ffi.string(arr[i]).decode() for i in range(n))


def _from_c(t: Any) -> ActionType:
    n, nf = int(t.n_params), int(t.n_features)
    return ActionType(
        name=ffi.string(t.name).decode(),
        param_names=_strings(t.param_names, n),
        param_units=_strings(t.param_units, n),
        param_defaults=tuple(float(t.param_defaults[i]) for i in range(n)),
        param_angular=tuple(bool(t.param_angular[i]) for i in range(n)),
        feature_names=_strings(t.feature_names, nf),
        c_type=t,
    )


@lru_cache(maxsize=None)
def builtin_types() -> dict[str, ActionType]:
    """The built-in action types of libsubgoal, by name."""
    n = ffi.new("size_t *")
    arr = _native.lib().sg_builtin_types(n)
    return {a.name: a for a in (_from_c(arr[i]) for i in range(n[0]))}


def action_type(name: str) -> ActionType:
    types = builtin_types()
    if name not in types:
        raise ValueError(f"unknown action type {name!r}; built-in types: {', '.join(types)}")
    return types[name]

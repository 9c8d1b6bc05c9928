"""The action catalogue of libsubgoal seen from Python: types, parameter rows and the C feature
maps. Everything here is read from the library (subgoal/catalogue.h); nothing is restated."""

from __future__ import annotations

import re
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from typing import Any

import numpy as np

from subgoal.core import _native
from subgoal.core._native import check, ffi

ROLES = {0: "setting", 1: "start", 2: "goal"}
DEFAULT_RULES = {0: "value", 1: "midpoint", 2: "hold"}


@dataclass(frozen=True)
class ParamInfo:
    """One parameter row of an action type (sg_param_info)."""
    name: str
    unit: str
    role: str          # "start", "goal" or "setting"
    var: str           # state variable or setting ("x", "phi", "vc1", "tx"; "" for none)
    angular: bool
    default_rule: str  # "value", "midpoint" or "hold"
    default_value: float
    min: float
    max: float

    def describe(self) -> str:
        default = {"value": f"default {self.default_value:g}", "midpoint": "default: midpoint",
                   "hold": f"default: hold its start {self.var}"}[self.default_rule]
        what = f"{self.role} {self.var}" if self.var else self.role
        dom = "" if self.min <= -1e299 and self.max >= 1e299 else \
            f"  domain [{self.min:g}, {'inf' if self.max >= 1e299 else f'{self.max:g}'}]"
        return f"{self.name:<6} [{self.unit}] {what}{' (angle)' if self.angular else ''}, " \
               f"{default}{dom}"


@dataclass(frozen=True)
class ActionType:
    name: str
    params: tuple[ParamInfo, ...]
    feature_names: tuple[str, ...]
    c_type: Any  # const sg_action_type *

    @property
    def n_params(self) -> int:
        return len(self.params)

    @property
    def n_features(self) -> int:
        return len(self.feature_names)

    @property
    def param_names(self) -> tuple[str, ...]:
        return tuple(p.name for p in self.params)

    @property
    def param_angular(self) -> tuple[bool, ...]:
        return tuple(p.angular for p in self.params)

    def param_index(self, name: str) -> int:
        try:
            return self.param_names.index(name)
        except ValueError:
            raise ValueError(f"action type {self.name!r} has no parameter {name!r} "
                             f"(it has {', '.join(self.param_names)})") from None

    def find(self, role: str, var: str) -> int:
        """Index of the parameter with this role and variable, or -1."""
        for j, p in enumerate(self.params):
            if p.role == role and p.var == var:
                return j
        return -1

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


def var_name(var: int) -> str:
    return ffi.string(_native.lib().sg_var_name(var)).decode()


@lru_cache(maxsize=None)
def state_vars() -> tuple[str, ...]:
    """The state variables a robot measures (sg_var 1 .. SG_STATE_VAR_END - 1), by index."""
    return tuple(var_name(v) for v in range(1, _native.lib().SG_STATE_VAR_END))


def _param(p: Any) -> ParamInfo:
    return ParamInfo(
        name=ffi.string(p.name).decode(), unit=ffi.string(p.unit).decode(),
        role=ROLES[int(p.role)], var=var_name(int(p.var)), angular=bool(p.angular),
        default_rule=DEFAULT_RULES[int(p.default_rule)], default_value=float(p.default_value),
        min=float(p.min), max=float(p.max))


def _from_c(t: Any) -> ActionType:
    n, nf = int(t.n_params), int(t.n_features)
    return ActionType(
        name=ffi.string(t.name).decode(),
        params=tuple(_param(t.params[i]) for i in range(n)),
        feature_names=tuple(ffi.string(t.feature_names[i]).decode() for i in range(nf)),
        c_type=t,
    )


@lru_cache(maxsize=None)
def builtin_types() -> dict[str, ActionType]:
    """The built-in action types of libsubgoal, by name."""
    n = ffi.new("size_t *")
    arr = _native.lib().sg_builtin_types(n)
    return {a.name: a for a in (_from_c(arr[i]) for i in range(n[0]))}


class UserTypesError(ValueError):
    """A shared object of user action types cannot be loaded (one line: the file and why)."""


# User types by name, and the types each loaded shared object gave (by resolved path). The
# objects stay loaded for the life of the process: their types' feature maps live in them.
_user_types: dict[str, ActionType] = {}
_user_objects: dict[str, tuple[Any, tuple[str, ...]]] = {}


def load_user_types(path: str | Path) -> tuple[str, ...]:
    """Load the action types of a user's shared object: it exports `sg_user_types` (declared in
    subgoal/catalogue.h, sg_builtin_types' contract). Every type passes sg_action_type_check and
    may shadow neither a built-in type nor a type of another object; loading the same object
    twice is a no-op. Returns the names of its types; afterwards action_type() and
    type_by_name() find them."""
    so = Path(path).resolve()
    key = str(so)
    if key in _user_objects:
        return _user_objects[key][1]
    if not so.is_file():
        raise UserTypesError(f"{path}: no such file (user action types; built by `make build`?)")
    try:
        handle = ffi.dlopen(key)
    except OSError as exc:
        reason = str(exc).split("  Additionally,")[0]     # cffi's ctypes fallback adds nothing
        raise UserTypesError(f"{path}: cannot be loaded: {reason}") from None
    try:
        entry = handle.sg_user_types
    except AttributeError:
        raise UserTypesError(f"{path}: exports no function sg_user_types "
                             f"(subgoal/catalogue.h)") from None
    n = ffi.new("size_t *")
    arr = entry(n)
    if n[0] == 0 or arr == ffi.NULL:
        raise UserTypesError(f"{path}: sg_user_types gave no types")
    L = _native.lib()
    loaded: dict[str, ActionType] = {}
    for i in range(n[0]):
        c_type = arr[i]
        if c_type == ffi.NULL:
            raise UserTypesError(f"{path}: sg_user_types: entry {i} is NULL")
        code = L.sg_action_type_check(c_type)
        label = ffi.string(c_type.name).decode(errors="replace") if c_type.name != ffi.NULL \
            else f"entry {i}"
        if code != 0:
            name, message = _native.status_text(code)
            raise UserTypesError(f"{path}: type {label!r}: sg_action_type_check: {message} "
                                 f"({name})")
        t = _from_c(c_type)
        if t.name in builtin_types() or re.fullmatch(r"direct\d+", t.name):
            raise UserTypesError(f"{path}: type {t.name!r} has the name of a built-in type")
        if t.name in _user_types or t.name in loaded:
            raise UserTypesError(f"{path}: type {t.name!r} is already defined"
                                 f"{' in this object' if t.name in loaded else ' by ' + _owner(t.name)}")
        loaded[t.name] = t
    _user_types.update(loaded)
    _user_objects[key] = (handle, tuple(loaded))
    return tuple(loaded)


def _owner(name: str) -> str:
    return next(p for p, (_, names) in _user_objects.items() if name in names)


def user_type_object(name: str) -> Path | None:
    """The shared object a user type was loaded from (None for built-in and unknown names)."""
    return Path(_owner(name)) if name in _user_types else None


def user_types() -> dict[str, ActionType]:
    """The user action types loaded so far, by name."""
    return dict(_user_types)


def action_type(name: str) -> ActionType:
    """A built-in type, or a user type loaded with load_user_types, by name."""
    types = builtin_types()
    if name in types:
        return types[name]
    if name in _user_types:
        return _user_types[name]
    user = f"; user types: {', '.join(_user_types)}" if _user_types else ""
    raise ValueError(f"unknown action type {name!r}; built-in types: {', '.join(types)}{user}")


def direct_type(n_params: int) -> ActionType:
    """The built-in direct type with n parameters ("direct<n>": the features are the
    parameters; the refiner exploits their structure, docs/refine.md)."""
    t = _native.lib().sg_direct_type(int(n_params))
    if t == ffi.NULL:
        raise ValueError(f"direct types have 1..16 parameters, not {n_params}")
    return _from_c(t)


def type_by_name(name: str) -> ActionType:
    """A built-in type, a direct<n> type or a loaded user type, by name."""
    m = re.fullmatch(r"direct(\d+)", name)
    if m and 1 <= int(m.group(1)) <= 16:
        return direct_type(int(m.group(1)))
    return action_type(name)

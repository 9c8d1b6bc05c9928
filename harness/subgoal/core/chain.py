"""ActionChain: an action chain with shared parameter ids, held in libsubgoal's own memory layout.

    chain = ActionChain()
    chain.bind(1, 0.0); ...; chain.set_free(13, -pi, pi, angular=True)
    chain.add("goto_pose", [1, 2, 3, 4, 11, 12, 13, 14], model)
    total, per_action = chain.cost(x)

Parameter references are ids, or (id, scale, offset) for a parameter that is an affine function
of an id. Chain files (JSON) are read by `ActionChain.from_json`; docs/chain-format.md.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Sequence, Union

import numpy as np

from subgoal.core import _native
from subgoal.core._native import check, ffi
from subgoal.core.catalogue import ActionType, load_user_types, type_by_name
from subgoal.core.tables import ModelTable

Ref = Union[int, tuple[int, float, float]]


@dataclass
class ChainAction:
    type: ActionType
    refs: list[tuple[int, float, float]]
    model: ModelTable | None
    label: str = ""


class ActionChain:
    def __init__(self, max_actions: int = 32, max_ids: int = 256) -> None:
        L = _native.lib()
        size = L.sg_chain_size(max_actions, max_ids)
        self._mem = ffi.new("double[]", (size + 7) // 8)  # double[] gives SG_ALIGN alignment
        out = ffi.new("sg_chain **")
        check(L.sg_chain_init(self._mem, size, max_actions, max_ids, out), "chain init")
        self._c = out[0]
        self.max_actions = max_actions
        self.max_ids = max_ids
        self.actions: list[ChainAction] = []

    # --- building ----------------------------------------------------------------------------
    def bind(self, id: int, value: float) -> None:
        check(_native.lib().sg_chain_bind(self._c, id, float(value)), f"bind id {id}")

    def set_free(self, id: int, lo: float, hi: float, angular: bool = False) -> None:
        check(_native.lib().sg_chain_set_free(self._c, id, float(lo), float(hi), int(angular)),
              f"free id {id} in [{lo}, {hi}]")

    def add(self, type_name: str | ActionType, refs: Sequence[Ref],
            model: ModelTable | None = None, label: str = "") -> int:
        """Append an action (a type, or its name: built-in or direct<n>); returns its index."""
        t = type_name if isinstance(type_name, ActionType) else type_by_name(type_name)
        type_name = t.name
        norm = [(r, 1.0, 0.0) if isinstance(r, (int, np.integer)) else
                (int(r[0]), float(r[1]), float(r[2])) for r in refs]
        if len(norm) != t.n_params:
            raise ValueError(f"{type_name} takes {t.n_params} parameters "
                             f"({', '.join(t.param_names)}), got {len(norm)}")
        crefs = ffi.new("sg_param_ref[]", len(norm))
        for j, (i, s, o) in enumerate(norm):
            crefs[j].id, crefs[j].scale, crefs[j].offset = int(i), s, o
        view = model.c_view if model is not None else ffi.NULL
        where = f"action {len(self.actions) + 1} ({type_name})"
        if model is not None:  # SG_E_MODEL_TYPE / SG_E_FEATURE_COUNT name the table
            where += (f", model {model.source} (for {model.name or 'any type'}, "
                      f"{model.n_features} features)")
        check(_native.lib().sg_chain_add_action_refs(self._c, t.c_type, view, crefs, len(norm)),
              where)
        self.actions.append(ChainAction(t, norm, model, label or type_name))
        return len(self.actions) - 1

    def set_model(self, action: int, model: ModelTable) -> None:
        kind = f" ({self.actions[action].type.name})" if 0 <= action < len(self.actions) else ""
        check(_native.lib().sg_chain_set_model(self._c, action, model.c_view),
              f"model of action {action + 1}{kind}: {model.source} "
              f"(for {model.name or 'any type'}, {model.n_features} features)")
        self.actions[action].model = model

    def validate(self) -> None:
        """sg_chain_validate: models present and of their action's type, free ranges within the
        parameters' domains. The error names the action (and parameter) sg_chain_validate_detail
        reports, on one line."""
        action, param = ffi.new("size_t *"), ffi.new("size_t *")
        code = _native.lib().sg_chain_validate_detail(self._c, action, param)
        if code != 0:
            check(code, self._fault_context(int(action[0]), int(param[0])))

    def _fault_context(self, action: int, param: int) -> str:
        if not 0 <= action < len(self.actions):
            return "chain"
        a = self.actions[action]
        where = f"chain: action {action + 1} ({a.label})"
        if not 0 <= param < a.type.n_params:
            return where
        p = a.type.params[param]
        i, s, o = a.refs[param]
        _, lo, hi, _ = self.free_info(self.free_index(i))
        ends = sorted((s * lo + o, s * hi + o))
        top = "inf" if p.max >= 1e299 else f"{p.max:g}"
        mapped = "" if (s, o) == (1.0, 0.0) else f", as {p.name} [{ends[0]:g}, {ends[1]:g}]"
        return (f"{where} parameter {p.name}: free id {i} in [{lo:g}, {hi:g}]{mapped}, "
                f"domain [{p.min:g}, {top}] {p.unit}".rstrip())

    # --- the decision vector -----------------------------------------------------------------
    @property
    def c_chain(self) -> Any:
        return self._c

    @property
    def n_free(self) -> int:
        return int(_native.lib().sg_chain_n_free(self._c))

    @property
    def free_ids(self) -> list[int]:
        return [self.free_info(k)[0] for k in range(self.n_free)]

    def free_info(self, k: int) -> tuple[int, float, float, bool]:
        i, lo, hi, ang = ffi.new("int32_t *"), ffi.new("double *"), ffi.new("double *"), ffi.new("int *")
        check(_native.lib().sg_chain_free_info(self._c, k, i, lo, hi, ang), f"free variable {k}")
        return int(i[0]), float(lo[0]), float(hi[0]), bool(ang[0])

    def bounds(self) -> np.ndarray:
        """(n_free, 2) array of [lo, hi]."""
        return np.array([self.free_info(k)[1:3] for k in range(self.n_free)], dtype=float).reshape(-1, 2)

    def id_table(self) -> list[tuple[int, bool, float, float, float, bool]]:
        """Every defined id in definition order, read from the C chain (sg_chain_id_at):
        (id, is_free, value, lo, hi, angular); value is NaN for free ids, lo and hi are NaN for
        bound ones."""
        L = _native.lib()
        i, f, v = ffi.new("int32_t *"), ffi.new("int *"), ffi.new("double *")
        lo, hi, ang = ffi.new("double *"), ffi.new("double *"), ffi.new("int *")
        rows = []
        for k in range(int(L.sg_chain_n_ids(self._c))):
            check(L.sg_chain_id_at(self._c, k, i, f, v, lo, hi, ang), f"id {k}")
            free = bool(f[0])
            rows.append((int(i[0]), free, math.nan if free else float(v[0]),
                         float(lo[0]) if free else math.nan, float(hi[0]) if free else math.nan,
                         bool(ang[0])))
        return rows

    def free_index(self, id: int) -> int:
        return int(_native.lib().sg_chain_free_index(self._c, id))

    def uses_free(self, action: int, k: int) -> bool:
        return bool(_native.lib().sg_chain_action_uses_free(self._c, action, k))

    def default_x(self) -> np.ndarray:
        x = np.zeros(self.n_free)
        check(_native.lib().sg_chain_default_x(self._c, self._ptr(x), x.size), "default values")
        return x

    # --- evaluation --------------------------------------------------------------------------
    @staticmethod
    def _ptr(x: np.ndarray) -> Any:
        return ffi.cast("double *", ffi.from_buffer(x))

    def _x(self, x: Sequence[float] | np.ndarray | None) -> np.ndarray:
        return np.ascontiguousarray(self.default_x() if x is None else x, dtype=np.float64)

    def cost(self, x: Sequence[float] | np.ndarray | None = None) -> tuple[float, np.ndarray]:
        """Predicted (total, per-action durations) for free values x (default values if None)."""
        xv = self._x(x)
        per = np.zeros(len(self.actions))
        total = ffi.new("double *")
        check(_native.lib().sg_chain_cost(self._c, self._ptr(xv), xv.size, total, self._ptr(per),
                                          per.size), "chain cost")
        return float(total[0]), per

    def cost_range(self, first: int, count: int, x: Sequence[float] | np.ndarray) -> float:
        xv = self._x(x)
        total = ffi.new("double *")
        check(_native.lib().sg_chain_cost_range(self._c, first, count, self._ptr(xv), xv.size,
                                                total, ffi.NULL), "chain cost")
        return float(total[0])

    def action_params(self, action: int, x: Sequence[float] | np.ndarray | None = None) -> np.ndarray:
        xv = self._x(x)
        t = self.actions[action].type
        out = np.zeros(t.n_params)
        check(_native.lib().sg_chain_action_params(self._c, action, self._ptr(xv), xv.size,
                                                   self._ptr(out), out.size), f"action {action + 1}")
        return out

    # --- presentation ------------------------------------------------------------------------
    def listing(self, x: Sequence[float] | np.ndarray | None = None) -> str:
        """The chain as in the paper's listing: id:name=value for bound, id:name=[lo,hi] for free
        (or =value<-[lo,hi] when x gives the chosen value)."""
        lines = []
        table = {row[0]: row for row in self.id_table()}
        for n, a in enumerate(self.actions, 1):
            parts = []
            for name, (i, s, o) in zip(a.type.param_names, a.refs):
                _, free, value, lo, hi, _ = table[i]
                kind = "free" if free else "bound"
                affine = "" if (s, o) == (1.0, 0.0) else f"{s:+g}*#{i}{o:+g} "
                if kind == "bound":
                    parts.append(f"{i}:{name}={affine}{s * value + o:.4g}")
                elif x is not None:
                    v = float(np.asarray(x)[self.free_index(i)])
                    parts.append(f"{i}:{name}={affine}{s * v + o:.4g}<-[{lo:.4g},{hi:.4g}]")
                else:
                    parts.append(f"{i}:{name}={affine}[{lo:.4g},{hi:.4g}]")
            lines.append(f"{n}: {a.label}(")
            lines.append("  " + ", ".join(parts))
            lines.append(")")
        return "\n".join(lines)

    # --- chain files -------------------------------------------------------------------------
    @classmethod
    def from_dict(cls, spec: dict[str, Any], base: Path | None = None) -> "ActionChain":
        """Build a chain from the JSON structure of docs/chain-format.md."""
        base = base or Path.cwd()
        try:
            params = spec["params"]
            actions = spec["actions"]
        except KeyError as exc:
            raise ValueError(f"chain file: missing key {exc.args[0]!r}") from None
        chain = cls(max_actions=max(1, len(actions)), max_ids=max(1, len(params)))
        for key, p in params.items():
            i = int(key)
            if "value" in p:
                chain.bind(i, float(p["value"]))
            elif "range" in p:
                lo, hi = p["range"]
                chain.set_free(i, float(lo), float(hi), bool(p.get("angular", False)))
            else:
                raise ValueError(f"chain file: parameter {key} needs 'value' or 'range'")
        types = spec.get("types", [])
        if not isinstance(types, list) or not all(isinstance(t, str) for t in types):
            raise ValueError("chain file: 'types' must be a list of shared object paths")
        for so in types:            # user action types, before the actions that use them
            load_user_types(base / so)
        models: dict[str, ModelTable] = {}
        for n, a in enumerate(actions, 1):
            if "type" not in a or "ids" not in a:
                raise ValueError(f"chain file: action {n} needs 'type' and 'ids'")
            model = None
            if a.get("model"):
                path = (base / a["model"]).resolve()
                if str(path) not in models:
                    models[str(path)] = ModelTable.load(path)
                model = models[str(path)]
            refs = [r if isinstance(r, int) else tuple(r) for r in a["ids"]]
            chain.add(a["type"], refs, model, a.get("label", ""))
        return chain

    @classmethod
    def from_json(cls, path: str | Path) -> "ActionChain":
        path = Path(path)
        try:
            spec = json.loads(path.read_text())
        except json.JSONDecodeError as exc:
            raise ValueError(f"{path}: not valid JSON: {exc}") from None
        return cls.from_dict(spec, path.parent)

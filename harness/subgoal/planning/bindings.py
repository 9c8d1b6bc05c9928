"""A user's own domain: the bindings file (TOML) that ties a PDDL domain to libsubgoal.

    b = load_bindings("bindings.toml", "domain.pddl", "problem.pddl")
    b.world        # WorldSchemas: the same structure as the built-in worlds of instantiate.py
    b.anchoring    # the problem's objects with their attributes, and the start state

The file maps every PDDL operator to a catalogue action type (built-in, or a user type from a
shared object named by `types`), with its label, the state variables it writes, its purpose
effects, the free ranges of what no condition binds and its settings; every predicate that a
causal link can carry to its continuous meaning; and gives the objects' attributes and the
start state. Format and worked example: docs/own-domain.md. Every error is one line naming the
file, the table and the key.
"""

from __future__ import annotations

import math
import re
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Mapping, Union

from subgoal.core.catalogue import ActionType, action_type, load_user_types, state_vars
from subgoal.planning.anchoring import Anchoring, ObjectAttributes, SymbolValue
from subgoal.planning.instantiate import (SLOTS, Bound, ExecutableSchema, Free, InstantiationError,
                                          Meaning, Ref, Spec, StepContext, Use, WorldSchemas)
from subgoal.planning.strips import Domain, Problem, read_domain, read_problem

__all__ = ["Bindings", "BindingsError", "load_bindings"]

# A number, or an angle written with pi: "pi", "-pi/2", "0.5*pi".
_PI_RE = re.compile(r"^(-)?(?:(\d+(?:\.\d*)?)\*)?pi(?:/(\d+))?$")
# An attribute of an argument: "?p.x".
_ATTR_RE = re.compile(r"^\?([A-Za-z][\w-]*)\.([A-Za-z_]\w*)$")

TOP_KEYS = {"world", "types", "models", "start", "objects", "predicates", "operators"}
OPERATOR_KEYS = {"action_type", "label", "writes", "purpose", "free", "settings"}


class BindingsError(ValueError):
    """The bindings file is wrong: one line naming the file, the table and the key."""


@dataclass(frozen=True)
class AttributeRef:
    """The attribute `attribute` of the object bound to PDDL parameter `param` (position
    `index` in the predicate's or operator's parameter list)."""
    param: str
    index: int
    attribute: str

    def __str__(self) -> str:
        return f"?{self.param}.{self.attribute}"


Value = Union[float, AttributeRef]


@dataclass
class Bindings:
    path: Path
    domain_path: Path
    problem_path: Path
    domain: Domain
    problem: Problem
    world: WorldSchemas
    anchoring: Anchoring
    types: tuple[Path, ...]      # shared objects of user action types (loaded)
    models: Path | None          # folder of <world>-<action type>.sgmt tables, if given


class _Reader:
    """Reads typed values out of the parsed TOML, each error naming file, table and key."""

    def __init__(self, path: Path) -> None:
        self.path = path

    def err(self, table: str, key: str | None, message: str) -> BindingsError:
        where = f"[{table}]" if table else "top level"
        return BindingsError(f"{self.path}: {where}{f' {key}' if key else ''}: {message}")

    def table(self, data: Mapping[str, Any], key: str, where: str) -> dict[str, Any]:
        v = data.get(key, {})
        if not isinstance(v, dict):
            raise self.err(where, key, f"must be a table, not {type(v).__name__}")
        return v

    def known_keys(self, data: Mapping[str, Any], allowed: set[str], where: str) -> None:
        for k in data:
            if k not in allowed:
                raise self.err(where, k, f"unknown key (known: {', '.join(sorted(allowed))})")

    def number(self, v: Any, where: str, key: str) -> float:
        if isinstance(v, bool):
            raise self.err(where, key, f"must be a number, not {v!r}")
        if isinstance(v, (int, float)):
            x = float(v)
        elif isinstance(v, str) and (m := _PI_RE.match(v.replace(" ", ""))):
            x = (float(m.group(2)) if m.group(2) else 1.0) * math.pi / \
                (float(m.group(3)) if m.group(3) else 1.0)
            x = -x if m.group(1) else x
        else:
            raise self.err(where, key, f"must be a number (or an angle like \"pi/2\"), "
                                       f"not {v!r}")
        if not math.isfinite(x):
            raise self.err(where, key, f"must be finite, not {v!r}")
        return x

    def string_list(self, v: Any, where: str, key: str) -> list[str]:
        if not isinstance(v, list) or not all(isinstance(x, str) for x in v):
            raise self.err(where, key, f"must be a list of strings, not {v!r}")
        return list(v)

    def range_(self, v: Any, where: str, key: str) -> tuple[float, float]:
        if not isinstance(v, list) or len(v) != 2:
            raise self.err(where, key, f"a range must be [lo, hi], not {v!r}")
        lo, hi = self.number(v[0], where, key), self.number(v[1], where, key)
        if lo >= hi:
            raise self.err(where, key, f"range [{lo:g}, {hi:g}] is empty or a point "
                                       f"(lo < hi; a single value is a number)")
        return lo, hi

    def attribute_ref(self, v: str, params: list[str], where: str, key: str) -> AttributeRef:
        m = _ATTR_RE.match(v)
        if not m:
            raise self.err(where, key, f"{v!r} is neither a number nor an attribute of an "
                                       f"argument like \"?p.x\"")
        name = m.group(1).lower()
        if name not in params:
            known = ", ".join(f"?{p}" for p in params) or "none"
            raise self.err(where, key, f"{v!r}: no parameter ?{name} (parameters: {known})")
        return AttributeRef(name, params.index(name), m.group(2))


def _state_var(r: _Reader, var: str, where: str, key: str | None = None) -> str:
    planning = [v for v in state_vars() if v in SLOTS]
    if var not in planning:
        raise r.err(where, key or var, f"unknown state variable {var!r} "
                                       f"(planning knows {', '.join(planning)})")
    return var


def _domain_of(t: ActionType, var: str) -> tuple[str, float, float] | None:
    """(parameter name, min, max) of the type's goal parameter of `var`, else its start one."""
    for role in ("goal", "start"):
        j = t.find(role, var)
        if j >= 0:
            p = t.params[j]
            return p.name, p.min, p.max
    return None


def _check_domain(r: _Reader, t: ActionType, var: str, lo: float, hi: float, where: str,
                  key: str) -> None:
    dom = _domain_of(t, var)
    if dom is not None and (lo < dom[1] or hi > dom[2]):
        top = "inf" if dom[2] >= 1e299 else f"{dom[2]:g}"
        bottom = "-inf" if dom[1] <= -1e299 else f"{dom[1]:g}"
        what = f"{lo:g}" if lo == hi else f"[{lo:g}, {hi:g}]"
        raise r.err(where, key, f"{what} leaves the domain [{bottom}, {top}] of "
                                f"{t.name}'s parameter {dom[0]}")


def _spec_source(r: _Reader, v: Any, var: str, params: list[str], where: str,
                 key: str) -> Spec | AttributeRef:
    if isinstance(v, list):
        lo, hi = r.range_(v, where, key)
        return Free(lo, hi, var == "phi")
    if isinstance(v, str) and v.startswith("?"):
        return r.attribute_ref(v, params, where, key)
    return Bound(r.number(v, where, key))


def _attribute(a: Anchoring, ref: AttributeRef, args: tuple[str, ...], source: str,
               where: str) -> float:
    symbol = args[ref.index]
    value = a.attribute(symbol, ref.attribute)
    if value is None:
        name = a.display.get(symbol, symbol)
        raise InstantiationError(f"{source}: [{where}]: {ref} needs attribute "
                                 f"{ref.attribute!r} of object {name}, and [objects.{name}] "
                                 f"has none")
    return value


def _meaning_of(source: str, name: str, specs: dict[str, Spec | AttributeRef]) -> Meaning:
    where = f"predicates.{name}"

    def meaning(u: Use, a: Anchoring) -> dict[str, Spec]:
        out: dict[str, Spec] = {}
        for var, s in specs.items():
            out[var] = Bound(_attribute(a, s, u.fact[1:], source, where)) \
                if isinstance(s, AttributeRef) else s
        return out
    return meaning


def _settings(source: str, op: str, t: ActionType,
              values: dict[str, Value]) -> Callable[[StepContext], dict[str, Ref]]:
    where = f"operators.{op}"

    def settings(c: StepContext) -> dict[str, Ref]:
        out: dict[str, Ref] = {}
        for name, v in values.items():
            x = _attribute(c.anchoring, v, c.step.args, source, where) \
                if isinstance(v, AttributeRef) else v
            p = t.params[t.param_index(name)]
            if not p.min <= x <= p.max:
                raise InstantiationError(f"{source}: [{where}] settings.{name}: {v} = {x:g} "
                                         f"(step {c.step.index} {c.step}) leaves the domain "
                                         f"[{p.min:g}, {p.max:g}] of {t.name}'s parameter "
                                         f"{name}")
            out[name] = c.local(x, f"[{where}] settings.{name} = "
                                   f"{v if isinstance(v, float) else f'{v} of {c.step.args[v.index]}'}")
        return out
    return settings


def _operator(r: _Reader, name: str, data: Any, domain: Domain) -> ExecutableSchema:
    where = f"operators.{name}"
    if not isinstance(data, dict):
        raise r.err("operators", name, "must be a table")
    r.known_keys(data, OPERATOR_KEYS, where)
    action = domain.actions[name]
    if "action_type" not in data or not isinstance(data["action_type"], str):
        raise r.err(where, "action_type", "missing: the catalogue action type the operator "
                                          "executes (a string)")
    try:
        t = action_type(data["action_type"])
    except ValueError as exc:
        raise r.err(where, "action_type", str(exc)) from None
    label = data.get("label", action.display)
    if not isinstance(label, str) or not label:
        raise r.err(where, "label", f"must be a non-empty string, not {label!r}")
    writes = tuple(_state_var(r, v, where, "writes")
                   for v in r.string_list(data.get("writes", []), where, "writes"))
    effects = {a.predicate for a in action.add}
    purpose = tuple(r.string_list(data.get("purpose", []), where, "purpose"))
    for p in purpose:
        if p.lower() not in effects:
            raise r.err(where, "purpose", f"{p!r} is no add effect of {action.display} "
                                          f"(it adds {', '.join(sorted(effects)) or 'nothing'})")
    free_data = r.table(data, "free", where)
    free: dict[str, Spec] = {}
    for var, v in free_data.items():
        _state_var(r, var, where, f"free.{var}")
        if var not in writes:
            raise r.err(where, f"free.{var}", f"{var} is not among the written variables "
                                              f"{list(writes)}")
        lo, hi = r.range_(v, where, f"free.{var}")
        _check_domain(r, t, var, lo, hi, where, f"free.{var}")
        angular = any(p.angular for p in t.params if p.var == var) or var == "phi"
        free[var] = Free(lo, hi, angular)
    settings_data = r.table(data, "settings", where)
    needed = [p.name for p in t.params if p.role == "setting"]
    op_params = [v.lstrip("?") for v, _ in action.params]
    values: dict[str, Value] = {}
    for key, v in settings_data.items():
        if key not in needed:
            raise r.err(where, f"settings.{key}", f"{t.name} has no setting {key!r} "
                                                  f"(settings: {', '.join(needed) or 'none'})")
        if isinstance(v, str) and v.startswith("?"):
            values[key] = r.attribute_ref(v, op_params, where, f"settings.{key}")
        else:
            x = r.number(v, where, f"settings.{key}")
            p = t.params[t.param_index(key)]
            if not p.min <= x <= p.max:
                raise r.err(where, f"settings.{key}", f"{x:g} leaves the domain "
                                                      f"[{p.min:g}, {p.max:g}] of {t.name}'s "
                                                      f"parameter {key}")
            values[key] = x
    for key in needed:
        if key not in values:
            p = t.params[t.param_index(key)]
            raise r.err(where, f"settings.{key}", f"missing: {t.name}'s setting {key} "
                                                  f"[{p.unit}] needs a number or an attribute "
                                                  f"like \"?{op_params[0] if op_params else 'p'}"
                                                  f".{key}\"")
    return ExecutableSchema(name, t.name, label, writes, tuple(p.lower() for p in purpose),
                            free, _settings(str(r.path), name, t, values) if needed else None)


def load_bindings(bindings: str | Path, domain: str | Path, problem: str | Path) -> Bindings:
    """Read and check a bindings file against its domain and problem; load its user types."""
    path, dpath, ppath = Path(bindings), Path(domain), Path(problem)
    r = _Reader(path)
    try:
        data = tomllib.loads(path.read_text())
    except FileNotFoundError:
        raise BindingsError(f"{path}: no such file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise BindingsError(f"{path}: cannot be read: {exc}") from None
    except tomllib.TOMLDecodeError as exc:
        raise BindingsError(f"{path}: not TOML: {exc}") from None
    for p in (dpath, ppath):
        if not p.is_file():
            raise BindingsError(f"{p}: no such file")
    dom = read_domain(dpath)
    prob = read_problem(ppath, dom)
    r.known_keys(data, TOP_KEYS, "")

    types: list[Path] = []
    raw_types = data.get("types", [])
    for so in ([raw_types] if isinstance(raw_types, str) else
               r.string_list(raw_types, "", "types")):
        so_path = (path.parent / so)
        try:
            load_user_types(so_path)
        except ValueError as exc:
            raise r.err("", "types", str(exc)) from None
        types.append(so_path.resolve())
    world = data.get("world", dom.name)
    if not isinstance(world, str) or not re.fullmatch(r"[A-Za-z][\w-]*", world):
        raise r.err("", "world", f"must be a name (letters, digits, - and _), not {world!r}")
    models: Path | None = None
    if "models" in data:
        if not isinstance(data["models"], str):
            raise r.err("", "models", "must be a folder (a string)")
        models = (path.parent / data["models"]).resolve()

    start_data = r.table(data, "start", "")
    if not start_data:
        raise r.err("start", None, "missing: the robot's state when the plan starts "
                                   "(e.g. x, y, phi, v)")
    start = {_state_var(r, var, "start"): r.number(v, "start", var)
             for var, v in start_data.items()}
    state = tuple(sorted(start, key=lambda v: SLOTS[v]))

    symbols: dict[str, SymbolValue] = {o: ObjectAttributes({}) for o in prob.objects}
    for obj, attrs in r.table(data, "objects", "").items():
        where = f"objects.{obj}"
        if obj.lower() not in prob.objects:
            raise r.err(where, None, f"{ppath} has no object {obj} (objects: "
                                     f"{', '.join(sorted(prob.objects))})")
        if not isinstance(attrs, dict):
            raise r.err("objects", obj, "must be a table of numeric attributes")
        symbols[obj.lower()] = ObjectAttributes({k: r.number(v, where, k)
                                                 for k, v in attrs.items()})

    meanings: dict[str, Meaning] = {}
    for pred, table in r.table(data, "predicates", "").items():
        where = f"predicates.{pred}"
        if pred.lower() not in dom.predicates:
            raise r.err(where, None, f"{dpath} has no predicate {pred} "
                                     f"(predicates: {', '.join(sorted(dom.predicates))})")
        if not isinstance(table, dict):
            raise r.err("predicates", pred, "must be a table (empty: no continuous meaning)")
        params = dom.predicate_params[pred.lower()]
        specs = {_state_var(r, var, where): _spec_source(r, v, var, params, where, var)
                 for var, v in table.items()}
        meanings[pred.lower()] = _meaning_of(str(path), pred.lower(), specs)

    ops = r.table(data, "operators", "")
    schemas: dict[str, ExecutableSchema] = {}
    for name, op in ops.items():
        if name.lower() not in dom.actions:
            raise r.err(f"operators.{name}", None, f"{dpath} has no operator {name} "
                        f"(operators: {', '.join(a.display for a in dom.actions.values())})")
        schemas[name.lower()] = _operator(r, name.lower(), op, dom)
    for name, action in dom.actions.items():
        if name not in schemas:
            raise r.err("operators", None, f"no table [operators.{action.display}] for the "
                                           f"operator {action.display} of {dpath}")
    _check_meaning_ranges(r, data, schemas)

    ws = WorldSchemas(state, meanings, schemas, world, None, str(path))
    anch = Anchoring(world, None, dict(prob.objects), sorted(prob.init), sorted(prob.goal),
                     symbols, dict(dom.display), start)
    return Bindings(path, dpath, ppath, dom, prob, ws, anch, tuple(types), models)


def _check_meaning_ranges(r: _Reader, data: Mapping[str, Any],
                          schemas: Mapping[str, ExecutableSchema]) -> None:
    """A predicate's constant or range must fit every action type that writes its variable."""
    for pred, table in data.get("predicates", {}).items():
        for var, v in table.items():
            if isinstance(v, str) and v.startswith("?"):
                continue
            lo, hi = r.range_(v, f"predicates.{pred}", var) if isinstance(v, list) else \
                (r.number(v, f"predicates.{pred}", var),) * 2
            for sch in schemas.values():
                if var in sch.writes:
                    _check_domain(r, action_type(sch.action_type), var, lo, hi,
                                  f"predicates.{pred}", var)

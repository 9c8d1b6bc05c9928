"""A small reader for the STRIPS + typing subset of PDDL, and the grounding of plan steps.

This is our own parser (pyperplan, being GPL, only runs as a separate process). It reads what
the domains in `planning/pddl/` use: `(:requirements :strips :typing)`, a type hierarchy, typed
predicates and constants, actions whose precondition is a conjunction of atoms and whose effect a
conjunction of atoms and negated atoms; problems with typed objects, an initial state of ground
atoms and a conjunctive goal. Names are case-insensitive (kept in lower case, with the spelling of
the file remembered for display). Every error names the file, line and column.

    domain = read_domain(path)
    problem = read_problem(problem_path, domain)
    step = domain.ground("approachball", ("startpose", "ballpos"), problem)
    step.pre, step.add, step.delete   # frozensets of Fact = tuple[str, ...]
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Iterator, Union

Fact = tuple[str, ...]  # ("robot-at", "ballpos"): predicate then arguments, lower case


class PddlError(ValueError):
    """A PDDL text that this reader does not accept: where, and why."""

    def __init__(self, source: str, line: int, col: int, message: str) -> None:
        self.source, self.line, self.col, self.message = source, line, col, message
        super().__init__(f"{source}:{line}:{col}: {message}")


# --- s-expressions --------------------------------------------------------------------------

@dataclass(frozen=True)
class Sym:
    text: str   # lower case
    raw: str    # as written
    line: int
    col: int


@dataclass
class SList:
    items: list["SExpr"]
    line: int
    col: int


SExpr = Union[Sym, SList]


def _tokens(text: str, source: str) -> Iterator[tuple[str, int, int]]:
    line, col, i, n = 1, 1, 0, len(text)
    while i < n:
        c = text[i]
        if c == "\n":
            line, col, i = line + 1, 1, i + 1
        elif c.isspace():
            col, i = col + 1, i + 1
        elif c == ";":
            while i < n and text[i] != "\n":
                i += 1
        elif c in "()":
            yield c, line, col
            col, i = col + 1, i + 1
        else:
            j = i
            while j < n and not text[j].isspace() and text[j] not in "();":
                j += 1
            yield text[i:j], line, col
            col, i = col + (j - i), j


def parse_sexprs(text: str, source: str = "<text>") -> list[SExpr]:
    """All top-level s-expressions of a text."""
    stack: list[SList] = []
    top: list[SExpr] = []
    for tok, line, col in _tokens(text, source):
        if tok == "(":
            stack.append(SList([], line, col))
        elif tok == ")":
            if not stack:
                raise PddlError(source, line, col, "unbalanced ')'")
            done = stack.pop()
            (stack[-1].items if stack else top).append(done)
        else:
            sym = Sym(tok.lower(), tok, line, col)
            if not stack:
                raise PddlError(source, line, col, f"symbol {tok!r} outside any '(...)'")
            stack[-1].items.append(sym)
    if stack:
        s = stack[-1]
        raise PddlError(source, s.line, s.col, "'(' is never closed")
    return top


# --- the model --------------------------------------------------------------------------------

@dataclass(frozen=True)
class Atom:
    """A predicate applied to variables (?x) or constants, as written in an action."""
    predicate: str
    args: tuple[str, ...]

    def bind(self, binding: dict[str, str]) -> Fact:
        return (self.predicate, *(binding.get(a, a) for a in self.args))


@dataclass
class Action:
    name: str
    display: str                        # the spelling of the domain file
    params: list[tuple[str, str]]       # (?var, type)
    pre: list[Atom]
    add: list[Atom]
    delete: list[Atom]


@dataclass(frozen=True)
class GroundStep:
    """One plan step with its arguments substituted."""
    index: int                          # 1-based position in the plan
    action: str                         # lower case
    display: str
    args: tuple[str, ...]
    pre: frozenset[Fact]
    add: frozenset[Fact]
    delete: frozenset[Fact]

    def __str__(self) -> str:
        return f"({self.display} {' '.join(self.args)})" if self.args else f"({self.display})"


@dataclass
class Domain:
    name: str
    source: str
    types: dict[str, str | None]        # type -> parent (None for the root "object")
    predicates: dict[str, list[str]]    # name -> argument types
    constants: dict[str, str]
    actions: dict[str, Action]
    display: dict[str, str] = field(default_factory=dict)  # lower -> spelling, for symbols

    def is_subtype(self, t: str, of: str) -> bool:
        seen: set[str] = set()
        cur: str | None = t
        while cur is not None and cur not in seen:
            if cur == of:
                return True
            seen.add(cur)
            cur = self.types.get(cur)
        return of == "object"

    def ground(self, action: str, args: tuple[str, ...], problem: "Problem",
               index: int = 0) -> GroundStep:
        """The ground preconditions and effects of `(action args...)` in `problem`."""
        name = action.lower()
        if name not in self.actions:
            raise ValueError(f"domain {self.name}: no action {action!r} "
                             f"(it has {', '.join(a.display for a in self.actions.values())})")
        a = self.actions[name]
        args = tuple(x.lower() for x in args)
        if len(args) != len(a.params):
            raise ValueError(f"({a.display} {' '.join(args)}): takes {len(a.params)} arguments")
        objects = {**self.constants, **problem.objects}
        binding: dict[str, str] = {}
        for (var, typ), obj in zip(a.params, args):
            if obj not in objects:
                raise ValueError(f"({a.display} {' '.join(args)}): unknown object {obj!r}")
            if not self.is_subtype(objects[obj], typ):
                raise ValueError(f"({a.display} {' '.join(args)}): {obj} is a {objects[obj]}, "
                                 f"not a {typ}")
            binding[var] = obj
        return GroundStep(index, name, a.display, args,
                          frozenset(x.bind(binding) for x in a.pre),
                          frozenset(x.bind(binding) for x in a.add),
                          frozenset(x.bind(binding) for x in a.delete))


@dataclass
class Problem:
    name: str
    domain: str
    source: str
    objects: dict[str, str]             # object -> type
    init: frozenset[Fact]
    goal: frozenset[Fact]


# --- reading helpers --------------------------------------------------------------------------

class _Reader:
    def __init__(self, source: str) -> None:
        self.source = source

    def err(self, at: SExpr, message: str) -> PddlError:
        return PddlError(self.source, at.line, at.col, message)

    def sym(self, e: SExpr, what: str) -> Sym:
        if not isinstance(e, Sym):
            raise self.err(e, f"expected {what}, got a list")
        return e

    def lst(self, e: SExpr, what: str) -> SList:
        if not isinstance(e, SList):
            raise self.err(e, f"expected {what} in '(...)', got {e.raw!r}")
        return e

    def typed_list(self, items: list[SExpr], variables: bool) -> list[tuple[Sym, str]]:
        """`a b - t c - u d` -> [(a, t), (b, t), (c, u), (d, object)]."""
        out: list[tuple[Sym, str]] = []
        pending: list[Sym] = []
        i = 0
        while i < len(items):
            s = self.sym(items[i], "a name")
            if s.text == "-":
                if i + 1 >= len(items):
                    raise self.err(s, "'-' must be followed by a type")
                t = self.sym(items[i + 1], "a type ('either' types are not supported)")
                if not pending:
                    raise self.err(s, "'-' without names before it")
                out.extend((p, t.text) for p in pending)
                pending = []
                i += 2
                continue
            if variables and not s.text.startswith("?"):
                raise self.err(s, f"expected a variable ?name, got {s.raw!r}")
            if not variables and s.text.startswith("?"):
                raise self.err(s, f"expected a name, got the variable {s.raw!r}")
            pending.append(s)
            i += 1
        out.extend((p, "object") for p in pending)
        return out

    def atom(self, e: SExpr, what: str) -> tuple[SList, str, list[Sym]]:
        lst = self.lst(e, what)
        if not lst.items:
            raise self.err(lst, f"empty {what}")
        head = self.sym(lst.items[0], "a predicate name")
        return lst, head.text, [self.sym(x, "an argument") for x in lst.items[1:]]

    def conjunction(self, e: SExpr, what: str) -> list[SExpr]:
        lst = self.lst(e, what)
        if lst.items and isinstance(lst.items[0], Sym) and lst.items[0].text == "and":
            return lst.items[1:]
        return [lst] if lst.items else []


def _sections(r: _Reader, top: list[SExpr], kind: str) -> tuple[Sym, list[SList]]:
    if len(top) != 1:
        where = top[1] if len(top) > 1 else None
        if where is None:
            raise PddlError(r.source, 1, 1, f"no '(define ({kind} ...) ...)' found")
        raise r.err(where, "text after the end of the definition")
    d = r.lst(top[0], "(define ...)")
    if len(d.items) < 2 or not isinstance(d.items[0], Sym) or d.items[0].text != "define":
        raise r.err(d, "expected (define ...)")
    head = r.lst(d.items[1], f"({kind} NAME)")
    if len(head.items) != 2 or r.sym(head.items[0], kind).text != kind:
        raise r.err(head, f"expected ({kind} NAME)")
    name = r.sym(head.items[1], f"a {kind} name")
    secs = []
    for s in d.items[2:]:
        s = r.lst(s, "a section such as (:predicates ...)")
        if not s.items or not isinstance(s.items[0], Sym) or not s.items[0].text.startswith(":"):
            raise r.err(s, "expected a section such as (:predicates ...)")
        secs.append(s)
    return name, secs


SUPPORTED_REQUIREMENTS = {":strips", ":typing"}
_NOT_STRIPS = {"or", "not", "and", "forall", "exists", "when", "imply", "="}


def parse_domain(text: str, source: str = "<domain>") -> Domain:
    r = _Reader(source)
    name, secs = _sections(r, parse_sexprs(text, source), "domain")
    dom = Domain(name.text, source, {"object": None}, {}, {}, {})
    dom.display[name.text] = name.raw
    for s in secs:
        key = s.items[0]
        assert isinstance(key, Sym)
        body = s.items[1:]
        if key.text == ":requirements":
            for req in body:
                q = r.sym(req, "a requirement")
                if q.text not in SUPPORTED_REQUIREMENTS:
                    raise r.err(q, f"requirement {q.raw} is not supported (only :strips :typing)")
        elif key.text == ":types":
            for tsym, parent in r.typed_list(body, variables=False):
                if tsym.text == "object":
                    continue
                dom.types[tsym.text] = parent
                # a parent used before (or without) its own declaration is a child of object
                dom.types.setdefault(parent, "object" if parent != "object" else None)
        elif key.text == ":constants":
            for csym, ctype in r.typed_list(body, variables=False):
                dom.constants[csym.text] = ctype
                dom.display[csym.text] = csym.raw
        elif key.text == ":predicates":
            for p in body:
                lst = r.lst(p, "a predicate (name ?arg - type ...)")
                if not lst.items:
                    raise r.err(lst, "empty predicate")
                pname = r.sym(lst.items[0], "a predicate name")
                if pname.text in dom.predicates:
                    raise r.err(pname, f"predicate {pname.raw} declared twice")
                dom.predicates[pname.text] = [typ for _, typ in r.typed_list(lst.items[1:], True)]
                dom.display[pname.text] = pname.raw
        elif key.text == ":action":
            a = _parse_action(r, s, dom)
            if a.name in dom.actions:
                raise r.err(s, f"action {a.display} defined twice")
            dom.actions[a.name] = a
        else:
            raise r.err(key, f"section {key.raw} is not supported in this STRIPS subset")
    if not dom.actions:
        raise PddlError(source, name.line, name.col, f"domain {name.raw} has no actions")
    return dom


def _parse_action(r: _Reader, s: SList, dom: Domain) -> Action:
    if len(s.items) < 2:
        raise r.err(s, "(:action NAME ...) needs a name")
    name = r.sym(s.items[1], "an action name")
    fields: dict[str, SExpr] = {}
    rest = s.items[2:]
    if len(rest) % 2:
        raise r.err(s, f"action {name.raw}: keys and values must come in pairs")
    for k, v in zip(rest[::2], rest[1::2]):
        key = r.sym(k, "a key such as :parameters")
        if key.text not in (":parameters", ":precondition", ":effect"):
            raise r.err(key, f"action {name.raw}: unknown key {key.raw}")
        fields[key.text] = v
    params_expr = fields.get(":parameters", SList([], s.line, s.col))
    params = [(v.text, t) for v, t in r.typed_list(r.lst(params_expr, "parameters").items, True)]
    for _, t in params:
        if t not in dom.types:
            raise r.err(params_expr, f"action {name.raw}: undeclared type {t}")
    variables = {v for v, _ in params}

    def check_atom(e: SExpr, what: str) -> Atom:
        head = r.lst(e, what).items[:1]
        if head and isinstance(head[0], Sym) and head[0].text in _NOT_STRIPS:
            raise r.err(e, f"action {name.raw}: '{head[0].raw}' is not allowed here "
                           f"(STRIPS subset: conjunctions of atoms)")
        lst, pred, args = r.atom(e, what)
        if pred not in dom.predicates:
            raise r.err(lst, f"action {name.raw}: undeclared predicate {pred}")
        if len(args) != len(dom.predicates[pred]):
            raise r.err(lst, f"action {name.raw}: ({pred} ...) takes "
                             f"{len(dom.predicates[pred])} arguments, got {len(args)}")
        for a in args:
            if a.text.startswith("?") and a.text not in variables:
                raise r.err(a, f"action {name.raw}: unknown variable {a.raw}")
            if not a.text.startswith("?") and a.text not in dom.constants:
                raise r.err(a, f"action {name.raw}: unknown constant {a.raw}")
        return Atom(pred, tuple(a.text for a in args))

    pre = [check_atom(e, "a precondition atom")
           for e in r.conjunction(fields.get(":precondition", SList([], s.line, s.col)),
                                  "precondition")]
    add: list[Atom] = []
    delete: list[Atom] = []
    for e in r.conjunction(fields.get(":effect", SList([], s.line, s.col)), "effect"):
        lst = r.lst(e, "an effect")
        if lst.items and isinstance(lst.items[0], Sym) and lst.items[0].text == "not":
            if len(lst.items) != 2:
                raise r.err(lst, "(not ...) takes one atom")
            delete.append(check_atom(lst.items[1], "a deleted atom"))
        else:
            add.append(check_atom(lst, "an effect atom"))
    dom.display[name.text] = name.raw
    return Action(name.text, name.raw, params, pre, add, delete)


def parse_problem(text: str, domain: Domain, source: str = "<problem>") -> Problem:
    r = _Reader(source)
    name, secs = _sections(r, parse_sexprs(text, source), "problem")
    prob = Problem(name.text, "", source, {}, frozenset(), frozenset())
    init: list[Fact] = []
    goal: list[Fact] = []
    seen: set[str] = set()

    def ground_atom(e: SExpr, what: str) -> Fact:
        lst, pred, args = r.atom(e, what)
        if pred not in domain.predicates:
            raise r.err(lst, f"undeclared predicate {pred} (domain {domain.name})")
        types = domain.predicates[pred]
        if len(args) != len(types):
            raise r.err(lst, f"({pred} ...) takes {len(types)} arguments, got {len(args)}")
        objs = {**domain.constants, **prob.objects}
        for a, t in zip(args, types):
            if a.text not in objs:
                raise r.err(a, f"unknown object {a.raw}")
            if not domain.is_subtype(objs[a.text], t):
                raise r.err(a, f"{a.raw} is a {objs[a.text]}, but ({pred} ...) wants a {t}")
        return (pred, *(a.text for a in args))

    for s in secs:
        key = s.items[0]
        assert isinstance(key, Sym)
        seen.add(key.text)
        body = s.items[1:]
        if key.text == ":domain":
            d = r.sym(body[0], "a domain name") if body else None
            if d is None or d.text != domain.name:
                raise r.err(s, f"problem is for domain {d.raw if d else '?'}, "
                               f"not {domain.name}")
            prob.domain = d.text
        elif key.text == ":objects":
            for o, t in r.typed_list(body, variables=False):
                if t not in domain.types:
                    raise r.err(o, f"object {o.raw}: undeclared type {t}")
                if o.text in prob.objects:
                    raise r.err(o, f"object {o.raw} declared twice")
                prob.objects[o.text] = t
                domain.display.setdefault(o.text, o.raw)
        elif key.text == ":init":
            init.extend(ground_atom(e, "an initial fact") for e in body)
        elif key.text == ":goal":
            if len(body) != 1:
                raise r.err(s, "(:goal ...) takes one condition")
            goal.extend(ground_atom(e, "a goal atom") for e in r.conjunction(body[0], "goal"))
        else:
            raise r.err(key, f"section {key.raw} is not supported in this STRIPS subset")
    for needed in (":domain", ":goal"):
        if needed not in seen:
            raise PddlError(source, name.line, name.col, f"problem {name.raw} has no {needed}")
    prob.init, prob.goal = frozenset(init), frozenset(goal)
    return prob


def read_domain(path: str | Path) -> Domain:
    path = Path(path)
    return parse_domain(path.read_text(), str(path))


def read_problem(path: str | Path, domain: Domain) -> Problem:
    path = Path(path)
    return parse_problem(path.read_text(), domain, str(path))


def fact_str(f: Fact, display: dict[str, str] | None = None) -> str:
    d = display or {}
    return "(" + " ".join(d.get(x, x) for x in f) + ")"


def problem_text(name: str, domain: str, objects: dict[str, str], init: list[Fact],
                 goal: list[Fact], comment: str = "") -> str:
    """A PDDL problem as text (objects grouped by type, facts in the given order)."""
    by_type: dict[str, list[str]] = {}
    for o, t in objects.items():
        by_type.setdefault(t, []).append(o)
    lines = [f"; {c}" for c in comment.splitlines()] if comment else []
    lines.append(f"(define (problem {name}) (:domain {domain})")
    lines.append("  (:objects " + " ".join(f"{' '.join(os)} - {t}" for t, os in by_type.items())
                 + ")")
    lines.append("  (:init")
    lines.extend(f"    {fact_str(f)}" for f in init)
    lines.append("  )")
    lines.append("  (:goal (and " + " ".join(fact_str(f) for f in goal) + ")))")
    return "\n".join(lines) + "\n"

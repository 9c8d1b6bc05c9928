"""A small reader for the STRIPS + typing subset of PDDL, and the grounding of plan steps.

This is our own parser (pyperplan, being GPL, only runs as a separate process). It reads STRIPS
with typing, negative preconditions and equality: a type hierarchy, typed predicates and
constants, actions whose precondition is a conjunction of atoms, negated atoms `(not (p ...))`,
equalities `(= ?a ?b)` and inequalities `(not (= ?a ?b))`, and whose effect is a conjunction of
atoms and negated atoms; problems with typed objects, an initial state of ground atoms and a
conjunctive goal of atoms and negated atoms. Names are case-insensitive (kept in lower case, with
the spelling of the file remembered for display). Every error names the file, line and column.

Requirements: `:strips :typing :negative-preconditions :equality` are read. Any other standard
requirement (`:adl`, `:conditional-effects`, ...) that a domain declares is accepted with a line
in `Domain.warnings`, because a domain this reader accepts cannot be using it: each construct
beyond the subset (`or`, `forall`, `when`, `:functions`, ...) is an error at its own position that
names the requirement it needs. An unknown requirement is an error.

    domain = read_domain(path)
    problem = read_problem(problem_path, domain)
    step = domain.ground("approachball", ("startpose", "ballpos"), problem)
    step.pre, step.add, step.delete   # frozensets of Fact = tuple[str, ...]
    step.pre_neg                      # atoms that must be false before the step
    domain.warnings                   # "file:line:col: warning: ..." lines for the caller to print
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
    end: tuple[int, int] | None = None  # line, column of its ')' (None while open)


SExpr = Union[Sym, SList]

# Heads that only a (define ...) holds directly, and keys that only an (:action ...) holds: met
# anywhere else in a text whose parentheses do not balance, they show which '(' was left open.
SECTION_KEYS = frozenset({":requirements", ":types", ":constants", ":predicates", ":functions",
                          ":action", ":durative-action", ":derived", ":domain", ":objects",
                          ":init", ":goal", ":metric", ":constraints"})
ACTION_KEYS = frozenset({":parameters", ":precondition", ":effect"})


def _tokens(text: str, source: str) -> Iterator[tuple[str, int, int, bool]]:
    """(token, line, column, first on its line)."""
    line, col, i, n = 1, 1, 0, len(text)
    first = True
    while i < n:
        c = text[i]
        if c == "\n":
            line, col, i, first = line + 1, 1, i + 1, True
        elif c.isspace():
            col, i = col + 1, i + 1
        elif c == ";":
            while i < n and text[i] != "\n":
                i += 1
        elif c in "()":
            yield c, line, col, first
            col, i, first = col + 1, i + 1, False
        else:
            j = i
            while j < n and not text[j].isspace() and text[j] not in "();":
                j += 1
            yield text[i:j], line, col, first
            col, i, first = col + (j - i), j, False


class _Open:
    """A list being read, with the indentation of the line it starts on."""

    def __init__(self, lst: SList, indent: int) -> None:
        self.lst, self.indent = lst, indent


def parse_sexprs(text: str, source: str = "<text>", single: bool = False) -> list[SExpr]:
    """All top-level s-expressions of a text.

    An unclosed '(' is reported where it is, by the first evidence in the text: a list that
    holds a section or action key it cannot hold (`(:action` inside `(:predicates`, `:effect`
    inside `(and`), or one that holds a line indented no deeper than its own first line; with
    no evidence, the innermost list still open at the end. With single=True (a PDDL file: one
    definition) an extra ')' that ends the definition early, before another ')' or a symbol, is
    reported at that ')'."""
    stack: list[_Open] = []
    top: list[SExpr] = []
    # the first evidence of each kind: (where it is, the list it blames, what it says)
    blame: tuple[tuple[int, int], SList, str] | None = None          # a misplaced key
    indent_blame: tuple[tuple[int, int], SList, str] | None = None   # a line not indented
    extra: PddlError | None = None      # an (:action ...) closed before one of its keys
    line_indent = 0

    def early_end() -> PddlError | None:
        """With single=True and the definition already closed: its ')' was an extra one."""
        first_list = top[0] if single and top else None
        if not isinstance(first_list, SList) or first_list.end is None:
            return None
        return PddlError(source, *first_list.end, f"extra ')': it ends the definition opened "
                                                  f"at {first_list.line}:{first_list.col} early")

    for tok, line, col, first in _tokens(text, source):
        if first:
            line_indent = col - 1
            # a line inside a list that is not indented deeper than the list's own first line
            # should have come after that list's ')' (the outermost list is exempt: PDDL files
            # often write their sections at column 1)
            if len(stack) > 1 and indent_blame is None and stack[-1].lst.line < line:
                cur = stack[-1]
                if (tok != ")" and col - 1 <= cur.indent) or (tok == ")" and col - 1 < cur.indent):
                    indent_blame = ((line, col), cur.lst, f"line {line} is not indented inside it")
        if tok == "(":
            stack.append(_Open(SList([], line, col), line_indent))
        elif tok == ")":
            if not stack:
                # right after the definition's own ')' this one is the extra; later, the
                # definition's ')' was (it came early, and more text followed it)
                raise extra or (early_end() if len(top) > 1 else None) or PddlError(
                    source, line, col, "unbalanced ')'")
            done = stack.pop().lst
            done.end = (line, col)
            (stack[-1].lst.items if stack else top).append(done)
        else:
            sym = Sym(tok.lower(), tok, line, col)
            if not stack:
                raise extra or early_end() or PddlError(source, line, col,
                                                        f"symbol {tok!r} outside any '(...)'")
            cur_list = stack[-1].lst
            if blame is None:
                if not cur_list.items and sym.text in SECTION_KEYS and len(stack) > 2:
                    blame = ((line, col), stack[-2].lst, f"({sym.raw} ...) at {cur_list.line}:"
                                                         f"{cur_list.col} is inside it")
                elif cur_list.items and sym.text in ACTION_KEYS and not (
                        isinstance(cur_list.items[0], Sym)
                        and cur_list.items[0].text in (":action", ":durative-action")):
                    blame = ((line, col), cur_list, f"{sym.raw} at {line}:{col} is inside it")
                    done = cur_list.items[-1]
                    if (extra is None and isinstance(done, SList) and done.end and done.items
                            and isinstance(done.items[0], Sym)
                            and done.items[0].text in (":action", ":durative-action")):
                        # the action just before the key was closed early: by an extra ')'
                        extra = PddlError(source, *done.end,
                                          f"extra ')': it ends the ({done.items[0].raw} ...) "
                                          f"opened at {done.line}:{done.col} before its "
                                          f"{sym.raw} at {line}:{col}")
            cur_list.items.append(sym)
    if stack:
        # the evidence on the earlier line wins; on one line, a misplaced key (sort is stable)
        found = sorted([e for e in (blame, indent_blame) if e is not None], key=lambda e: e[0][0])
        _, lst, why = found[0] if found else ((0, 0), stack[-1].lst, "")
        raise PddlError(source, lst.line, lst.col,
                        "'(' is never closed" + (f": {why}" if why else ""))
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
    pre_neg: list[Atom] = field(default_factory=list)    # (not (p ...)): must be false
    equal: list[tuple[str, str]] = field(default_factory=list)      # (= a b): same object
    not_equal: list[tuple[str, str]] = field(default_factory=list)  # (not (= a b))
    line: int = 0                       # where (:action ...) starts in the domain file
    col: int = 0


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
    pre_neg: frozenset[Fact] = frozenset()   # must be false in the state before the step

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
    warnings: list[str] = field(default_factory=list)      # "file:line:col: warning: ..."
    predicate_params: dict[str, list[str]] = field(default_factory=dict)  # name -> ?args, no "?"

    @property
    def negated_predicates(self) -> set[str]:
        """Predicates some precondition requires to be false."""
        return {x.predicate for a in self.actions.values() for x in a.pre_neg}

    @property
    def uses_equality(self) -> bool:
        return any(a.equal or a.not_equal for a in self.actions.values())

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
        call = f"({a.display} {' '.join(args)})"
        for (x, y), same in [(e, True) for e in a.equal] + [(e, False) for e in a.not_equal]:
            if (binding.get(x, x) == binding.get(y, y)) != same:
                raise ValueError(f"{call}: precondition {'' if same else '(not '}(= {x} {y})"
                                 f"{'' if same else ')'} does not hold")
        return GroundStep(index, name, a.display, args,
                          frozenset(x.bind(binding) for x in a.pre),
                          frozenset(x.bind(binding) for x in a.add),
                          frozenset(x.bind(binding) for x in a.delete),
                          frozenset(x.bind(binding) for x in a.pre_neg))


@dataclass
class Problem:
    name: str
    domain: str
    source: str
    objects: dict[str, str]             # object -> type
    init: frozenset[Fact]
    goal: frozenset[Fact]
    goal_neg: frozenset[Fact] = frozenset()  # (not (p ...)) in the goal: must end false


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
        first = top[0]
        if (isinstance(first, SList) and first.end and isinstance(where, SList) and where.items
                and isinstance(where.items[0], Sym) and where.items[0].text in SECTION_KEYS):
            # a section after the definition: the ')' that ended it early is the extra one
            raise PddlError(r.source, *first.end,
                            f"extra ')': it ends the definition opened at {first.line}:"
                            f"{first.col} before ({where.items[0].raw} ...) at "
                            f"{where.line}:{where.col}")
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


SUPPORTED_REQUIREMENTS = (":strips", ":typing", ":negative-preconditions", ":equality")
# The other requirements of PDDL 1.2-3.1: accepted when declared (with a warning), since a domain
# this reader accepts cannot be using them.
OTHER_REQUIREMENTS = frozenset({
    ":adl", ":disjunctive-preconditions", ":existential-preconditions",
    ":universal-preconditions", ":quantified-preconditions", ":conditional-effects",
    ":fluents", ":numeric-fluents", ":object-fluents", ":durative-actions",
    ":duration-inequalities", ":continuous-effects", ":derived-predicates",
    ":timed-initial-literals", ":preferences", ":constraints", ":action-costs",
    ":domain-axioms", ":action-expansions", ":foreach-expansions", ":dag-expansions",
    ":subgoals-through-axioms", ":safety-constraints", ":expression-evaluation",
    ":open-world", ":true-negation", ":ucpop"})
# what a construct beyond the subset needs (named in its error)
_NEEDS = {"or": ":disjunctive-preconditions", "imply": ":disjunctive-preconditions",
          "exists": ":existential-preconditions", "forall": ":universal-preconditions",
          "when": ":conditional-effects", ":functions": ":numeric-fluents",
          ":metric": ":numeric-fluents", ":derived": ":derived-predicates",
          ":durative-action": ":durative-actions", ":constraints": ":constraints"}
# requirements that cover a construct this reader supports (any one of them counts as used)
_COVERS = {"negation": (":negative-preconditions", ":adl"), "equality": (":equality", ":adl"),
           "typing": (":typing",)}   # :adl counts only for what it adds beyond :typing
_NOT_STRIPS = {"or", "and", "forall", "exists", "when", "imply"}


def _unsupported(what: str) -> str:
    need = _NEEDS.get(what)
    return f" (it needs {need}, which this reader does not support)" if need else ""


def _read_requirements(r: _Reader, body: list[SExpr], into: dict[str, Sym]) -> None:
    for req in body:
        q = r.sym(req, "a requirement")
        if q.text not in SUPPORTED_REQUIREMENTS and q.text not in OTHER_REQUIREMENTS:
            raise r.err(q, f"unknown requirement {q.raw} (this reader supports "
                           f"{' '.join(SUPPORTED_REQUIREMENTS)})")
        into.setdefault(q.text, q)


def _requirement_warnings(source: str, declared: dict[str, Sym],
                          used: dict[str, tuple[int, int]]) -> list[str]:
    """One line per declared requirement nothing uses, and per construct used undeclared."""
    out = []
    for text, q in declared.items():
        covers = [k for k, reqs in _COVERS.items() if text in reqs]
        if text == ":strips" or any(k in used for k in covers):
            continue
        out.append(f"{source}:{q.line}:{q.col}: warning: requirement {q.raw} is declared but "
                   f"never used (accepted)")
    for what, (line, col) in used.items():
        if what != "typing" and not any(q in declared for q in _COVERS[what]):
            out.append(f"{source}:{line}:{col}: warning: {what} is used but {_COVERS[what][0]} "
                       f"is not declared in (:requirements ...)")
    return out


def parse_domain(text: str, source: str = "<domain>") -> Domain:
    r = _Reader(source)
    name, secs = _sections(r, parse_sexprs(text, source, single=True), "domain")
    dom = Domain(name.text, source, {"object": None}, {}, {}, {})
    dom.display[name.text] = name.raw
    declared: dict[str, Sym] = {}
    used: dict[str, tuple[int, int]] = {}
    for s in secs:
        key = s.items[0]
        assert isinstance(key, Sym)
        body = s.items[1:]
        if key.text == ":requirements":
            _read_requirements(r, body, declared)
        elif key.text == ":types":
            # the only use of :typing: a typed constant, predicate or parameter needs its type
            # declared here first
            used.setdefault("typing", (key.line, key.col))
            for tsym, parent in r.typed_list(body, variables=False):
                if tsym.text == "object":
                    continue
                dom.types[tsym.text] = parent
                # a parent used before (or without) its own declaration is a child of object
                dom.types.setdefault(parent, "object" if parent != "object" else None)
        elif key.text == ":constants":
            for csym, ctype in r.typed_list(body, variables=False):
                if ctype not in dom.types:
                    raise r.err(csym, f"constant {csym.raw}: undeclared type {ctype}")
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
                typed = r.typed_list(lst.items[1:], True)
                for v, typ in typed:
                    if typ not in dom.types:
                        raise r.err(v, f"predicate {pname.raw}: undeclared type {typ}")
                dom.predicates[pname.text] = [typ for _, typ in typed]
                dom.predicate_params[pname.text] = [v.text[1:] for v, _ in typed]
                dom.display[pname.text] = pname.raw
        elif key.text == ":action":
            a = _parse_action(r, s, dom, used)
            if a.name in dom.actions:
                raise r.err(s, f"action {a.display} defined twice")
            dom.actions[a.name] = a
        else:
            raise r.err(key, f"section {key.raw} is not supported in this STRIPS subset"
                             f"{_unsupported(key.text)}")
    if not dom.actions:
        raise PddlError(source, name.line, name.col, f"domain {name.raw} has no actions")
    dom.warnings = _requirement_warnings(source, declared, used)
    return dom


def _parse_action(r: _Reader, s: SList, dom: Domain,
                  used: dict[str, tuple[int, int]]) -> Action:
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

    def term(a: Sym) -> str:
        if a.text.startswith("?") and a.text not in variables:
            raise r.err(a, f"action {name.raw}: unknown variable {a.raw}")
        if not a.text.startswith("?") and a.text not in dom.constants:
            raise r.err(a, f"action {name.raw}: unknown constant {a.raw}")
        return a.text

    def head(e: SExpr) -> str:
        items = e.items if isinstance(e, SList) else []
        return items[0].text if items and isinstance(items[0], Sym) else ""

    def check_atom(e: SExpr, what: str) -> Atom:
        h = head(r.lst(e, what))
        if h in _NOT_STRIPS or h in ("not", "="):
            raise r.err(e, f"action {name.raw}: '{h}' is not allowed here (STRIPS subset: "
                           f"conjunctions of atoms){_unsupported(h)}")
        lst, pred, args = r.atom(e, what)
        if pred not in dom.predicates:
            raise r.err(lst, f"action {name.raw}: undeclared predicate {pred}")
        if len(args) != len(dom.predicates[pred]):
            raise r.err(lst, f"action {name.raw}: ({pred} ...) takes "
                             f"{len(dom.predicates[pred])} arguments, got {len(args)}")
        return Atom(pred, tuple(term(a) for a in args))

    def equality(e: SList) -> tuple[str, str]:
        used.setdefault("equality", (e.line, e.col))
        if len(e.items) != 3:
            raise r.err(e, f"action {name.raw}: (= ...) takes 2 arguments, got "
                           f"{len(e.items) - 1}")
        return (term(r.sym(e.items[1], "a variable or constant")),
                term(r.sym(e.items[2], "a variable or constant")))

    act = Action(name.text, name.raw, params, [], [], [])
    for e in r.conjunction(fields.get(":precondition", SList([], s.line, s.col)),
                           "precondition"):
        lst = r.lst(e, "a precondition")
        if head(lst) == "=":
            act.equal.append(equality(lst))
        elif head(lst) == "not":
            if len(lst.items) != 2:
                raise r.err(lst, "(not ...) takes one atom")
            inner = r.lst(lst.items[1], "a negated atom")
            if head(inner) == "=":
                act.not_equal.append(equality(inner))
            else:
                used.setdefault("negation", (lst.line, lst.col))
                act.pre_neg.append(check_atom(inner, "a negated atom"))
        else:
            act.pre.append(check_atom(lst, "a precondition atom"))
    for e in r.conjunction(fields.get(":effect", SList([], s.line, s.col)), "effect"):
        lst = r.lst(e, "an effect")
        if head(lst) == "not":
            if len(lst.items) != 2:
                raise r.err(lst, "(not ...) takes one atom")
            act.delete.append(check_atom(lst.items[1], "a deleted atom"))
        else:
            act.add.append(check_atom(lst, "an effect atom"))
    dom.display[name.text] = name.raw
    act.line, act.col = s.line, s.col
    return act


def parse_problem(text: str, domain: Domain, source: str = "<problem>") -> Problem:
    r = _Reader(source)
    name, secs = _sections(r, parse_sexprs(text, source, single=True), "problem")
    prob = Problem(name.text, "", source, {}, frozenset(), frozenset())
    init: list[Fact] = []
    goal: list[Fact] = []
    goal_neg: list[Fact] = []
    seen: set[str] = set()
    declared: dict[str, Sym] = {}   # checked to be known; what a problem declares changes nothing

    def ground_atom(e: SExpr, what: str) -> Fact:
        items = r.lst(e, what).items
        pred = items[0].text if items and isinstance(items[0], Sym) else ""
        if pred in _NOT_STRIPS or pred in ("not", "="):
            raise r.err(e, f"'{pred}' is not allowed in {what}{_unsupported(pred)}")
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
        elif key.text == ":requirements":
            _read_requirements(r, body, declared)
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
            for e in r.conjunction(body[0], "goal"):
                lst = r.lst(e, "a goal atom")
                if lst.items and isinstance(lst.items[0], Sym) and lst.items[0].text == "not":
                    if len(lst.items) != 2:
                        raise r.err(lst, "(not ...) takes one atom")
                    goal_neg.append(ground_atom(lst.items[1], "a negated goal atom"))
                else:
                    goal.append(ground_atom(lst, "a goal atom"))
        else:
            raise r.err(key, f"section {key.raw} is not supported in this STRIPS subset"
                             f"{_unsupported(key.text)}")
    for needed in (":domain", ":goal"):
        if needed not in seen:
            raise PddlError(source, name.line, name.col, f"problem {name.raw} has no {needed}")
    prob.init, prob.goal, prob.goal_neg = frozenset(init), frozenset(goal), frozenset(goal_neg)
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

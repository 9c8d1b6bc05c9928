#!/usr/bin/env python3
"""Mutation testing of the harness's statistics, planning and learner (issue 18, Python half).

A small AST-based mutator with a pinned, versioned mutant list (tests/mutation/python_mutants.json)
instead of cosmic-ray: the mutants are a reviewed file in the repository (a survivor keeps its
id and its explanation across runs and source edits elsewhere in the file), every mutant is run
only against the tests that execute its lines, and a fork server imports numpy, scipy and
scikit-learn once per worker instead of once per mutant, so the whole set runs in minutes on 2
cores.

    python tests/mutation/run_python_mutants.py            # every mutant, 2 workers
    python tests/mutation/run_python_mutants.py --part statistics --jobs 1
    python tests/mutation/run_python_mutants.py --sample 40  # a fixed, spread subset (CI)
    python tests/mutation/run_python_mutants.py --pin        # re-pin the list after source edits
    python tests/mutation/run_python_mutants.py --survivors  # the last full run's survivors again
    python tests/mutation/run_python_mutants.py --list       # the mutants, nothing run

How it works:
  1. The harness and the tests are copied into build/mutate/py/w<k> (one copy per worker, never
     the working tree); the other top-level folders are linked there (models/ etc.), and
     SUBGOAL_BUILD points at the main build tree (its shared objects).
  2. Mutants come from the sources in scope (the json's "scope"): one change each, of the
     operators below, written as a minimal text edit whose parse is checked against the
     intended AST (a mutant whose text does not parse to it is rebuilt from the AST).
  3. A baseline pytest run over the candidate test files records, per test, its duration and
     the lines of the scoped files it executes (a settrace tracer limited to those files).
  4. Each mutant is written into a worker's copy and run with pytest -x against the tests that
     execute one of its lines (fastest first) in a forked child, under a timeout (3 x the
     tests' baseline time + 10 s). Failing tests or a timeout kill it; an unchanged pass, or no
     test executing it, lets it survive. The original file is restored after each mutant.
  5. build/reports/mutation_python.{md,json}: killed / valid per part, every survivor with its
     diff and, where the json explains it, why it is equivalent.
  6. --survivors runs only the last full run's survivors (and the mutants no test executed) after
     tests were added, and writes the full report again: the others keep their results (a test
     added cannot revive a killed mutant); refused when the pinned list changed since that run.

Operators: cmp_negate (< to >=, == to !=, in to not in, ...), cmp_boundary (< to <=, >= to >),
arith (+ -, * /, // *, % //, ** *, | &, augmented too), unary_drop (-x to x), not_drop,
bool_swap (and <-> or), const (int n to n + 1 and n - 1, float x to x + 1, True <-> False),
stmt_drop (a call, an assignment to an attribute or item or a re-assignment, break, continue,
raise: replaced by pass), return_none (return X to return None).
Not mutated: docstrings, strings and f-strings (messages), annotations, decorators, assert
statements, and statements marked `pragma: no cover`.
"""

from __future__ import annotations

import argparse
import ast
import difflib
import hashlib
import json
import os
import re
import select
import shutil
import signal
import subprocess
import sys
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any, Iterator

TOP = Path(__file__).resolve().parents[2]
LIST_FILE = Path(__file__).resolve().parent / "python_mutants.json"
GENERATOR_VERSION = 1

# --- mutant generation -------------------------------------------------------------------------

CMP_SYM = {ast.Lt: "<", ast.LtE: "<=", ast.Gt: ">", ast.GtE: ">=", ast.Eq: "==", ast.NotEq: "!=",
           ast.In: "in", ast.NotIn: "not in", ast.Is: "is", ast.IsNot: "is not"}
CMP_NEGATE = {ast.Lt: ast.GtE, ast.LtE: ast.Gt, ast.Gt: ast.LtE, ast.GtE: ast.Lt,
              ast.Eq: ast.NotEq, ast.NotEq: ast.Eq, ast.In: ast.NotIn, ast.NotIn: ast.In,
              ast.Is: ast.IsNot, ast.IsNot: ast.Is}
CMP_BOUNDARY = {ast.Lt: ast.LtE, ast.LtE: ast.Lt, ast.Gt: ast.GtE, ast.GtE: ast.Gt}
BIN_SYM = {ast.Add: "+", ast.Sub: "-", ast.Mult: "*", ast.Div: "/", ast.FloorDiv: "//",
           ast.Mod: "%", ast.Pow: "**", ast.BitOr: "|", ast.BitAnd: "&", ast.BitXor: "^",
           ast.LShift: "<<", ast.RShift: ">>", ast.MatMult: "@"}
BIN_SWAP = {ast.Add: ast.Sub, ast.Sub: ast.Add, ast.Mult: ast.Div, ast.Div: ast.Mult,
            ast.FloorDiv: ast.Mult, ast.Mod: ast.FloorDiv, ast.Pow: ast.Mult,
            ast.BitOr: ast.BitAnd, ast.BitAnd: ast.BitOr, ast.BitXor: ast.BitOr,
            ast.LShift: ast.RShift, ast.RShift: ast.LShift}
CMP_RE = re.compile(r"not\s+in\b|is\s+not\b|<=|>=|==|!=|<|>|\bin\b|\bis\b")
BIN_RE = re.compile(r"\*\*|//|<<|>>|[-+*/%@|&^]")
AUG_RE = re.compile(r"(\*\*|//|<<|>>|[-+*/%@|&^])=")
BOOL_RE = re.compile(r"\band\b|\bor\b")
NO_ARITH = (ast.JoinedStr, ast.List, ast.ListComp, ast.Tuple)


@dataclass
class Mutant:
    id: str
    part: str
    file: str            # relative to the repository
    function: str        # qualified name, "<module>" for module and class level
    operator: str
    line: int
    end_line: int
    original: str        # the source text that changes
    replacement: str
    text: str = field(default="", repr=False)   # the whole mutated file (not stored in json)
    valid: bool = True


def _strip_comments(s: str) -> str:
    return re.sub(r"#[^\n]*", "", s)


class _Source:
    """One scoped file: its text, AST with parents, and the helpers that turn an AST change into
    a minimal text edit."""

    def __init__(self, path: Path, rel: str) -> None:
        self.path, self.rel = path, rel
        self.text = path.read_text()
        self.data = self.text.encode()
        self.tree = ast.parse(self.text)
        self.dump = ast.dump(self.tree)
        self.lines = self.text.splitlines()
        self.starts = [0]
        for line in self.data.splitlines(keepends=True):
            self.starts.append(self.starts[-1] + len(line))
        for node in ast.walk(self.tree):
            for fname, value in ast.iter_fields(node):
                if isinstance(value, list):
                    for i, child in enumerate(value):
                        if isinstance(child, ast.AST):
                            child._mp = (node, fname, i)  # type: ignore[attr-defined]
                elif isinstance(value, ast.AST):
                    value._mp = (node, fname, None)  # type: ignore[attr-defined]

    def off(self, line: int, col: int) -> int:
        return self.starts[line - 1] + col

    def span(self, node: ast.AST) -> tuple[int, int]:
        return (self.off(node.lineno, node.col_offset),  # type: ignore[attr-defined]
                self.off(node.end_lineno, node.end_col_offset))  # type: ignore[attr-defined]

    def seg(self, a: int, b: int) -> str:
        return self.data[a:b].decode()

    def edit(self, a: int, b: int, new: str) -> str:
        return (self.data[:a] + new.encode() + self.data[b:]).decode()

    def expected(self, change: Any) -> str:
        """ast.dump of the module with `change` applied (and undone afterwards)."""
        undo = change()
        try:
            return ast.dump(self.tree)
        finally:
            undo()

    def parses_to(self, text: str, expect: str) -> bool:
        try:
            return ast.dump(ast.parse(text)) == expect
        except SyntaxError:
            return False


def _set_attr(node: ast.AST, name: str, value: Any):  # a reversible AST change
    def do():
        old = getattr(node, name)
        setattr(node, name, value)
        return lambda: setattr(node, name, old)
    return do


def _replace(node: ast.AST, new: ast.AST):
    def do():
        parent, fname, idx = node._mp  # type: ignore[attr-defined]
        if idx is None:
            setattr(parent, fname, new)
            return lambda: setattr(parent, fname, node)
        getattr(parent, fname)[idx] = new
        return lambda: getattr(parent, fname).__setitem__(idx, node)
    return do


def _stmt_of(node: ast.AST) -> ast.stmt:
    while not isinstance(node, ast.stmt):
        node = node._mp[0]  # type: ignore[attr-defined]
    return node


class Generator:
    """Walks one file and yields (node, operator, change, minimal edit or None)."""

    def __init__(self, src: _Source, part: str, functions: list[str] | None,
                 module_names: list[str] | None) -> None:
        self.src, self.part = src, part
        self.functions = functions
        self.module_names = module_names
        self.out: list[Mutant] = []

    # what is skipped
    def _skip_stmt(self, s: ast.stmt) -> bool:
        if isinstance(s, ast.Assert):
            return True
        line = self.src.lines[s.lineno - 1]
        if "pragma: no cover" in line:
            return True
        if isinstance(s, ast.If) and isinstance(s.test, ast.Name) and s.test.id == "TYPE_CHECKING":
            return True
        if isinstance(s, (ast.Import, ast.ImportFrom)):
            return True
        return False

    def run(self) -> list[Mutant]:
        self._body(self.src.tree.body, "<module>", top=True, assigned=set())
        return self.out

    def _in_scope(self, qual: str) -> bool:
        if self.functions is None:
            return True
        head = qual.split(".<locals>.")[0]
        return head in self.functions or head.split(".")[-1] in self.functions

    def _body(self, body: list[ast.stmt], qual: str, top: bool, assigned: set[str],
              in_func: bool = False) -> None:
        for i, s in enumerate(body):
            if self._skip_stmt(s):
                continue
            if i == 0 and isinstance(s, ast.Expr) and isinstance(s.value, ast.Constant) and \
                    isinstance(s.value.value, str):
                continue  # docstring
            if isinstance(s, (ast.FunctionDef, ast.AsyncFunctionDef)):
                name = s.name if qual == "<module>" else f"{qual}.{s.name}" if not in_func \
                    else f"{qual}.<locals>.{s.name}"
                # defaults are evaluated where the function is defined
                for d in s.args.defaults + [d for d in s.args.kw_defaults if d is not None]:
                    if self._module_ok(qual) or self._in_scope(name):
                        self._expr(d, qual if qual != "<module>" else "<module>")
                params = {a.arg for a in s.args.args + s.args.kwonlyargs + s.args.posonlyargs}
                if s.args.vararg:
                    params.add(s.args.vararg.arg)
                if s.args.kwarg:
                    params.add(s.args.kwarg.arg)
                if self._in_scope(name):
                    self._body(s.body, name, top=False, assigned=set(params), in_func=True)
                continue
            if isinstance(s, ast.ClassDef):
                cq = s.name if qual == "<module>" else f"{qual}.{s.name}"
                self._class(s, cq)
                continue
            if not in_func and not self._module_stmt_ok(s):
                continue
            self._stmt(s, qual, assigned, in_func)

    def _module_ok(self, qual: str) -> bool:
        return self.functions is None

    def _module_stmt_ok(self, s: ast.stmt) -> bool:
        if self.functions is None:
            return True
        if self.module_names and isinstance(s, (ast.Assign, ast.AnnAssign)):
            targets = s.targets if isinstance(s, ast.Assign) else [s.target]
            return any(isinstance(t, ast.Name) and t.id in self.module_names for t in targets)
        return False

    def _class(self, c: ast.ClassDef, cq: str) -> None:
        for i, s in enumerate(c.body):
            if self._skip_stmt(s):
                continue
            if i == 0 and isinstance(s, ast.Expr) and isinstance(s.value, ast.Constant):
                continue
            if isinstance(s, (ast.FunctionDef, ast.AsyncFunctionDef)):
                name = f"{cq}.{s.name}"
                if self._in_scope(name) or self._in_scope(cq):
                    for d in s.args.defaults + [d for d in s.args.kw_defaults if d is not None]:
                        self._expr(d, "<module>")
                    params = {a.arg for a in s.args.args + s.args.kwonlyargs}
                    self._body(s.body, name, top=False, assigned=params, in_func=True)
                continue
            if isinstance(s, ast.ClassDef):
                self._class(s, f"{cq}.{s.name}")
                continue
            if self.functions is not None and not self._in_scope(cq):
                continue
            if isinstance(s, ast.AnnAssign):   # dataclass fields: only their default
                if s.value is not None:
                    self._expr(s.value, "<module>")
                continue
            self._stmt(s, "<module>", set(), in_func=False)

    def _stmt(self, s: ast.stmt, qual: str, assigned: set[str], in_func: bool) -> None:
        src = self.src
        # statement-level operators
        if in_func:
            drop = False
            if isinstance(s, ast.Expr):
                drop = True
            elif isinstance(s, (ast.Break, ast.Continue, ast.Raise, ast.AugAssign, ast.Delete)):
                drop = True
            elif isinstance(s, (ast.Assign, ast.AnnAssign)) and s.value is not None:
                targets = s.targets if isinstance(s, ast.Assign) else [s.target]
                names = [n.id for t in targets for n in ast.walk(t) if isinstance(n, ast.Name)
                         and isinstance(n.ctx, ast.Store)]
                drop = any(isinstance(t, (ast.Attribute, ast.Subscript)) for t in targets) or \
                    (bool(names) and all(n in assigned for n in names))
            if drop:
                self._add(s, qual, "stmt_drop", _replace(s, ast.Pass()), src.span(s) + ("pass",))
            if isinstance(s, ast.Return) and s.value is not None and not (
                    isinstance(s.value, ast.Constant) and s.value.value is None):
                self._add(s.value, qual, "return_none",
                          _replace(s.value, ast.Constant(None)), src.span(s.value) + ("None",))
        # expressions of this statement (not of nested statements: those come below)
        for fname, value in ast.iter_fields(s):
            if fname in ("body", "orelse", "finalbody", "handlers", "annotation", "returns",
                         "decorator_list", "type_comment"):
                continue
            for v in (value if isinstance(value, list) else [value]):
                if isinstance(v, ast.expr):
                    self._expr(v, qual)
        if isinstance(s, ast.AugAssign) and type(s.op) in BIN_SWAP and \
                not isinstance(s.value, NO_ARITH):
            new = BIN_SWAP[type(s.op)]()
            a, b = src.span(s.target)[1], src.span(s.value)[0]
            gap = src.seg(a, b)
            m = list(AUG_RE.finditer(_strip_comments(gap)))
            edit = None
            if len(m) == 1:
                edit = (a + len(gap[:m[0].start()].encode()), a + len(gap[:m[0].end()].encode()),
                        BIN_SYM[type(new)] + "=")
            self._add(s, qual, "arith", _set_attr(s, "op", new), edit, stmt=s)
        for fname, value in ast.iter_fields(s):   # names this statement itself assigns
            if fname in ("body", "orelse", "finalbody", "handlers"):
                continue
            for v in (value if isinstance(value, list) else [value]):
                if isinstance(v, ast.AST):
                    assigned.update(n.id for n in ast.walk(v) if isinstance(n, ast.Name)
                                    and isinstance(n.ctx, ast.Store))
        for fname in ("body", "orelse", "finalbody"):
            sub = getattr(s, fname, None)
            if sub:
                self._body(sub, qual, top=False, assigned=assigned, in_func=in_func)
        for h in getattr(s, "handlers", []) or []:
            self._body(h.body, qual, top=False, assigned=assigned, in_func=in_func)

    def _expr(self, e: ast.expr, qual: str) -> None:
        src = self.src
        stack = [e]
        while stack:
            n = stack.pop()
            if isinstance(n, ast.JoinedStr):
                continue
            if isinstance(n, ast.Lambda):
                stack.append(n.body)
                continue
            if isinstance(n, ast.Compare):
                for i, op in enumerate(n.ops):
                    left = n.left if i == 0 else n.comparators[i - 1]
                    a, b = src.span(left)[1], src.span(n.comparators[i])[0]
                    for name, table in (("cmp_negate", CMP_NEGATE), ("cmp_boundary", CMP_BOUNDARY)):
                        if type(op) not in table:
                            continue
                        new = table[type(op)]()
                        ops = list(n.ops)
                        ops[i] = new
                        edit = self._gap_edit(a, b, CMP_RE, CMP_SYM[type(new)])
                        self._add(n, qual, name, _set_attr(n, "ops", ops), edit)
            elif isinstance(n, ast.BinOp) and type(n.op) in BIN_SWAP:
                if not (isinstance(n.left, NO_ARITH) or isinstance(n.right, NO_ARITH) or
                        _is_str(n.left) or _is_str(n.right)):
                    new = BIN_SWAP[type(n.op)]()
                    a, b = src.span(n.left)[1], src.span(n.right)[0]
                    edit = self._gap_edit(a, b, BIN_RE, BIN_SYM[type(new)])
                    self._add(n, qual, "arith", _set_attr(n, "op", new), edit)
            elif isinstance(n, ast.UnaryOp) and isinstance(n.op, (ast.USub, ast.Not)):
                opname = "unary_drop" if isinstance(n.op, ast.USub) else "not_drop"
                a, b = src.span(n)
                inner = src.seg(*src.span(n.operand))
                self._add(n, qual, opname, _replace(n, n.operand), (a, b, inner))
            elif isinstance(n, ast.BoolOp):
                new = ast.Or() if isinstance(n.op, ast.And) else ast.And()
                word = "or" if isinstance(n.op, ast.And) else "and"
                edits = []
                for x, y in zip(n.values, n.values[1:]):
                    a, b = src.span(x)[1], src.span(y)[0]
                    ed = self._gap_edit(a, b, BOOL_RE, word)
                    if ed is None:
                        edits = None
                        break
                    edits.append(ed)
                self._add(n, qual, "bool_swap", _set_attr(n, "op", new), edits)
            elif isinstance(n, ast.Constant) and not isinstance(n.value, (str, bytes)) and \
                    n.value is not None and n.value is not Ellipsis:
                v = n.value
                if isinstance(v, bool):
                    news = [not v]
                elif isinstance(v, int):
                    news = [v + 1, v - 1]
                elif isinstance(v, float):
                    news = [v + 1.0]
                else:
                    news = []
                for nv in news:
                    new_node = ast.Constant(nv) if isinstance(nv, bool) or nv >= 0 else \
                        ast.UnaryOp(ast.USub(), ast.Constant(-nv))  # how -1 parses
                    self._add(n, qual, "const", _replace(n, new_node), src.span(n) + (repr(nv),))
            for child in ast.iter_child_nodes(n):
                if isinstance(child, ast.expr):
                    stack.append(child)
                elif isinstance(child, ast.comprehension):
                    stack.append(child.iter)
                    stack.extend(child.ifs)
                elif isinstance(child, ast.keyword):
                    stack.append(child.value)

    def _gap_edit(self, a: int, b: int, pattern: re.Pattern, new: str) -> tuple | None:
        gap = self.src.seg(a, b)
        m = list(pattern.finditer(_strip_comments(gap)))
        if len(m) != 1:
            return None
        return (a + len(gap[:m[0].start()].encode()), a + len(gap[:m[0].end()].encode()), new)

    def _add(self, node: ast.AST, qual: str, op: str, change: Any, edit: Any,
             stmt: ast.stmt | None = None) -> None:
        """Record one mutant: `change` is the reversible AST change, `edit` the minimal text
        edit (a (start, end, new text) triple, a list of them, or None); the text is checked to
        parse to the changed AST, else the node, else its statement, is rebuilt from the AST."""
        src = self.src
        expect = src.expected(change)
        text = None
        triples = edit if isinstance(edit, list) else [edit] if edit is not None else None
        if triples and all(t is not None for t in triples):
            data = src.data
            for a, b, new in sorted(triples, reverse=True):
                data = data[:a] + new.encode() + data[b:]
            text = data.decode()
            if not src.parses_to(text, expect):
                text = None
        if text is None and not isinstance(node, ast.stmt):
            undo = change()
            try:
                parent, fname, idx = node._mp  # type: ignore[attr-defined]
                cur = getattr(parent, fname) if idx is None else getattr(parent, fname)[idx]
                new_src = "(" + ast.unparse(cur) + ")"
            finally:
                undo()
            cand = src.edit(*src.span(node), new_src)
            if src.parses_to(cand, expect):
                text = cand
        if text is None:
            s = stmt or _stmt_of(node)
            undo = change()
            try:
                new_src = ast.unparse(s).replace("\n", "\n" + " " * s.col_offset)
            finally:
                undo()
            cand = src.edit(*src.span(s), new_src)
            if src.parses_to(cand, expect):
                text = cand
        line = getattr(node, "lineno", 0)
        end = getattr(node, "end_lineno", line)
        original, replacement = _changed(src.text, text) if text else ("", "")
        self.out.append(Mutant("", self.part, src.rel, qual, op, line, end, original,
                               replacement, text or "", valid=text is not None))


def _is_str(n: ast.AST) -> bool:
    return isinstance(n, ast.Constant) and isinstance(n.value, (str, bytes))


def _changed(a: str, b: str) -> tuple[str, str]:
    """The differing middle of two texts, widened to whole tokens on the first changed line."""
    i = 0
    while i < min(len(a), len(b)) and a[i] == b[i]:
        i += 1
    j = 0
    while j < min(len(a), len(b)) - i and a[-1 - j] == b[-1 - j]:
        j += 1
    word = lambda c: c.isalnum() or c in "_.<>=!"  # noqa: E731
    while i > 0 and word(a[i - 1]):
        i -= 1
    while j > 0 and word(a[len(a) - j]):
        j -= 1
    return a[i:len(a) - j], b[i:len(b) - j]


def generate(config: dict[str, Any], root: Path = TOP) -> list[Mutant]:
    mutants: list[Mutant] = []
    for part, entries in config["scope"].items():
        for entry in entries:
            rel = entry["file"]
            src = _Source(root / rel, rel)
            g = Generator(src, part, entry.get("functions"), entry.get("module_names"))
            ms = g.run()
            seen: dict[str, int] = {}
            for m in ms:
                key = f"{m.function}|{m.operator}|{m.original}|{m.replacement}"
                h = hashlib.sha1(key.encode()).hexdigest()[:8]
                k = seen.get(h, 0)
                seen[h] = k + 1
                short = Path(rel).name.removesuffix(".py")
                m.id = f"{short}:{m.function}:{m.operator}:{h}" + (f".{k}" if k else "")
            mutants += ms
    return mutants


# --- the copies, the baseline and the tracer ---------------------------------------------------

TRACER = r'''
import json, os, sys, time
import pytest

_FILES = set(json.loads(os.environ["MUTATE_TRACE_FILES"]))
_OUT = os.environ["MUTATE_TRACE_OUT"]
_data = {}
_cur_sets = {}


def _global(frame, event, arg):
    f = frame.f_code.co_filename
    if f in _FILES:
        s = _cur_sets.setdefault(f, set())
        s.add(frame.f_lineno)

        def loc(frame, event, arg, s=s):
            if event == "line":
                s.add(frame.f_lineno)
            return loc
        return loc
    return None


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_protocol(item, nextitem):
    global _cur_sets
    _cur_sets = {}
    t0 = time.perf_counter()
    sys.settrace(_global)
    import threading
    threading.settrace(_global)
    outcome = []
    item._mutate_outcome = outcome
    try:
        yield
    finally:
        sys.settrace(None)
        threading.settrace(None)
    _data[item.nodeid] = {"seconds": time.perf_counter() - t0,
                          "ok": all(outcome) if outcome else False,
                          "lines": {f: sorted(s) for f, s in _cur_sets.items()}}


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_makereport(item, call):
    rep = yield
    r = rep.get_result()
    if r.when == "call" or r.failed:
        item._mutate_outcome.append(r.passed and not r.skipped)


def pytest_sessionfinish(session, exitstatus):
    with open(_OUT, "w") as f:
        json.dump(_data, f)
'''

WORKER = r'''
import json, os, signal, sys, time
os.environ.setdefault("MPLBACKEND", "Agg")
sys.dont_write_bytecode = True
import numpy, scipy.stats, scipy.signal, sklearn.base, sklearn.utils.validation, cffi
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot
import pytest
try:
    import hypothesis
except ImportError:
    pass

WDIR = sys.argv[1]


class _Select:
    def __init__(self, ids):
        self.ids = ids

    def pytest_collection_modifyitems(self, session, config, items):
        order = {n: i for i, n in enumerate(self.ids)}
        keep = [it for it in items if it.nodeid in order]
        keep.sort(key=lambda it: order[it.nodeid])
        items[:] = keep


_child = [0]


def _term(signum, frame):
    if _child[0]:
        try:
            os.killpg(_child[0], signal.SIGKILL)
        except ProcessLookupError:
            pass
    os._exit(143)


signal.signal(signal.SIGTERM, _term)
signal.signal(signal.SIGINT, _term)


def run(job):
    rel = job["file"]
    path = os.path.join(WDIR, rel)
    with open(path) as f:
        original = f.read()
    with open(path, "w") as f:
        f.write(job["text"])
    t0 = time.monotonic()
    pid = os.fork()
    _child[0] = pid
    if pid == 0:
        signal.signal(signal.SIGTERM, signal.SIG_DFL)
        signal.signal(signal.SIGINT, signal.SIG_DFL)
        try:
            os.setpgid(0, 0)
            os.chdir(WDIR)
            fd = os.open(os.path.join(WDIR, "last.log"), os.O_WRONLY | os.O_CREAT | os.O_TRUNC)
            os.dup2(fd, 1)
            os.dup2(fd, 2)
            files = sorted({n.split("::")[0] for n in job["tests"]})
            code = pytest.main(["-x", "-q", "-p", "no:cacheprovider", "-o", "addopts=",
                                "--basetemp", os.path.join(WDIR, "tmp"), "-W", "ignore"] + files,
                               plugins=[_Select(job["tests"])])
            sys.stdout.flush()
            sys.stderr.flush()
            os._exit(int(code))
        except BaseException:
            import traceback
            traceback.print_exc()
            os._exit(99)
    status, rc = None, None
    deadline = t0 + job["timeout"]
    while True:
        done, st = os.waitpid(pid, os.WNOHANG)
        if done:
            rc = os.waitstatus_to_exitcode(st)
            break
        if time.monotonic() > deadline:
            try:
                os.killpg(pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
            os.waitpid(pid, 0)
            status = "timeout"
            break
        time.sleep(0.02)
    _child[0] = 0
    with open(path, "w") as f:
        f.write(original)
    secs = time.monotonic() - t0
    if status is None:
        if rc == 0:
            status = "survived"
        elif rc in (1, 2):      # failed tests, or an error while collecting (import)
            status = "killed"
        else:
            status = "error"
    return {"id": job["id"], "status": status, "rc": rc, "seconds": secs}


print(json.dumps({"ready": True}), flush=True)
for line in sys.stdin:
    job = json.loads(line)
    print(json.dumps(run(job)), flush=True)
'''


def make_copy(dest: Path) -> None:
    if dest.exists():
        shutil.rmtree(dest)
    dest.mkdir(parents=True)
    ignore = shutil.ignore_patterns("__pycache__", "*.egg-info", ".pytest_cache", ".hypothesis",
                                    "corpus-*")
    shutil.copytree(TOP / "harness", dest / "harness", ignore=ignore)
    shutil.copytree(TOP / "tests", dest / "tests", ignore=ignore)
    for entry in TOP.iterdir():
        if entry.name in ("harness", "tests", "build", ".venv", ".git") or entry.name.startswith("."):
            continue
        (dest / entry.name).symlink_to(entry)


def env_for(copy: Path, build: Path) -> dict[str, str]:
    env = dict(os.environ)
    env["PYTHONPATH"] = f"{copy / 'harness'}:{copy / 'tests' / 'python'}"
    env["SUBGOAL_BUILD"] = str(build)
    env["PYTHONDONTWRITEBYTECODE"] = "1"
    env["MPLBACKEND"] = "Agg"
    env["OPENBLAS_NUM_THREADS"] = env.get("OPENBLAS_NUM_THREADS", "1")
    env["OMP_NUM_THREADS"] = env.get("OMP_NUM_THREADS", "1")
    env.pop("SUBGOAL_NETNS", None)
    return env


def baseline(copy: Path, build: Path, config: dict[str, Any], scoped: list[str],
             py: str) -> dict[str, Any]:
    """One pytest run over the candidate files with the line tracer: per test, its time, whether
    it passed, and the scoped lines it executed."""
    tests_dir = copy / "tests" / "python"
    files = sorted(str(p.relative_to(copy)) for p in tests_dir.glob("test_*.py")
                   if p.name not in config["tests"]["exclude_files"])
    (copy / "mutate_tracer.py").write_text(TRACER)
    env = env_for(copy, build)
    env["PYTHONPATH"] = f"{copy}:{env['PYTHONPATH']}"
    env["MUTATE_TRACE_FILES"] = json.dumps([str(copy / f) for f in scoped])
    out = copy / "baseline.json"
    env["MUTATE_TRACE_OUT"] = str(out)
    check = subprocess.run([py, "-c", "import subgoal; print(subgoal.__file__)"], env=env,
                           cwd=copy, capture_output=True, text=True)
    if not check.stdout.strip().startswith(str(copy)):
        raise SystemExit(f"mutate: the copy's harness is not the one imported "
                         f"({check.stdout.strip()} {check.stderr.strip()})")
    cmd = [py, "-m", "pytest", "-q", "-p", "mutate_tracer", "-p", "no:cacheprovider",
           "-o", "addopts=", "--basetemp", str(copy / "tmp"), "-W", "ignore"] + files
    t0 = time.monotonic()
    r = subprocess.run(cmd, env=env, cwd=copy, capture_output=True, text=True)
    print(f"mutate: baseline of {len(files)} test files in {time.monotonic() - t0:.0f} s "
          f"(pytest exit {r.returncode})", flush=True)
    if not out.exists():
        print(r.stdout[-3000:], r.stderr[-3000:])
        raise SystemExit("mutate: the baseline run wrote no coverage")
    data = json.loads(out.read_text())
    prefix = str(copy) + "/"
    for rec in data.values():
        rec["lines"] = {f[len(prefix):]: v for f, v in rec["lines"].items()}
    return data


def select_tests(m: Mutant, base: dict[str, Any], config: dict[str, Any],
                 func_lines: dict[tuple[str, str], set[int]]) -> list[str]:
    cap = float(config["tests"]["max_test_seconds"])
    want = set(range(m.line, m.end_line + 1))
    if m.function == "<module>":
        # module level and defaults: every test that runs code of the file
        want = func_lines.get((m.file, "<file>"), set())
    out = []
    for nodeid, rec in base.items():
        if not rec["ok"] or rec["seconds"] > cap:
            continue
        lines = rec["lines"].get(m.file)
        if lines and want.intersection(lines):
            out.append(nodeid)
    out.sort(key=lambda n: base[n]["seconds"])
    return out


# --- running -----------------------------------------------------------------------------------

class Worker:
    def __init__(self, k: int, copy: Path, build: Path, py: str) -> None:
        self.k, self.copy = k, copy
        (copy / "mutate_worker.py").write_text(WORKER)
        self.proc = subprocess.Popen([py, str(copy / "mutate_worker.py"), str(copy)],
                                     stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                     env=env_for(copy, build), cwd=copy, text=True, bufsize=1)
        first = self.proc.stdout.readline()  # type: ignore[union-attr]
        if not first.startswith("{"):
            raise SystemExit(f"mutate: worker {k} did not start")
        self.busy: str | None = None

    def send(self, job: dict[str, Any]) -> None:
        self.busy = job["id"]
        self.proc.stdin.write(json.dumps(job) + "\n")  # type: ignore[union-attr]
        self.proc.stdin.flush()  # type: ignore[union-attr]

    def close(self) -> None:
        if self.busy is not None:      # interrupted: the worker ends its running mutant
            self.proc.terminate()
        try:
            self.proc.stdin.close()  # type: ignore[union-attr]
            self.proc.wait(timeout=30)
        except Exception:
            self.proc.kill()


def run_mutants(jobs: list[dict[str, Any]], workers: list[Worker],
                verbose: bool = False) -> dict[str, dict[str, Any]]:
    results: dict[str, dict[str, Any]] = {}
    todo = list(jobs)
    free = list(workers)
    by_fd = {w.proc.stdout.fileno(): w for w in workers}  # type: ignore[union-attr]
    t0 = time.monotonic()
    total = len(jobs)
    while todo or len(free) < len(workers):
        while todo and free:
            free.pop().send(todo.pop(0))
        ready, _, _ = select.select(list(by_fd), [], [])
        for fd in ready:
            w = by_fd[fd]
            line = w.proc.stdout.readline()  # type: ignore[union-attr]
            if not line:
                raise SystemExit(f"mutate: worker {w.k} died")
            res = json.loads(line)
            results[res["id"]] = res
            w.busy = None
            free.append(w)
            n = len(results)
            if verbose:
                print(f"  {res['status']:<8} {res['seconds']:6.1f} s  {res['id']}", flush=True)
            if n % 25 == 0 or n == total:
                el = time.monotonic() - t0
                print(f"mutate: {n}/{total} mutants run, {el:.0f} s", flush=True)
    return results


def _git_commit() -> str:
    return subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=TOP, capture_output=True,
                          text=True).stdout.strip()


def _previous_full_run(reports: Path, config: dict[str, Any]
                       ) -> tuple[dict[str, Any], dict[str, dict[str, Any]]]:
    """The last full run's report and the results it keeps: every mutant it killed (or that
    timed out). Survivors and mutants no test executed are run again."""
    path = reports / "mutation_python.json"
    if not path.exists():
        raise SystemExit(f"mutate: --survivors: no earlier run ({path})")
    doc = json.loads(path.read_text())
    if doc["meta"].get("subset"):
        raise SystemExit(f"mutate: --survivors: {path} is a subset run; run the full set first")
    if doc["meta"].get("list_version") != config.get("list_version"):
        raise SystemExit(f"mutate: --survivors: {path} ran list version "
                         f"{doc['meta'].get('list_version')}, the list is at "
                         f"{config.get('list_version')}: run the full set")
    kept = {r["id"]: {"id": r["id"], "status": r["status"], "seconds": r.get("seconds", 0.0)}
            for r in doc["mutants"] if r["status"] in ("killed", "timeout")}
    return doc, kept


# --- the report --------------------------------------------------------------------------------

def unified(m: Mutant, root: Path) -> str:
    a = (root / m.file).read_text().splitlines(keepends=True)
    b = m.text.splitlines(keepends=True)
    return "".join(difflib.unified_diff(a, b, f"a/{m.file}", f"b/{m.file}", n=1))


def report(mutants: list[Mutant], results: dict[str, dict[str, Any]], config: dict[str, Any],
           out_dir: Path, meta: dict[str, Any], root: Path) -> dict[str, Any]:
    equivalent = config.get("equivalent", {})
    parts: dict[str, dict[str, Any]] = {}
    rows = []
    for m in mutants:
        p = parts.setdefault(m.part, {"total": 0, "valid": 0, "killed": 0, "timeout": 0,
                                      "survived": 0, "no_tests": 0, "equivalent": 0,
                                      "error": 0})
        p["total"] += 1
        if not m.valid:
            rows.append({**_row(m), "status": "invalid"})
            continue
        p["valid"] += 1
        r = results.get(m.id)
        status = r["status"] if r else "no_tests"
        if status == "timeout":
            p["timeout"] += 1
            p["killed"] += 1
        elif status == "killed":
            p["killed"] += 1
        elif status == "error":
            p["error"] += 1
        else:
            p["survived" if status == "survived" else "no_tests"] += 1
            if m.id in equivalent:
                p["equivalent"] += 1
        row = {**_row(m), "status": status, "seconds": round(r["seconds"], 2) if r else 0.0}
        if status in ("survived", "no_tests", "error"):
            row["diff"] = unified(m, root)
            if m.id in equivalent:
                row["equivalent"] = equivalent[m.id]
        rows.append(row)
    for p in parts.values():
        p["score"] = p["killed"] / p["valid"] if p["valid"] else None
        live = p["valid"] - p["equivalent"]
        p["score_without_equivalent"] = p["killed"] / live if live else None
    valid = sum(p["valid"] for p in parts.values())
    killed = sum(p["killed"] for p in parts.values())
    eq = sum(p["equivalent"] for p in parts.values())
    summary = {"mutants": valid, "killed": killed, "equivalent": eq,
               "mutation_kill_rate": killed / valid if valid else None,
               "kill_rate_without_equivalent": killed / (valid - eq) if valid - eq else None}
    doc = {"meta": meta, "summary": summary, "parts": parts, "mutants": rows}
    out_dir.mkdir(parents=True, exist_ok=True)
    (out_dir / "mutation_python.json").write_text(json.dumps(doc, indent=1) + "\n")
    (out_dir / "mutation_python.md").write_text(markdown(doc))
    return doc


def _row(m: Mutant) -> dict[str, Any]:
    d = asdict(m)
    d.pop("text")
    d.pop("valid")
    return d


def markdown(doc: dict[str, Any]) -> str:
    meta, s = doc["meta"], doc["summary"]
    lines = ["# Mutation testing of the harness (Python)", "",
             f"Generator version {meta['generator_version']}, mutant list version "
             f"{meta['list_version']}; {meta['jobs']} workers, wall time {meta['seconds']:.0f} s"
             f"{'; subset: ' + meta['subset'] if meta.get('subset') else ''}. "
             "Killed: a selected test failed, or the run timed out. Score = killed / valid; "
             "'without equivalent' leaves the survivors explained as equivalent out.", "",
             *[f"Survivors run again with the tests of {r['date']} (commit {r['commit']}, "
               f"{r['baseline_tests']} tests): {r['killed']} of {r['mutants']} killed "
               f"({r['seconds']:.0f} s).\n" for r in meta.get("survivors_rerun", [])],
             "| part | valid | killed (timeouts) | survived | no test runs it | equivalent | "
             "score | without equivalent |", "|---|---|---|---|---|---|---|---|"]
    for name, p in doc["parts"].items():
        lines.append(f"| {name} | {p['valid']} | {p['killed']} ({p['timeout']}) | "
                     f"{p['survived']} | {p['no_tests']} | {p['equivalent']} | "
                     f"{_pct(p['score'])} | {_pct(p['score_without_equivalent'])} |")
    lines.append(f"| all | {s['mutants']} | {s['killed']} | | | {s['equivalent']} | "
                 f"{_pct(s['mutation_kill_rate'])} | {_pct(s['kill_rate_without_equivalent'])} |")
    if meta.get("list_drift"):
        lines += ["", f"Pinned list drift: {meta['list_drift']}"]
    surv = [r for r in doc["mutants"] if r["status"] in ("survived", "no_tests", "error")]
    lines += ["", f"## Survivors ({len(surv)})", ""]
    for r in surv:
        why = f" -- equivalent: {r['equivalent']}" if r.get("equivalent") else ""
        lines += [f"### `{r['id']}` ({r['status']}, {r['file']}:{r['line']}){why}", "",
                  "```diff", r.get("diff", "").rstrip(), "```", ""]
    return "\n".join(lines) + "\n"


def _pct(x: float | None) -> str:
    return "-" if x is None else f"{100 * x:.1f} %"


# --- main --------------------------------------------------------------------------------------

def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--build", default=str(TOP / "build"), help="the main build tree")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--part", action="append", help="only these parts (repeatable)")
    ap.add_argument("--ids", help="comma-separated mutant ids, or a file with one per line")
    ap.add_argument("--sample", type=int, default=0,
                    help="run only N mutants spread evenly over the list (CI)")
    ap.add_argument("--list", action="store_true", help="print the mutants and stop")
    ap.add_argument("--pin", action="store_true",
                    help="write the generated mutants into the list file (keeps explanations)")
    ap.add_argument("--python", default=sys.executable)
    ap.add_argument("--verbose", action="store_true", help="one line per mutant")
    ap.add_argument("--baseline", help="reuse this baseline json (from an earlier run's copy)")
    ap.add_argument("--out-dir", default=None, help="default: BUILD/reports")
    ap.add_argument("--survivors", action="store_true",
                    help="only the last full run's survivors; then its report is rewritten")
    args = ap.parse_args(argv)
    config = json.loads(LIST_FILE.read_text())
    t_start = time.monotonic()
    mutants = generate(config)
    pinned = {m["id"] for m in config.get("mutants", [])}
    current = {m.id for m in mutants}
    drift = ""
    if pinned != current:
        drift = (f"{len(current - pinned)} mutants not in the pinned list, "
                 f"{len(pinned - current)} pinned mutants gone (sources changed: review and "
                 f"re-pin with --pin)")
    if args.pin:
        keep_eq = {k: v for k, v in config.get("equivalent", {}).items() if k in current}
        config["equivalent"] = keep_eq
        config["list_version"] = int(config.get("list_version", 0)) + (1 if pinned != current else 0)
        config["mutants"] = [{k: v for k, v in _row(m).items()} for m in mutants if m.valid]
        LIST_FILE.write_text(json.dumps(config, indent=1) + "\n")
        print(f"mutate: pinned {len(config['mutants'])} mutants "
              f"(list version {config['list_version']}); {drift or 'no change'}")
        return 0
    if drift:
        print(f"mutate: warning: {drift}", flush=True)
    subset = ""
    if args.part:
        mutants = [m for m in mutants if m.part in args.part]
        subset = "parts " + ", ".join(args.part)
    if args.ids:
        p = Path(args.ids)
        ids = set(p.read_text().split()) if p.exists() else set(args.ids.split(","))
        mutants = [m for m in mutants if m.id in ids]
        subset = f"{len(mutants)} listed mutants"
    previous: dict[str, Any] | None = None
    kept: dict[str, dict[str, Any]] = {}
    all_mutants = mutants
    if args.survivors:
        if subset or args.sample or drift:
            raise SystemExit("mutate: --survivors continues a full run: no --part/--ids/--sample, "
                             "and the pinned list must be unchanged")
        previous, kept = _previous_full_run(Path(args.out_dir) if args.out_dir
                                            else Path(args.build).resolve() / "reports", config)
        mutants = [m for m in mutants if m.valid and m.id not in kept]
    if args.sample and args.sample < len(mutants):
        step = len(mutants) / args.sample
        mutants = [mutants[int(i * step)] for i in range(args.sample)]
        subset = f"{args.sample} spread mutants"
    if args.list:
        for m in mutants:
            print(f"{m.id}\t{m.file}:{m.line}\t{m.original!r} -> {m.replacement!r}"
                  f"{'' if m.valid else '  (invalid)'}")
        by = {}
        for m in mutants:
            by.setdefault(m.part, [0, 0])
            by[m.part][0] += 1
            by[m.part][1] += m.valid
        print(json.dumps(by))
        return 0
    build = Path(args.build).resolve()
    work = build / "mutate" / "py"
    copies = [work / f"w{k}" for k in range(max(1, args.jobs))]
    for c in copies:
        make_copy(c)
    scoped = sorted({e["file"] for es in config["scope"].values() for e in es})
    if args.baseline:
        base = json.loads(Path(args.baseline).read_text())
    else:
        base = baseline(copies[0], build, config, scoped, args.python)
        (work / "baseline.json").write_text(json.dumps(base))
    func_lines: dict[tuple[str, str], set[int]] = {}
    for rec in base.values():
        if rec["ok"]:
            for f, ls in rec["lines"].items():
                func_lines.setdefault((f, "<file>"), set()).update(ls)
    jobs = []
    for m in mutants:
        if not m.valid:
            continue
        tests = select_tests(m, base, config, func_lines)
        if not tests:
            continue
        secs = sum(base[t]["seconds"] for t in tests)
        jobs.append({"id": m.id, "file": m.file, "text": m.text, "tests": tests,
                     "timeout": float(config["tests"]["timeout_factor"]) * secs +
                     float(config["tests"]["timeout_extra_seconds"])})
    print(f"mutate: {len(mutants)} mutants, {sum(m.valid for m in mutants)} valid, "
          f"{len(jobs)} executed by some test; {len(copies)} workers", flush=True)
    workers = [Worker(k, c, build, args.python) for k, c in enumerate(copies)]
    signal.signal(signal.SIGTERM, lambda *a: sys.exit(143))
    try:
        results = run_mutants(jobs, workers, args.verbose)
    finally:
        for w in workers:
            w.close()
    meta = {"generator_version": GENERATOR_VERSION, "list_version": config.get("list_version"),
            "jobs": len(copies), "seconds": time.monotonic() - t_start, "subset": subset,
            "list_drift": drift, "baseline_tests": len(base)}
    if previous is not None:
        rerun = {"date": time.strftime("%Y-%m-%dT%H:%M:%S"), "commit": _git_commit(),
                 "mutants": len(mutants), "seconds": meta["seconds"], "baseline_tests": len(base),
                 "killed": sum(r["status"] in ("killed", "timeout") for r in results.values())}
        meta = {**previous["meta"], "survivors_rerun": [
            *previous["meta"].get("survivors_rerun", []), rerun]}
        results = {**kept, **results}
        mutants = all_mutants
    out_dir = Path(args.out_dir) if args.out_dir else build / "reports"
    doc = report(mutants, results, config, out_dir, meta, TOP)
    for name, p in doc["parts"].items():
        print(f"mutate: {name}: {p['killed']} / {p['valid']} killed ({_pct(p['score'])}; "
              f"without equivalent {_pct(p['score_without_equivalent'])})")
    print(f"mutate: written {out_dir / 'mutation_python.md'}, {out_dir / 'mutation_python.json'}; "
          f"{meta['seconds']:.0f} s")
    errors = [r for r in results.values() if r["status"] == "error"]
    return 1 if errors else 0


if __name__ == "__main__":
    sys.exit(main())

"""The simulator's code stays split (issue 17): no C function in sim_ode/src or sim_ode/node is
longer than MAX_LINES lines, and the object files of sim_ode/src (and of the node) do not call
each other in a cycle. The call graph comes from `nm` of objects this test compiles into a temp
dir with the flags of sim_ode/build.mk (read from make, so they are the build's)."""

from __future__ import annotations

import re
import shutil
import subprocess
from pathlib import Path

import pytest

from subgoal.paths import REPO

#: the longest a top-level function definition may be, counted from the first line of its
#: declarator to its closing brace
MAX_LINES = 80

SIM = REPO / "sim_ode"


def _c_files(*dirs: str) -> list[Path]:
    return sorted(p for d in dirs for p in (SIM / d).glob("*.[ch]"))


def _blank_comments_and_literals(text: str) -> str:
    """The text with comments, string and character literals and preprocessor lines replaced by
    spaces (newlines kept, so line numbers stay)."""
    out: list[str] = []
    i, n = 0, len(text)
    at_line_start = True
    while i < n:
        c = text[i]
        if at_line_start and c == "#":  # a directive, with its continuation lines
            j = i
            while j < n and not (text[j] == "\n" and text[j - 1] != "\\"):
                j += 1
            out.append(re.sub(r"[^\n]", " ", text[i:j]))
            i = j
            continue
        if c == "/" and text.startswith("/*", i):
            j = text.find("*/", i + 2)
            j = n if j < 0 else j + 2
            out.append(re.sub(r"[^\n]", " ", text[i:j]))
            i = j
            continue
        if c == "/" and text.startswith("//", i):
            j = text.find("\n", i)
            j = n if j < 0 else j
            out.append(" " * (j - i))
            i = j
            continue
        if c in "\"'":
            j = i + 1
            while j < n and text[j] != c:
                j += 2 if text[j] == "\\" else 1
            out.append(c + re.sub(r"[^\n]", " ", text[i + 1:j]) + c)
            i = j + 1
            continue
        out.append(c)
        if c == "\n":
            at_line_start = True
        elif not c.isspace():
            at_line_start = False
        i += 1
    return "".join(out)


def function_lengths(path: Path) -> list[tuple[str, int, int]]:
    """(name, first line, line count) of each top-level function definition in a C file."""
    text = _blank_comments_and_literals(path.read_text())
    found: list[tuple[str, int, int]] = []
    depth = 0
    decl_start = 0   # offset where the current top-level declaration began
    body_start = -1  # offset of the '{' of the function being read, or -1
    name = ""
    for i, c in enumerate(text):
        if depth == 0 and c == ";":
            decl_start = i + 1
        elif c == "{":
            if depth == 0:
                head = text[decl_start:i].rstrip()
                m = re.search(r"([A-Za-z_]\w*)\s*\([^()]*(?:\([^()]*\)[^()]*)*\)$", head)
                if head.endswith(")") and m and not re.search(r"=\s*$", head[:m.start()]):
                    body_start, name = i, m.group(1)
            depth += 1
        elif c == "}":
            depth -= 1
            if depth == 0:
                if body_start >= 0:
                    first = decl_start + len(text[decl_start:]) - len(text[decl_start:].lstrip())
                    l0 = text.count("\n", 0, first) + 1
                    l1 = text.count("\n", 0, i) + 1
                    found.append((name, l0, l1 - l0 + 1))
                body_start = -1
                decl_start = i + 1
    return found


def test_function_counter_counts_definitions(tmp_path: Path) -> None:
    src = tmp_path / "x.c"
    src.write_text('#include <stdio.h>\n#define M(a) \\\n  { a }\nstatic int t[] = {1, 2};\n'
                   "struct s { int a; };\n/* int fake(void) { */\n"
                   "static int\nf(int (*g)(int), int b)\n{\n    const char *s = \"}\";\n"
                   "    if (b) {\n        return '{';\n    }\n    return g(b) + s[0];\n}\n"
                   "int h(void) { return 0; }\n")
    assert function_lengths(src) == [("f", 7, 9), ("h", 16, 1)]


def test_no_function_longer_than_the_limit() -> None:
    files = _c_files("src", "node")
    assert files, "no sources found under sim_ode/src and sim_ode/node"
    for p in files:  # the counter sees every body that opens on a line of its own
        bodies = sum(1 for ln in p.read_text().splitlines() if ln.rstrip() == "{")
        assert len(function_lengths(p)) >= bodies, f"{p}: the counter missed a function"
    offenders = [f"{p.relative_to(REPO)}:{line}: {name} is {n} lines"
                 for p in files for name, line, n in function_lengths(p) if n > MAX_LINES]
    assert not offenders, (f"functions longer than {MAX_LINES} lines (split them):\n"
                           + "\n".join(offenders))


def _make_var(name: str) -> str:
    """A variable of the build as make computes it."""
    r = subprocess.run(["make", "-s", "--no-print-directory",
                        f"--eval=print-var-of-test: ; @echo 'VALUE:' $({name})",
                        "print-var-of-test"], cwd=REPO, capture_output=True, text=True, check=True)
    values = [ln[len("VALUE:"):] for ln in r.stdout.splitlines() if ln.startswith("VALUE:")]
    assert values, f"make did not print {name}: {r.stdout}{r.stderr}"
    return values[-1].strip()


def _symbols(obj: Path) -> tuple[set[str], set[str]]:
    """(defined external symbols, undefined symbols) of an object file."""
    r = subprocess.run(["nm", "-P", str(obj)], capture_output=True, text=True, check=True)
    defined, undefined = set(), set()
    for line in r.stdout.splitlines():
        parts = line.split()
        if len(parts) < 2:
            continue
        sym, kind = parts[0], parts[1]
        if kind == "U":
            undefined.add(sym)
        elif kind.isupper():
            defined.add(sym)
    return defined, undefined


def call_graph(sources: list[Path], flags: list[str], out: Path,
               cc: str = "cc") -> dict[str, set[str]]:
    """Which of the sources' objects uses a symbol another one defines (file name -> names)."""
    defs: dict[str, set[str]] = {}
    uses: dict[str, set[str]] = {}
    for src in sources:
        obj = out / (src.stem + ".o")
        r = subprocess.run([cc, *flags, "-c", str(src), "-o", str(obj)], cwd=REPO,
                           capture_output=True, text=True)
        assert r.returncode == 0, f"{cc} {src} failed:\n{r.stderr}"
        defs[src.name], uses[src.name] = _symbols(obj)
    owner = {sym: f for f, syms in defs.items() for sym in syms}
    return {f: {owner[s] for s in used if s in owner and owner[s] != f}
            for f, used in uses.items()}


def find_cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """A cycle of the graph as [a, b, ..., a], or None."""
    state: dict[str, int] = {}  # 1: on the current path, 2: done
    path: list[str] = []

    def visit(v: str) -> list[str] | None:
        state[v] = 1
        path.append(v)
        for w in sorted(graph.get(v, ())):
            if state.get(w) == 1:
                return path[path.index(w):] + [w]
            if w not in state:
                c = visit(w)
                if c:
                    return c
        path.pop()
        state[v] = 2
        return None

    for v in sorted(graph):
        if v not in state:
            c = visit(v)
            if c:
                return c
    return None


NEEDS_TOOLS = pytest.mark.skipif(shutil.which("nm") is None or shutil.which("make") is None,
                                 reason="needs make and nm")


def test_find_cycle() -> None:
    assert find_cycle({"a": {"b"}, "b": {"c"}, "c": set()}) is None
    assert find_cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]


@NEEDS_TOOLS
def test_call_graph_sees_calls_and_data(tmp_path: Path) -> None:
    (tmp_path / "a.c").write_text("int b(void);\nint a(void) { return b(); }\n")
    (tmp_path / "b.c").write_text("extern const int t;\nint b(void) { return t; }\n")
    (tmp_path / "c.c").write_text("int a(void);\nconst int t = 1;\n"
                                  "static int u(void) { return a(); }\nint (*p)(void) = u;\n")
    g = call_graph(sorted(tmp_path.glob("*.c")), ["-std=c99"], tmp_path)
    assert g == {"a.c": {"b.c"}, "b.c": {"c.c"}, "c.c": {"a.c"}}
    assert find_cycle(g) == ["a.c", "b.c", "c.c", "a.c"]


@NEEDS_TOOLS
@pytest.mark.parametrize("part", ["src", "node"])
def test_no_cycle_among_objects(part: str, tmp_path: Path) -> None:
    flags = _make_var("SIM_CFLAGS").split()
    if part == "node":
        lcm = subprocess.run(["pkg-config", "--cflags", "lcm"], capture_output=True, text=True)
        if lcm.returncode != 0:
            pytest.skip("pkg-config does not know lcm")
        flags += lcm.stdout.split()
    sources = sorted((SIM / part).glob("*.c"))
    graph = call_graph(sources, flags, tmp_path, cc=_make_var("CC") or "cc")
    cycle = find_cycle(graph)
    assert cycle is None, "object files of sim_ode/%s call each other in a cycle: %s" % (
        part, " -> ".join(cycle or []))

"""The C library's structure stays as issue 17 left it: no circle among the object files of
libsubgoal/src (object A uses a symbol that object B defines: A -> B), the refinement layers in
one direction (driver -> searches -> problem -> chain and catalogue), and no function longer than
MAX_LINES lines in libsubgoal/src (the generated code in libsubgoal/src/lcm/ is exempt).

The graph comes from `nm` of objects this test compiles into a temporary directory with the
library's own flags (SG_CFLAGS, read from make), so it is the graph of the build."""

from __future__ import annotations

import os
import re
import shutil
import subprocess
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest

from subgoal.paths import REPO

#: the most lines a function body may have, counted between its opening and closing brace
MAX_LINES = 80

SRC = REPO / "libsubgoal" / "src"

#: generated code (lcm-gen, compiled through lcm_types.c) and the status texts: leaves that
#: every other object may use
LEAVES = ("lcm_types.c", "status.c")

#: the refinement layers, top down: a file may use the files of later layers only
REFINE_LAYERS = (
    ("refine.c",),                                       # the driver
    ("refine_local.c", "refine_exact.c", "refine_ga.c"),  # the searches
    ("refine_problem.c",),                               # the problem, its evaluation
    ("refine_direct.c", "chain.c", "catalogue.c"),       # types and chains (model.c below)
)


# --- function lengths ------------------------------------------------------------------------

def _blank(text: str) -> str:
    """The text with comments, string and character literals and preprocessor directives
    (with their continuation lines) replaced by spaces; newlines are kept."""
    out: list[str] = []
    i, n = 0, len(text)
    line_start = True
    while i < n:
        c = text[i]
        if line_start and c == "#":
            j = i
            while j < n and not (text[j] == "\n" and text[j - 1] != "\\"):
                j += 1
        elif text.startswith("/*", i):
            j = text.find("*/", i + 2)
            j = n if j < 0 else j + 2
        elif text.startswith("//", i):
            j = text.find("\n", i)
            j = n if j < 0 else j
        elif c in "\"'":
            j = i + 1
            while j < n and text[j] != c:
                j += 2 if text[j] == "\\" else 1
            j += 1
        else:
            out.append(c)
            line_start = c == "\n" or (line_start and c.isspace())
            i += 1
            continue
        out.append(re.sub(r"[^\n]", " ", text[i:j]))
        i = j
    return "".join(out)


_DECLARATOR = re.compile(r"([A-Za-z_]\w*)\s*\((?:[^()]|\([^()]*\))*\)\s*$")


def function_lengths(path: Path) -> list[tuple[str, int, int]]:
    """(name, line of the opening brace, lines between the braces) of every top-level function
    definition of a C file (initialisers and struct bodies are not functions)."""
    text = _blank(path.read_text())
    found: list[tuple[str, int, int]] = []
    depth, head_start, name, open_line = 0, 0, None, 0
    for m in re.finditer(r"[{};]", text):
        c = m.group()
        if c == ";" and depth == 0:
            head_start = m.end()
        elif c == "{":
            if depth == 0:
                head = text[head_start:m.start()]
                d = _DECLARATOR.search(head)
                name = d.group(1) if d and not re.search(r"=\s*$", head[:d.start()]) else None
                open_line = text.count("\n", 0, m.start()) + 1
            depth += 1
        elif c == "}":
            depth -= 1
            if depth == 0:
                if name:
                    close_line = text.count("\n", 0, m.start()) + 1
                    found.append((name, open_line, max(0, close_line - open_line - 1)))
                name = None
                head_start = m.end()
    return found


def test_function_counter(tmp_path: Path) -> None:
    src = tmp_path / "x.c"
    src.write_text("#include <stdio.h>\n"             # 1
                   "#define M(a) \\\n  { a }\n"        # 2-3
                   "static const int t[] = {1, 2};\n"  # 4
                   "struct s { int a; };\n"            # 5
                   "/* int fake(void) { */\n"          # 6
                   "static int\n"                      # 7
                   "f(int (*g)(int), int b)\n"         # 8
                   "{\n"                               # 9
                   "    const char *s = \"}\";\n"      # 10
                   "    if (b) {\n"                    # 11
                   "        return '{';\n"             # 12
                   "    }\n"                           # 13
                   "    return g(b) + s[0];\n"         # 14
                   "}\n"                               # 15
                   "int h(void) { return 0; }\n")      # 16
    assert function_lengths(src) == [("f", 9, 5), ("h", 16, 0)]


def test_no_function_longer_than_the_limit() -> None:
    files = sorted(SRC.glob("*.[ch]"))  # not lcm/: generated
    assert files, f"no sources in {SRC}"
    offenders = [f"{p.relative_to(REPO)}:{line}: {name} has {n} lines"
                 for p in files for name, line, n in function_lengths(p) if n > MAX_LINES]
    assert not offenders, (f"functions longer than {MAX_LINES} lines (split them):\n"
                           + "\n".join(offenders))


# --- the object graph ------------------------------------------------------------------------

Graph = dict[str, dict[str, set[str]]]  # file -> {file it uses: the symbols}


def _library_flags() -> list[str]:
    """The library's compile flags as make computes them (SG_CFLAGS)."""
    r = subprocess.run(["make", "-s", "--no-print-directory",
                        "--eval=print-sg-cflags: ; @echo $(SG_CFLAGS)", "print-sg-cflags"],
                       cwd=REPO, capture_output=True, text=True)
    if r.returncode != 0 or not r.stdout.strip():
        pytest.fail(f"cannot read SG_CFLAGS from make: {r.stderr.strip()}")
    return r.stdout.split()


def _symbols(obj: Path) -> tuple[set[str], set[str]]:
    """(defined external symbols, undefined symbols) of an object file."""
    r = subprocess.run(["nm", "-P", str(obj)], capture_output=True, text=True, check=True)
    defined: set[str] = set()
    undefined: set[str] = set()
    for line in r.stdout.splitlines():
        parts = line.split()
        if len(parts) < 2:
            continue
        if parts[1] == "U":
            undefined.add(parts[0])
        elif parts[1].isupper():  # global: text, data, bss, read-only data, ...
            defined.add(parts[0])
    return defined, undefined


def object_graph(sources: list[Path], flags: list[str], out: Path) -> Graph:
    """Compiles each source into out/ and returns which object uses which other's symbols."""
    cc = os.environ.get("CC", "cc")

    def compile_one(src: Path) -> tuple[str, set[str], set[str]]:
        obj = out / (src.stem + ".o")
        r = subprocess.run([cc, *flags, "-c", str(src), "-o", str(obj)], cwd=REPO,
                           capture_output=True, text=True)
        assert r.returncode == 0, f"{src.name} does not compile:\n{r.stderr}"
        return (src.name, *_symbols(obj))

    with ThreadPoolExecutor(max_workers=os.cpu_count() or 2) as pool:
        results = list(pool.map(compile_one, sources))
    owner = {sym: name for name, defined, _ in results for sym in defined}
    graph: Graph = {}
    for name, _, used in results:
        edges: dict[str, set[str]] = {}
        for sym in used:
            if sym in owner and owner[sym] != name:
                edges.setdefault(owner[sym], set()).add(sym)
        graph[name] = edges
    return graph


def find_cycle(graph: dict[str, dict[str, set[str]]] | dict[str, set[str]]) -> list[str] | None:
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


def test_find_cycle() -> None:
    assert find_cycle({"a": {"b"}, "b": {"c"}, "c": set()}) is None
    assert find_cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert find_cycle({"a": {"a"}}) == ["a", "a"]


def _describe(graph: Graph, cycle: list[str]) -> str:
    steps = []
    for a, b in zip(cycle, cycle[1:]):
        steps.append(f"  {a} -> {b}  (uses {', '.join(sorted(graph[a][b])[:6])})")
    return "\n".join(steps)


@pytest.fixture(scope="module")
def graph(tmp_path_factory: pytest.TempPathFactory) -> Graph:
    if shutil.which("nm") is None or shutil.which("make") is None:
        pytest.skip("needs make and nm (binutils)")
    if shutil.which(os.environ.get("CC", "cc")) is None:
        pytest.skip("needs a C compiler ($CC or cc)")
    sources = sorted(SRC.glob("*.c"))
    return object_graph(sources, _library_flags(), tmp_path_factory.mktemp("sg-objects"))


def test_no_cycle_among_objects(graph: Graph) -> None:
    cycle = find_cycle(graph)
    assert cycle is None, ("object files of libsubgoal/src use each other in a circle:\n"
                           + _describe(graph, cycle or []))


def test_leaves_use_no_other_object(graph: Graph) -> None:
    for leaf in LEAVES:
        assert leaf in graph, f"libsubgoal/src/{leaf} is gone: update LEAVES"
        assert not graph[leaf], f"{leaf} should be a leaf but uses " + ", ".join(
            f"{b} ({', '.join(sorted(s))})" for b, s in sorted(graph[leaf].items()))


def test_refinement_in_one_direction(graph: Graph) -> None:
    """Each refinement file uses files of the layers below its own only, none of its own layer
    (the searches are independent of each other) or above; chains and types, the bottom layer,
    use no refinement file but their own."""
    bad = []
    last = len(REFINE_LAYERS) - 1
    for k, layer in enumerate(REFINE_LAYERS):
        forbidden = {f for upper in REFINE_LAYERS[:k if k == last else k + 1] for f in upper}
        for f in layer:
            assert f in graph, f"libsubgoal/src/{f} is gone: update REFINE_LAYERS"
            for g, syms in sorted(graph[f].items()):
                if g in forbidden:
                    bad.append(f"  {f} -> {g}  (uses {', '.join(sorted(syms))})")
    assert not bad, ("refinement files use files of their own or a higher layer:\n"
                     + "\n".join(bad))

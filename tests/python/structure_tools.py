"""Helpers of the structure tests (test_c_structure.py, test_sim_structure.py,
test_structure.py): C function lengths, the object graph of C sources from `nm`, the import graph
of the Python package, cycles, and duplicated runs of lines."""

from __future__ import annotations

import ast
import os
import re
import subprocess
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

from subgoal.paths import REPO

#: the most lines a C function body may have, counted between its opening and closing brace
MAX_LINES = 80

Graph = dict[str, dict[str, set[str]]]  # node -> {node it uses: why (symbols, names)}


# --- C function lengths --------------------------------------------------------------------

def blank_c(text: str) -> str:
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
    text = blank_c(path.read_text())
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



def make_var(name: str) -> str:
    """A variable of the build as make computes it (e.g. SG_CFLAGS)."""
    r = subprocess.run(["make", "-s", "--no-print-directory",
                        f"--eval=print-var-of-test: ; @echo 'VALUE:' $({name})",
                        "print-var-of-test"], cwd=REPO, capture_output=True, text=True)
    values = [ln[len("VALUE:"):] for ln in r.stdout.splitlines() if ln.startswith("VALUE:")]
    if r.returncode != 0 or not values:
        raise AssertionError(f"make did not print {name}: {r.stdout}{r.stderr}")
    return values[-1].strip()


# --- the object graph of C sources ----------------------------------------------------------

def symbols(obj: Path) -> tuple[set[str], set[str]]:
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


def object_graph(sources: list[Path], flags: list[str], out: Path,
                 cc: str | None = None) -> Graph:
    """Compiles each source into out/ and returns which object uses which other's symbols."""
    cc = cc or os.environ.get("CC", "cc")

    def compile_one(src: Path) -> tuple[str, set[str], set[str]]:
        obj = out / (src.stem + ".o")
        r = subprocess.run([cc, *flags, "-c", str(src), "-o", str(obj)], cwd=REPO,
                           capture_output=True, text=True)
        assert r.returncode == 0, f"{src.name} does not compile:\n{r.stderr}"
        return (src.name, *symbols(obj))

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


# --- the Python package ---------------------------------------------------------------------

def python_modules(root: Path) -> dict[str, Path]:
    """Dotted module name -> file of every module below root (a directory holding packages)."""
    mods = {}
    for p in sorted(root.rglob("*.py")):
        parts = list(p.relative_to(root).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        mods[".".join(parts)] = p
    return mods


def import_graph(root: Path, package: str = "subgoal") -> Graph:
    """Which module imports which (module-level and function-level imports alike), for the
    modules of `package` below root; an import of a package counts as one of its __init__."""
    mods = python_modules(root)
    graph: Graph = {}
    for name, path in mods.items():
        if not name.startswith(package):
            continue
        edges: dict[str, set[str]] = {}
        is_pkg = path.name == "__init__.py"
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            targets: list[str] = []
            if isinstance(node, ast.ImportFrom):
                base = node.module or ""
                if node.level:
                    parent = name.split(".") if is_pkg else name.split(".")[:-1]
                    parent = parent[:len(parent) - node.level + 1]
                    base = ".".join(parent + ([node.module] if node.module else []))
                targets = [f"{base}.{a.name}" if f"{base}.{a.name}" in mods else base
                           for a in node.names]
            elif isinstance(node, ast.Import):
                targets = [a.name for a in node.names]
            for t in targets:
                if t in mods and t != name and t.startswith(package):
                    edges.setdefault(t, set()).add(f"line {node.lineno}")
        graph[name] = edges
    return graph


# --- cycles and duplicates ------------------------------------------------------------------

def find_cycle(graph: Graph | dict[str, set[str]]) -> list[str] | None:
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


def _significant(line: str) -> bool:
    s = line.strip()
    return bool(s) and not re.fullmatch(r"[{}()\[\];,]*|#.*|//.*|/\*.*|\*.*|\*/|\"\"\"", s)


def duplicated_runs(files: list[Path], n: int) -> list[tuple[str, int, str, int]]:
    """Places where n significant lines (stripped; blank lines, comments and lone brackets not
    counted) stand again, the same to the letter, in the same or another file: (file a, line,
    file b, line) of the first line of each such run, one entry per pair of places."""
    seen: dict[tuple[str, ...], tuple[str, int]] = {}
    found: list[tuple[str, int, str, int]] = []
    reported: set[tuple[str, str]] = set()
    for path in files:
        lines = [(i + 1, ln.strip()) for i, ln in enumerate(path.read_text().splitlines())
                 if _significant(ln)]
        rel = str(path.relative_to(REPO))
        for k in range(len(lines) - n + 1):
            key = tuple(t for _, t in lines[k:k + n])
            here = (rel, lines[k][0])
            if key in seen:
                there = seen[key]
                pair = (there[0], rel)
                if pair not in reported and (there[0] != rel or here[1] - there[1] >= n):
                    reported.add(pair)
                    found.append((there[0], there[1], rel, here[1]))
            else:
                seen[key] = here
    return found

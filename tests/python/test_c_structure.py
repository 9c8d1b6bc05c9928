"""The C library's structure stays as issue 17 left it: no circle among the object files of
libsubgoal/src (object A uses a symbol that object B defines: A -> B), the refinement layers in
one direction (driver -> searches -> problem -> chain and catalogue), and no function longer than
MAX_LINES lines in libsubgoal/src (the generated code in libsubgoal/src/lcm/ is exempt). The same
two rules (no circle, no long function) hold for the programs around the library, sg_controller
(libsubgoal/controller) and sg_lcm_relay (lcm_relay).

The graph comes from `nm` of objects this test compiles into a temporary directory with the
build's own flags (SG_CFLAGS, SGC_CFLAGS, RELAY_CFLAGS, read from make; the programs also with
`pkg-config --cflags lcm`), so it is the graph of the build."""

from __future__ import annotations

import os
import shutil
import subprocess
from pathlib import Path

import pytest
from structure_tools import (MAX_LINES, Graph, find_cycle, function_lengths, make_var,
                             object_graph)

from subgoal.paths import REPO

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

#: the programs around the library (LCM I/O): their folder and the make variable of their flags
PROGRAMS = {
    "libsubgoal/controller": "SGC_CFLAGS",  # sg_controller
    "lcm_relay": "RELAY_CFLAGS",            # sg_lcm_relay
}


# --- function lengths ------------------------------------------------------------------------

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
    return object_graph(sources, make_var("SG_CFLAGS").split(), tmp_path_factory.mktemp("sg-objects"))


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


# --- the programs ----------------------------------------------------------------------------

@pytest.mark.parametrize("folder", sorted(PROGRAMS))
def test_program_functions_within_the_limit(folder: str) -> None:
    files = sorted((REPO / folder).glob("*.[ch]"))
    assert len(files) > 2, f"{folder} is not split into files"
    for p in files:  # the counter sees every body that opens on a line of its own
        bodies = sum(1 for ln in p.read_text().splitlines() if ln.rstrip() == "{")
        assert len(function_lengths(p)) >= bodies, f"{p}: the counter missed a function"
    offenders = [f"{p.relative_to(REPO)}:{line}: {name} has {n} lines"
                 for p in files for name, line, n in function_lengths(p) if n > MAX_LINES]
    assert not offenders, (f"functions longer than {MAX_LINES} lines (split them):\n"
                           + "\n".join(offenders))


@pytest.mark.parametrize("folder", sorted(PROGRAMS))
def test_no_cycle_among_program_objects(folder: str, tmp_path: Path) -> None:
    if shutil.which("nm") is None or shutil.which("make") is None:
        pytest.skip("needs make and nm (binutils)")
    if shutil.which(os.environ.get("CC", "cc")) is None:
        pytest.skip("needs a C compiler ($CC or cc)")
    if shutil.which("pkg-config") is None:
        pytest.skip("needs pkg-config")
    lcm = subprocess.run(["pkg-config", "--cflags", "lcm"], capture_output=True, text=True)
    if lcm.returncode != 0:
        pytest.skip("pkg-config does not know lcm")
    flags = make_var(PROGRAMS[folder]).split() + lcm.stdout.split()
    graph = object_graph(sorted((REPO / folder).glob("*.c")), flags, tmp_path)
    cycle = find_cycle(graph)
    assert cycle is None, (f"object files of {folder} use each other in a circle:\n"
                           + _describe(graph, cycle or []))

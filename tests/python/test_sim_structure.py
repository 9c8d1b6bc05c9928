"""The simulator's code stays split (issue 17): no C function in sim_ode/src or sim_ode/node is
longer than MAX_LINES lines, and the object files of sim_ode/src (and of the node) do not call
each other in a cycle. The call graph comes from `nm` of objects this test compiles into a temp
dir with the flags of sim_ode/build.mk (read from make, so they are the build's); the helpers
are the ones of the library's structure test (structure_tools.py)."""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import pytest
from structure_tools import MAX_LINES, find_cycle, function_lengths, make_var, object_graph

from subgoal.paths import REPO

SIM = REPO / "sim_ode"
NEEDS_TOOLS = pytest.mark.skipif(shutil.which("nm") is None or shutil.which("make") is None,
                                 reason="needs make and nm")


def _c_files(*dirs: str) -> list[Path]:
    return sorted(p for d in dirs for p in (SIM / d).glob("*.[ch]"))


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


@NEEDS_TOOLS
def test_call_graph_sees_calls_and_data(tmp_path: Path) -> None:
    (tmp_path / "a.c").write_text("int b(void);\nint a(void) { return b(); }\n")
    (tmp_path / "b.c").write_text("extern const int t;\nint b(void) { return t; }\n")
    (tmp_path / "c.c").write_text("int a(void);\nconst int t = 1;\n"
                                  "static int u(void) { return a(); }\nint (*p)(void) = u;\n")
    g = object_graph(sorted(tmp_path.glob("*.c")), ["-std=c99"], tmp_path)
    assert {k: set(v) for k, v in g.items()} == {"a.c": {"b.c"}, "b.c": {"c.c"}, "c.c": {"a.c"}}
    assert find_cycle(g) == ["a.c", "b.c", "c.c", "a.c"]


@NEEDS_TOOLS
@pytest.mark.parametrize("part", ["src", "node"])
def test_no_cycle_among_objects(part: str, tmp_path: Path) -> None:
    flags = make_var("SIM_CFLAGS").split()
    if part == "node":
        lcm = subprocess.run(["pkg-config", "--cflags", "lcm"], capture_output=True, text=True)
        if lcm.returncode != 0:
            pytest.skip("pkg-config does not know lcm")
        flags += lcm.stdout.split()
    sources = sorted((SIM / part).glob("*.c"))
    graph = object_graph(sources, flags, tmp_path, cc=make_var("CC") or "cc")
    cycle = find_cycle(graph)
    assert cycle is None, "object files of sim_ode/%s call each other in a cycle: %s" % (
        part, " -> ".join(cycle or []))

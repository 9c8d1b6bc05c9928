"""The house stays in order (issue 17; docs/architecture.md): the Python package in layers, no
import circle, and no run of more than DUPLICATE_LINES lines written twice in the hand-written
code of the repository (generated code aside)."""

from __future__ import annotations

from pathlib import Path

from structure_tools import duplicated_runs, find_cycle, import_graph

from subgoal.paths import REPO

HARNESS = REPO / "harness"

#: the layers of docs/architecture.md, bottom up: a module may import its own layer and the
#: layers below it
LAYERS = (
    ("subgoal", "subgoal.errors", "subgoal.paths"),
    ("subgoal.core",),
    ("subgoal.learn", "subgoal.planning", "subgoal.sim"),
    ("subgoal.run",),
    ("subgoal.reports",),
    ("subgoal.commands", "subgoal.cli"),
)
#: imports within a layer between its packages (the learner babbles in the simulator; the CLI
#: gathers the commands)
PEERS = {("subgoal.learn", "subgoal.sim"), ("subgoal.cli", "subgoal.commands")}
#: generated modules (lcm-gen's package imports its types, which import the package back)
GENERATED_MODULES = ("subgoal.core.lcm_msgs",)
#: what is written by a generator (checked for staleness elsewhere), not by hand
GENERATED = ("harness/subgoal/core/lcm_msgs/", "harness/subgoal/core/_native/cdef.py",
             "libsubgoal/src/lcm/", "libsubgoal/include/subgoal/lcm/")
DUPLICATE_LINES = 20


def _part(module: str) -> tuple[int, str]:
    """(layer, package) of a module: the longest prefix named in LAYERS."""
    best = (-1, "")
    for k, layer in enumerate(LAYERS):
        for pkg in layer:
            if (module == pkg or module.startswith(pkg + ".")) and len(pkg) > len(best[1]):
                best = (k, pkg)
    assert best[0] >= 0, f"{module} belongs to no layer of LAYERS: add it there and to the docs"
    return best


def _graph() -> dict[str, dict[str, set[str]]]:
    def generated(m: str) -> bool:
        return any(m == g or m.startswith(g + ".") for g in GENERATED_MODULES)
    return {m: {d: w for d, w in deps.items() if not generated(d)}
            for m, deps in import_graph(HARNESS).items() if not generated(m)}


def test_no_import_circle() -> None:
    graph = _graph()
    assert len(graph) > 40, "the package was not found"
    cycle = find_cycle(graph)
    assert cycle is None, "modules import each other in a circle: " + " -> ".join(cycle or [])


def test_find_cycle_sees_a_circle() -> None:
    assert find_cycle({"a": {"b": set()}, "b": {"a": set()}}) == ["a", "b", "a"]


def test_layers_import_downwards() -> None:
    bad = []
    for module, deps in sorted(_graph().items()):
        layer, pkg = _part(module)
        for dep, where in sorted(deps.items()):
            dep_layer, dep_pkg = _part(dep)
            up = dep_layer > layer
            sideways = dep_layer == layer and dep_pkg != pkg and (pkg, dep_pkg) not in PEERS \
                and layer > 0
            if up or sideways:
                bad.append(f"  {module} -> {dep} ({', '.join(sorted(where))})")
    assert not bad, "imports against the layers of docs/architecture.md:\n" + "\n".join(bad)


def _hand_written() -> list[Path]:
    files = []
    for pattern in ("harness/**/*.py", "tests/**/*.py", "libsubgoal/**/*.[ch]", "sim_ode/**/*.[ch]",
                    "lcm_relay/*.c", "tests/**/*.c"):
        for p in REPO.glob(pattern):
            rel = str(p.relative_to(REPO))
            if not any(rel.startswith(g) for g in GENERATED) and p.is_file():
                files.append(p)
    return sorted(set(files))


def test_no_long_run_written_twice() -> None:
    files = _hand_written()
    assert len(files) > 50
    runs = duplicated_runs(files, DUPLICATE_LINES + 1)
    assert not runs, (f"runs of more than {DUPLICATE_LINES} lines written twice (make one "
                      f"source):\n" + "\n".join(f"  {a}:{la} ~ {b}:{lb}" for a, la, b, lb in runs))


def test_duplicated_runs_finds_a_copy(tmp_path: Path) -> None:
    body = [f"x{i} = {i} * 2" for i in range(25)]
    (tmp_path / "a.py").write_text("\n".join(["import os"] + body))
    (tmp_path / "b.py").write_text("\n".join(["import sys", ""] + body + ["y = 1"]))
    import structure_tools
    old = structure_tools.REPO
    structure_tools.REPO = tmp_path
    try:
        found = duplicated_runs(sorted(tmp_path.glob("*.py")), 21)
    finally:
        structure_tools.REPO = old
    assert found == [("a.py", 2, "b.py", 3)]

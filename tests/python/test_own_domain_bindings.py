"""Bindings files and user action types: every error is one line naming file, table and key
(checked by exact text), shared objects of user types are checked and cannot shadow built-ins,
and the built-in soccer world written as a bindings file gives the built-in chain bit for bit."""

from __future__ import annotations

import math
import subprocess
from pathlib import Path

import pytest

from subgoal.cli import main
from subgoal.core import _native
from subgoal.core.catalogue import (UserTypesError, action_type, builtin_types, load_user_types,
                                   user_types)
from subgoal.paths import REPO, build_dir
from subgoal.planning import plan_bindings, plan_chain
from subgoal.planning.bindings import BindingsError, load_bindings
from subgoal.planning.causal_links import causal_links
from subgoal.planning.examples import random_belief
from subgoal.planning.instantiate import InstantiationError, instantiate
from subgoal.planning.planner import domain_path

EXAMPLE = REPO / "examples" / "warehouse"
SO = build_dir() / "examples" / "warehouse" / "libwarehouse_types.so"
TEXT = (EXAMPLE / "bindings.toml").read_text()
TYPES_LINE = 'types = "../../build/examples/warehouse/libwarehouse_types.so"'


def _vg_domain() -> str:
    """goto_pose's goal speed domain as the messages print it, read from the catalogue."""
    p = action_type("goto_pose").params[action_type("goto_pose").param_index("vg")]
    return f"[{p.min:g}, {'inf' if p.max >= 1e299 else f'{p.max:g}'}]"


def _bindings(tmp: Path, text: str) -> Path:
    assert TYPES_LINE in TEXT
    p = tmp / "b.toml"
    p.write_text(text.replace(TYPES_LINE, f'types = "{SO}"'))
    return p


def _load(tmp: Path, old: str, new: str):  # type: ignore[no-untyped-def]
    assert old in TEXT, old
    return load_bindings(_bindings(tmp, TEXT.replace(old, new, 1)), EXAMPLE / "domain.pddl",
                         EXAMPLE / "problem.pddl")


def _error(tmp: Path, old: str, new: str) -> str:
    with pytest.raises(BindingsError) as e:
        _load(tmp, old, new)
    msg = str(e.value)
    assert "\n" not in msg and msg.startswith(f"{tmp}/b.toml: ")
    return msg.removeprefix(f"{tmp}/b.toml: ")


def test_the_example_loads(tmp_path: Path) -> None:
    b = _load(tmp_path, "", "")
    assert b.world.name == "warehouse" and b.world.state == ("x", "y", "phi", "v")
    assert {k: (s.action_type, s.label, s.writes, s.purpose) for k, s in b.world.schemas.items()} \
        == {"drive": ("goto_pose", "drive", ("x", "y", "phi", "v"), ("robot-at",)),
            "pick": ("pick", "pick", (), ()), "drop": ("drop", "drop", (), ())}
    assert b.anchoring.attribute("shelfA", "face") == math.pi / 2
    assert b.anchoring.attribute("belt", "face") == math.pi
    assert b.anchoring.start_values() == {"x": 0.5, "y": 0.5, "phi": 0.0, "v": 0.0}


@pytest.mark.parametrize("old, new, message", [
    ('action_type = "pick"', 'action_type = "pik"',
     "[operators.pick] action_type: unknown action type 'pik'; built-in types: goto_pose, "
     "dribble_ball, reach, goto_pose_arm, grip, put; user types: {USER}"),
    ('writes = ["x", "y", "phi", "v"]', 'writes = ["x", "y", "z", "v"]',
     "[operators.drive] writes: unknown state variable 'z' (planning knows x, y, phi, v, q1, "
     "q2)"),
    ("[predicates.stopped]\nv = 0.0", "[predicates.stopped]\ndq1 = 0.0",
     "[predicates.stopped] dq1: unknown state variable 'dq1' (planning knows x, y, phi, v, q1, "
     "q2)"),
    ("v = [0.0, 1.0]", "v = [-0.5, 1.0]",
     f"[operators.drive] free.v: [-0.5, 1] leaves the domain {_vg_domain()} of goto_pose's "
     f"parameter vg"),
    ("[predicates.stopped]\nv = 0.0", "[predicates.stopped]\nv = -0.1",
     f"[predicates.stopped] v: -0.1 leaves the domain {_vg_domain()} of goto_pose's parameter "
     f"vg"),
    ('settings = { face = "?c.face", height = "?c.height" }',
     'settings = { face = "?c.face", height = 2.5 }',
     "[operators.drop] settings.height: 2.5 leaves the domain [0, 2] of drop's parameter height"),
    ('settings = { face = "?c.face", height = "?c.height" }', 'settings = { face = "?c.face" }',
     "[operators.drop] settings.height: missing: drop's setting height [m] needs a number or "
     "an attribute like \"?i.height\""),
    ('settings = { face = "?s.face", height = "?i.height" }',
     'settings = { face = "?x.face", height = "?i.height" }',
     "[operators.pick] settings.face: '?x.face': no parameter ?x (parameters: ?i, ?s)"),
    ('[operators.drop]\naction_type = "drop"', '[operators.dropp]\naction_type = "drop"',
     "[operators.dropp]: " + str(EXAMPLE / "domain.pddl") + " has no operator dropp "
     "(operators: drive, pick, drop)"),
    ('label = "drive"', 'lable = "drive"',
     "[operators.drive] lable: unknown key (known: action_type, free, label, purpose, settings, "
     "writes)"),
    ('purpose = ["robot-at"]', 'purpose = ["stopped", "holding"]',
     "[operators.drive] purpose: 'holding' is no add effect of drive (it adds robot-at, "
     "stopped)"),
    ('x = "?p.x"', 'x = "?q.x"',
     "[predicates.robot-at] x: '?q.x': no parameter ?q (parameters: ?p)"),
    ("[objects.box2]", "[objects.box3]",
     "[objects.box3]: " + str(EXAMPLE / "problem.pddl") + " has no object box3 (objects: belt, "
     "box1, box2, dock, shelfa, shelfb)"),
    ('face = "pi/2"', 'face = "half pi"',
     "[objects.shelfA] face: must be a number (or an angle like \"pi/2\"), not 'half pi'"),
    ("free = { phi = [\"-pi\", \"pi\"], v = [0.0, 1.0] }", "free = { phi = [1.0, 1.0] }",
     "[operators.drive] free.phi: range [1, 1] is empty or a point (lo < hi; a single value is "
     "a number)"),
    ("[start]\nx = 0.5", "[start]\nw = 0.5",
     "[start] w: unknown state variable 'w' (planning knows x, y, phi, v, q1, q2)"),
    ('world = "warehouse"', 'world = "ware house"',
     "top level world: must be a name (letters, digits, - and _), not 'ware house'"),
])
def test_bindings_errors_name_file_table_and_key(tmp_path: Path, old: str, new: str,
                                                  message: str) -> None:
    # {USER}: the user types loaded in this process so far (pick, drop, and any a test added)
    assert _error(tmp_path, old, new) == message.replace("{USER}", ", ".join(user_types()))


def test_an_operator_without_binding(tmp_path: Path) -> None:
    start = TEXT.index("[operators.drop]")
    p = _bindings(tmp_path, TEXT[:start])
    with pytest.raises(BindingsError) as e:
        load_bindings(p, EXAMPLE / "domain.pddl", EXAMPLE / "problem.pddl")
    assert str(e.value) == (f"{p}: [operators]: no table [operators.drop] for the operator drop "
                            f"of {EXAMPLE / 'domain.pddl'}")


def test_not_toml_and_missing_types(tmp_path: Path) -> None:
    p = tmp_path / "b.toml"
    p.write_text("world = \n")
    with pytest.raises(BindingsError, match=r"b.toml: not TOML: Invalid value \(at line 1"):
        load_bindings(p, EXAMPLE / "domain.pddl", EXAMPLE / "problem.pddl")
    p.write_text(TEXT)      # the relative types path, now relative to tmp_path: absent
    with pytest.raises(BindingsError) as e:
        load_bindings(p, EXAMPLE / "domain.pddl", EXAMPLE / "problem.pddl")
    assert str(e.value) == (f"{p}: top level types: {tmp_path}/../../build/examples/warehouse/"
                            f"libwarehouse_types.so: no such file (user action types; built by "
                            f"`make build`?)")


def test_instantiation_errors_name_the_bindings(tmp_path: Path) -> None:
    """Errors only a plan reveals: a linked predicate without meaning, a missing attribute."""
    b = _load(tmp_path, "[predicates.holding]\n", "")
    with pytest.raises(InstantiationError) as e:
        plan_bindings(b)
    assert str(e.value) == (f"{tmp_path}/b.toml: [predicates.holding]: no such table, but the "
                            f"plan links (holding box1): give its continuous meaning (an empty "
                            f"table if it has none)")
    b = _load(tmp_path, 'face = "pi/2"\n', "")
    with pytest.raises(InstantiationError) as e:
        plan_bindings(b)
    assert str(e.value) == (f"{tmp_path}/b.toml: [operators.pick]: ?s.face needs attribute "
                            f"'face' of object shelfA, and [objects.shelfA] has none")
    b = _load(tmp_path, "[start]\nx = 0.5", "[start]\nx = 0.7")
    with pytest.raises(InstantiationError, match=r"start x and \(robot-at dock\) of the initial "
                                                 r"state: bound to both 0.7 and 0.5"):
        plan_bindings(b)


def test_cli_errors_are_one_line(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    p = _bindings(tmp_path, TEXT.replace('action_type = "pick"', 'action_type = "pik"'))
    args = ["plan", "--domain", str(EXAMPLE / "domain.pddl"), "--problem",
            str(EXAMPLE / "problem.pddl"), "--bindings", str(p)]
    assert main(args) == 1
    err = capsys.readouterr().err
    assert err.startswith(f"subgoal plan: error: {p}: [operators.pick] action_type: unknown "
                          f"action type 'pik'") and err.count("\n") == 1
    assert main(args[:3]) == 1
    assert capsys.readouterr().err == ("subgoal plan: error: a user's domain needs all three of "
                                       "--domain, --problem and --bindings\n")
    assert main(["plan", "--scenario", "soccer", *args[1:]]) == 1
    assert "not both" in capsys.readouterr().err
    good = _bindings(tmp_path, TEXT)
    assert main([*args[:5], "--bindings", str(good), "--models", str(tmp_path / "none")]) == 1
    assert capsys.readouterr().err == (f"subgoal plan: error: --models: {tmp_path}/none: no such "
                                       f"folder\n")
    junk = tmp_path / "junk.so"
    junk.write_text("not an object\n")
    assert main([*args[:5], "--bindings", str(_bindings(tmp_path, TEXT.replace(
        TYPES_LINE, f'types = "{junk}"')))]) == 1
    err = capsys.readouterr().err
    assert err.startswith(f"subgoal plan: error: {tmp_path}/b.toml: top level types: {junk}: "
                          f"cannot be loaded: ") and err.count("\n") == 1


# --- user types' shared objects ---------------------------------------------------------------

BAD_TYPES = r"""
#include "subgoal/catalogue.h"
static const sg_param_info k_params[] = {
    {"a", "m", SG_ROLE_SETTING, SG_VAR_NONE, ANGULAR, SG_DEFAULT_VALUE, 0.0, 0.0, 1.0}};
static const char *const k_features[] = {"a"};
static sg_status f(const sg_action_type *t, const sg_real *p, sg_real *out)
{
    (void)t;
    out[0] = p[0];
    return SG_OK;
}
static const sg_action_type k_type = {NAME, 1, k_params, 1, k_features, f, NULL, NULL};
static const sg_action_type *const k_types[] = {&k_type};
const sg_action_type *const *sg_user_types(size_t *n)
{
    *n = 1;
    return k_types;
}
"""


def _so(tmp: Path, stem: str, name: str, angular: int = 0, source: str = BAD_TYPES) -> Path:
    c, so = tmp / f"{stem}.c", tmp / f"lib{stem}.so"
    c.write_text(source)
    subprocess.run(["gcc", "-std=c99", "-Wall", "-Wextra", "-Wpedantic", "-Werror", "-fPIC",
                    "-shared", f"-I{REPO / 'libsubgoal' / 'include'}", f'-DNAME="{name}"',
                    f"-DANGULAR={angular}", str(c), "-o", str(so)], check=True)
    return so


def test_user_type_objects_are_checked(tmp_path: Path) -> None:
    bad = _so(tmp_path, "angular", "belt_a", angular=2)      # angular is 0 or 1
    with pytest.raises(UserTypesError) as e:
        load_user_types(bad)
    code = _native.lib().SG_E_BAD_TYPE
    assert str(e.value) == (f"{bad}: type 'belt_a': sg_action_type_check: "
                            f"{_native.status_text(code)[1]} (SG_E_BAD_TYPE)")
    with pytest.raises(ValueError, match="unknown action type 'belt_a'"):
        action_type("belt_a")
    shadow = _so(tmp_path, "shadow", "grip")
    with pytest.raises(UserTypesError) as e:
        load_user_types(shadow)
    assert str(e.value) == f"{shadow}: type 'grip' has the name of a built-in type"
    assert action_type("grip").n_params == 7                 # still the built-in
    load_user_types(SO)
    twice = _so(tmp_path, "twice", "pick")
    with pytest.raises(UserTypesError) as e:
        load_user_types(twice)
    assert str(e.value) == f"{twice}: type 'pick' is already defined by {SO.resolve()}"
    none = _so(tmp_path, "none", "x", source="int sg_not_types(void);\nint sg_not_types(void) "
                                             "{ return 0; }\n")
    with pytest.raises(UserTypesError) as e:
        load_user_types(none)
    assert str(e.value) == f"{none}: exports no function sg_user_types (subgoal/catalogue.h)"
    ok = _so(tmp_path, "belt", "belt_ok")
    assert load_user_types(ok) == ("belt_ok",)
    assert action_type("belt_ok").features([0.25]).tolist() == [0.25]


# --- the built-in soccer world, written as bindings -------------------------------------------

SOCCER_BINDINGS = """
[start]             # not used: the anchoring of the belief gives the start state
x = 0.0
[predicates.robot-at]
x = "?p.x"
y = "?p.y"
[predicates.robot-oriented]
phi = "?p.phi"
[predicates.slow]
v = [0.0, 0.3]
[predicates.stopped]
v = 0.0
[predicates.ball-at]
[operators.approachBall]
action_type = "goto_pose"
label = "approachBall"
writes = ["x", "y", "phi", "v"]
purpose = ["robot-at"]
free = { phi = ["-pi", "pi"], v = [0.0, 2.0] }
[operators.dribbleBall]
action_type = "dribble_ball"
label = "dribbleBall"
writes = ["x", "y", "phi", "v"]
purpose = ["robot-at"]
free = { phi = ["-pi", "pi"], v = [0.0, 0.3] }
"""


def test_soccer_as_bindings_gives_the_builtin_chain(tmp_path: Path) -> None:
    """The soccer world's schemas and meanings (instantiate.py, docs/planning.md) expressed in
    the bindings format: the same instantiation path makes the same chain, bit for bit."""
    (tmp_path / "soccer.toml").write_text(SOCCER_BINDINGS)
    for k in range(6):
        builtin = plan_chain("soccer", random_belief("soccer", 1, k, seed=5))
        (tmp_path / "p.pddl").write_text(builtin.anchoring.problem_text())
        b = load_bindings(tmp_path / "soccer.toml", domain_path("soccer"), tmp_path / "p.pddl")
        steps = builtin.plan.steps
        links = causal_links(steps, builtin.plan.problem.init, builtin.plan.problem.goal)
        own = instantiate(b.world, steps, links, builtin.anchoring)
        assert own.to_chain_dict() == builtin.instantiation.to_chain_dict()
        assert own.describe() == builtin.instantiation.describe()


def test_cli_prints_the_domains_warnings_and_the_search(tmp_path: Path,
                                                       capsys: pytest.CaptureFixture[str]) -> None:
    """A requirement the domain declares but never uses is accepted: `subgoal plan` prints the
    reader's one warning line (file:line:column) on stderr and plans; the listing names the
    search that ran."""
    text = (EXAMPLE / "domain.pddl").read_text()
    assert "(:requirements :strips :typing)" in text
    domain = tmp_path / "domain.pddl"
    domain.write_text(text.replace("(:requirements :strips :typing)",
                                   "(:requirements :strips :typing :adl)"))
    line = next(k for k, ln in enumerate(text.splitlines(), 1) if ":requirements" in ln)
    col = text.splitlines()[line - 1].index(":typing") + len(":typing") + 2
    assert main(["plan", "--domain", str(domain), "--problem", str(EXAMPLE / "problem.pddl"),
                 "--bindings", str(_bindings(tmp_path, TEXT.replace(
                     'models = "models"', f'models = "{EXAMPLE / "models"}"')))]) == 0
    out, err = capsys.readouterr()
    assert err == f"{domain}:{line}:{col}: warning: requirement :adl is declared but never used " \
                  f"(accepted)\n"
    assert "\nplanner: pyperplan (bfs), 8 steps in " in out


def test_actions_lists_user_types(capsys: pytest.CaptureFixture[str]) -> None:
    """`subgoal actions --types SO` lists the built-in types, then the shared object's, with
    their rows as the catalogue reads them from C."""
    assert main(["actions", "--types", str(SO)]) == 0
    out = capsys.readouterr().out
    names = [ln for ln in out.splitlines() if ln and not ln.startswith(" ")]
    assert names[-2:] == ["pick", "drop"] and names[:-2] == list(builtin_types())
    pick = action_type("pick")
    block = out.split("\npick\n")[1].split("\ndrop\n")[0].splitlines()
    assert block == [f"    param   {p.describe()}" for p in pick.params] + \
        [f"    features {', '.join(pick.feature_names)}"]
    assert [p.name for p in pick.params] == ["phi", "face", "height"]
    assert main(["actions", "--types", "/nonexistent/lib.so"]) == 1
    assert capsys.readouterr().err == ("subgoal actions: error: /nonexistent/lib.so: no such "
                                       "file (user action types; built by `make build`?)\n")

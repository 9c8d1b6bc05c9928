"""Bindings files, value by value: the angle grammar against hand-computed multiples of pi, each
check's exact one-line error (file, table, key), the domain boundaries of settings and free
ranges (a value on the bound is accepted, just past it refused; bounds of magnitude >= 1e299
print as inf), and what a loaded file holds (its user types, its models folder, the values the
chain carries). The example edited here is examples/warehouse (test_own_domain_bindings.py)."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from subgoal.planning import plan_bindings
from subgoal.planning.bindings import Bindings, BindingsError, load_bindings
from subgoal.planning.instantiate import Free, InstantiationError
from test_own_domain_bindings import EXAMPLE, SO, TEXT, TYPES_LINE, _bindings, _error, _load, _so

DOMAIN, PROBLEM = EXAMPLE / "domain.pddl", EXAMPLE / "problem.pddl"
DRIVE_FREE = 'free = { phi = ["-pi", "pi"], v = [0.0, 1.0] }'
DROP_SETTINGS = 'settings = { face = "?c.face", height = "?c.height" }'
START = "[start]\nx = 0.5\ny = 0.5\nphi = 0.0\nv = 0.0\n"
PICK = '[operators.pick]\naction_type = "pick"\n'


def _drop_settings(b: Bindings) -> list[tuple[float, ...]]:
    """(face, height) of every drop step of the planned chain, in the catalogue's layout
    (drop's parameters: phi, face, height)."""
    chain = plan_bindings(b).instantiation.to_chain_dict()
    return [tuple(chain["params"][str(i)]["value"] for i in a["ids"][1:])
            for a in chain["actions"] if a["type"] == "drop"]


# --- numbers and angles ------------------------------------------------------------------------

@pytest.mark.parametrize("written, value", [
    ('"pi"', math.pi), ('"-pi"', -math.pi), ('"pi/2"', math.pi / 2), ('"-pi/4"', -math.pi / 4),
    ('"0.5*pi"', 0.5 * math.pi), ('"-0.5*pi"', -0.5 * math.pi), ('"3.*pi"', 3 * math.pi),
    ('"-1.5*pi/3"', -(1.5 * math.pi / 3)), ('" 2 * pi / 8 "', 2 * math.pi / 8),
    ("7", 7.0), ("-0.25", -0.25)])
def test_angles_are_multiples_of_pi(tmp_path: Path, written: str, value: float) -> None:
    b = _load(tmp_path, 'face = "pi/2"', f"face = {written}")
    got = b.anchoring.attribute("shelfA", "face")
    assert type(got) is float and got == value


@pytest.mark.parametrize("written, message", [
    ("true", "must be a number, not True"),
    ("inf", "must be finite, not inf"),
    ("-inf", "must be finite, not -inf"),
    ("nan", "must be finite, not nan"),
    # 10^309 overflows a double: its multiple of pi is inf
    (f'"1{"0" * 309}*pi"', f"must be finite, not '1{'0' * 309}*pi'"),
    ('"1e3*pi"', "must be a number (or an angle like \"pi/2\"), not '1e3*pi'"),
])
def test_what_is_not_a_number(tmp_path: Path, written: str, message: str) -> None:
    assert _error(tmp_path, 'face = "pi/2"', f"face = {written}") == \
        f"[objects.shelfA] face: {message}"


# --- every check's message ---------------------------------------------------------------------

@pytest.mark.parametrize("old, new, message", [
    (DRIVE_FREE, "free = 3", "[operators.drive] free: must be a table, not int"),
    ('writes = ["x", "y", "phi", "v"]', 'writes = "x"',
     "[operators.drive] writes: must be a list of strings, not 'x'"),
    ('writes = ["x", "y", "phi", "v"]', 'writes = ["x", 1]',
     "[operators.drive] writes: must be a list of strings, not ['x', 1]"),
    (DRIVE_FREE, "free = { v = [0.0] }",
     "[operators.drive] free.v: a range must be [lo, hi], not [0.0]"),
    (DRIVE_FREE, "free = { v = [0.0, 0.5, 1.0] }",
     "[operators.drive] free.v: a range must be [lo, hi], not [0.0, 0.5, 1.0]"),
    (DRIVE_FREE, "free = { v = 0.5 }",
     "[operators.drive] free.v: a range must be [lo, hi], not 0.5"),
    (DRIVE_FREE, "free = { z = [0.0, 1.0] }",
     "[operators.drive] free.z: unknown state variable 'z' (planning knows x, y, phi, v, q1, "
     "q2)"),
    (PICK, PICK + 'free = { phi = ["-pi", "pi"] }\n',
     "[operators.pick] free.phi: phi is not among the written variables []"),
    ('x = "?p.x"', 'x = "?p"',
     "[predicates.robot-at] x: '?p' is neither a number nor an attribute of an argument like "
     "\"?p.x\""),
    (PICK + 'settings = { face = "?s.face", height = "?i.height" }', "[operators]\npick = 3",
     "[operators] pick: must be a table"),
    (PICK, "[operators.pick]\n",
     "[operators.pick] action_type: missing: the catalogue action type the operator executes "
     "(a string)"),
    (PICK, "[operators.pick]\naction_type = 3\n",
     "[operators.pick] action_type: missing: the catalogue action type the operator executes "
     "(a string)"),
    ('label = "drive"', 'label = ""', "[operators.drive] label: must be a non-empty string, "
                                      "not ''"),
    ('label = "drive"', "label = 3", "[operators.drive] label: must be a non-empty string, "
                                     "not 3"),
    (DROP_SETTINGS, 'settings = { face = "?c.face", height = "?c.height", speed = 1.0 }',
     "[operators.drop] settings.speed: drop has no setting 'speed' (settings: face, height)"),
    (DRIVE_FREE, DRIVE_FREE + "\nsettings = { vg = 1.0 }",
     "[operators.drive] settings.vg: goto_pose has no setting 'vg' (settings: none)"),
    (DROP_SETTINGS, 'settings = { face = "?c.face", height = -0.1 }',
     "[operators.drop] settings.height: -0.1 leaves the domain [0, 2] of drop's parameter "
     "height"),
    (DROP_SETTINGS, 'settings = { face = "3.2", height = 1.0 }',
     "[operators.drop] settings.face: must be a number (or an angle like \"pi/2\"), not '3.2'"),
    (DROP_SETTINGS, 'settings = { face = 3.2, height = 1.0 }',
     "[operators.drop] settings.face: 3.2 leaves the domain [-3.14159, 3.14159] of drop's "
     "parameter face"),
    ('world = "warehouse"', 'colour = 1\nworld = "warehouse"',
     "top level colour: unknown key (known: models, objects, operators, predicates, start, "
     "types, world)"),
    ('models = "models"', "models = 3", "top level models: must be a folder (a string)"),
    (START, "", "[start]: missing: the robot's state when the plan starts (e.g. x, y, phi, v)"),
    (START, "[start]\n",
     "[start]: missing: the robot's state when the plan starts (e.g. x, y, phi, v)"),
    ("[objects.dock]\nx = 0.5\ny = 0.5\n", "[objects]\ndock = 3\n",
     "[objects] dock: must be a table of numeric attributes"),
    ("[predicates.hand-empty]", "[predicates.flying]",
     f"[predicates.flying]: {DOMAIN} has no predicate flying (predicates: hand-empty, holding, "
     f"item-at, robot-at, stopped)"),
    ("[predicates.stopped]\nv = 0.0", "[predicates]\nstopped = 0.0",
     "[predicates] stopped: must be a table (empty: no continuous meaning)"),
])
def test_each_check_names_table_and_key(tmp_path: Path, old: str, new: str,
                                        message: str) -> None:
    assert _error(tmp_path, old, new) == message


def test_start_must_be_a_table(tmp_path: Path) -> None:
    p = _bindings(tmp_path, TEXT.replace(START, "").replace('world = "warehouse"',
                                                             'start = 3\nworld = "warehouse"'))
    with pytest.raises(BindingsError) as e:
        load_bindings(p, DOMAIN, PROBLEM)
    assert str(e.value) == f"{p}: top level start: must be a table, not int"


def test_files_that_cannot_be_read(tmp_path: Path) -> None:
    good = _bindings(tmp_path, TEXT)
    missing = tmp_path / "none.toml"
    with pytest.raises(BindingsError) as e:
        load_bindings(missing, DOMAIN, PROBLEM)
    assert str(e.value) == f"{missing}: no such file"
    with pytest.raises(BindingsError) as e:
        load_bindings(tmp_path, DOMAIN, PROBLEM)        # a folder
    assert str(e.value) == f"{tmp_path}: cannot be read: [Errno 21] Is a directory: '{tmp_path}'"
    latin = tmp_path / "latin.toml"
    latin.write_bytes(b"\xff = 1\n")
    with pytest.raises(BindingsError) as e:
        load_bindings(latin, DOMAIN, PROBLEM)
    assert str(e.value) == (f"{latin}: cannot be read: 'utf-8' codec can't decode byte 0xff in "
                            f"position 0: invalid start byte")
    for d, p in ((tmp_path / "d.pddl", PROBLEM), (DOMAIN, tmp_path / "p.pddl")):
        with pytest.raises(BindingsError) as e:
            load_bindings(good, d, p)
        assert str(e.value) == f"{d if d != DOMAIN else p}: no such file"


# --- domain boundaries ---------------------------------------------------------------------------

@pytest.mark.parametrize("face, height, values", [
    ('"-pi"', "0.0", (-math.pi, 0.0)),          # drop's lower bounds (warehouse_types.c)
    ('"pi"', "2.0", (math.pi, 2.0)),            # its upper bounds
    ("0.25", "1", (0.25, 1.0))])
def test_numeric_settings_on_the_bounds_reach_the_chain(tmp_path: Path, face: str, height: str,
                                                        values: tuple[float, float]) -> None:
    b = _load(tmp_path, DROP_SETTINGS, f"settings = {{ face = {face}, height = {height} }}")
    assert _drop_settings(b) == [values, values]     # the plan drops twice, onto the belt


def test_attribute_settings_are_checked_per_step(tmp_path: Path) -> None:
    """?c.height is the belt's height: on drop's bounds [0, 2] it is used, past them the step
    that uses it is named (the plan: drive, pick, drive, drop box1 belt, ...)."""
    for height in (0.0, 2.0):
        b = _load(tmp_path, "height = 0.8", f"height = {height}")
        assert _drop_settings(b) == [(math.pi, height)] * 2
    for height, shown in ((2.5, "2.5"), (-0.5, "-0.5")):
        b = _load(tmp_path, "height = 0.8", f"height = {height}")
        with pytest.raises(InstantiationError) as e:
            plan_bindings(b)
        assert str(e.value) == (f"{tmp_path}/b.toml: [operators.drop] settings.height: "
                                f"?c.height = {shown} (step 4 (drop box1 belt)) leaves the domain "
                                f"[0, 2] of drop's parameter height")


def test_free_ranges_use_the_types_own_parameter(tmp_path: Path) -> None:
    """pick has only a start heading (index 0 of its parameters): a free heading is checked
    against it, unlimited (+-1e300, printed as inf); a finite 1e301 still leaves it."""
    new = PICK + 'writes = ["phi"]\nfree = { phi = ["-pi", "pi"] }\n'
    b = _load(tmp_path, PICK, new)
    assert b.world.schemas["pick"].defaults == {"phi": Free(-math.pi, math.pi, True)}
    for rng, shown in (("[-1e301, 0.0]", "[-1e+301, 0]"), ("[0.0, 1e301]", "[0, 1e+301]")):
        assert _error(tmp_path, PICK, PICK + f'writes = ["phi"]\nfree = {{ phi = {rng} }}\n') \
            == f"[operators.pick] free.phi: {shown} leaves the domain [-inf, inf] of pick's " \
               f"parameter phi"


def test_a_free_heading_is_angular_without_a_heading_parameter(tmp_path: Path) -> None:
    """reach has no phi parameter: a free phi is still an angle, a free v is not."""
    drive = TEXT[TEXT.index("[operators.drive]"):TEXT.index("[operators.pick]")]
    reach = ('[operators.drive]\naction_type = "reach"\nwrites = ["phi", "v"]\n'
             'free = { phi = ["-pi", "pi"], v = [0.0, 1.0] }\n'
             "settings = { vc1 = 1.0, vc2 = 1.0, acc1 = 1.0, acc2 = 1.0 }\n\n")
    b = _load(tmp_path, drive, reach)
    s = b.world.schemas["drive"]
    assert (s.action_type, s.writes) == ("reach", ("phi", "v"))
    assert s.defaults == {"phi": Free(-math.pi, math.pi, True), "v": Free(0.0, 1.0, False)}


EDGE_TYPE = r"""
#include "subgoal/catalogue.h"
/* Bounds right on the 1e299 at which bindings.py prints a domain end as inf. */
static const sg_param_info k_params[] = {
    {"x", "m", SG_ROLE_START, SG_VAR_X, 0, SG_DEFAULT_VALUE, 0.0, -1e299, 1e299},
    {"xg", "m", SG_ROLE_GOAL, SG_VAR_X, 0, SG_DEFAULT_VALUE, 0.0, -1e299, 1e299}};
static const char *const k_features[] = {"dx"};
static sg_status f(const sg_action_type *t, const sg_real *p, sg_real *out)
{
    (void)t;
    out[0] = p[1] - p[0];
    return SG_OK;
}
static const sg_action_type k_type = {NAME, 2, k_params, 1, k_features, f, NULL, NULL};
static const sg_action_type *const k_types[] = {&k_type};
const sg_action_type *const *sg_user_types(size_t *n)
{
    *n = 1;
    return k_types;
}
"""


@pytest.fixture(scope="module")
def edge_so(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return _so(tmp_path_factory.mktemp("edge"), "edge", "edge_x", source=EDGE_TYPE)


def test_domain_ends_at_1e299_print_as_inf(tmp_path: Path, edge_so: Path) -> None:
    drive = TEXT[TEXT.index("[operators.drive]"):TEXT.index("[operators.pick]")]
    text = TEXT.replace(TYPES_LINE, f'types = ["{SO}", "{edge_so}"]')
    for rng, shown in (("[-2e299, 0.0]", "[-2e+299, 0]"), ("[0.0, 2e299]", "[0, 2e+299]")):
        p = tmp_path / "b.toml"
        p.write_text(text.replace(drive, f'[operators.drive]\naction_type = "edge_x"\n'
                                         f'writes = ["x"]\nfree = {{ x = {rng} }}\n\n'))
        with pytest.raises(BindingsError) as e:
            load_bindings(p, DOMAIN, PROBLEM)
        assert str(e.value) == (f"{p}: [operators.drive] free.x: {shown} leaves the domain "
                                f"[-inf, inf] of edge_x's parameter xg")
    p.write_text(text.replace(drive, '[operators.drive]\naction_type = "edge_x"\n'
                                     'writes = ["x"]\nfree = { x = [-1e299, 1e299] }\n\n'))
    b = load_bindings(p, DOMAIN, PROBLEM)
    assert b.world.schemas["drive"].defaults == {"x": Free(-1e299, 1e299, False)}
    assert b.types == (SO.resolve(), edge_so.resolve())


# --- what a loaded file holds --------------------------------------------------------------------

def test_types_and_models_are_paths_next_to_the_file(tmp_path: Path) -> None:
    b = _load(tmp_path, "", "")
    assert b.types == (SO.resolve(),) and b.models == (tmp_path / "models").resolve()
    b = _load(tmp_path, 'models = "models"', 'models = "../m"')
    assert b.models == tmp_path.parent / "m"
    b = _load(tmp_path, 'models = "models"\n', "")
    assert b.models is None


def test_a_predicates_name_is_not_its_parameter(tmp_path: Path) -> None:
    """The parameters an attribute may name are the predicate's arguments only, also when its
    name starts with "?" (the PDDL reader accepts such a name)."""
    domain, problem, bindings = tmp_path / "d.pddl", tmp_path / "p.pddl", tmp_path / "b.toml"
    domain.write_text("(define (domain odd) (:requirements :strips)\n"
                      "  (:predicates (?odd ?x) (at ?p))\n"
                      "  (:action go :parameters (?p) :precondition (and (at ?p))\n"
                      "     :effect (and (at ?p))))\n")
    problem.write_text("(define (problem o) (:domain odd) (:objects a) (:init (at a))\n"
                       "  (:goal (and (at a))))\n")
    bindings.write_text('[start]\nx = 0.0\n[predicates."?odd"]\nx = "?q.x"\n')
    with pytest.raises(BindingsError) as e:
        load_bindings(bindings, domain, problem)
    assert str(e.value) == (f"{bindings}: [predicates.?odd] x: '?q.x': no parameter ?q "
                            f"(parameters: ?x)")

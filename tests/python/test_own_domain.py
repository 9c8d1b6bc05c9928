"""The warehouse example end to end (examples/warehouse/README.md): its commands run through the
real CLI and the real planner, and the results are checked against independent references: the
plan derived by hand, the bindings file read by tomllib, the user types' feature map against a
NumPy formula, and the refined chain against the synthetic robot's own timing model."""

from __future__ import annotations

import importlib.util
import json
import math
import re
import shlex
import subprocess
import sys
import tomllib
from pathlib import Path

import numpy as np
import pytest

from subgoal.core.catalogue import action_type, load_user_types, type_by_name
from subgoal.core.chain import ActionChain
from subgoal.paths import REPO, build_dir

EXAMPLE = REPO / "examples" / "warehouse"
SO = build_dir() / "examples" / "warehouse" / "libwarehouse_types.so"
PLAN = ["drive dock shelfa", "pick box1 shelfa", "drive shelfa belt", "drop box1 belt",
        "drive belt shelfb", "pick box2 shelfb", "drive shelfb belt", "drop box2 belt"]


def _timing_model():  # type: ignore[no-untyped-def]
    spec = importlib.util.spec_from_file_location("warehouse_make_log", EXAMPLE / "make_log.py")
    assert spec and spec.loader
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def _readme_commands() -> list[list[str]]:
    text = (EXAMPLE / "README.md").read_text()
    block = re.search(r"```sh\n(.*?)```", text, re.S)
    assert block, "README.md has no ```sh block"
    return [shlex.split(line) for line in block.group(1).splitlines()
            if line.strip() and line.split()[0] != "make"]     # `make build` ran already


def _wrap(a: float) -> float:
    return (a + math.pi) % (2 * math.pi) - math.pi


@pytest.fixture(scope="module")
def readme_run(tmp_path_factory: pytest.TempPathFactory) -> dict[str, object]:
    """Runs the README's commands with their outputs redirected to a temporary folder."""
    tmp = tmp_path_factory.mktemp("warehouse")
    outputs: dict[str, object] = {"tmp": tmp}
    for cmd in _readme_commands():
        exe = Path(cmd[0]).name
        if exe == "python":
            cmd = [sys.executable, *cmd[1:], "--out", str(tmp / "logs")]
        else:
            assert exe == "subgoal", cmd
            cmd = [sys.executable, "-m", "subgoal.cli", *cmd[1:]]
            if cmd[3] == "fit-tree":
                i = cmd.index("--out") + 1
                cmd[i] = str(tmp / Path(cmd[i]).name)
            cmd = [str(tmp / "chain.json") if c == "build/warehouse-chain.json" else c
                   for c in cmd]
            if cmd[3] == "refine":
                cmd += ["--json", str(tmp / "refined.json")]
        p = subprocess.run(cmd, cwd=REPO, capture_output=True, text=True, timeout=300)
        assert p.returncode == 0, f"{' '.join(cmd)}:\n{p.stderr}"
        assert "Traceback" not in p.stderr
        outputs[cmd[3] if cmd[1] == "-m" else "make_log"] = p.stdout
        if cmd[1] == "-m" and cmd[3] == "plan":
            outputs["plan"] = p.stdout
    return outputs


def test_log_and_models_are_reproduced(readme_run: dict[str, object]) -> None:
    tmp = Path(str(readme_run["tmp"]))
    for name in ("goto_pose", "pick", "drop"):
        for part in ("train", "test"):
            f = f"{name}-{part}.csv"
            assert (tmp / "logs" / f).read_bytes() == (EXAMPLE / "logs" / f).read_bytes(), f
        m = f"warehouse-{name}.sgmt"
        assert (tmp / m).read_bytes() == (EXAMPLE / "models" / m).read_bytes(), m


def test_plan_listing_against_the_bindings(readme_run: dict[str, object]) -> None:
    out = str(readme_run["plan"])
    steps = re.findall(r"^(\d): \((.*)\)$", out, re.M)
    assert [s.lower() for _, s in steps] == PLAN
    b = tomllib.loads((EXAMPLE / "bindings.toml").read_text())
    obj = {k.lower(): v for k, v in b["objects"].items()}
    spec = json.loads((Path(str(readme_run["tmp"])) / "chain.json").read_text())
    params = spec["params"]
    free = {int(k): v for k, v in params.items() if "range" in v}
    assert free == {i: {"range": [-math.pi, math.pi], "angular": True} for i in (13, 33, 53, 73)}
    assert "free parameters (4):" in out
    face = {"shelfa": math.pi / 2, "shelfb": 0.0, "belt": math.pi}     # "pi/2", 0.0, "pi"
    for j, step in enumerate(PLAN, 1):
        op, *args = step.split()
        if op == "drive":                      # ends at ?to, standing (a pick or drop follows)
            to = obj[args[1]]
            assert params[str(10 * j + 1)] == {"value": to["x"]}
            assert params[str(10 * j + 2)] == {"value": to["y"]}
            assert params[str(10 * j + 4)] == {"value": 0.0}
        else:                                  # settings: ?s.face / ?c.face, height of the level
            item, place = args
            height = obj[item if op == "pick" else place]["height"]
            a = spec["actions"][j - 1]
            assert a["type"] == op and a["ids"][0] == 10 * (j - 1) + 3
            assert params[str(a["ids"][1])]["value"] == pytest.approx(face[place], abs=1e-15)
            assert params[str(a["ids"][2])] == {"value": height}
    assert len(spec["types"]) == 1       # the shared object of pick and drop, relative
    assert (Path(str(readme_run["tmp"])) / spec["types"][0]).resolve() == SO.resolve()


def test_refined_beats_default_on_the_models_and_the_robot(readme_run: dict[str, object]) -> None:
    tmp = Path(str(readme_run["tmp"]))
    res = json.loads((tmp / "refined.json").read_text())
    assert res["free_ids"] == [13, 33, 53, 73]
    default, refined = res["default"], res["refined"]
    assert default["x"] == [0.0, 0.0, 0.0, 0.0]
    assert refined["total"] <= default["total"] - 5.0
    plan_total = float(str(readme_run["plan"]).split("  total ")[1].split()[0])
    assert plan_total == pytest.approx(default["total"], abs=5e-4)     # plan's listing: 3 digits
    cost = subprocess.run([sys.executable, "-m", "subgoal.cli", "cost", str(tmp / "chain.json"),
                           "--x", ",".join(f"{v:.17g}" for v in refined["x"])],
                          cwd=REPO, capture_output=True, text=True, timeout=120)
    assert cost.returncode == 0, cost.stderr
    assert float(cost.stdout.split("total ")[-1].split()[0]) == pytest.approx(refined["total"],
                                                                         abs=5e-4)
    # the refined heading at each shelf and at the belt is nearer its face than the default 0
    x = dict(zip(res["free_ids"], refined["x"]))
    assert abs(_wrap(x[13] - math.pi / 2)) < abs(_wrap(0.0 - math.pi / 2)) - 1.0
    assert abs(_wrap(x[33] - math.pi)) < abs(_wrap(0.0 - math.pi)) - 1.0
    # ... and the synthetic robot itself (its timing model, no noise) is faster with it
    tm = _timing_model()
    chain = ActionChain.from_json(tmp / "chain.json")

    def robot_time(xs: list[float]) -> float:
        total = 0.0
        for k, a in enumerate(chain.actions):
            p = chain.action_params(k, np.array(xs))
            if a.type.name == "goto_pose":
                _, t = _drive_time(tm, p)
            else:
                fixed = tm.PICK_FIXED if a.type.name == "pick" else tm.DROP_FIXED
                t = fixed + abs(_wrap(p[0] - p[1])) / tm.TURRET_RATE + 2 * p[2] / tm.LIFT_SPEED
            total += t
        return total
    assert robot_time(refined["x"]) <= robot_time(default["x"]) - 5.0


def _drive_time(tm, p: np.ndarray) -> tuple[float, float]:  # type: ignore[no-untyped-def]
    x, y, phi, v, xg, yg, phig, vg = p
    line = math.atan2(yg - y, xg - x)
    turn = (abs(_wrap(line - phi)) + abs(_wrap(phig - line))) / tm.TURN_RATE
    straight = float(tm.straight_time(np.array([math.hypot(xg - x, yg - y)]), np.array([v]),
                                      np.array([vg]))[0])
    return turn, turn + straight + tm.DRIVE_SETTLE


def test_models_predict_the_timing_model() -> None:
    """The learned pick/drop models against the formula they were learned from (noise 0.05 s)."""
    from subgoal.core.tables import ModelTable
    tm = _timing_model()
    load_user_types(SO)
    rng = np.random.default_rng(3)
    for name, fixed in (("pick", tm.PICK_FIXED), ("drop", tm.DROP_FIXED)):
        model = ModelTable.load(EXAMPLE / "models" / f"warehouse-{name}.sgmt")
        P = np.column_stack([rng.uniform(-4, 4, 50), rng.uniform(-3, 3, 50),
                             rng.uniform(0.1, 1.8, 50)])
        F = action_type(name).features(P)
        want = fixed + np.abs(np.vectorize(_wrap)(P[:, 0] - P[:, 1])) / tm.TURRET_RATE \
            + 2 * P[:, 2] / tm.LIFT_SPEED
        assert np.max(np.abs(model.predict(F) - want)) < 0.15


def test_user_types_feature_map_against_numpy() -> None:
    names = load_user_types(SO)
    assert names == ("pick", "drop") and load_user_types(SO) == names   # twice: a no-op
    rng = np.random.default_rng(7)
    P = np.column_stack([rng.uniform(-20, 20, 400), rng.uniform(-math.pi, math.pi, 400),
                         rng.uniform(0, 2, 400)])
    P[:4, 0] = [P[0, 1] + math.pi, P[1, 1] - math.pi, P[2, 1], P[3, 1] + 6 * math.pi]
    for name in names:
        t = type_by_name(name)
        assert t.param_names == ("phi", "face", "height")
        assert [(p.role, p.var, p.angular) for p in t.params] == [
            ("start", "phi", True), ("setting", "", False), ("setting", "", False)]
        assert (t.params[1].min, t.params[1].max, t.params[2].min, t.params[2].max) == (
            -math.pi, math.pi, 0.0, 2.0)
        assert t.feature_names == ("misalign", "height")
        F = t.features(P)
        d = np.abs(P[:, 0] - P[:, 1]) % (2 * math.pi)
        ref = np.minimum(d, 2 * math.pi - d)            # the unsigned angle between the two
        np.testing.assert_allclose(F[:, 0], ref, atol=1e-12)
        assert F[2, 0] == 0.0 and F[0, 0] == pytest.approx(math.pi)
        np.testing.assert_array_equal(F[:, 1], P[:, 2])
        assert F[:, 0].min() >= 0.0 and F[:, 0].max() <= math.pi


def test_cli_never_shows_a_traceback(tmp_path: Path) -> None:
    p = subprocess.run([sys.executable, "-m", "subgoal.cli", "plan", "--domain",
                        str(EXAMPLE / "domain.pddl"), "--problem", str(tmp_path / "none.pddl"),
                        "--bindings", str(EXAMPLE / "bindings.toml")],
                       cwd=REPO, capture_output=True, text=True, timeout=120)
    assert p.returncode == 1 and p.stderr == f"subgoal plan: error: {tmp_path}/none.pddl: " \
                                             f"no such file\n"


@pytest.mark.parametrize("cc", ["gcc", "clang"])
def test_user_types_build_warning_free(cc: str, tmp_path: Path) -> None:
    """warehouse_types.c under the library's warning contract, with both compilers."""
    import shutil
    if shutil.which(cc) is None:
        pytest.skip(f"{cc} is not installed")
    p = subprocess.run([cc, "-std=c99", "-Wall", "-Wextra", "-Wpedantic", "-Werror", "-fPIC",
                        "-shared", f"-I{REPO / 'libsubgoal' / 'include'}",
                        str(EXAMPLE / "warehouse_types.c"), "-o", str(tmp_path / "t.so"),
                        f"-L{build_dir() / 'lib'}", "-lsubgoal", "-lm"],
                       capture_output=True, text=True, timeout=120)
    assert p.returncode == 0 and p.stderr == "", p.stderr

"""The `subgoal` CLI as a user meets it (issue 16): --version, one-line errors with exit status 1
for every OS error (a folder as input, a path under a regular file, no permission), output
folders checked before the work, values outside their ranges named with the range, a closed
stdout pipe ending quietly with 141, `replay --strict` failing a truncated log at its offset,
one scenario naming. Help time is measured in tests/bench/bench_cli.py, not asserted here."""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
from importlib.metadata import version
from pathlib import Path

import pytest

from subgoal.cli import EXIT_BROKEN_PIPE, main
from subgoal.core.catalogue import action_type
from subgoal.paths import models_dir
from subgoal.sim.episodes import SCENARIOS

ROOT = Path(__file__).resolve().parents[2]
MODEL = models_dir() / "soccer-goto_pose.sgmt"


def run_cli(*args: str, stdout: int | None = subprocess.PIPE) -> subprocess.CompletedProcess:
    """The CLI as its own process (what the console script `subgoal` runs)."""
    return subprocess.run([sys.executable, "-m", "subgoal.cli", *args], stdout=stdout,
                          stderr=subprocess.PIPE, text=True, timeout=120,
                          env={**os.environ, "PYTHONPATH": str(ROOT / "harness")})


def one_line_error(capsys: pytest.CaptureFixture[str], argv: list[str]) -> str:
    """Run argv, expect exit 1 and exactly one line on stderr; return it without the newline."""
    assert main(argv) == 1
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.endswith("\n"), err
    return err[:-1]


def test_version_is_the_package_metadata() -> None:
    r = run_cli("--version")
    assert r.returncode == 0 and r.stdout == f"subgoal {version('subgoal')}\n" and r.stderr == ""


def test_help_lists_every_command_and_exits_0() -> None:
    r = run_cli("--help")
    assert r.returncode == 0
    for command in ("inspect", "actions", "cost", "babble", "fit-tree", "predict", "run",
                    "lcm-run", "replay", "reproduce", "sim", "refine", "plan"):
        assert f"    {command}" in r.stdout, command
    assert run_cli().returncode == 2  # no command: the help, status 2


def test_a_folder_as_input_is_one_line(tmp_path: Path, capsys) -> None:
    d = str(tmp_path)
    assert one_line_error(capsys, ["inspect", d]) == f"subgoal inspect: error: {d}: Is a directory"
    assert one_line_error(capsys, ["predict", "--model", d, "--input", str(MODEL), "--out",
                                   str(tmp_path / "p.csv")]) == \
        f"subgoal predict: error: {d}: Is a directory"
    assert one_line_error(capsys, ["predict", "--model", str(MODEL), "--input", d, "--out",
                                   str(tmp_path / "p.csv")]) == \
        f"subgoal predict: error: {d}: Is a directory"
    assert one_line_error(capsys, ["fit-tree", "--train", d, "--target", "y", "--out",
                                   str(tmp_path / "m.sgmt")]) == \
        f"subgoal fit-tree: error: {d}: Is a directory"
    assert one_line_error(capsys, ["replay", d]) == f"subgoal replay: error: {d}: Is a directory"
    assert list(tmp_path.iterdir()) == []


def test_a_path_under_a_regular_file_is_one_line(tmp_path: Path, capsys) -> None:
    """ENOTDIR: works as root too (chmod does not stop root; a file is never a folder)."""
    f = tmp_path / "file"
    f.write_text("x\n")
    bad = f"{f}/x"
    assert one_line_error(capsys, ["fit-tree", "--train", bad, "--target", "y", "--out",
                                   str(tmp_path / "m.sgmt")]) == \
        f"subgoal fit-tree: error: {bad}: Not a directory"
    assert one_line_error(capsys, ["predict", "--model", bad, "--input", bad, "--out",
                                   str(tmp_path / "p.csv")]) == \
        f"subgoal predict: error: {bad}: Not a directory"
    assert one_line_error(capsys, ["babble", "--world", "arm2", "--action", "reach",
                                   "--episodes", "2", "--out", f"{f}/b.csv"]) == \
        f"subgoal babble: error: --out {f}/b.csv: {f} is not a folder"


@pytest.mark.skipif(os.geteuid() == 0, reason="root reads files whatever their mode; the "
                    "path-under-a-file test covers the OS error path as root")
def test_no_permission_is_one_line(tmp_path: Path, capsys) -> None:
    f = tmp_path / "locked.csv"
    f.write_text("a,y\n1,2\n")
    f.chmod(0)
    for argv in (["fit-tree", "--train", str(f), "--target", "y", "--out",
                  str(tmp_path / "m.sgmt")],
                 ["predict", "--model", str(MODEL), "--input", str(f), "--out",
                  str(tmp_path / "p.csv")]):
        assert one_line_error(capsys, argv) == \
            f"subgoal {argv[0]}: error: {f}: Permission denied"
    locked = tmp_path / "ro"
    locked.mkdir(mode=0o500)
    assert one_line_error(capsys, ["babble", "--world", "arm2", "--action", "reach",
                                   "--episodes", "2", "--out", str(locked / "b.csv")]) == \
        f"subgoal babble: error: --out {locked / 'b.csv'}: the folder {locked} is not writable"


def test_output_folders_are_checked_before_the_work(tmp_path: Path, capsys) -> None:
    """The output's folder is checked first: with a training file that does not even exist the
    error is still the output's, and it names the path given, not a temporary."""
    out = tmp_path / "no" / "m.sgmt"
    assert one_line_error(capsys, ["fit-tree", "--train", str(tmp_path / "missing.csv"),
                                   "--target", "y", "--out", str(out)]) == \
        f"subgoal fit-tree: error: --out {out}: the folder {out.parent} does not exist"
    p = tmp_path / "no" / "p.csv"
    assert one_line_error(capsys, ["predict", "--model", str(MODEL), "--input", str(MODEL),
                                   "--out", str(p)]) == \
        f"subgoal predict: error: --out {p}: the folder {p.parent} does not exist"
    assert one_line_error(capsys, ["export-c", str(MODEL), "--out", str(tmp_path)]) == \
        f"subgoal export-c: error: --out {tmp_path}: is a directory (expected a file name)"
    assert one_line_error(capsys, ["run", "--scenario", "soccer", "--plot", str(p)]) == \
        f"subgoal run: error: --plot {p}: the folder {p.parent} does not exist"
    assert list(tmp_path.iterdir()) == []


def test_broken_pipe_is_quiet_with_141() -> None:
    """`subgoal actions | head -1` with the reader gone before the first write: a pipe whose
    read end is closed before the process starts, so every write fails (no race)."""
    read, write = os.pipe()
    os.close(read)
    try:
        r = run_cli("actions", stdout=write)
    finally:
        os.close(write)
    assert r.returncode == EXIT_BROKEN_PIPE == 141 and r.stderr == ""
    ok = run_cli("actions")  # the same command with a reader: all of it, status 0
    assert ok.returncode == 0 and ok.stdout.startswith("goto_pose\n")


def test_broken_pipe_through_head() -> None:
    """The shell form: head exits after one line while the CLI still writes (the listing is
    longer than one pipe buffer is not needed: head closes early, the CLI then gets EPIPE or
    has finished; either way no traceback reaches the user)."""
    sh = subprocess.run(["bash", "-c", f"set -o pipefail; '{sys.executable}' -m subgoal.cli "
                         "actions | head -1"], capture_output=True, text=True, timeout=120,
                        env={**os.environ, "PYTHONPATH": str(ROOT / "harness")})
    assert sh.stdout == "goto_pose\n" and "Traceback" not in sh.stderr and sh.stderr == ""
    assert sh.returncode in (0, EXIT_BROKEN_PIPE)


def chain_file(tmp_path: Path) -> Path:
    """The chain of docs/chain-format.md (free: heading 13 in [-pi, pi], speed 14 in
    [0, 0.3])."""
    spec = {"params": {"1": {"value": 0.0}, "2": {"value": 1.0}, "3": {"value": 0.0},
                       "4": {"value": 0.0}, "11": {"value": 3.0}, "12": {"value": 1.0},
                       "13": {"range": [-math.pi, math.pi], "angular": True},
                       "14": {"range": [0.0, 0.3]}, "21": {"value": 1.0},
                       "22": {"value": 3.0}, "23": {"value": 2.6}, "24": {"value": 0.0}},
            "actions": [{"type": "goto_pose", "ids": [1, 2, 3, 4, 11, 12, 13, 14],
                         "model": str(models_dir() / "soccer-goto_pose.sgmt"),
                         "label": "approachBall"},
                        {"type": "dribble_ball", "ids": [11, 12, 13, 14, 21, 22, 23, 24],
                         "model": str(models_dir() / "soccer-dribble_ball.sgmt"),
                         "label": "dribbleBall"}]}
    path = tmp_path / "chain.json"
    path.write_text(json.dumps(spec))
    return path


def test_cost_x_count_and_ranges(tmp_path: Path, capsys) -> None:
    c = str(chain_file(tmp_path))
    expect = "2 value(s), for the free ids 13 (approachBall.phig), 14 (approachBall.vg)"
    assert one_line_error(capsys, ["cost", c, "--x", "0.5"]) == \
        f"subgoal cost: error: --x '0.5': 1 value(s), expected {expect}"
    assert one_line_error(capsys, ["cost", c, "--x", "0.5,0.1,2"]) == \
        f"subgoal cost: error: --x '0.5,0.1,2': 3 value(s), expected {expect}"
    assert one_line_error(capsys, ["cost", c, "--x", "0.5,5"]) == \
        "subgoal cost: error: --x: value 2 (5) of id 14 (approachBall.vg) is outside its free " \
        "range [0, 0.3]"
    assert one_line_error(capsys, ["cost", c, "--x", "0.5,nan"]).endswith(
        "is outside its free range [0, 0.3]")
    assert one_line_error(capsys, ["cost", c, "--x", "a,0.1"]) == \
        "subgoal cost: error: --x: value 1 'a' (id 13 (approachBall.phig)) is not a number"
    # the range's ends are inside
    assert main(["cost", c, f"--x={-math.pi!r},0.3"]) == 0
    assert main(["cost", c, "--x=-1,0"]) == 0
    assert "total " in capsys.readouterr().out


def test_chain_values_outside_the_catalogue_domain(tmp_path: Path, capsys) -> None:
    """A chain file whose free range reaches beyond a parameter's domain in the catalogue
    (ParamInfo.max of goto_pose's vg, read here as the code does) is refused by cost and refine
    with libsubgoal's code and the domain (sg_chain_validate); one inside passes."""
    vg = action_type("goto_pose").params[action_type("goto_pose").param_index("vg")]
    assert math.isfinite(vg.max), "the catalogue has a physical limit on vg"
    path = chain_file(tmp_path)
    spec = json.loads(path.read_text())
    spec["params"]["14"] = {"range": [0.0, 2 * vg.max]}
    path.write_text(json.dumps(spec))
    for command in ("cost", "refine"):
        line = one_line_error(capsys, [command, str(path)])
        assert line.startswith(f"subgoal {command}: error: chain: action 1 (approachBall) "
                               f"parameter vg: free id 14 in [0, {2 * vg.max:g}], domain "
                               f"[{vg.min:g}, {vg.max:g}] m/s: SG_E_RANGE_DOMAIN: "), line


def test_refine_option_ranges(tmp_path: Path, capsys) -> None:
    c = str(chain_file(tmp_path))
    assert one_line_error(capsys, ["refine", c, "--first-action", "2"]) == \
        "subgoal refine: error: --first-action 2: the chain has actions 0..1"
    assert one_line_error(capsys, ["refine", c, "--budget", "0"]) == \
        "subgoal refine: error: --budget 0: must be >= 1 cost evaluation"
    assert one_line_error(capsys, ["refine", c, "--accept-fraction", "-0.1"]) == \
        "subgoal refine: error: --accept-fraction -0.1: must be a number >= 0"


def test_refine_mode_choices_are_the_library_s(tmp_path: Path, capsys) -> None:
    from subgoal.core.refine import MODES

    with pytest.raises(SystemExit) as exc:
        main(["refine", str(chain_file(tmp_path)), "--mode", "nosuch"])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert f"invalid choice: 'nosuch' (choose from {', '.join(map(repr, MODES))})" in err


def test_sim_params_count_and_domain(capsys) -> None:
    t = action_type("goto_pose")
    vg = t.params[t.param_index("vg")]
    assert one_line_error(capsys, ["sim", "--world", "soccer", "--action", "goto_pose",
                                   "--params", "0,0,0"]) == \
        f"subgoal sim: error: --params: 3 value(s), goto_pose takes {t.n_params}: " \
        f"{','.join(t.param_names)}"
    assert one_line_error(capsys, ["sim", "--world", "soccer", "--action", "goto_pose",
                                   "--params", "0,0,0,0,3,1,0,-1"]) == \
        f"subgoal sim: error: --params: vg = -1 is outside its domain [{vg.min:g}, " \
        f"{'inf' if vg.max >= 1e299 else f'{vg.max:g}'}] (m/s; subgoal actions)"
    assert one_line_error(capsys, ["sim", "--world", "soccer", "--action", "goto_pose",
                                   "--params", "0,0,0,0,3,1,0,0", "--option", "dtt=1"]).startswith(
        "subgoal sim: error: --option 'dtt=1': unknown option 'dtt' (one of dt, ")


def test_replay_strict_fails_a_truncated_log(tmp_path: Path, capsys) -> None:
    """An LCM log whose last record lost its final bytes: the report says so; --strict fails
    naming the byte offset where that record starts. LCM's record: a 28-byte header (sync word,
    event number, time stamp, channel and data lengths), then the channel and the data."""
    import lcm

    path = tmp_path / "t.lcmlog"
    log = lcm.EventLog(str(path), "w", overwrite=True)
    for k in range(3):
        log.write_event(1000 + k, "OTHER", b"0123456789")
    log.close()
    record = 28 + len("OTHER") + 10
    assert path.stat().st_size == 3 * record
    assert main(["replay", "--strict", str(path)]) == 0
    capsys.readouterr()
    path.write_bytes(path.read_bytes()[:-4])
    assert main(["replay", str(path)]) == 0
    assert (f"warning: {path}: truncated: an incomplete final record at byte offset "
            f"{2 * record} ({record - 4} of {3 * record - 4} bytes)") in capsys.readouterr().out
    assert main(["replay", "--strict", str(path)]) == 1
    err = capsys.readouterr().err
    assert err == (f"subgoal replay: error: {path}: truncated: an incomplete final record at "
                   f"byte offset {2 * record} (--strict)\n")


def test_one_scenario_naming(capsys) -> None:
    """run and lcm-run take the names of subgoal.sim.episodes.SCENARIOS (no --world)."""
    for command in ("run", "lcm-run"):
        with pytest.raises(SystemExit) as exc:
            main([command, "--scenario", "kitchen3"])
        assert exc.value.code == 2
        err = capsys.readouterr().err
        assert f"invalid choice: 'kitchen3' (choose from {', '.join(map(repr, SCENARIOS))})" \
            in err
        with pytest.raises(SystemExit):
            main([command, "--world", "kitchen", "--scenario", "kitchen1"])
        assert "unrecognized arguments: --world kitchen" in capsys.readouterr().err


def test_reports_rows_are_named_as_the_scenarios(capsys) -> None:
    from subgoal.reports.episodes import GROUPS

    assert one_line_error(capsys, ["reproduce", "table2", "--scenarios", "soccer,arm_F"]) == \
        "subgoal reproduce table2: error: --scenarios: arm_F is part of the manipulation row " \
        f"(all of {', '.join(GROUPS['manipulation'])}): name manipulation"
    assert one_line_error(capsys, ["reproduce", "oracle", "--scenarios", "kitchen"]) == \
        "subgoal reproduce oracle: error: --scenarios: unknown row 'kitchen': expected " \
        f"{', '.join(GROUPS)}"


def test_an_internal_error_is_still_one_line(monkeypatch, capsys) -> None:
    """A bug (here: an action listing that raises TypeError) is one line saying so and how to
    see the traceback; SUBGOAL_TRACEBACK=1 re-raises it."""
    import subgoal.core.catalogue as catalogue

    def broken() -> dict:
        raise TypeError("boom")

    monkeypatch.setattr(catalogue, "builtin_types", broken)
    assert one_line_error(capsys, ["actions"]) == \
        "subgoal actions: error: internal error TypeError: boom (please report it; " \
        "SUBGOAL_TRACEBACK=1 shows where)"
    monkeypatch.setenv("SUBGOAL_TRACEBACK", "1")
    with pytest.raises(TypeError, match="boom"):
        main(["actions"])


@pytest.mark.parametrize("argv,line", [
    (["demo", "--episodes", "0"], "subgoal demo: error: --episodes 0: must be >= 1"),
    (["reproduce", "table2", "--per-letter", "0"],
     "subgoal reproduce table2: error: --per-letter 0: must be >= 1"),
    (["reproduce", "fig3", "--episode", "-1"],
     "subgoal reproduce fig3: error: --episode -1: must be >= 0"),
    (["babble", "--world", "arm2", "--action", "reach", "--episodes", "0", "--out", "x.csv"],
     "subgoal babble: error: --episodes 0: must be >= 1"),
    (["run", "--scenario", "soccer", "--episode", "-1"],
     "subgoal run: error: --episode -1: must be >= 0"),
])
def test_counts_below_their_minimum(argv: list[str], line: str, capsys) -> None:
    assert one_line_error(capsys, argv) == line

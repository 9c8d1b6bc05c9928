#!/usr/bin/env python3
"""Mutation testing of the C code: libsubgoal, sg_controller and the simulator (issue 18, C half).

There is no packaged mutation tool for C here, so the mutants are a small, pinned, reviewed set in
tests/mutation/c_mutants.json: each names its file, an anchor text that occurs exactly once there,
the replacement, the operator and the part, and (for a survivor no test can kill) why it is
equivalent. tests/mutation/README.md describes the format and the kill tests.

    make mutate-c                                      # every mutant, 2 workers (also `make mutate`)
    python tests/mutation/run_c_mutants.py --part controller
    python tests/mutation/run_c_mutants.py --only chain-03 link-07
    python tests/mutation/run_c_mutants.py --check     # anchors still unique? nothing run
    python tests/mutation/run_c_mutants.py --survivors # only the last full run's survivors

How it works:
  1. The repository's files (git ls-files: tracked and untracked-not-ignored, as they are in the
     working tree, edits included) are copied into build/mutate/c/tree-<k>, one copy per worker;
     .venv is linked. The working tree is never written.
  2. Each copy is built once (`make build` and the C test programs), with the project's flags
     (-std=c99 -Wall -Wextra -Wpedantic -Werror).
  3. A baseline run of every kill set on the unmutated copy: the C tests must pass; pytest tests
     that fail there are deselected for the mutants (and named in the report).
  4. Each mutant is applied to a worker's copy, rebuilt incrementally (a build that fails, e.g. on
     a warning, makes the mutant "invalid"), its part's kill tests run (C programs first, then the
     part's pytest files through mk/run-pytest.sh, inside the private network namespace, against
     the copy's build: SUBGOAL_BUILD and PYTHONPATH point into the copy), each phase under a
     timeout (a hang counts as killed), and the file is restored.
  5. build/reports/mutation.{md,json}: killed / valid per part and per operator, every survivor
     with its line and diff and, where the mutant file explains it, why it is equivalent;
     build/reports/mutation-c-summary.json the numbers `make bench` picks up (a full run only).
  6. --survivors re-runs only the survivors of the last full run (build/reports/mutation.json)
     after tests were added, and writes the full report again: the other mutants keep their
     results (added tests cannot revive a killed mutant; a changed source would need a full
     run, so a changed mutated file is refused), the meta says when and at which commit the
     survivors ran.
"""

from __future__ import annotations

import argparse
import collections
import datetime
import difflib
import json
import os
import queue
import re
import shutil
import signal
import subprocess
import sys
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

TOP = Path(__file__).resolve().parents[2]
MUTANTS_FILE = Path(__file__).resolve().parent / "c_mutants.json"
FORMAT_VERSION = 1
PARTS = ("libsubgoal", "controller", "simulator")
EXCLUSIVE = threading.Lock()


# --- the mutant file -----------------------------------------------------------------------------

@dataclass
class Mutant:
    id: str
    part: str
    file: str
    operator: str
    anchor: str
    replace: str
    why: str
    kill: str
    equivalent: str | None = None
    line: int = 0
    # results
    status: str = "pending"  # killed, survived, invalid, stale
    killed_by: str = ""      # "c", "pytest", "timeout (c)", ...
    failing: list[str] = field(default_factory=list)
    seconds: float = 0.0
    detail: str = ""


def load(path: Path) -> tuple[dict[str, Any], list[Mutant]]:
    doc = json.loads(path.read_text())
    if doc.get("format_version") != FORMAT_VERSION:
        raise SystemExit(f"{path}: format_version {doc.get('format_version')} is not "
                         f"{FORMAT_VERSION}")
    kill = doc["kill"]
    by_prefix = doc["kill_by_prefix"]
    mutants, seen = [], set()
    for row in doc["mutants"]:
        if row["id"] in seen:
            raise SystemExit(f"{path}: mutant id {row['id']} twice")
        seen.add(row["id"])
        if row["part"] not in PARTS:
            raise SystemExit(f"{path}: {row['id']}: unknown part {row['part']}")
        k = row.get("kill") or next((v for p, v in by_prefix if row["file"].startswith(p)), None)
        if k not in kill:
            raise SystemExit(f"{path}: {row['id']}: no kill set for {row['file']}")
        mutants.append(Mutant(row["id"], row["part"], row["file"], row["operator"], row["anchor"],
                              row["replace"], row.get("why", ""), k, row.get("equivalent")))
    return doc, mutants


def locate(m: Mutant, root: Path) -> str | None:
    """Sets m.line from the source in root; returns why the mutant cannot be applied, or None."""
    try:
        text = (root / m.file).read_text()
    except OSError as e:
        return f"cannot read {m.file}: {e}"
    n = text.count(m.anchor)
    if n != 1:
        return f"anchor occurs {n} times in {m.file}"
    m.line = text[:text.index(m.anchor)].count("\n") + 1
    return None


def diff_of(m: Mutant, text: str) -> str:
    new = text.replace(m.anchor, m.replace, 1)
    lines = difflib.unified_diff(text.splitlines(), new.splitlines(), f"a/{m.file}", f"b/{m.file}",
                                 n=1, lineterm="")
    return "\n".join(list(lines)[2:])  # without the file header lines


# --- processes -------------------------------------------------------------------------------------

def run(cmd: list[str], cwd: Path, timeout: float, env: dict[str, str] | None = None
        ) -> tuple[int | None, str, float]:
    """Runs cmd in its own process group; returns (exit code or None on timeout, output, s)."""
    t0 = time.monotonic()
    p = subprocess.Popen(cmd, cwd=cwd, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                         text=True, errors="replace", start_new_session=True)
    try:
        out, _ = p.communicate(timeout=timeout)
        return p.returncode, out, time.monotonic() - t0
    except subprocess.TimeoutExpired:
        try:
            os.killpg(p.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        out, _ = p.communicate()
        return None, out, time.monotonic() - t0


def tail(text: str, n: int = 12) -> str:
    return "\n".join(text.strip().splitlines()[-n:])


# --- the copies ------------------------------------------------------------------------------------

def source_files() -> list[str]:
    out = subprocess.run(["git", "ls-files", "-z", "--cached", "--others", "--exclude-standard"],
                         cwd=TOP, check=True, capture_output=True).stdout.decode()
    return sorted({f for f in out.split("\0") if f and (TOP / f).is_file()})


def make_copy(dest: Path, files: list[str]) -> None:
    if dest.exists():
        shutil.rmtree(dest)
    for f in files:
        (dest / f).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(TOP / f, dest / f)
    # the copy's make finds the project's venv where the Makefile looks for it
    if (TOP / ".venv").exists():
        os.symlink(TOP / ".venv", dest / ".venv")


class Tree:
    """One worker's copy of the repository."""

    def __init__(self, path: Path, kill: dict[str, Any], python: str, timeouts: dict[str, float]):
        self.path = path
        self.kill = kill
        self.python = python
        self.timeouts = timeouts
        self.deselect: dict[str, list[str]] = {}

    def env(self) -> dict[str, str]:
        env = dict(os.environ)
        env["SUBGOAL_BUILD"] = str(self.path / "build")
        env["PYTHONPATH"] = str(self.path / "harness")
        env.pop("MAKEFLAGS", None)
        env.pop("MFLAGS", None)
        env.pop("MAKELEVEL", None)
        return env

    def make(self, targets: list[str], timeout: float) -> tuple[int | None, str, float]:
        return run(["make", "--no-print-directory", "-s", *targets], self.path, timeout, self.env())

    def pytest(self, kset: str, extra: list[str], timeout: float
               ) -> tuple[int | None, str, float]:
        expr = self.kill[kset]["pytest"]
        args = ["bash", "mk/run-pytest.sh", self.python, "-k", expr, "-p", "no:cacheprovider",
                f"--basetemp={self.path / 'build' / 'mutate-pytest'}", *extra]
        for nodeid in self.kill[kset].get("deselect", []) + self.deselect.get(kset, []):
            args += ["--deselect", nodeid]
        if not self.kill[kset].get("exclusive"):
            return run(args, self.path, timeout, self.env())
        with EXCLUSIVE:  # one LCM session at a time: a loaded machine drops datagrams
            return run(args, self.path, timeout, self.env())


def failing_tests(out: str) -> list[str]:
    return sorted(set(re.findall(r"^(?:FAILED|ERROR) (\S+)", out, re.M)))


def failing_programs(out: str) -> list[str]:
    progs, current = [], None
    for line in out.splitlines():
        if line.startswith("== "):
            current = line[3:].strip()
        elif re.search(r": \d+ passed, [1-9]\d* failed", line) or "CHECK failed" in line:
            if current and current not in progs:
                progs.append(current)
    return progs or ([current] if current else [])


# --- one mutant ------------------------------------------------------------------------------------

def try_mutant(tree: Tree, m: Mutant) -> None:
    src = tree.path / m.file
    original = src.read_text()
    if original.count(m.anchor) != 1:
        m.status, m.detail = "stale", "anchor not unique in the copy"
        return
    ks = tree.kill[m.kill]
    t0 = time.monotonic()
    src.write_text(original.replace(m.anchor, m.replace, 1))
    try:
        code, out, _ = tree.make(ks["build"], tree.timeouts["build"])
        if code != 0:
            m.status, m.killed_by = "invalid", "build"
            m.detail = tail("\n".join(l for l in out.splitlines() if "error" in l or "Error" in l)
                            or out, 6)
            return
        if ks.get("run"):
            code, out, _ = tree.make(ks["run"], tree.timeouts["c"])
            if code is None:
                m.status, m.killed_by = "killed", "timeout (C tests)"
                return
            if code != 0:
                m.status, m.killed_by = "killed", "C tests"
                m.failing = failing_programs(out)
                return
        if ks.get("pytest"):
            code, out, _ = tree.pytest(m.kill, ["-x", "-q"], tree.timeouts["pytest"])
            if code is None:
                m.status, m.killed_by = "killed", "timeout (pytest)"
                return
            if code != 0:
                m.failing = failing_tests(out)
                if m.failing:  # a kill must repeat: the failing tests once more, alone
                    code2, out2, _ = tree.pytest(m.kill, ["-q", *m.failing], tree.timeouts["pytest"])
                    if code2 == 0:
                        m.status, m.detail = "survived", (
                            f"flaky: {', '.join(m.failing)} failed once, then passed alone")
                        m.failing = []
                        return
                m.status, m.killed_by = "killed", "pytest"
                if not m.failing:
                    m.detail = tail(out, 6)
                return
        m.status = "survived"
    finally:
        src.write_text(original)
        m.seconds = time.monotonic() - t0


# --- setup and baseline ------------------------------------------------------------------------

def build_tree(tree: Tree, kill: dict[str, Any]) -> None:
    targets = ["build"]
    for ks in kill.values():
        targets += [t for t in ks["build"] if t not in targets]
    code, out, secs = tree.make(["-j1", *targets], tree.timeouts["initial"])
    if code != 0:
        raise SystemExit(f"run_c_mutants: building the copy {tree.path} failed:\n{tail(out, 30)}")
    print(f"  built {tree.path.relative_to(TOP)} in {secs:.0f} s", flush=True)


def baseline(trees: list[Tree], kill: dict[str, Any], wanted: set[str]) -> dict[str, Any]:
    """Runs every wanted kill set on the unmutated copies (spread over the trees)."""
    info: dict[str, Any] = {}
    jobs: "queue.Queue[str]" = queue.Queue()
    for k in sorted(wanted):
        jobs.put(k)
    lock = threading.Lock()
    errors: list[str] = []

    def work(tree: Tree) -> None:
        while True:
            try:
                k = jobs.get_nowait()
            except queue.Empty:
                return
            ks, rec = kill[k], {"c_s": 0.0, "pytest_s": 0.0, "deselected": []}
            if ks.get("run"):
                code, out, secs = tree.make(ks["run"], tree.timeouts["c"])
                rec["c_s"] = round(secs, 2)
                if code != 0:
                    with lock:
                        errors.append(f"kill set {k}: the C tests fail on the unmutated copy:\n"
                                      f"{tail(out, 20)}")
            if ks.get("pytest"):
                code, out, secs = tree.pytest(k, ["-q", "-ra"], tree.timeouts["pytest"])
                rec["pytest_s"] = round(secs, 2)
                rec["deselected"] = failing_tests(out)
                if code not in (0, 1) or (code == 1 and not rec["deselected"]):
                    with lock:
                        errors.append(f"kill set {k}: pytest exit {code} on the unmutated copy:\n"
                                      f"{tail(out, 20)}")
            with lock:
                info[k] = rec

    threads = [threading.Thread(target=work, args=(t,)) for t in trees]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    if errors:
        raise SystemExit("run_c_mutants: baseline failed\n" + "\n".join(errors))
    for tree in trees:
        tree.deselect = {k: v["deselected"] for k, v in info.items()}
    return info


# --- the report ------------------------------------------------------------------------------------

def rate(a: int, b: int) -> float | None:
    return round(a / b, 4) if b else None


def tally(ms: list[Mutant]) -> dict[str, Any]:
    c = collections.Counter(m.status for m in ms)
    valid = c["killed"] + c["survived"]
    eq = sum(1 for m in ms if m.status == "survived" and m.equivalent)
    return {"mutants": len(ms), "valid": valid, "invalid": c["invalid"], "stale": c["stale"],
            "killed": c["killed"], "survived": c["survived"], "equivalent": eq,
            "kill_rate": rate(c["killed"], valid),
            "kill_rate_without_equivalent": rate(c["killed"], valid - eq)}


def pct(x: float | None) -> str:
    return "-" if x is None else f"{100 * x:.1f} %"


def write_reports(doc: dict[str, Any], ms: list[Mutant], meta: dict[str, Any], out_dir: Path,
                  full: bool) -> dict[str, Any]:
    parts = {p: tally([m for m in ms if m.part == p]) for p in PARTS}
    ops = {o: tally([m for m in ms if m.operator == o]) for o in sorted({m.operator for m in ms})}
    total = tally(ms)
    rows = []
    for m in ms:
        text = (TOP / m.file).read_text() if (TOP / m.file).exists() else ""
        rows.append({"id": m.id, "part": m.part, "file": m.file, "line": m.line,
                     "operator": m.operator, "why": m.why, "status": m.status,
                     "killed_by": m.killed_by, "failing": m.failing, "seconds": round(m.seconds, 1),
                     "equivalent": m.equivalent, "detail": m.detail,
                     "diff": diff_of(m, text) if m.anchor in text else ""})
    report = {"meta": meta, "total": total, "parts": parts, "operators": ops, "mutants": rows}
    out_dir.mkdir(parents=True, exist_ok=True)
    (out_dir / "mutation.json").write_text(json.dumps(report, indent=1) + "\n")

    L = [f"# Mutation testing of the C code ({'full run' if full else 'partial run'})", "",
         f"{meta['date']}, commit {meta['commit']}{' + working-tree changes' if meta['dirty'] else ''}"
         f", {meta['jobs']} workers, wall time {meta['wall_s'] / 60:.1f} min "
         f"(setup and baseline {meta['setup_s'] / 60:.1f} min). Mutants: "
         f"tests/mutation/c_mutants.json; how: tests/mutation/README.md.", "",
         *[f"Survivors run again with the tests of {r['date']}, commit {r['commit']}"
           f"{' + working-tree changes' if r['dirty'] else ''}: {r['killed']} of {r['mutants']} "
           f"killed ({r['wall_s'] / 60:.1f} min).\n" for r in meta.get("survivors_rerun", [])],
         "| part | mutants | valid | killed | survived | of which equivalent | kill rate | "
         "without equivalent |", "|---|---|---|---|---|---|---|---|"]
    for name, t in [*parts.items(), ("all", total)]:
        L.append(f"| {name} | {t['mutants']} | {t['valid']} | {t['killed']} | {t['survived']} | "
                 f"{t['equivalent']} | {pct(t['kill_rate'])} | "
                 f"{pct(t['kill_rate_without_equivalent'])} |")
    L += ["", "Kill rate = killed / valid (valid: the mutant builds with the warning contract); "
          "the last column leaves out survivors explained as equivalent.", "",
          "| operator | valid | killed | kill rate |", "|---|---|---|---|"]
    for o, t in ops.items():
        L.append(f"| {o} | {t['valid']} | {t['killed']} | {pct(t['kill_rate'])} |")
    L += ["", "## Kill tests per part", ""]
    for k, ks in doc["kill"].items():
        b = meta["baseline"].get(k)
        L.append(f"- **{k}**: {ks['about']}" + (
            f" Baseline: C {b['c_s']} s, pytest {b['pytest_s']} s." if b else ""))
        if b and b["deselected"]:
            L.append(f"  Failing on the unmutated copy, so deselected: {', '.join(b['deselected'])}")
    for title, pick in (("Survivors explained as equivalent", lambda m: m.equivalent),
                        ("Survivors", lambda m: not m.equivalent)):
        sv = [r for r, m in zip(rows, ms) if m.status == "survived" and pick(m)]
        L += ["", f"## {title} ({len(sv)})", ""]
        for r in sv:
            L += [f"### {r['id']}: {r['file']}:{r['line']} ({r['operator']})", "", r["why"] + ".", ""]
            if r["equivalent"]:
                L += [f"Equivalent: {r['equivalent']}", ""]
            L += ["```diff", r["diff"], "```", ""]
    odd = [r for r in rows if r["status"] in ("invalid", "stale")]
    if odd:
        L += ["", f"## Invalid and stale ({len(odd)})", ""]
        for r in odd:
            L.append(f"- {r['id']} ({r['file']}:{r['line']}): {r['status']}"
                     + (f": {r['detail'].splitlines()[0]}" if r["detail"] else ""))
    L += ["", "## Every mutant", "", "| id | part | where | operator | result | by | s |",
          "|---|---|---|---|---|---|---|"]
    for r in rows:
        by = r["killed_by"] + (f": {', '.join(r['failing'][:2])}" if r["failing"] else "")
        L.append(f"| {r['id']} | {r['part']} | {r['file']}:{r['line']} | {r['operator']} | "
                 f"{r['status']} | {by} | {r['seconds']} |")
    (out_dir / "mutation.md").write_text("\n".join(L) + "\n")

    summary = {"mutation_kill_rate_c": total["kill_rate"], "mutation_mutants_c": total["valid"],
               "mutation_killed_c": total["killed"],
               "mutation_equivalent_c": total["equivalent"],
               "mutation_wall_s_c": round(meta["wall_s"], 1)}
    for p, t in parts.items():
        summary[f"mutation_kill_rate_{p}"] = t["kill_rate"]
    summary["_meta"] = {"date": meta["date"], "commit": meta["commit"], "dirty": meta["dirty"]}
    if full:
        (out_dir / "mutation-c-summary.json").write_text(json.dumps(summary, indent=1) + "\n")
    return report


def git_state() -> tuple[str, bool]:
    commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=TOP, capture_output=True,
                            text=True).stdout.strip()
    dirty = bool(subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=TOP,
                                capture_output=True, text=True).stdout.strip())
    return commit, dirty


def load_previous(reports: Path) -> dict[str, Any]:
    """The last full run's report (the one mutation-c-summary.json was written with)."""
    path, summary = reports / "mutation.json", reports / "mutation-c-summary.json"
    if not path.exists() or not summary.exists():
        raise SystemExit(f"--survivors: no full run to continue ({path}, {summary})")
    doc = json.loads(path.read_text())
    if json.loads(summary.read_text()).get("_meta", {}).get("date") != doc["meta"]["date"]:
        raise SystemExit(f"--survivors: {path} is a partial run; run the full set first")
    return doc


def restore_previous(previous: dict[str, Any], mutants: list[Mutant]) -> list[Mutant]:
    """Gives every mutant its earlier result; returns the survivors, to be run again. A mutated
    file that changed since (its diff differs) would make the old results stale: refused."""
    rows = {r["id"]: r for r in previous["mutants"]}
    again = []
    for m in mutants:
        r = rows.get(m.id)
        if r is None or m.status == "stale":
            raise SystemExit(f"--survivors: {m.id} is new or stale since the full run; run it all")
        text = (TOP / m.file).read_text()
        if r["diff"] and diff_of(m, text) != r["diff"]:
            raise SystemExit(f"--survivors: {m.file} changed around {m.id} since the full run")
        m.status, m.killed_by, m.failing = r["status"], r["killed_by"], list(r["failing"])
        m.seconds, m.detail = float(r["seconds"]), r["detail"]
        if m.status == "survived":
            m.status = "pending"
            again.append(m)
    return again


# --- main --------------------------------------------------------------------------------------------

def main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--jobs", type=int, default=2, help="workers, one copy each (default 2)")
    ap.add_argument("--part", choices=PARTS, action="append", help="only this part (repeatable)")
    ap.add_argument("--only", nargs="+", metavar="ID", help="only these mutants")
    ap.add_argument("--check", action="store_true", help="check the anchors; run nothing")
    ap.add_argument("--list", action="store_true", help="list the mutants; run nothing")
    ap.add_argument("--reuse", action="store_true",
                    help="keep the copies of an earlier run (quicker; only for working on tests: "
                         "the copies then hold the sources of that run plus changed test files)")
    ap.add_argument("--survivors", action="store_true",
                    help="only the survivors of the last full run; then its report is rewritten")
    ap.add_argument("--python", default=sys.executable, help="the Python that runs pytest")
    args = ap.parse_args(argv)
    commit, dirty = git_state()     # what is copied now, not what HEAD is when the run ends
    previous = load_previous(TOP / "build" / "reports") if args.survivors else None

    doc, mutants = load(MUTANTS_FILE)
    stale = []
    for m in mutants:
        why = locate(m, TOP)
        if why:
            m.status, m.detail = "stale", why
            stale.append(f"{m.id}: {why}")
    if args.list:
        for m in mutants:
            print(f"{m.id:22} {m.part:11} {m.file}:{m.line} {m.operator:13} {m.why}")
        return 0
    if args.check:
        print(f"{len(mutants)} mutants, {len(stale)} stale" + "".join(f"\n  {s}" for s in stale))
        return 1 if stale else 0
    chosen = [m for m in mutants if m.status != "stale" and
              (not args.part or m.part in args.part) and (not args.only or m.id in args.only)]
    if args.only and len(chosen) != len(args.only):
        known = {m.id for m in mutants}
        raise SystemExit(f"unknown or stale ids: {sorted(set(args.only) - {m.id for m in chosen})}"
                         f"{'' if set(args.only) <= known else ' (unknown)'}")
    full = not args.part and not args.only
    if previous is not None:
        if args.part or args.only:
            raise SystemExit("--survivors runs every survivor of the last full run: no --part/--only")
        chosen = restore_previous(previous, mutants)
    for s in stale:
        print(f"run_c_mutants: stale, not run: {s}", file=sys.stderr)

    t_start = time.monotonic()
    timeouts = {"initial": 1800.0, "build": 600.0, "c": 120.0, "pytest": 900.0}
    base = TOP / "build" / "mutate" / "c"
    files = source_files()
    jobs = max(1, min(args.jobs, len(chosen)))
    trees = [Tree(base / f"tree-{k}", doc["kill"], args.python, timeouts) for k in range(jobs)]
    print(f"run_c_mutants: {len(chosen)} mutants, {jobs} workers; copying and building "
          f"{len(files)} files into {base.relative_to(TOP)}", flush=True)
    for t in trees:
        if args.reuse and (t.path / "build").exists():
            for f in files:
                if f.startswith("tests/") and (TOP / f).read_bytes() != (
                        (t.path / f).read_bytes() if (t.path / f).exists() else b""):
                    (t.path / f).parent.mkdir(parents=True, exist_ok=True)
                    shutil.copy2(TOP / f, t.path / f)
        else:
            make_copy(t.path, files)
    builders = [threading.Thread(target=build_tree, args=(t, doc["kill"])) for t in trees]
    for b in builders:
        b.start()
    for b in builders:
        b.join()
    if any(not (t.path / "build" / "lib" / "libsubgoal.a").exists() for t in trees):
        return 2
    wanted = {m.kill for m in chosen}
    base_info = baseline(trees, doc["kill"], wanted)
    setup_s = time.monotonic() - t_start
    print(f"run_c_mutants: baseline done after {setup_s:.0f} s: "
          + ", ".join(f"{k} {v['c_s'] + v['pytest_s']:.0f} s" for k, v in sorted(base_info.items())),
          flush=True)

    # LCM kill sets run one at a time (EXCLUSIVE): worker 0 takes those first, the others take
    # the rest first; each queue slowest kill set first, so that the workers finish together
    cost = {k: v["c_s"] + v["pytest_s"] for k, v in base_info.items()}
    order = sorted(chosen, key=lambda m: -cost.get(m.kill, 0.0))
    lanes: list["queue.Queue[Mutant]"] = [queue.Queue(), queue.Queue()]
    for m in order:
        lanes[0 if doc["kill"][m.kill].get("exclusive") else 1].put(m)
    done = [0]
    lock = threading.Lock()

    def next_mutant(k: int) -> Mutant | None:
        for lane in (lanes[0], lanes[1]) if k == 0 else (lanes[1], lanes[0]):
            try:
                return lane.get_nowait()
            except queue.Empty:
                pass
        return None

    def worker(k: int, tree: Tree) -> None:
        while True:
            m = next_mutant(k)
            if m is None:
                return
            try:
                try_mutant(tree, m)
            except Exception as e:  # a broken runner must not pass a mutant
                m.status, m.detail = "invalid", f"runner error: {e!r}"
            with lock:
                done[0] += 1
                mark = {"killed": "killed", "survived": "SURVIVED", "invalid": "invalid"}.get(
                    m.status, m.status)
                print(f"  [{done[0]:3}/{len(chosen)}] {m.id:22} {mark:8} "
                      f"{m.killed_by:18} {m.seconds:5.1f} s", flush=True)

    threads = [threading.Thread(target=worker, args=(k, t)) for k, t in enumerate(trees)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()

    meta = {"date": datetime.datetime.now().isoformat(timespec="seconds"), "commit": commit,
            "dirty": dirty, "jobs": jobs, "wall_s": time.monotonic() - t_start,
            "setup_s": setup_s, "baseline": base_info, "format_version": FORMAT_VERSION,
            "stale": stale}
    if previous is not None:
        rerun = {"date": meta["date"], "commit": commit, "dirty": dirty, "mutants": len(chosen),
                 "killed": sum(m.status == "killed" for m in chosen), "wall_s": meta["wall_s"]}
        meta = {**previous["meta"], "survivors_rerun": [
            *previous["meta"].get("survivors_rerun", []), rerun]}
        chosen = mutants        # the whole set, the earlier results kept
    report_set = chosen + [m for m in mutants if m.status == "stale"] if full else chosen
    report = write_reports(doc, report_set, meta, TOP / "build" / "reports", full)
    print()
    for p, t in report["parts"].items():
        print(f"{p:11} {t['killed']:4}/{t['valid']:<4} killed ({pct(t['kill_rate'])}), "
              f"{t['survived']} survived ({t['equivalent']} equivalent), {t['invalid']} invalid")
    t = report["total"]
    print(f"{'all':11} {t['killed']:4}/{t['valid']:<4} killed ({pct(t['kill_rate'])}); "
          f"wall time {meta['wall_s'] / 60:.1f} min; build/reports/mutation.md")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

"""The abstract planner: pyperplan run as a separate process (it is GPL; we never import it).

    plan = solve(domain_path, problem_text, time_limit=10.0)
    for step in plan.steps: print(step)          # (approachBall startpose ballpos) ...

Determinism: pyperplan grounds operators by iterating over Python sets of object names, whose
order depends on the string hash seed, and breadth-first search keeps the first shortest plan it
meets in that order. We run it with PYTHONHASHSEED=0 and objects written in sorted order, so the
same domain and problem always give the same plan. Breadth-first search (no heuristic) also makes
the plan a shortest one.

Errors: a domain or problem that our own STRIPS reader rejects raises `PddlError` (file, line,
column) before the planner runs; otherwise a planner crash (e.g. its parser rejecting the text),
an unsolvable problem, a timeout, or a plan that does not check out raise `PlannerError` (or its
subclasses `PlannerUnsolvable`, `PlannerTimeout`) carrying the planner's own message.
"""

from __future__ import annotations

import importlib.util
import os
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

from subgoal.planning.strips import (Domain, Fact, GroundStep, PddlError, Problem, fact_str,
                                     parse_domain, parse_problem)

PDDL_DIR = Path(__file__).resolve().parent / "pddl"
SEARCHES = ("bfs", "astar", "gbf", "wastar", "ehs", "ids")


class PlannerError(RuntimeError):
    """The planner failed; `planner_output` holds what it printed."""

    def __init__(self, message: str, planner_output: str = "") -> None:
        self.message = message
        self.planner_output = planner_output
        super().__init__(message)


class PlannerUnsolvable(PlannerError):
    """The planner searched the whole space and found no plan."""


class PlannerTimeout(PlannerError):
    """The planner did not finish within the time limit (it was killed)."""


@dataclass
class Plan:
    domain: Domain
    problem: Problem
    steps: list[GroundStep]
    seconds: float          # wall time of the planner process
    planner_output: str

    def __str__(self) -> str:
        return "\n".join(f"{s.index}: {s}" for s in self.steps)

    def display(self, symbol: str) -> str:
        return self.domain.display.get(symbol, symbol)


def domain_path(world: str) -> Path:
    """The shipped domain of a world ("soccer", "kitchen")."""
    path = PDDL_DIR / f"{world}-domain.pddl"
    if not path.exists():
        known = sorted(p.name.removesuffix("-domain.pddl") for p in PDDL_DIR.glob("*-domain.pddl"))
        raise ValueError(f"no PDDL domain for world {world!r} (known: {', '.join(known)})")
    return path


def _last_error_line(text: str) -> str:
    lines = [ln.strip() for ln in text.strip().splitlines() if ln.strip()]
    for ln in reversed(lines):
        if "Error" in ln or "error" in ln or "Exception" in ln:
            return ln
    return lines[-1] if lines else "(no output)"


def _text(x: str | Path) -> tuple[str, str]:
    """(text, source name) of a path, or of PDDL text (a str with a parenthesis in it)."""
    if isinstance(x, str) and "(" not in x:
        x = Path(x)
    if isinstance(x, Path):
        if not x.exists():
            raise FileNotFoundError(f"{x}: no such PDDL file")
        return x.read_text(), str(x)
    return x, "<problem>"


def solve(domain: str | Path, problem: str | Path, time_limit: float = 30.0,
          search: str = "bfs", check: bool = True) -> Plan:
    """Plan with pyperplan. `domain`/`problem` are paths (Path) or PDDL text (str).

    With check=True (the default) both are first read by our STRIPS reader, so mistakes are
    reported with file, line and column; check=False hands them to pyperplan unread (then its
    parser's message is what the PlannerError carries)."""
    if search not in SEARCHES:
        raise ValueError(f"unknown search {search!r} (one of {', '.join(SEARCHES)})")
    if time_limit <= 0:
        raise ValueError(f"time limit must be positive, got {time_limit}")
    dom_text, dom_src = _text(domain)
    prob_text, prob_src = _text(problem)
    if dom_src == "<problem>":
        dom_src = "<domain>"
    dom = prob = None
    if check:
        dom = parse_domain(dom_text, dom_src)
        prob = parse_problem(prob_text, dom, prob_src)
    if importlib.util.find_spec("pyperplan") is None:
        raise PlannerError(f"pyperplan is not installed for {sys.executable} (run `make setup`)")
    with tempfile.TemporaryDirectory(prefix="subgoal-plan-") as tmp:
        dpath, ppath = Path(tmp) / "domain.pddl", Path(tmp) / "problem.pddl"
        dpath.write_text(dom_text)
        ppath.write_text(prob_text)
        cmd = [sys.executable, "-m", "pyperplan", "-l", "info", "-s", search, str(dpath),
               str(ppath)]
        env = {**os.environ, "PYTHONHASHSEED": "0"}
        t0 = time.monotonic()
        try:
            res = subprocess.run(cmd, capture_output=True, text=True, timeout=time_limit,
                                 env=env, cwd=tmp)
        except subprocess.TimeoutExpired as exc:
            out = (exc.stdout or b"").decode() if isinstance(exc.stdout, bytes) else (exc.stdout or "")
            raise PlannerTimeout(f"pyperplan did not finish within {time_limit:g} s "
                                 f"(problem {prob_src}); it was stopped", out) from None
        seconds = time.monotonic() - t0
        output = res.stdout + res.stderr
        if res.returncode != 0:
            raise PlannerError(f"pyperplan failed (exit {res.returncode}) on {dom_src} / "
                               f"{prob_src}: {_last_error_line(res.stderr or res.stdout)}", output)
        soln = Path(str(ppath) + ".soln")
        if "No solution could be found" in output or not soln.exists():
            raise PlannerUnsolvable(f"pyperplan found no plan for {prob_src}: the goal is "
                                    f"unreachable from the initial state", output)
        lines = [ln.strip() for ln in soln.read_text().splitlines() if ln.strip()]
    if dom is None or prob is None:
        try:
            dom = parse_domain(dom_text, dom_src)
            prob = parse_problem(prob_text, dom, prob_src)
        except PddlError as exc:
            raise PlannerError(f"pyperplan solved a problem our reader rejects: {exc}",
                               output) from None
    steps = [_parse_step(ln, n, dom, prob, output) for n, ln in enumerate(lines, 1)]
    _verify(steps, prob, dom, output)
    return Plan(dom, prob, steps, seconds, output)


def _parse_step(line: str, index: int, dom: Domain, prob: Problem, output: str) -> GroundStep:
    if not (line.startswith("(") and line.endswith(")")):
        raise PlannerError(f"plan line {index}: cannot read {line!r}", output)
    words = line[1:-1].split()
    if not words:
        raise PlannerError(f"plan line {index}: empty step", output)
    try:
        return dom.ground(words[0], tuple(words[1:]), prob, index)
    except ValueError as exc:
        raise PlannerError(f"plan line {index} {line}: {exc}", output) from None


def _verify(steps: list[GroundStep], prob: Problem, dom: Domain, output: str) -> None:
    """Replays the plan from the initial state: every precondition must hold, and the goal."""
    state: set[Fact] = set(prob.init)
    for s in steps:
        missing = sorted(s.pre - state)
        if missing:
            raise PlannerError(f"plan step {s.index} {s}: precondition "
                               f"{fact_str(missing[0], dom.display)} does not hold", output)
        state = (state - s.delete) | s.add
    missing = sorted(prob.goal - state)
    if missing:
        raise PlannerError(f"the plan does not reach the goal {fact_str(missing[0], dom.display)}",
                           output)

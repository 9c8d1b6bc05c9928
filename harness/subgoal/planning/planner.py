"""The abstract planner: pyperplan in a separate process (it is GPL; we never import it).

    plan = solve(domain_path, problem_text, time_limit=10.0)
    for step in plan.steps: print(step)          # (approachBall startpose ballpos) ...

The process: a kept-alive worker (planner_worker.py) that imports pyperplan once and answers
requests over pipes, so planning after the first call costs milliseconds, not the 0.3-0.5 s of
starting Python and importing pyperplan; `warm=False` runs `python -m pyperplan` once per call
instead (the same plans; tests compare the two). A worker that dies is replaced (the request it
died in fails with a PlannerError naming it); a time limit kills it and the next call starts a
fresh one; it ends with our process (docs/planning.md, "The planner process").

Search: `search="auto"` (the default) is breadth-first search, which returns a shortest plan,
while the problem has at most AUTO_BFS_MAX_FLUENT_ATOMS ground atoms that actions can change,
and greedy best-first search with the FF heuristic above that (breadth-first search grows with
the reachable states: 0.16 s at 10 cups of the kitchen, about 9 s at 14; gbf+hFF plans 20 cups
in about 0.1 s, not necessarily shortest). Every shipped scenario is below the threshold.

Determinism: pyperplan grounds operators by iterating over Python sets of object names, whose
order depends on the string hash seed, and breadth-first search keeps the first shortest plan it
meets in that order. We run it with PYTHONHASHSEED=0 and objects written in sorted order, so the
same domain and problem always give the same plan; greedy best-first search breaks ties by
insertion order and is deterministic likewise.

Negative preconditions and equality, which pyperplan cannot read, are handed to it rewritten in
positive STRIPS (positive_strips.py); plans are replayed against the original domain.

Errors: a domain or problem that our own STRIPS reader rejects raises `PddlError` (file, line,
column) before the planner runs; otherwise a planner crash (e.g. its parser rejecting the text),
an unsolvable problem, a timeout, or a plan that does not check out raise `PlannerError` (or its
subclasses `PlannerUnsolvable`, `PlannerTimeout`) carrying the planner's own message.
"""

from __future__ import annotations

import atexit
import importlib.util
import json
import math
import os
import select
import signal
import subprocess
import sys
import tempfile
import threading
import time
from dataclasses import dataclass
from pathlib import Path
from typing import IO, Any

from subgoal.planning.positive_strips import needs_rewriting, rewrite
from subgoal.planning.strips import (Domain, Fact, GroundStep, PddlError, Problem, fact_str,
                                     parse_domain, parse_problem)

PDDL_DIR = Path(__file__).resolve().parent / "pddl"
WORKER_SCRIPT = Path(__file__).resolve().parent / "planner_worker.py"
SEARCHES = ("auto", "bfs", "astar", "gbf", "wastar", "ehs", "ids")
BLIND_SEARCHES = ("bfs", "ids")          # the others run with pyperplan's default heuristic, hFF
HEURISTIC = "hff"
# auto: breadth-first search up to this many ground fluent atoms (kitchen: 5 + 3 per cup with
# three places, so up to 6 cups; the shipped scenarios have 11-12), gbf + hFF above it
AUTO_BFS_MAX_FLUENT_ATOMS = 24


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
    seconds: float          # wall time of the planner (the request to the worker, or the process)
    planner_output: str
    search: str = "bfs"     # the search that ran ("auto" resolved)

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


def fluent_atoms(dom: Domain, prob: Problem) -> int:
    """How many ground atoms the actions can change: the size measure of search="auto"."""
    objects = {**dom.constants, **prob.objects}
    changed = {x.predicate for a in dom.actions.values() for x in a.add + a.delete}
    return sum(math.prod(sum(1 for t in objects.values() if dom.is_subtype(t, want))
                         for want in dom.predicates[p]) for p in changed)


def choose_search(dom: Domain, prob: Problem) -> str:
    return "bfs" if fluent_atoms(dom, prob) <= AUTO_BFS_MAX_FLUENT_ATOMS else "gbf"


def _describe_exit(code: int) -> str:
    if code < 0:
        try:
            return f"killed by signal {-code} ({signal.Signals(-code).name})"
        except ValueError:
            return f"killed by signal {-code}"
    return f"exit code {code}"


def _write_all(proc: subprocess.Popen[bytes], data: bytes) -> None:
    assert proc.stdin is not None
    view = memoryview(data)
    while view:
        view = view[proc.stdin.write(view) or 0:]


class _Worker:
    """The kept-alive planner process (planner_worker.py), one request at a time."""

    def __init__(self) -> None:
        self.proc: subprocess.Popen[bytes] | None = None
        self.stderr: IO[bytes] | None = None
        self.owner = os.getpid()
        self.lock = threading.Lock()

    @property
    def pid(self) -> int | None:
        return self.proc.pid if self.proc is not None and self.proc.poll() is None else None

    def _start(self) -> subprocess.Popen[bytes]:
        self.stderr = tempfile.TemporaryFile(prefix="subgoal-planner-stderr-")
        self.proc = subprocess.Popen(
            [sys.executable, str(WORKER_SCRIPT), str(os.getpid())], stdin=subprocess.PIPE,
            stdout=subprocess.PIPE, stderr=self.stderr, env={**os.environ, "PYTHONHASHSEED": "0"},
            cwd=tempfile.gettempdir(), bufsize=0)
        return self.proc

    def _stderr_tail(self) -> str:
        if self.stderr is None:
            return ""
        self.stderr.seek(0)
        lines = [ln.strip() for ln in self.stderr.read().decode(errors="replace").splitlines()
                 if ln.strip()]
        return lines[-1] if lines else ""

    def stop(self, kill: bool = False) -> None:
        """End the worker and reap it (no zombie): close its input, or kill it."""
        proc, self.proc = self.proc, None
        if proc is not None:
            if proc.stdin is not None:
                try:
                    proc.stdin.close()
                except OSError:
                    pass
            if kill:
                proc.kill()
            try:
                proc.wait(timeout=2.0)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait()
            if proc.stdout is not None:
                proc.stdout.close()
        if self.stderr is not None:
            self.stderr.close()
            self.stderr = None

    def _ready(self) -> subprocess.Popen[bytes]:
        if self.owner != os.getpid():       # a forked child: the pipes belong to the parent
            self.proc, self.stderr, self.owner = None, None, os.getpid()
        if self.proc is not None and self.proc.poll() is not None:
            self.stop()                     # died while idle: reap it, start another
        return self.proc if self.proc is not None else self._start()

    def request(self, req: dict[str, Any], time_limit: float, what: str) -> dict[str, Any]:
        with self.lock:
            deadline = time.monotonic() + time_limit
            line = json.dumps(req).encode() + b"\n"
            proc = self._ready()
            try:
                _write_all(proc, line)
            except BrokenPipeError:         # it died just now, before reading: once more
                self.stop()
                proc = self._start()
                _write_all(proc, line)
            assert proc.stdout is not None
            fd = proc.stdout.fileno()
            chunks: list[bytes] = []
            while not (chunks and chunks[-1].endswith(b"\n")):
                left = deadline - time.monotonic()
                ready = select.select([fd], [], [], max(left, 0.0))[0] if left > 0 else []
                if not ready:
                    self.stop(kill=True)
                    raise PlannerTimeout(f"pyperplan did not finish within {time_limit:g} s "
                                         f"({what}); it was stopped")
                chunk = os.read(fd, 1 << 16)
                if not chunk:
                    pid, tail = proc.pid, self._stderr_tail()
                    code = proc.wait()
                    self.stop()
                    raise PlannerError(f"the planner worker (pid {pid}) died while planning "
                                       f"{what}: {_describe_exit(code)}"
                                       f"{': ' + tail if tail else ''}; the next call starts "
                                       f"a new one", tail)
                chunks.append(chunk)
            answer: dict[str, Any] = json.loads(b"".join(chunks))
            return answer


_WORKER = _Worker()
atexit.register(_WORKER.stop)


def worker_pid() -> int | None:
    """The pid of the running planner worker, if any (for tests and diagnostics)."""
    return _WORKER.pid


def stop_worker() -> None:
    """End the planner worker now (the next call starts a new one)."""
    with _WORKER.lock:
        _WORKER.stop()


def _plan_once(dom_text: str, prob_text: str, search: str, time_limit: float,
               what: str) -> tuple[list[str] | None, str]:
    """One `python -m pyperplan` process: (plan lines or None if unsolvable, its output)."""
    with tempfile.TemporaryDirectory(prefix="subgoal-plan-") as tmp:
        dpath, ppath = Path(tmp) / "domain.pddl", Path(tmp) / "problem.pddl"
        dpath.write_text(dom_text)
        ppath.write_text(prob_text)
        cmd = [sys.executable, "-m", "pyperplan", "-l", "info", "-s", search]
        if search not in BLIND_SEARCHES:
            cmd += ["-H", HEURISTIC]
        env = {**os.environ, "PYTHONHASHSEED": "0"}
        try:
            res = subprocess.run(cmd + [str(dpath), str(ppath)], capture_output=True, text=True,
                                 timeout=time_limit, env=env, cwd=tmp)
        except subprocess.TimeoutExpired as exc:
            out = exc.stdout.decode() if isinstance(exc.stdout, bytes) else (exc.stdout or "")
            raise PlannerTimeout(f"pyperplan did not finish within {time_limit:g} s "
                                 f"({what}); it was stopped", out) from None
        output = res.stdout + res.stderr
        if res.returncode != 0:
            raise PlannerError(f"pyperplan failed (exit {res.returncode}) on {what}: "
                               f"{_last_error_line(res.stderr or res.stdout)}", output)
        soln = Path(str(ppath) + ".soln")
        if "No solution could be found" in output or not soln.exists():
            return None, output
        return [ln.strip() for ln in soln.read_text().splitlines() if ln.strip()], output


def solve(domain: str | Path, problem: str | Path, time_limit: float = 30.0,
          search: str = "auto", check: bool = True, warm: bool = True) -> Plan:
    """Plan with pyperplan. `domain`/`problem` are paths (Path) or PDDL text (str).

    With check=True (the default) both are first read by our STRIPS reader, so mistakes are
    reported with file, line and column; check=False hands them to pyperplan unread (then its
    parser's message is what the PlannerError carries, and search="auto" is breadth-first).
    warm=False plans in a fresh `python -m pyperplan` process instead of the kept-alive worker."""
    if search not in SEARCHES:
        raise ValueError(f"unknown search {search!r} (one of {', '.join(SEARCHES)})")
    if not time_limit > 0:
        raise ValueError(f"time limit must be positive, got {time_limit}")
    dom_text, dom_src = _text(domain)
    prob_text, prob_src = _text(problem)
    if dom_src == "<problem>":
        dom_src = "<domain>"
    dom = prob = None
    plan_dom, plan_prob = dom_text, prob_text
    if check:
        dom = parse_domain(dom_text, dom_src)
        prob = parse_problem(prob_text, dom, prob_src)
        if needs_rewriting(dom, prob):
            plan_dom, plan_prob = rewrite(dom, prob)
        if search == "auto":
            search = choose_search(dom, prob)
    if search == "auto":
        search = "bfs"
    what = f"{dom_src} / {prob_src}"
    if importlib.util.find_spec("pyperplan") is None:     # found, not imported
        raise PlannerError(f"pyperplan is not installed for {sys.executable} (run `make setup`)")
    t0 = time.monotonic()
    if warm:
        answer = _WORKER.request({"domain": plan_dom, "problem": plan_prob, "search": search,
                                  "heuristic": None if search in BLIND_SEARCHES else HEURISTIC},
                                 time_limit, what)
        output = answer["output"]
        if "error" in answer:
            raise PlannerError(f"pyperplan failed on {what}: {answer['error']}", output)
        lines = answer["plan"]
    else:
        lines, output = _plan_once(plan_dom, plan_prob, search, time_limit, what)
    seconds = time.monotonic() - t0
    if lines is None:
        raise PlannerUnsolvable(f"pyperplan found no plan for {prob_src}: the goal is "
                                f"unreachable from the initial state", output)
    if dom is None or prob is None:
        try:
            dom = parse_domain(dom_text, dom_src)
            prob = parse_problem(prob_text, dom, prob_src)
        except PddlError as exc:
            raise PlannerError(f"pyperplan solved a problem our reader rejects: {exc}",
                               output) from None
    steps = [_parse_step(ln, n, dom, prob, output) for n, ln in enumerate(lines, 1)]
    _verify(steps, prob, dom, output)
    return Plan(dom, prob, steps, seconds, output, search)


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
    """Replays the plan from the initial state: every precondition must hold (atoms true,
    negated atoms false; equalities were checked when the step was grounded), and the goal."""
    state: set[Fact] = set(prob.init)
    for s in steps:
        missing = sorted(s.pre - state)
        if missing:
            raise PlannerError(f"plan step {s.index} {s}: precondition "
                               f"{fact_str(missing[0], dom.display)} does not hold", output)
        present = sorted(s.pre_neg & state)
        if present:
            raise PlannerError(f"plan step {s.index} {s}: precondition (not "
                               f"{fact_str(present[0], dom.display)}) does not hold", output)
        state = (state - s.delete) | s.add
    missing = sorted(prob.goal - state)
    if missing:
        raise PlannerError(f"the plan does not reach the goal {fact_str(missing[0], dom.display)}",
                           output)
    present = sorted(prob.goal_neg & state)
    if present:
        raise PlannerError(f"the plan does not reach the goal (not "
                           f"{fact_str(present[0], dom.display)})", output)

"""The kept-alive planner worker (subgoal.planning.planner_worker): the same plans as one
`python -m pyperplan` process per call on the shipped scenarios and on seeded random problems,
pyperplan never imported into our process, a restart after the worker is killed (idle or in the
middle of a request), the time limit, and no worker left behind when our process ends."""

from __future__ import annotations

import os
import random
import signal
import statistics
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

from subgoal.planning.anchoring import anchor
from subgoal.planning.belief import Cup, Delivery, KitchenBelief, RobotState, Table, WayPoint
from subgoal.planning.examples import example_belief, random_belief
from subgoal.planning.planner import (PDDL_DIR, PlannerError, PlannerTimeout, domain_path,
                                      solve, stop_worker, worker_pid)
from test_planner_scaling import kitchen_with_cups

# the shipped scenarios' plans as the planner gave them before the worker existed
SHIPPED = {
    "soccer-example-problem": ("soccer", [
        "(approachBall startpose ballpos)", "(dribbleBall ballpos goalpose)"]),
    "kitchen-s1-example-problem": ("kitchen", [
        "(goToPose start tablea)", "(grip cup1 tablea)", "(goToPose tablea hall)",
        "(goToPose hall tableb)", "(put cup1 tableb)"]),
    "kitchen-s2-example-problem": ("kitchen", [
        "(goToPose start tablea)", "(grip cup2 tablea)", "(goToPose tablea hall)",
        "(goToPose hall tableb)", "(put cup2 tableb)", "(goToPose tableb hall)",
        "(goToPose hall tablea)", "(grip cup1 tablea)", "(goToPose tablea hall)",
        "(goToPose hall tableb)", "(put cup1 tableb)"]),
}


def running(pid: int) -> bool:
    """Is pid a live process? A zombie has exited, but only once its last thread has: the
    worker has a watcher thread, and a killed multi-threaded process shows its leader as a
    zombie while the other threads still exit, when its parent cannot reap it yet (waitpid
    sees it running)."""
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
        threads = len(os.listdir(f"/proc/{pid}/task"))
    except (FileNotFoundError, ProcessLookupError):
        return False
    return state != "Z" or threads > 1


def wait_gone(pid: int, seconds: float) -> bool:
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        if not running(pid):
            return True
        time.sleep(0.02)
    return not running(pid)


def many_cups(n: int) -> str:
    """n cups from table A to table B (breadth-first search takes many seconds from 14 on)."""
    return anchor(kitchen_with_cups(n)).problem_text()


@pytest.mark.parametrize("name", sorted(SHIPPED))
def test_shipped_plans_warm_cold_and_unchanged(name: str) -> None:
    world, expected = SHIPPED[name]
    text = (PDDL_DIR / f"{name}.pddl").read_text()
    warm = solve(domain_path(world), text)
    assert warm.search == "bfs"                         # auto: small problems stay on bfs
    assert [str(s) for s in warm.steps] == expected
    cold = solve(domain_path(world), text, warm=False)
    assert [str(s) for s in cold.steps] == expected
    for search in ("gbf", "astar"):
        assert [str(s) for s in solve(domain_path(world), text, search=search).steps] == \
            [str(s) for s in solve(domain_path(world), text, search=search, warm=False).steps]


def random_kitchen(rng: random.Random) -> str:
    """1-4 cups on two or three tables, a random route graph through one or two way-points."""
    tables = [Table("tableA", (1.0, 3.5), (1.6, 0.6)), Table("tableB", (4.5, 1.0), (0.6, 1.6), "-x"),
              Table("tableC", (-2.0, 0.0), (1.6, 0.6))][:rng.randint(2, 3)]
    ways = [WayPoint("hall", (3.0, 2.5)), WayPoint("door", (0.0, 2.0))][:rng.randint(1, 2)]
    places = ["start"] + [t.name for t in tables] + [w.name for w in ways]
    edges = {tuple(sorted(rng.sample(places, 2))) for _ in range(rng.randint(3, 8))}
    edges |= {(places[i], places[i + 1]) for i in range(len(places) - 1)}    # connected
    cups, dl = [], []
    for i in range(rng.randint(1, 4)):
        src, dst = rng.sample(tables, 2)
        cups.append(Cup(f"cup{i}", (src.centre[0] - 0.2 + 0.1 * i, src.centre[1]), src.name))
        dl.append(Delivery(f"cup{i}", dst.name, (dst.centre[0], dst.centre[1] - 0.2 + 0.1 * i)))
    b = KitchenBelief(RobotState(0.5, 0.8, 0.0), (1.2, -2.4), tuple(tables), tuple(cups),
                      tuple(dl), tuple(ways), tuple(sorted(edges)))
    return anchor(b).problem_text()


def random_problems() -> list[tuple[str, str]]:
    rng = random.Random(16)
    out = [("kitchen", random_kitchen(rng)) for _ in range(6)]
    out += [("kitchen", anchor(random_belief("kitchen", sc, ep)).problem_text())
            for sc, ep in ((1, 3), (2, 5))]
    out += [("soccer", anchor(random_belief("soccer", 1, ep)).problem_text()) for ep in (0, 1)]
    return out


@pytest.mark.parametrize("k", range(10))
def test_random_problems_plan_the_same_warm_and_cold(k: int) -> None:
    world, text = random_problems()[k]
    for search in ("bfs", "gbf"):
        warm = solve(domain_path(world), text, search=search)
        cold = solve(domain_path(world), text, search=search, warm=False)
        assert [str(s) for s in warm.steps] == [str(s) for s in cold.steps], (search, text)


def test_negation_rewritten_plans_the_same_warm_and_cold() -> None:
    from test_planner_negation import DOOR, door_problem
    text = door_problem(3, [(0, 1), (1, 2), (2, 0)], key=0, locked=True, goal=2, drop_key=True)
    for search in ("bfs", "gbf"):
        assert [str(s) for s in solve(DOOR, text, search=search).steps] == \
            [str(s) for s in solve(DOOR, text, search=search, warm=False).steps]


def test_pyperplan_stays_out_of_our_process() -> None:
    code = ("import sys; from subgoal.planning.planner import solve, domain_path, PDDL_DIR\n"
            "p = solve(domain_path('soccer'), (PDDL_DIR / 'soccer-example-problem.pddl')"
            ".read_text())\n"
            "print(len(p.steps), 'pyperplan' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=60)
    assert out.stdout.split() == ["2", "False"], out.stderr


def test_the_worker_runs_with_hash_seed_0_and_is_reused() -> None:
    text = (PDDL_DIR / "kitchen-s1-example-problem.pddl").read_text()
    solve(domain_path("kitchen"), text)
    pid = worker_pid()
    assert pid is not None
    env = Path(f"/proc/{pid}/environ").read_bytes().split(b"\0")
    assert b"PYTHONHASHSEED=0" in env
    times = []
    for _ in range(9):
        t0 = time.perf_counter()
        solve(domain_path("kitchen"), text)
        times.append(time.perf_counter() - t0)
        assert worker_pid() == pid
    # warm calls cost milliseconds (bench_planning.py measures them); a process per call
    # would cost hundreds
    assert statistics.median(times) < 0.1, times


def test_a_killed_idle_worker_is_replaced() -> None:
    text = (PDDL_DIR / "soccer-example-problem.pddl").read_text()
    solve(domain_path("soccer"), text)
    pid = worker_pid()
    assert pid is not None
    os.kill(pid, signal.SIGKILL)
    assert wait_gone(pid, 5.0)
    plan = solve(domain_path("soccer"), text)
    assert len(plan.steps) == 2
    new = worker_pid()
    assert new is not None and new != pid
    assert not Path(f"/proc/{pid}").exists()    # reaped, not a zombie


def test_a_worker_killed_during_a_request_is_named_and_replaced() -> None:
    solve(domain_path("soccer"), (PDDL_DIR / "soccer-example-problem.pddl").read_text())
    pid = worker_pid()
    assert pid is not None
    killer = threading.Timer(0.5, os.kill, (pid, signal.SIGKILL))
    killer.start()
    try:
        with pytest.raises(PlannerError, match=rf"the planner worker \(pid {pid}\) died while "
                                               rf"planning .*: killed by signal 9 \(SIGKILL\); "
                                               rf"the next call starts a new one"):
            solve(domain_path("kitchen"), many_cups(16), search="bfs", time_limit=60)
    finally:
        killer.cancel()
    assert not Path(f"/proc/{pid}").exists()
    assert len(solve(domain_path("soccer"),
                     (PDDL_DIR / "soccer-example-problem.pddl").read_text()).steps) == 2
    assert worker_pid() not in (None, pid)


def test_a_time_limit_kills_the_worker_and_the_next_call_starts_fresh() -> None:
    solve(domain_path("soccer"), (PDDL_DIR / "soccer-example-problem.pddl").read_text())
    pid = worker_pid()
    assert pid is not None
    t0 = time.monotonic()
    with pytest.raises(PlannerTimeout, match=r"did not finish within 0.5 s .*it was stopped"):
        solve(domain_path("kitchen"), many_cups(16), search="bfs", time_limit=0.5)
    assert time.monotonic() - t0 < 3.0
    assert worker_pid() is None and not Path(f"/proc/{pid}").exists()
    plan = solve(domain_path("kitchen"), many_cups(16), time_limit=30)     # auto: gbf
    assert plan.search == "gbf" and len(plan.steps) >= 4 * 16
    assert worker_pid() not in (None, pid)


CHILD = """
import sys, time
from subgoal.planning.planner import solve, domain_path, PDDL_DIR, worker_pid
solve(domain_path('soccer'), (PDDL_DIR / 'soccer-example-problem.pddl').read_text())
print(worker_pid(), flush=True)
if sys.argv[1] == 'busy':
    sys.path.insert(0, sys.argv[2])
    from test_planner_worker import many_cups
    solve(domain_path('kitchen'), many_cups(16), search='bfs', time_limit=120)
"""


def test_the_worker_ends_with_our_process() -> None:
    """A normal exit closes the worker's input and reaps it; a killed parent (the worker in the
    middle of a long search) is noticed by the worker itself."""
    here = str(Path(__file__).resolve().parent)
    done = subprocess.run([sys.executable, "-c", CHILD, "idle", here], capture_output=True,
                          text=True, timeout=60)
    pid = int(done.stdout.split()[0])
    assert wait_gone(pid, 5.0)
    busy = subprocess.Popen([sys.executable, "-c", CHILD, "busy", here], stdout=subprocess.PIPE,
                            text=True)
    assert busy.stdout is not None
    pid = int(busy.stdout.readline())
    time.sleep(0.5)                 # the long search has started
    assert running(pid)
    busy.kill()
    busy.wait()
    assert wait_gone(pid, 3.0)


def test_stop_worker() -> None:
    solve(domain_path("soccer"), (PDDL_DIR / "soccer-example-problem.pddl").read_text())
    pid = worker_pid()
    assert pid is not None
    stop_worker()
    assert worker_pid() is None and not Path(f"/proc/{pid}").exists()
    stop_worker()                   # nothing to stop: no error


def test_a_forked_child_starts_its_own_worker() -> None:
    """The parent's pipes are not the child's to use: the child starts a worker of its own and
    the parent's keeps serving the parent."""
    text = (PDDL_DIR / "soccer-example-problem.pddl").read_text()
    solve(domain_path("soccer"), text)
    parent_worker = worker_pid()
    child = os.fork()
    if child == 0:
        code = 1
        try:
            ok = len(solve(domain_path("soccer"), text).steps) == 2
            code = 0 if ok and worker_pid() not in (None, parent_worker) else 1
            stop_worker()
        finally:
            os._exit(code)
    _, status = os.waitpid(child, 0)
    assert os.waitstatus_to_exitcode(status) == 0
    assert worker_pid() == parent_worker and len(solve(domain_path("soccer"), text).steps) == 2


def test_a_request_bigger_than_a_pipe_buffer() -> None:
    """The request is written in full even when it is far bigger than the pipe's buffer."""
    text = (PDDL_DIR / "kitchen-s1-example-problem.pddl").read_text()
    padded = "".join(f"; padding line {i} " + "x" * 80 + "\n" for i in range(12000)) + text
    assert len(padded) > 1_000_000
    plan = solve(domain_path("kitchen"), padded)
    assert [str(s) for s in plan.steps] == SHIPPED["kitchen-s1-example-problem"][1]

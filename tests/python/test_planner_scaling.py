"""Big problems: search="auto" (breadth-first search while the problem is small, greedy
best-first search with hFF above AUTO_BFS_MAX_FLUENT_ATOMS ground fluent atoms), the size
measure by hand, and the 20-cup kitchen anchored from a real KitchenBelief, planned in under a
second and checked cup by cup. `kitchen_with_cups` is also the bench's problem
(tests/bench/bench_planning.py)."""

from __future__ import annotations

import time

import pytest

from subgoal.planning.anchoring import anchor
from subgoal.planning.belief import Cup, Delivery, KitchenBelief, RobotState, Table
from subgoal.planning.examples import example_belief
from subgoal.planning.planner import (AUTO_BFS_MAX_FLUENT_ATOMS, PDDL_DIR, choose_search,
                                      domain_path, fluent_atoms, solve)
from subgoal.planning.strips import parse_problem, read_domain


def kitchen_with_cups(n: int) -> KitchenBelief:
    """n cups in a row on table A, each to go to its spot on table B; every place connected
    (no route graph), the robot standing at the origin."""
    w = 0.2 * n + 1
    tables = (Table("tableA", (0.0, 3.5), (w, 0.6), "-y"), Table("tableB", (5.0, 3.5), (w, 0.6)))
    cups = tuple(Cup(f"cup{i}", (-0.1 * (n - 1) + 0.2 * i, 3.4), "tableA") for i in range(n))
    dl = tuple(Delivery(f"cup{i}", "tableB", (5.0 - 0.1 * (n - 1) + 0.2 * i, 3.4))
               for i in range(n))
    return KitchenBelief(RobotState(0.0, 0.0, 0.0), (1.2, -2.4), tables, cups, dl)


def test_fluent_atoms_by_hand() -> None:
    k = read_domain(domain_path("kitchen"))
    s = read_domain(domain_path("soccer"))
    # soccer: robot-at, robot-oriented, ball-at over 3 poses, slow, stopped
    soccer = parse_problem((PDDL_DIR / "soccer-example-problem.pddl").read_text(), s)
    assert fluent_atoms(s, soccer) == 3 + 3 + 3 + 1 + 1
    # kitchen scenario 2: at over 4 places (start, hall, 2 tables), on 2 cups x 2 tables,
    # holding 2 cups, hand-empty, stopped; connected is static and does not count
    s2 = parse_problem((PDDL_DIR / "kitchen-s2-example-problem.pddl").read_text(), k)
    assert fluent_atoms(k, s2) == 4 + 4 + 2 + 1 + 1
    for n in (1, 6, 7, 20):
        p = parse_problem(anchor(kitchen_with_cups(n)).problem_text(), k)
        assert fluent_atoms(k, p) == 3 + 2 * n + n + 2
    assert AUTO_BFS_MAX_FLUENT_ATOMS == 24


@pytest.mark.parametrize("n, search", [(1, "bfs"), (6, "bfs"), (7, "gbf"), (20, "gbf")])
def test_auto_switches_above_the_documented_size(n: int, search: str) -> None:
    k = read_domain(domain_path("kitchen"))
    text = anchor(kitchen_with_cups(n)).problem_text()
    assert choose_search(k, parse_problem(text, k)) == search
    assert solve(domain_path("kitchen"), text).search == search


def test_every_shipped_and_example_scenario_stays_on_bfs() -> None:
    for world, sc in (("soccer", 1), ("kitchen", 1), ("kitchen", 2)):
        text = anchor(example_belief(world, sc)).problem_text()
        assert solve(domain_path(world), text).search == "bfs", (world, sc)


def cup_places(plan_steps: list, belief: KitchenBelief) -> dict[str, str]:
    """Where each cup ends up, followed step by step (independent of the replay in solve):
    a grip takes the cup off the table the robot is at, a put sets it down there."""
    where = {c.name.lower(): c.table.lower() for c in belief.cups}
    robot, hand = "start", None
    for s in plan_steps:
        if s.action == "gotopose":
            assert s.args[0] == robot, s
            robot = s.args[1]
        elif s.action == "grip":
            cup, table = s.args
            assert hand is None and table == robot and where[cup] == table, s
            hand, where[cup] = cup, "hand"
        elif s.action == "put":
            cup, table = s.args
            assert hand == cup and table == robot, s
            hand, where[cup] = None, table
    assert hand is None
    return where


def test_twenty_cups_in_under_a_second() -> None:
    belief = kitchen_with_cups(20)
    text = anchor(belief).problem_text()
    solve(domain_path("kitchen"), (PDDL_DIR / "kitchen-s1-example-problem.pddl").read_text())
    t0 = time.perf_counter()
    plan = solve(domain_path("kitchen"), text, time_limit=30)     # warm worker, auto -> gbf
    seconds = time.perf_counter() - t0
    assert plan.search == "gbf"
    assert seconds < 1.0, seconds
    assert cup_places(plan.steps, belief) == {f"cup{i}": "tableb" for i in range(20)}
    # each cup needs a grip, a put and the trips between the tables: at least 4 steps a cup
    assert len(plan.steps) >= 4 * 20


def test_bfs_and_gbf_agree_where_both_are_cheap() -> None:
    """At 6 cups breadth-first search (shortest) and gbf+hFF both finish fast; on this problem
    gbf's plan is as short and both deliver every cup."""
    belief = kitchen_with_cups(6)
    text = anchor(belief).problem_text()
    bfs = solve(domain_path("kitchen"), text, search="bfs")
    gbf = solve(domain_path("kitchen"), text, search="gbf")
    assert len(bfs.steps) == 4 * 6 <= len(gbf.steps)
    for p in (bfs, gbf):
        assert set(cup_places(p.steps, belief).values()) == {"tableb"}

"""The STRIPS reader, the planner process and its errors."""

from __future__ import annotations

from pathlib import Path

import pytest

from subgoal.planning.anchoring import anchor
from subgoal.planning.belief import Cup, Delivery, KitchenBelief, RobotState, Table
from subgoal.planning.examples import example_belief
from subgoal.planning.planner import (PDDL_DIR, PlannerError, PlannerTimeout, PlannerUnsolvable,
                                      domain_path, solve)
from subgoal.planning.strips import PddlError, parse_domain, parse_problem, read_domain

SOCCER_PROBLEM = """(define (problem p) (:domain soccer)
  (:objects startpose ballpos goalpose - pose)
  (:init (robot-at startpose) (ball-at ballpos) (slow) (stopped))
  (:goal (and (robot-at goalpose) (ball-at goalpose) (robot-oriented goalpose) (stopped))))
"""


def test_domains_read_and_typed() -> None:
    k = read_domain(domain_path("kitchen"))
    assert set(k.actions) == {"gotopose", "grip", "put"}
    assert k.is_subtype("table", "place") and not k.is_subtype("cup", "place")
    g = k.actions["grip"]
    assert [(a.predicate, a.args) for a in g.pre] == [
        ("at", ("?t",)), ("stopped", ()), ("on", ("?c", "?t")), ("hand-empty", ())]
    assert [(a.predicate, a.args) for a in g.delete] == [("on", ("?c", "?t")), ("hand-empty", ())]
    s = read_domain(domain_path("soccer"))
    assert s.display["approachball"] == "approachBall"
    step = s.ground("approachBall", ("startpose", "ballpos"), parse_problem(SOCCER_PROBLEM, s))
    assert step.pre == {("robot-at", "startpose"), ("ball-at", "ballpos")}
    assert ("slow",) in step.add and step.delete == {("robot-at", "startpose")}


def test_shipped_example_problems_match_anchoring() -> None:
    """The problems in planning/pddl/ are what anchoring makes of the built-in examples."""
    for world, sc, name in (("soccer", 1, "soccer-example-problem"),
                            ("kitchen", 1, "kitchen-s1-example-problem"),
                            ("kitchen", 2, "kitchen-s2-example-problem")):
        text = (PDDL_DIR / f"{name}.pddl").read_text()
        assert text == anchor(example_belief(world, sc)).problem_text(), name


@pytest.mark.parametrize("text, where, message", [
    ("(define (domain d) (:requirements :strips :adl)", (1, 1), "never closed"),
    ("(define (domain d) (:requirements :strips :stripes))", (1, 43),
     "unknown requirement :stripes"),
    ("(define (domain d)\n (:predicates (p))\n (:action a :parameters ()\n"
     "   :precondition (and (q)) :effect (p)))", (4, 23), "undeclared predicate q"),
    ("(define (domain d) (:predicates (p ?x))\n (:action a :parameters (?y)\n"
     "   :precondition (p ?x) :effect (p ?y)))", (3, 21), "unknown variable ?x"),
    ("(define (domain d) (:predicates (p))\n (:action a :parameters ()\n"
     "   :precondition (or (p) (p)) :effect (p)))", (3, 18), "'or' is not allowed"),
    ("(define (domain d) (:predicates (p)))", (1, 17), "has no actions"),
])
def test_domain_errors_name_line_and_column(text: str, where: tuple[int, int],
                                            message: str) -> None:
    with pytest.raises(PddlError) as e:
        parse_domain(text, "bad.pddl")
    assert (e.value.line, e.value.col) == where, str(e.value)
    assert message in str(e.value) and str(e.value).startswith(f"bad.pddl:{where[0]}:{where[1]}:")


def test_problem_errors() -> None:
    dom = read_domain(domain_path("soccer"))
    with pytest.raises(PddlError, match=r"p.pddl:3:40: unknown object nowhere"):
        parse_problem(SOCCER_PROBLEM.replace("(ball-at ballpos)", "(ball-at nowhere)"), dom,
                      "p.pddl")
    with pytest.raises(PddlError, match="takes 1 arguments, got 0"):
        parse_problem(SOCCER_PROBLEM.replace("(ball-at ballpos)", "(ball-at)"), dom)
    with pytest.raises(PddlError, match="not soccer"):
        parse_problem(SOCCER_PROBLEM.replace("(:domain soccer)", "(:domain kitchen)"), dom)
    kdom = read_domain(domain_path("kitchen"))
    text = anchor(example_belief("kitchen", 1)).problem_text()
    with pytest.raises(PddlError, match="cup1 is a cup, but .on .... wants a table"):
        parse_problem(text.replace("(on cup1 tableA)", "(on cup1 cup1)"), kdom)


def test_solve_soccer_plan_and_determinism() -> None:
    plans = [solve(domain_path("soccer"), SOCCER_PROBLEM) for _ in range(2)]
    for p in plans:
        assert [str(s) for s in p.steps] == ["(approachBall startpose ballpos)",
                                             "(dribbleBall ballpos goalpose)"]
    kitchen = anchor(example_belief("kitchen", 2)).problem_text()
    a, b = (solve(domain_path("kitchen"), kitchen) for _ in range(2))
    assert [str(s) for s in a.steps] == [str(s) for s in b.steps]
    assert len(a.steps) == 11  # two round trips through the hall


def test_robot_already_at_the_ball_plans_only_the_dribble() -> None:
    p = solve(domain_path("soccer"), SOCCER_PROBLEM.replace("(robot-at startpose)",
                                                            "(robot-at ballpos)"))
    assert [str(s) for s in p.steps] == ["(dribbleBall ballpos goalpose)"]


def test_bad_domain_carries_the_planners_message(tmp_path: Path) -> None:
    broken = domain_path("soccer").read_text().replace("(:types pose)", "(:types pose")
    bad = tmp_path / "bad-domain.pddl"
    bad.write_text(broken)
    # the '(' of (:types pose, not the (define at 12:1 that is left open at the end of the text
    with pytest.raises(PddlError, match="bad-domain.pddl:14:3: '\\(' is never closed: "
                                        "\\(:predicates ...\\) at 15:3 is inside it"):
        solve(bad, SOCCER_PROBLEM)
    with pytest.raises(PlannerError) as e:        # unread: pyperplan's own parser rejects it
        solve(bad, SOCCER_PROBLEM, check=False)
    assert "missing closing parenthesis" in str(e.value)
    assert "Traceback" in e.value.planner_output


def test_unsolvable_problem() -> None:
    # The ball only moves with the robot, so they cannot end in different places.
    text = SOCCER_PROBLEM.replace(
        "(:goal (and (robot-at goalpose) (ball-at goalpose) (robot-oriented goalpose) (stopped)))",
        "(:goal (and (robot-at goalpose) (ball-at startpose)))")
    assert "ball-at startpose" in text
    with pytest.raises(PlannerUnsolvable, match="found no plan") as e:
        solve(domain_path("soccer"), text)
    assert "No solution could be found" in e.value.planner_output


def test_timeout_stops_the_planner() -> None:
    n = 16  # breadth-first search over 2^16 cup placements takes many seconds (auto: gbf)
    tables = (Table("tableA", (1, 3.5), (3.6, 0.6), "-y"), Table("tableB", (6, 3.5), (3.6, 0.6)))
    cups = tuple(Cup(f"c{i}", (-0.6 + 0.2 * i, 3.4), "tableA") for i in range(n))
    dl = tuple(Delivery(f"c{i}", "tableB", (4.4 + 0.2 * i, 3.4)) for i in range(n))
    b = KitchenBelief(RobotState(0, 0, 0), (0, -2.4), tables, cups, dl)
    with pytest.raises(PlannerTimeout, match="did not finish within 1 s"):
        solve(domain_path("kitchen"), anchor(b).problem_text(), time_limit=1.0, search="bfs")


def test_unknown_world_and_bad_arguments() -> None:
    with pytest.raises(ValueError, match="no PDDL domain for world 'arm'"):
        domain_path("arm")
    with pytest.raises(ValueError, match="unknown search"):
        solve(domain_path("soccer"), SOCCER_PROBLEM, search="dfs")


def test_solve_takes_paths_as_strings() -> None:
    p = solve(str(domain_path("kitchen")), str(PDDL_DIR / "kitchen-s1-example-problem.pddl"))
    assert len(p.steps) == 5 and p.problem.source.endswith("kitchen-s1-example-problem.pddl")
    with pytest.raises(FileNotFoundError, match="no such PDDL file"):
        solve(domain_path("kitchen"), "nowhere.pddl")

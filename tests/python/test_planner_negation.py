"""Negative preconditions, negated goals and equality, planned by pyperplan through the positive
STRIPS rewriting (subgoal.planning.positive_strips) and replayed against the original domain:
a problem whose plan is wrong when the negation is ignored, the replay refusing such a plan, the
complement facts against an independent enumeration, the refused add-and-delete case, and
shortest plan lengths against our own breadth-first search over the original semantics on
seeded random problems."""

from __future__ import annotations

import itertools
import random
from collections import deque

import pytest

from subgoal.planning.planner import PlannerError, PlannerUnsolvable, _verify, solve
from subgoal.planning.positive_strips import needs_rewriting, rewrite
from subgoal.planning.strips import (Domain, Fact, PddlError, Problem, parse_domain,
                                     parse_problem)

DOOR = """(define (domain door)
  (:requirements :strips :typing :negative-preconditions :equality)
  (:types room)
  (:predicates (in ?r - room) (locked) (has-key) (key-in ?r - room) (link ?a ?b - room))
  (:action take :parameters (?r - room)
    :precondition (and (in ?r) (key-in ?r) (not (has-key)))
    :effect (and (has-key) (not (key-in ?r))))
  (:action drop :parameters (?r - room)
    :precondition (and (in ?r) (has-key))
    :effect (and (key-in ?r) (not (has-key))))
  (:action unlock :parameters ()
    :precondition (and (has-key) (locked))
    :effect (not (locked)))
  (:action move :parameters (?a ?b - room)
    :precondition (and (in ?a) (link ?a ?b) (not (locked)) (not (= ?a ?b)))
    :effect (and (in ?b) (not (in ?a)))))
"""


def door_problem(rooms: int, links: list[tuple[int, int]], key: int, locked: bool,
                 goal: int, drop_key: bool = False) -> str:
    objs = " ".join(f"r{i}" for i in range(rooms))
    init = ["(in r0)", f"(key-in r{key})"] + (["(locked)"] if locked else [])
    init += [f"(link r{a} r{b})" for a, b in links]
    goals = [f"(in r{goal})"] + (["(not (has-key))"] if drop_key else [])
    return (f"(define (problem p) (:domain door) (:objects {objs} - room)\n"
            f"  (:init {' '.join(init)})\n  (:goal (and {' '.join(goals)})))\n")


def test_ignoring_the_negation_gives_a_wrong_plan() -> None:
    """Locked: the key must be taken and the door unlocked before moving. Without the (not
    (locked)) the planner moves at once, and our replay refuses that plan."""
    problem = door_problem(2, [(0, 1)], key=0, locked=True, goal=1)
    plan = solve(DOOR, problem, search="bfs")
    assert [str(s) for s in plan.steps] == ["(take r0)", "(unlock)", "(move r0 r1)"]
    assert plan.steps[0].pre_neg == {("has-key",)} and plan.steps[2].pre_neg == {("locked",)}
    ignored = DOOR.replace("(not (locked)) (not (= ?a ?b))", "(not (= ?a ?b))").replace(
        " (not (has-key))", "")
    wrong = solve(ignored, problem, search="bfs")
    assert [str(s) for s in wrong.steps] == ["(move r0 r1)"]
    dom, prob = plan.domain, plan.problem
    with pytest.raises(PlannerError, match=r"plan step 1 \(move r0 r1\): precondition "
                                           r"\(not \(locked\)\) does not hold"):
        _verify([dom.ground("move", ("r0", "r1"), prob, 1)], prob, dom, "")


def test_a_negated_goal_and_equality() -> None:
    """The goal (not (has-key)) makes the plan drop the key; (not (= ?a ?b)) rules out the
    move of a room onto itself, which a self link would allow."""
    problem = door_problem(2, [(0, 1), (1, 1)], key=0, locked=True, goal=1, drop_key=True)
    plan = solve(DOOR, problem, search="bfs")
    dom, prob = plan.domain, plan.problem
    assert prob.goal_neg == {("has-key",)}
    assert len(plan.steps) == shortest_length(dom, prob) == 4
    assert [s.action for s in plan.steps].count("drop") == 1
    with pytest.raises(ValueError, match=r"\(move r1 r1\): precondition \(not \(= \?a \?b\)\)"):
        dom.ground("move", ("r1", "r1"), prob)
    steps = [dom.ground(a, args, prob, i) for i, (a, args) in enumerate(
        [("take", ("r0",)), ("unlock", ()), ("move", ("r0", "r1"))], 1)]
    with pytest.raises(PlannerError, match=r"does not reach the goal \(not \(has-key\)\)"):
        _verify(steps, prob, dom, "")


def test_equality_with_a_constant_restricts_the_action() -> None:
    dom = """(define (domain g) (:requirements :strips :typing :equality)
      (:types spot) (:constants home - spot)
      (:predicates (at ?s - spot) (done))
      (:action walk :parameters (?a ?b - spot) :precondition (at ?a)
        :effect (and (at ?b) (not (at ?a))))
      (:action rest :parameters (?s - spot) :precondition (and (at ?s) (= ?s home))
        :effect (done)))"""
    prob = ("(define (problem q) (:domain g) (:objects a b - spot) (:init (at a))"
            " (:goal (done)))")
    plan = solve(dom, prob, search="bfs")
    assert [str(s) for s in plan.steps] == ["(walk a home)", "(rest home)"]
    # an equality and its negation together: no spot can rest, so no plan
    with pytest.raises(PlannerUnsolvable):
        solve(dom.replace("(= ?s home)", "(= ?s home) (not (= home ?s))"), prob, search="bfs")


def test_the_rewriting_against_an_independent_enumeration() -> None:
    dom = parse_domain("""(define (domain t) (:requirements :strips :typing :negative-preconditions
        :equality) (:types item - object box - item) (:constants lid - item)
      (:predicates (inside ?i - item ?b - box) (open ?b - box) (not-open ?b - box))
      (:action put :parameters (?i - item ?b - box)
        :precondition (and (open ?b) (not (inside ?i ?b)) (not (= ?i ?b)))
        :effect (inside ?i ?b))
      (:action shut :parameters (?b - box) :precondition (open ?b)
        :effect (and (not (open ?b)) (not-open ?b))))""")
    prob = parse_problem("(define (problem q) (:domain t) (:objects b1 b2 - box x - item)"
                         " (:init (open b1) (inside x b1)) (:goal (and (inside lid b2)"
                         " (not (inside x b1)))))", dom)
    assert needs_rewriting(dom, prob)
    dtext, ptext = rewrite(dom, prob)
    # the rewritten pair is positive STRIPS that our reader reads without warnings
    pdom = parse_domain(dtext, "rewritten")
    pprob = parse_problem(ptext, pdom)
    assert pdom.warnings == [] and pdom.negated_predicates == set() and not pdom.uses_equality
    assert not needs_rewriting(pdom, pprob)
    # not-open is taken by the domain itself: the complement of inside is not-inside, that of
    # open is not needed (never negated); the inequality predicate is different-objects
    assert set(pdom.predicates) == {"inside", "open", "not-open", "not-inside",
                                    "different-objects"}
    # complement facts: every (item, box) pair not inside, with boxes being items too
    items, boxes = ["b1", "b2", "lid", "x"], ["b1", "b2"]
    expected = {("not-inside", i, b) for i in items for b in boxes} - {("not-inside", "x", "b1")}
    assert {f for f in pprob.init if f[0] == "not-inside"} == expected
    assert {f for f in pprob.init if f[0] == "different-objects"} == {
        ("different-objects", a, b) for a in items for b in items if a != b}
    assert {f for f in pprob.init if f[0] in ("open", "inside")} == prob.init
    assert pprob.goal == {("inside", "lid", "b2"), ("not-inside", "x", "b1")}
    put = pdom.actions["put"]
    assert [(a.predicate, a.args) for a in put.pre] == [
        ("open", ("?b",)), ("not-inside", ("?i", "?b")), ("different-objects", ("?i", "?b"))]
    assert [(a.predicate, a.args) for a in put.delete] == [("not-inside", ("?i", "?b"))]
    shut = pdom.actions["shut"]     # open is not negated anywhere: no complement effects
    assert [(a.predicate, a.args) for a in shut.add] == [("not-open", ("?b",))]


def test_an_add_and_delete_that_can_coincide_is_refused() -> None:
    base = """(define (domain m) (:requirements :strips :negative-preconditions)
      (:predicates (at ?p) (seen ?p))
      (:action look :parameters (?p) :precondition (not (seen ?p)) :effect (seen ?p))
      (:action go :parameters (?from ?to) :precondition (and (at ?from)PRE)
        :effect (and (at ?to) (not (at ?from)))))"""
    prob = "(define (problem q) (:domain m) (:objects a b) (:init (at a)) (:goal (seen b)))"
    # at is not negated: nothing to refuse
    assert solve(base.replace("PRE", ""), prob, search="bfs").steps[0].action == "look"
    negated = base.replace("(not (seen ?p))", "(and (not (seen ?p)) (not (at ?p)))")
    with pytest.raises(PddlError) as e:
        solve(negated.replace("PRE", ""), prob, search="bfs")
    assert (e.value.line, e.value.col) == (4, 7)
    assert "action go: adds (at ?to) and deletes (at ?from), which can be the same atom" in \
        e.value.message and "(not (= ?to ?from))" in e.value.message
    ok = solve(negated.replace("PRE", " (not (= ?from ?to))"), prob, search="bfs")
    assert [str(s) for s in ok.steps] == ["(look b)"]


# --- shortest plans against our own search over the original semantics --------------------------

def _ground_all(dom: Domain, prob: Problem) -> list:
    objects = {**dom.constants, **prob.objects}
    steps = []
    for act in dom.actions.values():
        choices = [[o for o in sorted(objects) if dom.is_subtype(objects[o], t)]
                   for _, t in act.params]
        for args in itertools.product(*choices):
            try:
                steps.append(dom.ground(act.name, tuple(args), prob))
            except ValueError:      # an equality that does not hold
                pass
    return steps


def shortest_length(dom: Domain, prob: Problem) -> int | None:
    """Breadth-first search over states with the original STRIPS semantics (None: no plan)."""
    steps = _ground_all(dom, prob)
    start = frozenset(prob.init)
    seen = {start}
    queue: deque[tuple[frozenset[Fact], int]] = deque([(start, 0)])
    while queue:
        state, depth = queue.popleft()
        if prob.goal <= state and not (prob.goal_neg & state):
            return depth
        for s in steps:
            if s.pre <= state and not (s.pre_neg & state):
                nxt = (state - s.delete) | s.add
                if nxt not in seen:
                    seen.add(nxt)
                    queue.append((nxt, depth + 1))
    return None


def random_door(rng: random.Random) -> str:
    """Rooms on a chain with some links missing and a few extra (self links included); the key
    anywhere (locked with the key elsewhere than r0: no plan)."""
    rooms = rng.randint(2, 5)
    links = {(a, a + 1) for a in range(rooms - 1) if rng.random() < 0.85}
    links |= {(rng.randrange(rooms), rng.randrange(rooms)) for _ in range(rng.randint(0, 3))}
    return door_problem(rooms, sorted(links), key=rng.choice([0, 0, rng.randrange(rooms)]),
                        locked=rng.random() < 0.6, goal=rng.randint(1, rooms - 1),
                        drop_key=rng.random() < 0.5)


@pytest.mark.parametrize("seed", range(16))
def test_plan_lengths_match_a_search_over_the_original_semantics(seed: int) -> None:
    text = random_door(random.Random(seed))
    dom = parse_domain(DOOR)
    prob = parse_problem(text, dom)
    best = shortest_length(dom, prob)
    if best is None:
        with pytest.raises(PlannerUnsolvable):
            solve(DOOR, text, search="bfs")
        return
    plan = solve(DOOR, text, search="bfs")         # replayed by solve itself
    assert len(plan.steps) == best, text
    heuristic = solve(DOOR, text, search="gbf")    # valid (replayed), possibly longer
    assert len(heuristic.steps) >= best

"""The positive STRIPS rewriting (subgoal.planning.positive_strips) in its parts, against texts
and values derived by hand: fresh names for complements that collide with declared predicates
(and with each other), the may-coincide test of an add and a delete, the order of the types
(parents first, also for a type cycle), and the whole rewritten text of a small untyped domain.
test_planner_negation.py plans with the rewriting; this file checks what it writes."""

from __future__ import annotations

import pytest

from subgoal.planning.positive_strips import _fresh, _may_coincide, _types_in_order, rewrite
from subgoal.planning.strips import Action, Atom, parse_domain, parse_problem


def test_fresh_names_count_from_two_and_are_taken() -> None:
    taken: set[str] = set()
    assert _fresh("p", taken) == "p" and taken == {"p"}
    assert _fresh("p", taken) == "p-2" and taken == {"p", "p-2"}
    assert _fresh("p", taken) == "p-3" and taken == {"p", "p-2", "p-3"}
    assert _fresh("q", taken) == "q" and "q" in taken


def test_complements_that_collide_with_predicates_and_each_other() -> None:
    """a and a-2 are negated; not-a is declared, so a's complement is not-a-2, which a-2's own
    complement (not-a-2) then must avoid: not-a-2-2."""
    dom = parse_domain("""(define (domain d) (:requirements :strips :negative-preconditions)
      (:predicates (a ?x) (not-a ?x) (a-2 ?x))
      (:action go :parameters (?x) :precondition (and (not (a ?x)) (not (a-2 ?x)))
        :effect (and (a ?x) (a-2 ?x))))""")
    prob = parse_problem("(define (problem p) (:domain d) (:objects o) (:init) (:goal (a o)))",
                         dom)
    text, problem = rewrite(dom, prob)
    assert ("(:predicates (a ?a1 - object) (not-a ?a1 - object) (a-2 ?a1 - object) "
            "(not-a-2 ?a1 - object) (not-a-2-2 ?a1 - object))") in text
    assert ":precondition (and (not-a-2 ?x) (not-a-2-2 ?x))" in text
    assert "(not-a-2 o)\n    (not-a-2-2 o)\n" in problem


def _act(not_equal: list[tuple[str, str]] | None = None) -> Action:
    return Action("t", "t", [], [], [], [], not_equal=not_equal or [])


@pytest.mark.parametrize("a, b, differ, expected", [
    (("c",), ("c",), [], True),                    # the same constant
    (("?x",), ("?x",), [], True),                  # the same variable
    (("c", "?x"), ("c", "?x"), [], True),
    (("c",), ("d",), [], False),                   # two different constants
    (("c", "?x"), ("d", "?x"), [], False),
    (("?x", "c"), ("?x", "d"), [], False),         # the constants in a later position
    (("?x",), ("c",), [], True),                   # a variable can be that constant
    (("c",), ("?x",), [], True),
    (("?x",), ("?y",), [], True),
    (("?x",), ("?y",), [("?y", "?x")], False),     # (not (= ?y ?x)) rules it out
    (("?x", "?z"), ("?y", "?z"), [("?x", "?y")], False),
    (("?x", "?z"), ("?y", "?w"), [("?x", "?z")], True),  # an inequality of other pairs
])
def test_may_coincide(a: tuple[str, ...], b: tuple[str, ...], differ: list[tuple[str, str]],
                      expected: bool) -> None:
    assert _may_coincide(Atom("p", a), Atom("p", b), _act(differ)) is expected


def _types(decl: str):
    return parse_domain(f"""(define (domain t) (:requirements :strips :typing)
      (:types {decl}) (:predicates (p))
      (:action z :parameters () :precondition (and) :effect (p)))""")


def test_types_in_order_parents_first() -> None:
    """Sorted by name, a comes before its parent b and b before its parent c."""
    assert _types_in_order(_types("c - object b - c a - b")) == [
        ("c", "object"), ("b", "c"), ("a", "b")]
    assert _types_in_order(_types("room door - object")) == [("door", "object"),
                                                              ("room", "object")]


def test_types_in_order_of_a_cycle() -> None:
    """a - b, b - c, c - a: no type is ready, so the first by name (a) goes, then the one whose
    parent is placed (c, then b)."""
    assert _types_in_order(_types("a - b b - c c - a")) == [("a", "b"), ("c", "a"), ("b", "c")]


def test_rewriting_of_an_untyped_domain() -> None:
    """No :types section when only object exists; predicate arguments ?a1 ?a2 ...; equality
    and inequality as static predicates over all pairs of objects."""
    dom = parse_domain("""(define (domain d)
      (:requirements :strips :negative-preconditions :equality)
      (:predicates (at ?x ?y) (q))
      (:action mv :parameters (?x ?y ?z)
        :precondition (and (at ?x ?y) (not (q)) (= ?x ?x) (not (= ?y ?z)))
        :effect (and (at ?x ?z) (not (at ?x ?y)) (q))))""")
    prob = parse_problem("(define (problem p) (:domain d) (:objects o1 o2) (:init (at o1 o1))"
                         " (:goal (at o1 o2)))", dom)
    text, problem = rewrite(dom, prob)
    assert text == """\
; d rewritten in positive STRIPS by subgoal.planning.positive_strips
(define (domain d)
  (:requirements :strips :typing)
  (:predicates (at ?a1 - object ?a2 - object) (q) (not-q) (same-object ?a1 ?a2 - object) \
(different-objects ?a1 ?a2 - object))
  (:action mv :parameters (?x - object ?y - object ?z - object)
    :precondition (and (at ?x ?y) (not-q) (same-object ?x ?x) (different-objects ?y ?z))
    :effect (and (at ?x ?z) (q) (not (at ?x ?y)) (not (not-q))))
)
"""
    assert problem.endswith("""(:init
    (at o1 o1)
    (not-q)
    (same-object o1 o1)
    (same-object o2 o2)
    (different-objects o1 o2)
    (different-objects o2 o1)
  )
  (:goal (and (at o1 o2))))
""")

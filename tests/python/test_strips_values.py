"""The STRIPS reader (subgoal.planning.strips) at the edges test_strips_reader.py leaves open:
texts ending inside a token or a list, empty and section-less definitions, the spelling kept for
display, parent types used without their own declaration, and the default step index."""

from __future__ import annotations

import pytest

from subgoal.planning.strips import PddlError, Sym, parse_domain, parse_problem, parse_sexprs

ACTION = "(:action go :parameters (?a - place) :precondition (at ?a) :effect (not (at ?a)))"


def where(e: pytest.ExceptionInfo[PddlError]) -> tuple[int, int]:
    return (e.value.line, e.value.col)


def test_a_text_ending_in_a_symbol() -> None:
    """The last token may run to the very end of the text (no newline after it)."""
    with pytest.raises(PddlError, match="'\\(' is never closed") as e:
        parse_sexprs("(a b")
    assert where(e) == (1, 1)
    with pytest.raises(PddlError, match="outside any") as e:
        parse_sexprs("(a) bc")
    assert where(e) == (1, 5)
    [lst] = parse_sexprs("(a bc)")
    assert [s.raw for s in lst.items if isinstance(s, Sym)] == ["a", "bc"]


def test_the_innermost_unclosed_list_is_reported() -> None:
    """Two lists left open: the error points at the later (inner) one, which is missing its ')'
    first."""
    with pytest.raises(PddlError, match="never closed") as e:
        parse_sexprs("(a\n  (b")
    assert where(e) == (2, 3)


@pytest.mark.parametrize("text", ["", "; only a comment\n", "   \n\t"])
def test_a_text_without_any_definition(text: str) -> None:
    with pytest.raises(PddlError, match="no '\\(define \\(domain ...\\) ...\\)' found") as e:
        parse_domain(text, "x.pddl")
    assert where(e) == (1, 1)


def test_definitions_without_sections() -> None:
    """(define (domain d)) is a well-formed definition with no actions, (define (problem p)) one
    without its :domain: the errors say so at the name, not that the define is malformed."""
    with pytest.raises(PddlError, match="domain D has no actions") as e:
        parse_domain("(define (domain D))")
    assert where(e) == (1, 17)
    dom = parse_domain(f"(define (domain d) (:types place) (:predicates (at ?p - place)) {ACTION})")
    with pytest.raises(PddlError, match="problem p has no :domain") as e:
        parse_problem("(define (problem p))", dom)
    assert where(e) == (1, 18)
    with pytest.raises(PddlError, match="expected \\(define ...\\)"):
        parse_domain("(define)")


def test_display_spellings_of_the_domain_and_its_predicates() -> None:
    dom = parse_domain("(define (domain KitChen) (:types place) (:predicates (Robot-At ?p - place))"
                       " (:action Go :parameters (?a - place) :precondition (robot-at ?a)"
                       " :effect (not (ROBOT-AT ?a))))")
    assert dom.name == "kitchen" and dom.display["kitchen"] == "KitChen"
    assert dom.display["robot-at"] == "Robot-At" and dom.display["go"] == "Go"


def test_a_parent_type_used_before_its_declaration_is_a_child_of_object() -> None:
    """(:types cup - thing) makes `thing` a type (under object) even though it is never declared
    itself: parameters may be of type thing, and a cup is a thing."""
    dom = parse_domain("(define (domain d) (:types cup - thing place)"
                       " (:predicates (has ?t - thing) (at ?p - place))"
                       " (:action take :parameters (?t - thing) :precondition (has ?t)"
                       " :effect (not (has ?t))))")
    assert dom.types == {"object": None, "cup": "thing", "thing": "object", "place": "object"}
    assert dom.actions["take"].params == [("?t", "thing")]
    assert dom.is_subtype("cup", "thing") and dom.is_subtype("thing", "object")
    assert not dom.is_subtype("thing", "cup")


def test_ground_without_an_index_is_step_0() -> None:
    """A step grounded outside a plan has index 0 (plan steps are numbered from 1)."""
    dom = parse_domain(f"(define (domain d) (:types place) (:predicates (at ?p - place)) {ACTION})")
    prob = parse_problem("(define (problem p) (:domain d) (:objects h - place) (:goal (at h)))",
                         dom)
    step = dom.ground("go", ("h",), prob)
    assert step.index == 0 and step.pre == {("at", "h")} and step.delete == {("at", "h")}
    assert dom.ground("go", ("h",), prob, 3).index == 3


def test_an_action_with_only_a_name() -> None:
    """(:action wait) has no parameters, precondition or effect: a no-op, not an error."""
    dom = parse_domain("(define (domain d) (:predicates (p)) (:action wait))")
    a = dom.actions["wait"]
    assert (a.params, a.pre, a.add, a.delete) == ([], [], [], [])
    with pytest.raises(PddlError, match="needs a name"):
        parse_domain("(define (domain d) (:predicates (p)) (:action))")


def test_read_domain_and_problem_take_string_paths(tmp_path) -> None:
    from subgoal.planning.strips import read_domain, read_problem
    d = tmp_path / "d.pddl"
    d.write_text(f"(define (domain d) (:types place) (:predicates (at ?p - place)) {ACTION})")
    p = tmp_path / "p.pddl"
    p.write_text("(define (problem p) (:domain d) (:objects h - place) (:goal (at h)))")
    dom = read_domain(str(d))
    assert dom.source == str(d) and "go" in dom.actions
    prob = read_problem(str(p), dom)
    assert prob.source == str(p) and prob.goal == {("at", "h")}


def test_declaring_object_itself_keeps_it_the_root() -> None:
    """(:types object place): object stays the root type (parent None), not a child of itself."""
    dom = parse_domain("(define (domain d) (:types object place) (:predicates (at ?p - place))"
                       f" {ACTION})")
    assert dom.types == {"object": None, "place": "object"}

"""The STRIPS reader (subgoal.planning.strips) beyond test_planning_pddl.py: every refusal of a
domain or problem text with its file, line and column, the token positions across lines, tabs
and comments, typed lists, constants, the type hierarchy, grounding and its errors, and the
problem text the anchoring writes."""

from __future__ import annotations

import pytest

from subgoal.planning.strips import (PddlError, Sym, SList, fact_str, parse_domain,
                                     parse_problem, parse_sexprs, problem_text)

DOMAIN = """(define (domain d) (:requirements :strips :typing) (:types place - object table - place cup)
 (:constants Home - place)
 (:predicates (at ?p - place) (on ?c - cup ?t - table) (free))
 (:action Go :parameters (?a ?b - place) :precondition (and (at ?a)) :effect (and (at ?b) (not (at ?a)))))"""
PROBLEM = """(define (problem p) (:domain d) (:objects t1 - table C1 - cup hall)
 (:init (at home) (on c1 t1))
 (:goal (and (at t1) (free))))"""


def test_a_domain_and_a_problem_read() -> None:
    d = parse_domain(DOMAIN, "d.pddl")
    assert d.name == "d" and d.source == "d.pddl"
    assert d.types == {"object": None, "place": "object", "table": "place", "cup": "object"}
    assert d.constants == {"home": "place"} and d.display["home"] == "Home"
    assert d.predicates == {"at": ["place"], "on": ["cup", "table"], "free": []}
    go = d.actions["go"]
    assert (go.name, go.display, go.params) == ("go", "Go", [("?a", "place"), ("?b", "place")])
    assert [(a.predicate, a.args) for a in go.pre] == [("at", ("?a",))]
    assert [(a.predicate, a.args) for a in go.add] == [("at", ("?b",))]
    assert [(a.predicate, a.args) for a in go.delete] == [("at", ("?a",))]
    p = parse_problem(PROBLEM, d, "p.pddl")
    assert (p.name, p.domain, p.source) == ("p", "d", "p.pddl")
    assert p.objects == {"t1": "table", "c1": "cup", "hall": "object"}
    assert p.init == {("at", "home"), ("on", "c1", "t1")} and p.goal == {("at", "t1"), ("free",)}
    assert d.display["c1"] == "C1"
    # a goal of one atom needs no (and ...); an empty one is no goal at all
    assert parse_problem("(define (problem q) (:domain d) (:goal (at home)))", d).goal == {
        ("at", "home")}
    assert parse_problem("(define (problem q) (:domain d) (:goal ()))", d).goal == frozenset()


def test_types_and_grounding() -> None:
    d = parse_domain(DOMAIN)
    assert d.is_subtype("table", "place") and d.is_subtype("table", "object")
    assert d.is_subtype("table", "table") and d.is_subtype("unknown", "object")
    assert not d.is_subtype("cup", "place") and not d.is_subtype("place", "table")
    assert not d.is_subtype("unknown", "place")
    cyclic = parse_domain("(define (domain c) (:types a - b b - a) (:predicates (p))"
                          " (:action x :effect (p)))")
    assert not cyclic.is_subtype("a", "cup") and cyclic.is_subtype("a", "b")
    p = parse_problem(PROBLEM, d)
    s = d.ground("GO", ("HOME", "T1"), p, index=3)
    assert (s.index, s.action, s.display, s.args, str(s)) == (3, "go", "Go", ("home", "t1"),
                                                              "(Go home t1)")
    assert s.pre == {("at", "home")} and s.add == {("at", "t1")} and s.delete == {("at", "home")}
    for args, message in [(("home",), r"\(Go home\): takes 2 arguments"),
                          (("home", "mars"), r"\(Go home mars\): unknown object 'mars'"),
                          (("home", "c1"), r"c1 is a cup, not a place"),
                          (("home", "hall"), r"hall is a object, not a place")]:
        with pytest.raises(ValueError, match=message):
            d.ground("go", args, p)
    with pytest.raises(ValueError, match=r"domain d: no action 'fly' \(it has Go\)"):
        d.ground("fly", ("home", "t1"), p)
    nullary = parse_domain("(define (domain n) (:predicates (p)) (:action Wait :effect (p)))")
    assert str(nullary.ground("wait", (), parse_problem(
        "(define (problem q) (:domain n) (:goal (p)))", nullary))) == "(Wait)"


def test_token_positions_across_lines_tabs_and_comments() -> None:
    text = "; a comment with ( and )\n(define\t(domain x) ; more )\n\n  (:predicates (p))  )"
    [top] = parse_sexprs(text)
    assert isinstance(top, SList) and (top.line, top.col) == (2, 1)
    define, head, preds = top.items
    assert define == Sym("define", "define", 2, 2)
    assert isinstance(head, SList) and (head.line, head.col) == (2, 9)
    assert head.items[1] == Sym("x", "x", 2, 17)
    assert isinstance(preds, SList) and (preds.line, preds.col) == (4, 3)
    assert preds.items[0] == Sym(":predicates", ":predicates", 4, 4)
    assert parse_sexprs("(A;b\nc)")[0].items == [Sym("a", "A", 1, 2), Sym("c", "c", 2, 1)]  # type: ignore[union-attr]
    assert parse_sexprs("") == [] and parse_sexprs("; only (a comment)") == []


DOMAIN_ERRORS = [
    ("(define (domain d)))", (1, 20), "unbalanced ')'"),
    ("foo (define (domain d))", (1, 1), "symbol 'foo' outside any '(...)'"),
    ("", (1, 1), "no '(define (domain ...) ...)' found"),
    ("(define (domain d) (:action a)) (x)", (1, 33), "text after the end of the definition"),
    ("(definx (domain d))", (1, 1), "expected (define ...)"),
    ("(define)", (1, 1), "expected (define ...)"),
    ("((define) (domain d))", (1, 1), "expected (define ...)"),
    ("(define (problem d) (:action a))", (1, 9), "expected (domain NAME)"),
    ("(define (domain) (:action a))", (1, 9), "expected (domain NAME)"),
    ("(define (domain (d)) (:action a))", (1, 17), "expected a domain name, got a list"),
    ("(define (domain d) foo)", (1, 20), "expected a section such as (:predicates ...) in '(...)', got 'foo'"),
    ("(define (domain d) (actions))", (1, 20), "expected a section such as (:predicates ...)"),
    ("(define (domain d) ())", (1, 20), "expected a section such as (:predicates ...)"),
    ("(define (domain d) ((:types)))", (1, 20), "expected a section such as (:predicates ...)"),
    ("(define (domain d) (:requirements (:strips)))", (1, 35), "expected a requirement, got a list"),
    ("(define (domain d) (:types ?x))", (1, 28), "expected a name, got the variable '?x'"),
    ("(define (domain d) (:types a -))", (1, 30), "'-' must be followed by a type"),
    ("(define (domain d) (:types - a))", (1, 28), "'-' without names before it"),
    ("(define (domain d) (:types a - (either b c)))", (1, 32), "expected a type ('either' types"),
    ("(define (domain d) (:constants ?c))", (1, 32), "expected a name, got the variable '?c'"),
    ("(define (domain d) (:predicates ()))", (1, 33), "empty predicate"),
    ("(define (domain d) (:predicates (p) (p)))", (1, 38), "predicate p declared twice"),
    ("(define (domain d) (:predicates (p x)))", (1, 36), "expected a variable ?name, got 'x'"),
    ("(define (domain d) (:predicates p))", (1, 33), "expected a predicate (name ?arg - type ...)"),
    ("(define (domain d) (:predicates (p)) (:action))", (1, 38), "(:action NAME ...) needs a name"),
    ("(define (domain d) (:predicates (p)) (:action a :parameters))", (1, 38),
     "action a: keys and values must come in pairs"),
    ("(define (domain d) (:predicates (p)) (:action a :pre (p)))", (1, 49), "action a: unknown key :pre"),
    ("(define (domain d) (:predicates (p)) (:action a :parameters (?x - thing) :effect (p)))",
     (1, 61), "action a: undeclared type thing"),
    ("(define (domain d) (:predicates (p)) (:action a :effect (p)) (:action a :effect (p)))",
     (1, 62), "action a defined twice"),
    ("(define (domain d) (:predicates (p ?x)) (:action a :parameters (?x) :effect (p)))",
     (1, 77), "action a: (p ...) takes 1 arguments, got 0"),
    ("(define (domain d) (:predicates (p ?x)) (:action a :parameters (?x) :effect (p k)))",
     (1, 80), "action a: unknown constant k"),
    ("(define (domain d) (:predicates (p)) (:action a :effect (not (p) (p))))", (1, 57),
     "(not ...) takes one atom"),
    ("(define (domain d) (:predicates (p)) (:action a :effect (and ())))", (1, 62),
     "empty an effect atom"),
    ("(define (domain d) (:predicates (p)) (:action a :effect ((p))))", (1, 58),
     "expected a predicate name, got a list"),
    ("(define (domain d) (:predicates (p)) (:action a :effect (not (or (p)))))", (1, 62),
     "action a: 'or' is not allowed here"),
    ("(define (domain d) (:functions (f)))", (1, 21), "section :functions is not supported"),
    ("; c (\n(define (domain d) ; x )\n\t(:predicates (p)) (:bad))", (3, 21),
     "section :bad is not supported"),
]


@pytest.mark.parametrize("text,where,message", DOMAIN_ERRORS)
def test_domain_refusals(text: str, where: tuple[int, int], message: str) -> None:
    with pytest.raises(PddlError) as e:
        parse_domain(text, "x.pddl")
    assert (e.value.source, e.value.line, e.value.col) == ("x.pddl", *where), str(e.value)
    assert e.value.message.startswith(message), e.value.message
    assert str(e.value) == f"x.pddl:{where[0]}:{where[1]}: {e.value.message}"


PROBLEM_ERRORS = [
    ("(define (problem p) (:objects a - place) (:goal (at a)))", (1, 18), "problem p has no :domain"),
    ("(define (problem p) (:domain d))", (1, 18), "problem p has no :goal"),
    ("(define (problem p) (:domain) (:goal (free)))", (1, 21), "problem is for domain ?, not d"),
    ("(define (problem p) (:domain e) (:goal (free)))", (1, 21), "problem is for domain e, not d"),
    ("(define (problem p) (:domain d) (:objects a - thing) (:goal (free)))", (1, 43),
     "object a: undeclared type thing"),
    ("(define (problem p) (:domain d) (:objects a b a - place) (:goal (free)))", (1, 47),
     "object a declared twice"),
    ("(define (problem p) (:domain d) (:init (near home)) (:goal (free)))", (1, 40),
     "undeclared predicate near (domain d)"),
    ("(define (problem p) (:domain d) (:init (at)) (:goal (free)))", (1, 40),
     "(at ...) takes 1 arguments, got 0"),
    ("(define (problem p) (:domain d) (:init (at nowhere)) (:goal (free)))", (1, 44),
     "unknown object nowhere"),
    ("(define (problem p) (:domain d) (:objects c - cup) (:init (at c)) (:goal (free)))",
     (1, 63), "c is a cup, but (at ...) wants a place"),
    ("(define (problem p) (:domain d) (:goal (free) (free)))", (1, 33),
     "(:goal ...) takes one condition"),
    ("(define (problem p) (:domain d) (:metric minimize) (:goal (free)))", (1, 34),
     "section :metric is not supported"),
    ("(define (problem p) (:domain d) (:init (at ?x)) (:goal (free)))", (1, 44),
     "unknown object ?x"),
    ("(define (domain p) (:domain d))", (1, 9), "expected (problem NAME)"),
]


@pytest.mark.parametrize("text,where,message", PROBLEM_ERRORS)
def test_problem_refusals(text: str, where: tuple[int, int], message: str) -> None:
    d = parse_domain(DOMAIN)
    with pytest.raises(PddlError) as e:
        parse_problem(text, d, "p.pddl")
    assert (e.value.source, e.value.line, e.value.col) == ("p.pddl", *where), str(e.value)
    assert e.value.message.startswith(message), e.value.message


def test_problem_text_and_facts() -> None:
    text = problem_text("n", "d", {"a": "place", "b": "place", "c": "cup"},
                        [("at", "a"), ("free",)], [("at", "b")], comment="x\ny")
    assert text == ("; x\n; y\n(define (problem n) (:domain d)\n  (:objects a b - place c - cup)\n"
                    "  (:init\n    (at a)\n    (free)\n  )\n  (:goal (and (at b))))\n")
    assert problem_text("n", "d", {}, [], []).startswith("(define (problem n) (:domain d)")
    assert fact_str(("at", "a"), {"a": "A"}) == "(at A)" and fact_str(("free",)) == "(free)"
    # what problem_text writes reads back
    d = parse_domain(DOMAIN)
    p = parse_problem(problem_text("n", "d", {"t1": "table", "c1": "cup"},
                                   [("on", "c1", "t1"), ("at", "home")], [("at", "t1")]), d)
    assert p.init == {("on", "c1", "t1"), ("at", "home")} and p.goal == {("at", "t1")}


# --- parentheses: where the missing or extra one is -------------------------------------------

KITCHEN_LINES = [
    "(define (domain k)",                                                 # 1
    "  (:requirements :strips :typing)",                                  # 2
    "  (:types place cup - object table - place)",                        # 3
    "  (:predicates",                                                     # 4
    "    (at ?p - place)",                                                # 5
    "    (on ?c - cup ?t - table)",                                       # 6
    "    (holding ?c - cup))",                                            # 7
    "  (:action grip",                                                    # 8
    "    :parameters (?c - cup ?t - table)",                              # 9
    "    :precondition (and (at ?t) (on ?c ?t))",                         # 10
    "    :effect (and (holding ?c) (not (on ?c ?t))))",                   # 11
    "  (:action put",                                                     # 12
    "    :parameters (?c - cup ?t - table)",                              # 13
    "    :precondition (and (at ?t) (holding ?c))",                       # 14
    "    :effect (and (on ?c ?t) (not (holding ?c)))))",                  # 15
]


def kitchen_text(line: int, old: str, new: str) -> str:
    lines = list(KITCHEN_LINES)
    assert old in lines[line - 1]
    lines[line - 1] = lines[line - 1].replace(old, new, 1)
    return "\n".join(lines) + "\n"


def test_the_kitchen_text_reads() -> None:
    d = parse_domain(kitchen_text(1, "(", "("), "k.pddl")
    assert set(d.actions) == {"grip", "put"} and d.warnings == []


@pytest.mark.parametrize("line, old, new, where, why", [
    # (:predicates never closed: the (:action ...) on line 8 is inside it
    (7, "(holding ?c - cup))", "(holding ?c - cup)", (4, 3),
     "(:action ...) at 8:3 is inside it"),
    # the precondition's (and never closed: grip's :effect is inside it
    (10, "(on ?c ?t))", "(on ?c ?t)", (10, 19), ":effect at 11:5 is inside it"),
    # grip never closed: put is inside it
    (11, "(not (on ?c ?t))))", "(not (on ?c ?t)))", (8, 3),
     "(:action ...) at 12:3 is inside it"),
    # :parameters never closed: :precondition is inside it
    (13, "?t - table)", "?t - table", (13, 17), ":precondition at 14:5 is inside it"),
    # an atom never closed in the predicates: the next predicate's line is not indented in it
    (5, "(at ?p - place)", "(at ?p - place", (5, 5), "line 6 is not indented inside it"),
    # the last ')' missing: only (define ...) is left open, with no evidence against another
    (15, "(holding ?c)))))", "(holding ?c))))", (1, 1), ""),
])
def test_a_missing_paren_names_the_open_paren(line: int, old: str, new: str,
                                              where: tuple[int, int], why: str) -> None:
    with pytest.raises(PddlError) as e:
        parse_domain(kitchen_text(line, old, new), "k.pddl")
    assert (e.value.line, e.value.col) == where, str(e.value)
    assert e.value.message == "'(' is never closed" + (f": {why}" if why else "")


@pytest.mark.parametrize("line, old, new, where, message", [
    # an extra ')' after the predicates ends the definition; grip and put follow it, and the
    # ')' of the definition at the end is then unbalanced
    (7, "(holding ?c - cup))", "(holding ?c - cup)))", (7, 24),
     "extra ')': it ends the definition opened at 1:1 early"),
    # an extra ')' in grip's effect ends the definition; put's closing ')' is then unbalanced
    (11, "(not (on ?c ?t))))", "(not (on ?c ?t)))))", (11, 49),
     "extra ')': it ends the definition opened at 1:1 early"),
    # an extra ')' after grip's precondition ends the action before its :effect
    (10, "(on ?c ?t))", "(on ?c ?t)))", (10, 43),
     "extra ')': it ends the (:action ...) opened at 8:3 before its :effect at 11:5"),
    # an extra ')' at the very end is its own position
    (15, "(holding ?c)))))", "(holding ?c))))))", (15, 50), "unbalanced ')'"),
])
def test_an_extra_paren_names_itself(line: int, old: str, new: str, where: tuple[int, int],
                                     message: str) -> None:
    with pytest.raises(PddlError) as e:
        parse_domain(kitchen_text(line, old, new), "k.pddl")
    assert (e.value.line, e.value.col) == where, str(e.value)
    assert e.value.message == message


def test_a_problem_with_a_missing_paren() -> None:
    d = parse_domain(kitchen_text(1, "(", "("))
    text = ("(define (problem p) (:domain k)\n  (:objects c1 - cup t1 t2 - table\n"
            "  (:init (at t1) (on c1 t1))\n  (:goal (and (on c1 t2))))\n")
    with pytest.raises(PddlError) as e:
        parse_problem(text, d, "p.pddl")
    assert (e.value.line, e.value.col, e.value.message) == (
        2, 3, "'(' is never closed: (:init ...) at 3:3 is inside it")


def test_balanced_texts_keep_the_readers_own_errors() -> None:
    """The evidence only counts when the parentheses do not balance: a section nested inside a
    list that is closed is the reader's ordinary error at that list."""
    with pytest.raises(PddlError, match="expected a section") as e:
        parse_domain("(define (domain d)\n  ((:types a)))")
    assert (e.value.line, e.value.col) == (2, 3)
    # a flat layout is fine when the text balances
    d = parse_domain("(define (domain d)\n(:predicates (p))\n(:action a\n:effect (p)))")
    assert set(d.actions) == {"a"}


# --- requirements -------------------------------------------------------------------------------

def test_unused_requirements_are_warnings() -> None:
    text = kitchen_text(2, ":strips :typing", ":strips :typing :adl :equality :conditional-effects")
    d = parse_domain(text, "k.pddl")
    assert d.warnings == [
        "k.pddl:2:34: warning: requirement :adl is declared but never used (accepted)",
        "k.pddl:2:39: warning: requirement :equality is declared but never used (accepted)",
        "k.pddl:2:49: warning: requirement :conditional-effects is declared but never used "
        "(accepted)"]
    assert set(d.actions) == {"grip", "put"}
    # used: no warning for them (:adl covers the negation and the equality here)
    used = text.replace("(and (at ?t) (on ?c ?t))", "(and (at ?t) (on ?c ?t) (not (holding ?c)) "
                                                    "(not (= ?t ?t)))")
    assert parse_domain(used, "k.pddl").warnings == [
        "k.pddl:2:49: warning: requirement :conditional-effects is declared but never used "
        "(accepted)"]
    # :typing declared in a domain without types is unused as well
    assert parse_domain("(define (domain n) (:requirements :strips :typing) (:predicates (p))"
                        " (:action a :effect (p)))", "n.pddl").warnings == [
        "n.pddl:1:43: warning: requirement :typing is declared but never used (accepted)"]
    assert parse_domain("(define (domain n) (:requirements :typing) (:predicates (p ?x))"
                        " (:action a :parameters (?x) :effect (p ?x)))", "n.pddl").warnings == [
        "n.pddl:1:35: warning: requirement :typing is declared but never used (accepted)"]
    assert parse_domain("(define (domain n) (:requirements :typing) (:types t) (:predicates (p))"
                        " (:action a :parameters (?x - t) :effect (p)))").warnings == []


def test_constructs_used_without_their_requirement_are_warnings() -> None:
    text = ("(define (domain d) (:requirements :strips) (:predicates (p) (q))\n"
            " (:action a :parameters (?x ?y) :precondition (and (not (p)) (not (= ?x ?y)))"
            " :effect (q)))")
    assert parse_domain(text, "d.pddl").warnings == [
        "d.pddl:2:52: warning: negation is used but :negative-preconditions is not declared in "
        "(:requirements ...)",
        "d.pddl:2:67: warning: equality is used but :equality is not declared in "
        "(:requirements ...)"]


@pytest.mark.parametrize("text, where, message", [
    ("(define (domain d) (:requirements :strips :stripes))", (1, 43),
     "unknown requirement :stripes (this reader supports :strips :typing "
     ":negative-preconditions :equality)"),
    ("(define (domain d) (:requirements :adl) (:predicates (p))\n (:action a :precondition"
     " (or (p) (p)) :effect (p)))", (2, 27), "action a: 'or' is not allowed here (STRIPS subset:"
     " conjunctions of atoms) (it needs :disjunctive-preconditions, which this reader does not "
     "support)"),
    ("(define (domain d) (:predicates (p))\n (:action a :effect (when (p) (p))))", (2, 21),
     "action a: 'when' is not allowed here (STRIPS subset: conjunctions of atoms) (it needs "
     ":conditional-effects, which this reader does not support)"),
    ("(define (domain d) (:predicates (p))\n (:action a :precondition (forall (?x) (p))"
     " :effect (p)))", (2, 27), "action a: 'forall' is not allowed here"),
    ("(define (domain d) (:predicates (p)) (:functions (f)))", (1, 39),
     "section :functions is not supported in this STRIPS subset (it needs :numeric-fluents, "
     "which this reader does not support)"),
    ("(define (domain d) (:predicates (p))\n (:action a :effect (not (= a a))))", (2, 26),
     "action a: '=' is not allowed here"),
    ("(define (domain d) (:predicates (p))\n (:action a :precondition (not (not (p)))"
     " :effect (p)))", (2, 32), "action a: 'not' is not allowed here"),
    ("(define (domain d) (:predicates (p))\n (:action a :precondition (= ?x) :effect (p)))",
     (2, 27), "action a: (= ...) takes 2 arguments, got 1"),
    ("(define (domain d) (:predicates (p))\n (:action a :precondition (= ?x ?x) :effect (p)))",
     (2, 30), "action a: unknown variable ?x"),
    ("(define (domain d) (:predicates (p))\n (:action a :precondition (not (p) (p)) :effect"
     " (p)))", (2, 27), "(not ...) takes one atom"),
])
def test_unsupported_constructs_name_their_requirement(text: str, where: tuple[int, int],
                                                      message: str) -> None:
    with pytest.raises(PddlError) as e:
        parse_domain(text, "x.pddl")
    assert (e.value.line, e.value.col) == where, str(e.value)
    assert e.value.message.startswith(message), e.value.message


# --- negation and equality ----------------------------------------------------------------------

NEG_DOMAIN = """(define (domain n) (:requirements :strips :typing :negative-preconditions :equality)
 (:types place)
 (:constants home - place)
 (:predicates (at ?p - place) (blocked ?p - place) (done))
 (:action go :parameters (?a ?b - place)
   :precondition (and (at ?a) (not (blocked ?b)) (not (= ?a ?b)))
   :effect (and (at ?b) (not (at ?a))))
 (:action finish :parameters (?p - place)
   :precondition (and (at ?p) (= ?p home))
   :effect (done)))"""


def test_negated_atoms_and_equalities_are_read_and_grounded() -> None:
    d = parse_domain(NEG_DOMAIN, "n.pddl")
    assert d.warnings == []
    go, finish = d.actions["go"], d.actions["finish"]
    assert [(a.predicate, a.args) for a in go.pre] == [("at", ("?a",))]
    assert [(a.predicate, a.args) for a in go.pre_neg] == [("blocked", ("?b",))]
    assert (go.equal, go.not_equal) == ([], [("?a", "?b")])
    assert (finish.equal, finish.not_equal) == ([("?p", "home")], [])
    assert d.negated_predicates == {"blocked"} and d.uses_equality
    assert (go.line, go.col) == (5, 2)
    p = parse_problem("(define (problem q) (:domain n) (:objects x y - place)\n"
                      " (:init (at x) (blocked y)) (:goal (and (done) (not (blocked x)))))", d)
    assert p.goal == {("done",)} and p.goal_neg == {("blocked", "x")}
    s = d.ground("go", ("x", "home"), p, 1)
    assert s.pre == {("at", "x")} and s.pre_neg == {("blocked", "home")}
    with pytest.raises(ValueError, match=r"\(go x x\): precondition \(not \(= \?a \?b\)\) does "
                                         r"not hold"):
        d.ground("go", ("x", "x"), p)
    assert d.ground("finish", ("home",), p).pre == {("at", "home")}
    with pytest.raises(ValueError, match=r"\(finish y\): precondition \(= \?p home\) does not "
                                         r"hold"):
        d.ground("finish", ("y",), p)
    # the domain without negation or equality uses neither
    plain = parse_domain(DOMAIN)
    assert plain.negated_predicates == set() and not plain.uses_equality


@pytest.mark.parametrize("goal, where, message", [
    ("(= x y)", (1, 63), "'=' is not allowed in a goal atom"),
    ("(not (= x y))", (1, 68), "'=' is not allowed in a negated goal atom"),
    ("(not (done) (done))", (1, 63), "(not ...) takes one atom"),
    ("(or (done))", (1, 63), "'or' is not allowed in a goal atom (it needs "
                             ":disjunctive-preconditions"),
])
def test_goal_refusals(goal: str, where: tuple[int, int], message: str) -> None:
    d = parse_domain(NEG_DOMAIN)
    with pytest.raises(PddlError) as e:
        parse_problem(f"(define (problem q) (:domain n) (:objects x y - place) (:goal {goal}))",
                      d, "q.pddl")
    assert (e.value.line, e.value.col) == where, str(e.value)
    assert e.value.message.startswith(message), e.value.message


def test_problem_requirements_are_checked_and_accepted() -> None:
    d = parse_domain(NEG_DOMAIN)
    p = parse_problem("(define (problem q) (:domain n) (:requirements :strips :adl)"
                      " (:goal (done)))", d)
    assert p.goal == {("done",)}
    with pytest.raises(PddlError, match="unknown requirement :fast"):
        parse_problem("(define (problem q) (:domain n) (:requirements :fast) (:goal (done)))", d)


# --- where an unbalanced text is blamed (parse_sexprs' evidence, one case each) ---------------

@pytest.mark.parametrize("text, single, where, message", [
    # a line no deeper than the line its list opened on; the first line may be indented too
    ("   (a (b\n  c)", False, (1, 7), "'(' is never closed: line 2 is not indented inside it"),
    # indentation counts the line's first token only: (b opens at column 6 of a line indented 2
    ("(d\n  (a (b\n   c)\n", False, (2, 3), "'(' is never closed"),
    # the outermost list is exempt: sections at column 1 are common
    ("(define\n(a b)", False, (1, 1), "'(' is never closed"),
    # a ')' at its list's own indentation is the usual layout; one shallower is evidence
    ("(d\n  (a\n  )\n  (b\n", False, (4, 3), "'(' is never closed"),
    ("(d\n  (a\n )\n  (b\n", False, (2, 3),
     "'(' is never closed: line 3 is not indented inside it"),
    ("(d\n    (a\n  )\n  (b\n", False, (2, 5),
     "'(' is never closed: line 3 is not indented inside it"),
    # a symbol one column deeper is inside; at the list's indentation it is not
    ("(d\n  (a\n   b)\n  (c\n", False, (4, 3), "'(' is never closed"),
    ("(d\n  (a\n  b)\n  (c\n", False, (2, 3),
     "'(' is never closed: line 3 is not indented inside it"),
    # an action key right after a list's head: the list (and ...) is blamed
    ("(a (and :effect", False, (1, 4), "'(' is never closed: :effect at 1:9 is inside it"),
    # an (:action ...) closed just before its key: that ')' is the extra one, even when the
    # action has no name or a list in its place
    ("(d (:action) :effect ()))", True, (1, 12),
     "extra ')': it ends the (:action ...) opened at 1:4 before its :effect at 1:14"),
    ("(d (:action (x) :parameters ()) :effect ()))", True, (1, 31),
     "extra ')': it ends the (:action ...) opened at 1:4 before its :effect at 1:33"),
    # a symbol between the closed action and the key: no evidence of an early ')'
    ("(d (:action a :parameters (x)) zz :effect (p)))", False, (1, 47), "unbalanced ')'"),
])
def test_where_an_unbalanced_text_is_blamed(text: str, single: bool, where: tuple[int, int],
                                            message: str) -> None:
    with pytest.raises(PddlError) as e:
        parse_sexprs(text, "t.pddl", single=single)
    assert (e.value.source, e.value.line, e.value.col, e.value.message) == ("t.pddl", *where,
                                                                            message)


def test_a_section_after_an_early_end_of_the_definition() -> None:
    """Balanced, but the domain's ')' came before a section: that ')' is the extra one (and
    the missing '(' later balanced it); text that is no section is just text after the end."""
    with pytest.raises(PddlError) as e:
        parse_domain("(define (domain d) (:requirements :strips) (:predicates (p)))\n"
                     "(:action a :effect (p))", "d.pddl")
    assert (e.value.line, e.value.col, e.value.message) == (
        1, 61, "extra ')': it ends the definition opened at 1:1 before (:action ...) at 2:1")
    with pytest.raises(PddlError) as e:
        parse_domain("(define (domain d) (:predicates (p)) (:action a :effect (p)))\n(x)", "d.pddl")
    assert (e.value.line, e.value.col, e.value.message) == (
        2, 1, "text after the end of the definition")


PQ_DOMAIN = ("(define (domain d) (:requirements :strips) (:predicates (p ?x))"
             " (:action a :parameters (?x) :effect (p ?x)))")


def test_a_problem_ended_early_and_empty_atoms() -> None:
    d = parse_domain(PQ_DOMAIN)
    # a problem is one definition too: its early ')' is named, not the last one
    with pytest.raises(PddlError) as e:
        parse_problem("(define (problem q) (:domain d) (:objects o))\n"
                      "  (:init (p o)) (:goal (p o)))", d, "q.pddl")
    assert (e.value.line, e.value.col, e.value.message) == (
        1, 45, "extra ')': it ends the definition opened at 1:1 early")
    for text, where, what in [
            ("(define (problem q) (:domain d) (:objects o) (:init () (p o)) (:goal (p o)))",
             (1, 53), "an initial fact"),
            ("(define (problem q) (:domain d) (:objects o) (:init (p o)) (:goal (and () (p o))))",
             (1, 72), "a goal atom")]:
        with pytest.raises(PddlError) as e:
            parse_problem(text, d, "q.pddl")
        assert (e.value.line, e.value.col, e.value.message) == (*where, f"empty {what}")


def test_a_types_section_uses_typing() -> None:
    """(:types ...) alone, with untyped predicates and parameters, uses :typing."""
    assert parse_domain("(define (domain n) (:requirements :strips :typing) (:types room)"
                        " (:predicates (p)) (:action a :effect (p)))").warnings == []


@pytest.mark.parametrize("text, where, message", [
    # a predicate's or constant's type must be declared in (:types ...), like a parameter's
    ("(define (domain d) (:requirements :strips :typing) (:predicates (at ?p - place))"
     " (:action a :parameters (?x) :effect (at ?x)))", (1, 69),
     "predicate at: undeclared type place"),
    ("(define (domain d) (:requirements :typing) (:predicates (p ?x ?y - object ?z - room))"
     " (:action a :effect (p)))", (1, 75), "predicate p: undeclared type room"),
    ("(define (domain d) (:requirements :typing) (:constants Home - place) (:predicates (p))"
     " (:action a :effect (p)))", (1, 56), "constant Home: undeclared type place"),
    # declared after its use is not declared yet (sections are read in order)
    ("(define (domain d) (:requirements :typing) (:predicates (at ?p - place)) (:types place)"
     " (:action a :effect (p)))", (1, 61), "predicate at: undeclared type place"),
])
def test_undeclared_types_of_predicates_and_constants(text: str, where: tuple[int, int],
                                                       message: str) -> None:
    with pytest.raises(PddlError) as e:
        parse_domain(text, "d.pddl")
    assert (e.value.line, e.value.col, e.value.message) == (*where, message)
    # declared, they read (and object needs no declaration)
    fixed = text.replace("(:requirements", "(:types place room) (:requirements").replace(
        " (:types place)", "").replace("(:action a :effect (p))", "(:action a :effect (and))")
    assert parse_domain(fixed, "d.pddl").warnings == []

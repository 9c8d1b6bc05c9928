"""Property tests (hypothesis) of the causal-link extractor (subgoal.planning.causal_links)
against brute force on random small STRIPS plans, steps that delete and re-add a fact included.

The brute force knows only STRIPS semantics: a step applies to a state as (state - delete) | add
(a fact both deleted and added holds afterwards), a plan is valid when every step's precondition
and the goal hold where they are needed. From that alone:

  * the extractor raises InvalidPlan exactly for the invalid plans;
  * each consumed fact's producer is the latest step before the consumer that adds it, or the
    initial state;
  * the threats are the steps (other than producer and consumer) that delete a linked fact
    without re-adding it, demoted before the producer or promoted after the consumer;
  * the reported orderings are a transitive reduction of the order those links and threats
    impose (same closure, no edge implied by the others);
  * every order of the steps that the partial order allows (all permutations tried) is a valid
    plan, `linearisations` lists exactly those orders, and `precedes` / `unordered_pairs` agree
    with the closure."""

from __future__ import annotations

import itertools

import pytest
from hypothesis import given
from hypothesis import strategies as st

from hypothesis_settings import PROPERTY
from subgoal.planning.causal_links import (CausalLink, CausalStructure, InvalidPlan, Threat,
                                           causal_links, linearisations)
from subgoal.planning.strips import GroundStep

FACTS = [("p",), ("q",), ("at", "a"), ("at", "b"), ("r", "a", "b")]


def apply(state: frozenset, s: GroundStep) -> frozenset:
    return (state - s.delete) | s.add


def runs(steps: list[GroundStep], order: list[int], init: frozenset, goal: frozenset) -> bool:
    state = init
    for k in order:
        s = steps[k - 1]
        if not s.pre <= state:
            return False
        state = apply(state, s)
    return goal <= state


def closure(edges: set, size: int) -> set:
    reach = {a: {b for x, b in edges if x == a} for a in range(size)}
    changed = True
    while changed:
        changed = False
        for a in range(size):
            more = set().union(*(reach[b] for b in reach[a])) - reach[a] if reach[a] else set()
            if more:
                reach[a] |= more
                changed = True
    return {(a, b) for a in range(size) for b in reach[a]}


subsets = st.sets(st.sampled_from(FACTS), max_size=3).map(frozenset)


@st.composite
def plans(draw: st.DrawFn) -> tuple[list[GroundStep], frozenset, frozenset]:
    """A random plan of 1..5 steps; mostly valid (preconditions drawn from the state the plan
    has reached), some not (a precondition or goal drawn from all facts). A third of the steps
    delete a fact and add it again."""
    init = draw(subsets)
    valid = draw(st.integers(0, 4)) > 0
    state = init
    steps = []
    for k in range(1, draw(st.integers(1, 5)) + 1):
        pool = sorted(state) if valid else FACTS
        pre = frozenset(draw(st.sets(st.sampled_from(pool), max_size=3))) if pool else frozenset()
        delete = draw(subsets)
        add = draw(subsets)
        if delete and draw(st.integers(0, 2)) == 0:   # deletes and re-adds a fact
            add = add | {draw(st.sampled_from(sorted(delete)))}
        s = GroundStep(k, f"a{k}", f"A{k}", (), pre, add, delete)
        steps.append(s)
        state = apply(state, s)
    pool = sorted(state) if valid else FACTS
    goal = frozenset(draw(st.sets(st.sampled_from(pool), max_size=3))) if pool else frozenset()
    return steps, init, goal


def brute_links(steps: list[GroundStep], init: frozenset, goal: frozenset) -> set[CausalLink]:
    n = len(steps)
    out = set()
    for c, pre in [(s.index, s.pre) for s in steps] + [(n + 1, goal)]:
        for f in pre:
            adders = [k for k in range(1, c) if f in steps[k - 1].add]
            out.add(CausalLink(max(adders) if adders else 0, c, f))
    return out


def brute_threats(steps: list[GroundStep], links: set[CausalLink]) -> set[Threat]:
    out = set()
    for l in links:
        for t in steps:
            if t.index in (l.producer, l.consumer) or l.fact not in t.delete - t.add:
                continue
            assert not l.producer < t.index < l.consumer     # the plan would not be valid
            out.add(Threat(t.index, l, "demotion" if t.index < l.producer else "promotion"))
    return out


@PROPERTY
@given(plan=plans())
def test_causal_links_match_brute_force(plan) -> None:
    steps, init, goal = plan
    n = len(steps)
    if not runs(steps, list(range(1, n + 1)), init, goal):
        with pytest.raises(InvalidPlan):
            causal_links(steps, init, goal)
        return
    cs = causal_links(steps, init, goal)
    links = brute_links(steps, init, goal)
    assert set(cs.links) == links and len(cs.links) == len(links)
    assert set(cs.threats) == brute_threats(steps, links) and cs.threats == sorted(cs.threats)
    for l in links:
        assert cs.producer(l.consumer, l.fact) == l.producer
    for k in range(n + 2):
        assert set(cs.links_from(k)) == {l for l in links if l.producer == k}
        assert set(cs.links_into(k)) == {l for l in links if l.consumer == k}
    # the order: links, threat resolutions, 0 first and n + 1 last
    edges = {(0, k) for k in range(1, n + 2)} | {(k, n + 1) for k in range(1, n + 1)}
    edges |= {(l.producer, l.consumer) for l in links}
    edges |= {t.ordering for t in cs.threats}
    full = closure(edges, n + 2)
    assert closure(set(cs.orderings), n + 2) == full
    for e in cs.orderings:                                 # nothing redundant
        assert closure(set(cs.orderings) - {e}, n + 2) != full
    assert cs.orderings == sorted(cs.orderings)
    for a in range(n + 2):
        for b in range(n + 2):
            assert cs.precedes(a, b) == ((a, b) in full)
    assert cs.unordered_pairs() == [(a, b) for a in range(1, n + 1) for b in range(a + 1, n + 1)
                                    if (a, b) not in full and (b, a) not in full]
    # every order the partial order allows executes; linearisations lists exactly those
    allowed = [list(p) for p in itertools.permutations(range(1, n + 1))
               if all((p[j], p[i]) not in full for i in range(n) for j in range(i + 1, n))]
    assert all(runs(steps, order, init, goal) for order in allowed)
    assert linearisations(cs) == allowed
    assert linearisations(cs, limit=1) == allowed[:1]


def test_a_step_that_deletes_and_re_adds_a_fact() -> None:
    """Step 2 deletes (p) and adds it again: it produces (p) for step 3 and threatens no link on
    (p), so it may run anywhere relative to step 1's consumer; step 4 deletes (p) for good and
    must wait for step 3."""
    p, q = ("p",), ("q",)
    steps = [GroundStep(1, "a", "a", (), frozenset({p}), frozenset({q}), frozenset()),
             GroundStep(2, "b", "b", (), frozenset(), frozenset({p}), frozenset({p})),
             GroundStep(3, "c", "c", (), frozenset({p, q}), frozenset(), frozenset()),
             GroundStep(4, "d", "d", (), frozenset(), frozenset(), frozenset({p}))]
    cs = causal_links(steps, {p}, {q})
    assert set(cs.links) == {CausalLink(0, 1, p), CausalLink(2, 3, p), CausalLink(1, 3, q),
                             CausalLink(1, 5, q)}
    assert [(t.step, t.link, t.resolution) for t in cs.threats] == [
        (4, CausalLink(0, 1, p), "promotion"), (4, CausalLink(2, 3, p), "promotion")]
    assert not cs.precedes(1, 2) and not cs.precedes(2, 1)   # the re-adding step is no threat
    assert (1, 2) in cs.unordered_pairs()
    assert linearisations(cs) == [[1, 2, 3, 4], [2, 1, 3, 4]]


# --- the partial order alone: random orders of the steps, pseudo-steps, names and limits -------

def bare(k: int) -> GroundStep:
    return GroundStep(k, f"a{k}", f"A{k}", (), frozenset(), frozenset(), frozenset())


def reduction(edges: set, size: int) -> list[tuple[int, int]]:
    full = closure(edges, size)
    return sorted((a, b) for a, b in full
                  if not any((a, k) in full and (k, b) in full for k in range(size)))


@st.composite
def orders(draw: st.DrawFn) -> tuple[int, set]:
    """A random partial order of n = 1..5 steps that need not follow the step numbers (step 1
    may come after step 3): edges only forward along a random permutation, so it is acyclic."""
    n = draw(st.integers(1, 5))
    perm = draw(st.permutations(range(1, n + 1)))
    pairs = [(perm[i], perm[j]) for i in range(n) for j in range(i + 1, n)]
    return n, set(draw(st.lists(st.sampled_from(pairs), max_size=6))) if pairs else set()


@PROPERTY
@given(order=orders())
def test_an_order_of_the_steps_in_any_numbering_matches_brute_force(order) -> None:
    """The partial order's doc: 0 < every step < n + 1, any order between steps. Edges into
    step 1 and out of step n count like the others; linearisations are all permutations that
    respect the order, in lexicographic order, and unordered pairs are those without a path."""
    n, between = order
    edges = between | {(0, k) for k in range(1, n + 2)} | {(k, n + 1) for k in range(1, n + 1)}
    cs = CausalStructure([bare(k) for k in range(1, n + 1)], [], [], reduction(edges, n + 2))
    full = closure(edges, n + 2)
    allowed = [list(p) for p in itertools.permutations(range(1, n + 1))
               if all((p[j], p[i]) not in full for i in range(n) for j in range(i + 1, n))]
    assert linearisations(cs) == allowed
    for a in range(n + 2):
        for b in range(n + 2):
            assert cs.precedes(a, b) == ((a, b) in full)
    assert cs.unordered_pairs() == [(a, b) for a in range(1, n + 1) for b in range(a + 1, n + 1)
                                    if (a, b) not in full and (b, a) not in full]


def test_steps_ordered_against_their_numbers() -> None:
    """3 < 1 and 2 < 3 (against the numbering): the only linearisation is 2, 3, 1."""
    edges = {(0, 2), (2, 3), (3, 1), (1, 4)}
    cs = CausalStructure([bare(k) for k in (1, 2, 3)], [], [], sorted(edges))
    assert linearisations(cs) == [[2, 3, 1]]
    assert cs.unordered_pairs() == []
    assert cs.precedes(3, 1) and not cs.precedes(1, 3)


@pytest.mark.timeout(10)
def test_precedes_visits_each_step_once() -> None:
    """A ladder of 40 rungs (two steps each, every step before both of the next rung) has 2^40
    paths from its bottom; `precedes` searching a step it cannot reach must visit each step once,
    not each path (a search without its visited set never ends)."""
    rungs = 40
    n = 2 * rungs
    edges = {(0, 1), (0, 2)} | {(k, n + 1) for k in (n - 1, n)}
    for r in range(rungs - 1):
        for a in (2 * r + 1, 2 * r + 2):
            edges |= {(a, 2 * r + 3), (a, 2 * r + 4)}
    cs = CausalStructure([bare(k) for k in range(1, n + 1)], [], [], sorted(edges))
    assert not cs.precedes(1, 2)           # the two steps of the first rung: no path
    assert not cs.precedes(1, 0)
    assert cs.precedes(1, n) and cs.precedes(2, n + 1)


def test_goal_and_names_of_the_pseudo_steps() -> None:
    """Steps are 1..n, 0 the initial state and n + 1 the goal; listings name them so."""
    cs = causal_links([bare(1), bare(2)], set(), set())
    assert (cs.n, cs.goal) == (2, 3)
    assert [cs.name(k) for k in range(4)] == ["init", "1", "2", "goal"]
    empty = causal_links([], set(), set())
    assert (empty.n, empty.goal) == (0, 1)
    assert [empty.name(0), empty.name(1)] == ["init", "goal"]


def test_the_empty_plan() -> None:
    """No steps, no goal: the order is only init < goal; one (empty) linearisation; the goal's
    facts come from the initial state."""
    cs = causal_links([], set(), set())
    assert (cs.links, cs.threats, cs.orderings) == ([], [], [(0, 1)])
    assert cs.unordered_pairs() == [] and linearisations(cs) == [[]]
    assert cs.describe() == "causal links:\nthreats: none\npartial order: init < goal"
    p = ("p",)
    cs = causal_links([], {p}, {p})
    assert (cs.links, cs.orderings) == ([CausalLink(0, 1, p)], [(0, 1)])


def test_describe_lists_links_threats_and_the_order() -> None:
    """Step 2 re-adds (p) for step 3, step 4 deletes it after both of its links (promotions);
    the display map respells facts, the pseudo-steps are named init and goal."""
    p, q = ("p",), ("q",)
    steps = [GroundStep(1, "a", "a", (), frozenset({p}), frozenset({q}), frozenset()),
             GroundStep(2, "b", "b", (), frozenset(), frozenset({p}), frozenset({p})),
             GroundStep(3, "c", "c", (), frozenset({p, q}), frozenset(), frozenset()),
             GroundStep(4, "d", "d", (), frozenset(), frozenset(), frozenset({p}))]
    assert causal_links(steps, {p}, {q}).describe({"p": "P"}) == "\n".join([
        "causal links:",
        "  init --(P)--> 1",
        "     2 --(P)--> 3",
        "     1 --(q)--> 3",
        "     1 --(q)--> goal",
        "threats:",
        "  step 4 deletes (P) of link init->1: promotion, 1 < 4",
        "  step 4 deletes (P) of link 2->3: promotion, 3 < 4",
        "partial order: init < 1, init < 2, 1 < 3, 2 < 3, 3 < 4, 4 < goal"])


def test_a_demotion_threat() -> None:
    """Step 1 deletes (r), which step 2 adds again for step 3: step 1 must stay before the
    producer (demotion, 1 < 2)."""
    r = ("r",)
    steps = [GroundStep(1, "a", "a", (), frozenset(), frozenset(), frozenset({r})),
             GroundStep(2, "b", "b", (), frozenset(), frozenset({r}), frozenset()),
             GroundStep(3, "c", "c", (), frozenset({r}), frozenset(), frozenset())]
    cs = causal_links(steps, {r}, set())
    assert cs.links == [CausalLink(2, 3, r)]
    assert cs.threats == [Threat(1, CausalLink(2, 3, r), "demotion")]
    assert cs.threats[0].ordering == (1, 2)
    assert cs.orderings == [(0, 1), (1, 2), (2, 3), (3, 4)]
    assert cs.describe().splitlines()[2:4] == ["threats:",
                                               "  step 1 deletes (r) of link 2->3: demotion, 1 < 2"]


def test_linearisations_stop_at_the_default_limit_of_1000() -> None:
    """Seven unordered steps have 7! = 5040 orders: by default the first 1000 (lexicographic),
    all of them with a limit above 5040."""
    cs = causal_links([bare(k) for k in range(1, 8)], set(), set())
    allowed = [list(p) for p in itertools.permutations(range(1, 8))]
    assert linearisations(cs) == allowed[:1000]
    assert linearisations(cs, limit=5041) == allowed
    assert linearisations(cs, limit=999) == allowed[:999]


def test_refusals_of_the_extractor() -> None:
    """Steps out of order are refused; asking for a link that does not exist is a KeyError."""
    with pytest.raises(ValueError, match="numbered 1..n in order"):
        causal_links([bare(2)], set(), set())
    cs = causal_links([bare(1)], set(), set())
    with pytest.raises(KeyError, match="no causal link"):
        cs.producer(1, ("p",))


# --- negative preconditions: links that keep a fact false ----------------------------------------

def runs_neg(steps: list[GroundStep], order: list[int], init: frozenset, goal: frozenset,
             goal_neg: frozenset) -> bool:
    """STRIPS with negative preconditions: a step also needs its pre_neg false before it."""
    state = init
    for k in order:
        s = steps[k - 1]
        if not s.pre <= state or s.pre_neg & state:
            return False
        state = apply(state, s)
    return goal <= state and not goal_neg & state


@st.composite
def neg_plans(draw: st.DrawFn) -> tuple[list[GroundStep], frozenset, frozenset, frozenset]:
    """A random plan of 1..5 steps with positive and negative preconditions and goals: mostly
    valid (drawn from what holds, resp. does not hold, where they are needed), some not."""
    init = draw(subsets)
    valid = draw(st.integers(0, 4)) > 0
    state = init
    steps = []
    for k in range(1, draw(st.integers(1, 5)) + 1):
        pos = sorted(state) if valid else FACTS
        neg = sorted(set(FACTS) - state) if valid else FACTS
        pre = frozenset(draw(st.sets(st.sampled_from(pos), max_size=2))) if pos else frozenset()
        pre_neg = frozenset(draw(st.sets(st.sampled_from(neg), max_size=2))) if neg else frozenset()
        delete, add = draw(subsets), draw(subsets)
        if delete and draw(st.integers(0, 2)) == 0:   # deletes and re-adds a fact
            add = add | {draw(st.sampled_from(sorted(delete)))}
        s = GroundStep(k, f"a{k}", f"A{k}", (), pre, add, delete, pre_neg)
        steps.append(s)
        state = apply(state, s)
    pos = sorted(state) if valid else FACTS
    neg = sorted(set(FACTS) - state) if valid else FACTS
    goal = frozenset(draw(st.sets(st.sampled_from(pos), max_size=2))) if pos else frozenset()
    goal_neg = frozenset(draw(st.sets(st.sampled_from(neg), max_size=2))) if neg else frozenset()
    return steps, init, goal, goal_neg


@PROPERTY
@given(plan=neg_plans())
def test_negative_preconditions_match_brute_force(plan) -> None:
    """A negated link's producer is the latest step before its consumer that leaves the fact
    false (deletes it without re-adding it), or the initial state; its threats are the steps
    that add the fact; InvalidPlan exactly for the plans that do not run; every order the
    partial order allows runs under the negative semantics."""
    steps, init, goal, goal_neg = plan
    n = len(steps)
    if not runs_neg(steps, list(range(1, n + 1)), init, goal, goal_neg):
        with pytest.raises(InvalidPlan):
            causal_links(steps, init, goal, goal_neg)
        return
    cs = causal_links(steps, init, goal, goal_neg)
    want = set(brute_links([GroundStep(s.index, s.action, s.display, (), s.pre, s.add,
                                       s.delete) for s in steps], init, goal))
    for c, facts in [(s.index, s.pre_neg) for s in steps] + [(n + 1, goal_neg)]:
        for f in facts:
            falsifiers = [k for k in range(1, c) if f in steps[k - 1].delete - steps[k - 1].add]
            want.add(CausalLink(max(falsifiers) if falsifiers else 0, c, f, True))
    assert set(cs.links) == want and len(cs.links) == len(want)
    for l in cs.links:
        assert cs.producer(l.consumer, l.fact, l.negated) == l.producer
    threats = set()
    for l in want:
        for t in steps:
            undoes = l.fact in t.add if l.negated else l.fact in t.delete - t.add
            if t.index in (l.producer, l.consumer) or not undoes:
                continue
            threats.add(Threat(t.index, l, "demotion" if t.index < l.producer else "promotion"))
    assert set(cs.threats) == threats
    full = closure(set(cs.orderings), n + 2)
    allowed = [list(p) for p in itertools.permutations(range(1, n + 1))
               if all((p[j], p[i]) not in full for i in range(n) for j in range(i + 1, n))]
    assert all(runs_neg(steps, order, init, goal, goal_neg) for order in allowed)
    assert linearisations(cs) == allowed


def test_a_step_that_adds_a_fact_another_needs_false_is_ordered_after_it() -> None:
    """Step 1 needs (door-open) false, step 2 opens the door: without the negated link's threat
    the partial order would let step 2 run first, and step 1 would then fail."""
    door, q = ("door-open",), ("q",)
    steps = [GroundStep(1, "a", "a", (), frozenset(), frozenset({q}), frozenset(),
                        frozenset({door})),
             GroundStep(2, "b", "b", (), frozenset(), frozenset({door}), frozenset())]
    cs = causal_links(steps, set(), {q, door})
    assert CausalLink(0, 1, door, True) in cs.links
    assert [(t.step, t.resolution, t.ordering) for t in cs.threats] == [(2, "promotion", (1, 2))]
    assert linearisations(cs) == [[1, 2]]
    assert "  init --(not (door-open))--> 1" in cs.describe()
    assert "  step 2 adds (door-open) of link init->1: promotion, 1 < 2" in cs.describe()
    with pytest.raises(InvalidPlan, match=r"^\(not \(door-open\)\), needed by step 1: "
                                          r"\(door-open\) holds initially"):
        causal_links(steps, {door}, {q})
    opens_first = [GroundStep(1, "b", "b", (), frozenset(), frozenset({door}), frozenset()),
                   GroundStep(2, "a", "a", (), frozenset(), frozenset({q}), frozenset(),
                              frozenset({door}))]
    with pytest.raises(InvalidPlan, match=r"^step 1 \(b\) adds \(door-open\), which step 2 "
                                          r"needs false$"):
        causal_links(opens_first, set(), {q})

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
from subgoal.planning.causal_links import (CausalLink, InvalidPlan, Threat, causal_links,
                                           linearisations)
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

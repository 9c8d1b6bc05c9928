"""Causal links, threats and partial orders against hand-derived expectations."""

from __future__ import annotations

import pytest

from subgoal.planning import plan_chain
from subgoal.planning.causal_links import CausalLink, InvalidPlan, causal_links, linearisations
from subgoal.planning.examples import example_belief
from subgoal.planning.strips import GroundStep


def step(i: int, name: str, pre: set, add: set, delete: set = frozenset()) -> GroundStep:
    return GroundStep(i, name, name, (), frozenset(pre), frozenset(add), frozenset(delete))


def L(p: int, c: int, *fact: str) -> CausalLink:
    return CausalLink(p, c, tuple(fact))


def test_soccer_links() -> None:
    r = plan_chain("soccer", example_belief("soccer"))
    assert sorted(r.links.links) == sorted([
        L(0, 1, "ball-at", "ballpos"), L(0, 1, "robot-at", "startpose"),
        L(0, 2, "ball-at", "ballpos"),
        L(1, 2, "robot-at", "ballpos"), L(1, 2, "slow"),          # approachBall makes it slow
        L(2, 3, "ball-at", "goalpose"), L(2, 3, "robot-at", "goalpose"),
        L(2, 3, "robot-oriented", "goalpose"), L(2, 3, "stopped")])
    [t] = r.links.threats          # dribbling moves the ball away from where approachBall needs it
    assert (t.step, t.link, t.resolution, t.ordering) == (
        2, L(0, 1, "ball-at", "ballpos"), "promotion", (1, 2))
    assert r.links.orderings == [(0, 1), (1, 2), (2, 3)]
    assert r.links.producer(2, ("slow",)) == 1


def test_kitchen_scenario1_links() -> None:
    r = plan_chain("kitchen", example_belief("kitchen", 1))
    assert [str(s) for s in r.plan.steps] == [
        "(goToPose start tablea)", "(grip cup1 tablea)", "(goToPose tablea hall)",
        "(goToPose hall tableb)", "(put cup1 tableb)"]
    assert sorted(r.links.links) == sorted([
        L(0, 1, "at", "start"), L(0, 1, "connected", "start", "tablea"),
        L(1, 2, "at", "tablea"), L(1, 2, "stopped"), L(0, 2, "hand-empty"),
        L(0, 2, "on", "cup1", "tablea"),
        L(1, 3, "at", "tablea"), L(0, 3, "connected", "tablea", "hall"),
        L(3, 4, "at", "hall"), L(0, 4, "connected", "hall", "tableb"),
        L(4, 5, "at", "tableb"), L(4, 5, "stopped"), L(2, 5, "holding", "cup1"),
        L(5, 6, "on", "cup1", "tableb")])
    assert [(t.step, t.link, t.ordering) for t in r.links.threats] == [
        (3, L(1, 2, "at", "tablea"), (2, 3))]   # leaving table A must wait for the grip
    assert r.links.orderings == [(k, k + 1) for k in range(6)]


def test_kitchen_scenario2_second_trip_links() -> None:
    r = plan_chain("kitchen", example_belief("kitchen", 2))
    steps = r.plan.steps
    assert len(steps) == 11
    grips = [s.index for s in steps if s.action == "grip"]
    puts = [s.index for s in steps if s.action == "put"]
    assert grips == [2, 8] and puts == [5, 11]
    # the second grip's empty hand comes from the first put, not from the initial state
    assert r.links.producer(8, ("hand-empty",)) == 5
    assert r.links.producer(2, ("hand-empty",)) == 0
    # every goal fact comes from the put of that cup
    assert {l.fact: l.producer for l in r.links.links_into(12)} == {
        ("on", steps[4].args[0], "tableb"): 5, ("on", steps[10].args[0], "tableb"): 11}
    assert len(linearisations(r.links)) == 1


def test_partial_order_leaves_independent_steps_unordered() -> None:
    steps = [step(1, "a", set(), {("p",)}), step(2, "b", set(), {("q",)}),
             step(3, "c", {("p",)}, {("r",)}, {("p",)})]
    cs = causal_links(steps, set(), {("q",), ("r",)})
    assert sorted(cs.links) == [L(1, 3, "p"), L(2, 4, "q"), L(3, 4, "r")]
    assert cs.threats == []
    assert cs.orderings == [(0, 1), (0, 2), (1, 3), (2, 4), (3, 4)]
    assert cs.unordered_pairs() == [(1, 2), (2, 3)]
    assert linearisations(cs) == [[1, 2, 3], [1, 3, 2], [2, 1, 3]]


def test_threat_demotion_orders_the_deleter_first() -> None:
    steps = [step(1, "b", set(), {("q",)}, {("p",)}), step(2, "a", set(), {("p",)}),
             step(3, "c", {("p",)}, {("r",)}, {("p",)})]
    cs = causal_links(steps, set(), {("q",), ("r",)})
    [t] = cs.threats
    assert (t.step, t.link, t.resolution) == (1, L(2, 3, "p"), "demotion")
    assert cs.orderings == [(0, 1), (1, 2), (2, 3), (3, 4)]
    assert linearisations(cs) == [[1, 2, 3]]


def test_latest_achiever_wins_and_init_counts() -> None:
    steps = [step(1, "a", set(), {("p",)}), step(2, "a2", set(), {("p",)}),
             step(3, "c", {("p",), ("s",)}, set())]
    cs = causal_links(steps, {("s",)}, set())
    assert sorted(cs.links_into(3)) == [L(0, 3, "s"), L(2, 3, "p")]


def test_invalid_plans_are_refused() -> None:
    with pytest.raises(InvalidPlan, match=r"\(p\), needed by step 1, holds neither"):
        causal_links([step(1, "a", {("p",)}, set())], set(), set())
    steps = [step(1, "a", set(), {("p",)}), step(2, "b", set(), set(), {("p",)})]
    with pytest.raises(InvalidPlan, match=r"step 2 \(b\) deletes \(p\), which the goal needs"):
        causal_links(steps, set(), {("p",)})

"""Causal links, threats and the partial order of a sequential STRIPS plan.

Steps are numbered 1..n; 0 is the initial state and n+1 the goal (pseudo-steps).

- A causal link (p, c, f): step p achieves fact f for step c, where p is the latest step before c
  that adds f (or 0, the initial state, when no step before c touches f). A valid plan has no step
  between p and c that deletes f (checked).
- A threat: a step t (not p, not c) that deletes f. In the sequential plan t lies before p
  (resolved by demotion: t < p) or after c (promotion: c < t).
- Negative preconditions (strips.GroundStep.pre_neg, Problem.goal_neg): a negated link
  (p, c, not f) says that step p makes f false for c: p is the latest step before c that deletes
  f without adding it again (or 0 when no step before c touches f and f is not initially true);
  its threats are the steps that add f.
- The partial order: 0 < every step < n+1, p < c for every link, and the threat orderings;
  `orderings` is its transitive reduction. Any linearisation of it executes correctly.
"""

from __future__ import annotations

from dataclasses import dataclass
from subgoal.planning.strips import Fact, GroundStep, fact_str


@dataclass(frozen=True, order=True)
class CausalLink:
    producer: int       # 0: initial state
    consumer: int       # n+1: the goal
    fact: Fact
    negated: bool = False   # the consumer needs `fact` false (a negative precondition)

    def label(self, display: dict[str, str] | None = None) -> str:
        f = fact_str(self.fact, display)
        return f"(not {f})" if self.negated else f


@dataclass(frozen=True, order=True)
class Threat:
    step: int           # the step deleting link.fact (adding it, for a negated link)
    link: CausalLink
    resolution: str     # "demotion" (step < producer) or "promotion" (consumer < step)

    @property
    def ordering(self) -> tuple[int, int]:
        if self.resolution == "demotion":
            return (self.step, self.link.producer)
        return (self.link.consumer, self.step)


class InvalidPlan(ValueError):
    """The sequential plan does not execute: a precondition is not achieved."""


@dataclass
class CausalStructure:
    steps: list[GroundStep]
    links: list[CausalLink]
    threats: list[Threat]
    orderings: list[tuple[int, int]]    # transitive reduction of the partial order

    @property
    def n(self) -> int:
        return len(self.steps)

    @property
    def goal(self) -> int:
        return self.n + 1

    def producer(self, consumer: int, fact: Fact, negated: bool = False) -> int:
        for l in self.links:
            if l.consumer == consumer and l.fact == fact and l.negated == negated:
                return l.producer
        what = f"(not {fact_str(fact)})" if negated else fact_str(fact)
        raise KeyError(f"no causal link for {what} into step {consumer}")

    def links_from(self, producer: int) -> list[CausalLink]:
        return [l for l in self.links if l.producer == producer]

    def links_into(self, consumer: int) -> list[CausalLink]:
        return [l for l in self.links if l.consumer == consumer]

    def precedes(self, a: int, b: int) -> bool:
        """a < b in the partial order (transitively)."""
        succ: dict[int, list[int]] = {}
        for x, y in self.orderings:
            succ.setdefault(x, []).append(y)
        todo, seen = [a], set()
        while todo:
            x = todo.pop()
            for y in succ.get(x, []):
                if y == b:
                    return True
                if y not in seen:
                    seen.add(y)
                    todo.append(y)
        return False

    def unordered_pairs(self) -> list[tuple[int, int]]:
        """Pairs of steps that the partial order leaves unordered (could run either way)."""
        return [(a, b) for a in range(1, self.n + 1) for b in range(a + 1, self.n + 1)
                if not self.precedes(a, b) and not self.precedes(b, a)]

    def name(self, i: int) -> str:
        if i == 0:
            return "init"
        if i == self.goal:
            return "goal"
        return str(i)

    def describe(self, display: dict[str, str] | None = None) -> str:
        lines = ["causal links:"]
        for l in self.links:
            lines.append(f"  {self.name(l.producer):>4} --{l.label(display)}--> "
                         f"{self.name(l.consumer)}")
        lines.append("threats:" + ("" if self.threats else " none"))
        for t in self.threats:
            verb = "adds" if t.link.negated else "deletes"
            lines.append(f"  step {t.step} {verb} {fact_str(t.link.fact, display)} of link "
                         f"{self.name(t.link.producer)}->{self.name(t.link.consumer)}: "
                         f"{t.resolution}, {self.name(t.ordering[0])} < {self.name(t.ordering[1])}")
        lines.append("partial order: " + ", ".join(f"{self.name(a)} < {self.name(b)}"
                                                   for a, b in self.orderings))
        return "\n".join(lines)


def causal_links(steps: list[GroundStep], init: frozenset[Fact] | set[Fact],
                 goal: frozenset[Fact] | set[Fact],
                 goal_neg: frozenset[Fact] | set[Fact] = frozenset()) -> CausalStructure:
    """The links, threats and partial order of a sequential plan; `goal_neg`: facts the goal
    needs false. Raises InvalidPlan if the plan does not execute."""
    n = len(steps)
    for k, s in enumerate(steps, 1):
        if s.index != k:
            raise ValueError(f"plan steps must be numbered 1..n in order; step {k} has {s.index}")
    consumers: list[tuple[int, frozenset[Fact], bool]] = []
    for s in steps:
        consumers += [(s.index, s.pre, False), (s.index, s.pre_neg, True)]
    consumers += [(n + 1, frozenset(goal), False), (n + 1, frozenset(goal_neg), True)]
    links: list[CausalLink] = []
    for c, pre, negated in consumers:
        who = "the goal" if c == n + 1 else f"step {c}"
        for f in sorted(pre):
            producer = None
            for k in range(c - 1, 0, -1):
                sk = steps[k - 1]
                # a step that deletes and adds f leaves it true
                makes, breaks = (f in sk.delete and f not in sk.add, f in sk.add) if negated \
                    else (f in sk.add, f in sk.delete)
                if makes:
                    producer = k
                    break
                if breaks:
                    if negated:
                        raise InvalidPlan(f"step {k} {sk} adds {fact_str(f)}, which {who} "
                                          f"needs false")
                    raise InvalidPlan(f"step {k} {sk} deletes {fact_str(f)}, which {who} needs")
            if producer is None:
                if negated and f in init:
                    raise InvalidPlan(f"(not {fact_str(f)}), needed by {who}: {fact_str(f)} "
                                      f"holds initially and no earlier step deletes it")
                if not negated and f not in init:
                    raise InvalidPlan(f"{fact_str(f)}, needed by {who}, holds neither "
                                      f"initially nor after an earlier step")
                producer = 0
            links.append(CausalLink(producer, c, f, negated))
    threats: list[Threat] = []
    for l in links:
        for t in steps:
            k = t.index
            undoes = l.fact in t.add if l.negated else (l.fact in t.delete and l.fact not in t.add)
            if k in (l.producer, l.consumer) or not undoes:
                continue
            if k < l.producer:
                threats.append(Threat(k, l, "demotion"))
            elif k > l.consumer:
                threats.append(Threat(k, l, "promotion"))
            else:  # pragma: no cover - excluded by the producer search above
                raise InvalidPlan(f"step {k} undoes {l.label()} inside its link")
    edges = {(0, k) for k in range(1, n + 2)} | {(k, n + 1) for k in range(1, n + 1)}
    edges |= {(l.producer, l.consumer) for l in links}
    edges |= {t.ordering for t in threats}
    return CausalStructure(list(steps), links, sorted(threats), _reduce(edges, n + 2))


def _reduce(edges: set[tuple[int, int]], size: int) -> list[tuple[int, int]]:
    """Transitive reduction of an acyclic relation on 0..size-1."""
    reach = [[False] * size for _ in range(size)]
    for a, b in edges:
        if a == b:
            raise InvalidPlan(f"ordering {a} < {a}")
        reach[a][b] = True
    for k in range(size):
        for i in range(size):
            if reach[i][k]:
                for j in range(size):
                    if reach[k][j]:
                        reach[i][j] = True
    for i in range(size):
        if reach[i][i]:
            raise InvalidPlan("the orderings contain a cycle")
    out = []
    for a, b in sorted(edges):
        if not any(reach[a][k] and reach[k][b] for k in range(size) if k not in (a, b)):
            out.append((a, b))
    return out


def linearisations(cs: CausalStructure, limit: int = 1000) -> list[list[int]]:
    """Orders of steps 1..n consistent with the partial order (at most `limit`)."""
    preds: dict[int, set[int]] = {k: set() for k in range(1, cs.n + 1)}
    for a, b in cs.orderings:
        if 0 < a <= cs.n and 0 < b <= cs.n:
            preds[b].add(a)
    out: list[list[int]] = []

    def extend(prefix: list[int], left: set[int]) -> None:
        if len(out) >= limit:
            return
        if not left:
            out.append(list(prefix))
            return
        for k in sorted(left):
            if not (preds[k] & left):
                prefix.append(k)
                extend(prefix, left - {k})
                prefix.pop()

    extend([], set(preds))
    return out

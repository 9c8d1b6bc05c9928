"""Negative preconditions and equality rewritten as plain (positive) STRIPS, for pyperplan.

pyperplan's grounder reads conjunctions of positive atoms only. A domain our reader accepts with
`(not (p ...))` in a precondition or goal, `(= ?a ?b)` or `(not (= ?a ?b))` is handed to it as
the standard compilation:

- each negated predicate p gets a complement predicate `not-p` (a fresh name if taken) with the
  same arguments: true in the initial state for every type-correct tuple p is false on, deleted
  by every effect that adds p, added by every effect that deletes p; `(not (p x))` becomes
  `(not-p x)`;
- equality becomes a static predicate true exactly on (o, o), inequality one true exactly on
  pairs of different objects (pyperplan drops operators whose static preconditions fail).

The plan comes back with the domain's own action names and arguments; our replay
(planner._verify) checks it against the original semantics. One case has no exact rewriting
with one operator per action: an action that adds and deletes atoms of a negated predicate that
may be the same atom (STRIPS: the add wins, so the complement must end false, but pyperplan
would also apply the complement's add). It is refused with its position; an inequality in the
precondition, e.g. `(not (= ?from ?to))`, rules the case out.
"""

from __future__ import annotations

from itertools import product

from subgoal.planning.strips import Action, Atom, Domain, Fact, PddlError, Problem, problem_text


def needs_rewriting(dom: Domain, prob: Problem) -> bool:
    return bool(dom.negated_predicates or dom.uses_equality or prob.goal_neg)


def _fresh(name: str, taken: set[str]) -> str:
    out, k = name, 1
    while out in taken:
        k += 1
        out = f"{name}-{k}"
    taken.add(out)
    return out


def _may_coincide(a: Atom, b: Atom, act: Action) -> bool:
    """Can the two atoms of one action ground to the same fact (all positions equal)?"""
    differ = {frozenset(p) for p in act.not_equal}
    for x, y in zip(a.args, b.args):
        if x == y:
            continue
        if not x.startswith("?") and not y.startswith("?"):
            return False        # two different constants
        if frozenset((x, y)) in differ:
            return False
    return True


def _atom_text(pred: str, args: tuple[str, ...]) -> str:
    return f"({pred}{''.join(' ' + a for a in args)})"


def _check_exact(dom: Domain, complements: dict[str, str]) -> None:
    for act in dom.actions.values():
        for a in act.add:
            for d in act.delete:
                if a.predicate == d.predicate and a.predicate in complements and \
                        _may_coincide(a, d, act):
                    raise PddlError(
                        dom.source, act.line, act.col,
                        f"action {act.display}: adds {_atom_text(a.predicate, a.args)} and "
                        f"deletes {_atom_text(d.predicate, d.args)}, which can be the same atom, "
                        f"and ({a.predicate} ...) is negated elsewhere; the planner's rewriting "
                        f"of negation is exact only if they differ: add an inequality such as "
                        f"(not (= {a.args[0] if a.args else '?x'} "
                        f"{d.args[0] if d.args else '?y'})) to its precondition")


def _types_in_order(dom: Domain) -> list[tuple[str, str]]:
    """(type, parent) with every parent before its children, object left out."""
    out: list[tuple[str, str]] = []
    placed = {"object"}
    pending = sorted((t, p or "object") for t, p in dom.types.items() if t != "object")
    while pending:
        ready = [(t, p) for t, p in pending if p in placed]
        if not ready:           # a cycle of types: pyperplan reads it in any order as well
            ready = pending[:1]
        for t, p in ready:
            out.append((t, p))
            placed.add(t)
        pending = [x for x in pending if x not in ready]
    return out


def rewrite(dom: Domain, prob: Problem) -> tuple[str, str]:
    """(domain text, problem text) in positive STRIPS with the same plans as dom/prob."""
    taken = set(dom.predicates)
    negated = sorted(dom.negated_predicates | {f[0] for f in prob.goal_neg})
    comp = {p: _fresh(f"not-{p}", taken) for p in negated}
    _check_exact(dom, comp)
    uses_eq = any(a.equal for a in dom.actions.values())
    uses_neq = any(a.not_equal for a in dom.actions.values())
    same = _fresh("same-object", taken) if uses_eq else ""
    differ = _fresh("different-objects", taken) if uses_neq else ""

    lines = [f"; {dom.name} rewritten in positive STRIPS by subgoal.planning.positive_strips",
             f"(define (domain {dom.name})", "  (:requirements :strips :typing)"]
    if len(dom.types) > 1:
        lines.append("  (:types " + " ".join(f"{t} - {p}" for t, p in _types_in_order(dom)) + ")")
    if dom.constants:
        lines.append("  (:constants " + " ".join(f"{c} - {t}" for c, t in dom.constants.items())
                     + ")")

    def signature(types: list[str]) -> str:
        return "".join(f" ?a{i} - {t}" for i, t in enumerate(types, 1))

    preds = [f"({p}{signature(ts)})" for p, ts in dom.predicates.items()]
    preds += [f"({comp[p]}{signature(dom.predicates[p])})" for p in negated]
    preds += [f"({q} ?a1 ?a2 - object)" for q in (same, differ) if q]
    lines.append("  (:predicates " + " ".join(preds) + ")")
    for act in dom.actions.values():
        pre = [_atom_text(x.predicate, x.args) for x in act.pre]
        pre += [_atom_text(comp[x.predicate], x.args) for x in act.pre_neg]
        pre += [_atom_text(same, e) for e in act.equal]
        pre += [_atom_text(differ, e) for e in act.not_equal]
        eff = [_atom_text(x.predicate, x.args) for x in act.add]
        eff += [f"(not {_atom_text(x.predicate, x.args)})" for x in act.delete]
        eff += [f"(not {_atom_text(comp[x.predicate], x.args)})" for x in act.add
                if x.predicate in comp]
        eff += [_atom_text(comp[x.predicate], x.args) for x in act.delete if x.predicate in comp]
        params = " ".join(f"{v} - {t}" for v, t in act.params)
        lines.append(f"  (:action {act.name} :parameters ({params})\n"
                     f"    :precondition (and {' '.join(pre)})\n"
                     f"    :effect (and {' '.join(eff)}))")
    lines.append(")")

    objects = {**dom.constants, **prob.objects}
    names = sorted(objects)
    init: list[Fact] = sorted(prob.init)
    for p in negated:
        domains = [[o for o in names if dom.is_subtype(objects[o], t)]
                   for t in dom.predicates[p]]
        init += [(comp[p], *args) for args in product(*domains) if (p, *args) not in prob.init]
    if same:
        init += [(same, o, o) for o in names]
    if differ:
        init += [(differ, a, b) for a in names for b in names if a != b]
    goal = sorted(prob.goal) + [(comp[f[0]], *f[1:]) for f in sorted(prob.goal_neg)]
    problem = problem_text(prob.name, dom.name, dict(prob.objects), init, goal,
                           comment="rewritten in positive STRIPS by "
                                   "subgoal.planning.positive_strips")
    return "\n".join(lines) + "\n", problem

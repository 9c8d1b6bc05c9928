"""Planning layer: anchoring, PDDL planning (pyperplan in a separate process), causal links and
instantiation of the plan as an executable action chain (paper section III-A/B).

    from subgoal.planning import plan_chain
    result = plan_chain("soccer", belief, models={"goto_pose": m1, "dribble_ball": m2})
    print(result.plan); print(result.links.describe()); print(result.chain.listing())

    # a user's own domain (docs/own-domain.md)
    result = plan_bindings(load_bindings("bindings.toml", "domain.pddl", "problem.pddl"))
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping

from subgoal.core.chain import ActionChain
from subgoal.planning.anchoring import Anchoring, Belief, anchor
from subgoal.planning.bindings import Bindings
from subgoal.planning.causal_links import CausalStructure, causal_links
from subgoal.planning.instantiate import Instantiation, instantiate
from subgoal.planning.planner import Plan, domain_path, solve
from subgoal.core.tables import ModelTable

__all__ = ["PlanResult", "plan_chain", "plan_abstract", "plan_bindings"]


@dataclass
class PlanResult:
    world: str
    anchoring: Anchoring
    plan: Plan
    links: CausalStructure
    instantiation: Instantiation

    @property
    def chain(self) -> ActionChain:
        return self.instantiation.chain

    def plan_text(self) -> str:
        d = self.plan.domain.display
        return "\n".join(f"{s.index}: ({s.display} {' '.join(d.get(a, a) for a in s.args)})"
                         for s in self.plan.steps)

    def report(self) -> str:
        """The paper's listing: abstract chain, causal links, executable chain, parameters."""
        d = self.plan.domain.display
        return "\n".join([
            "Abstract action chain", self.plan_text(), "",
            self.links.describe(d), "",
            "Executable action sequence", self.chain.listing(), "",
            self.instantiation.describe()])


def plan_abstract(world: str, belief: Belief, time_limit: float = 30.0) -> tuple[Anchoring, Plan]:
    anch = anchor(belief)
    if anch.world != world:
        raise ValueError(f"a {anch.world} belief state cannot be planned in world {world}")
    plan = solve(domain_path(world), anch.problem_text(), time_limit=time_limit)
    return anch, plan


def plan_chain(world: str, belief: Belief,
               models: Mapping[str, ModelTable | None] | None = None,
               time_limit: float = 30.0) -> PlanResult:
    """Anchor, plan, link and instantiate. `models`: catalogue action type -> model table (or
    None; models can also be attached later with chain.set_model)."""
    anch, plan = plan_abstract(world, belief, time_limit)
    links = causal_links(plan.steps, plan.problem.init, plan.problem.goal,
                         plan.problem.goal_neg)
    inst = instantiate(world, plan.steps, links, anch, models)
    return PlanResult(world, anch, plan, links, inst)


def plan_bindings(b: Bindings, models: Mapping[str, ModelTable | None] | None = None,
                  time_limit: float = 30.0) -> PlanResult:
    """Plan a user's domain and problem (subgoal.planning.bindings.load_bindings), link and
    instantiate it by the same path as the built-in worlds."""
    plan = solve(b.domain_path, b.problem_path.read_text(), time_limit=time_limit)
    links = causal_links(plan.steps, plan.problem.init, plan.problem.goal,
                         plan.problem.goal_neg)
    inst = instantiate(b.world, plan.steps, links, b.anchoring, models)
    return PlanResult(b.world.name, b.anchoring, plan, links, inst)

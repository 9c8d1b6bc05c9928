"""`subgoal plan`: anchor a belief state, plan with PDDL, derive causal links and print the
executable action chain with its bound and free parameters (the paper's listing, section III-B)."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from subgoal.core.catalogue import action_type
from subgoal.run.scenarios import default_models_dir
from subgoal.planning import plan_chain
from subgoal.planning.examples import SCENARIOS, example_belief
from subgoal.run.episode_belief import belief_from_episode
from subgoal.sim.episodes import episode
from subgoal.planning.instantiate import WORLDS
from subgoal.planning.planner import PlannerError
from subgoal.core.tables import ModelTable

EPILOG = """\
belief states: episode K (--episode, default 0) of the simulator's episode generator
(subgoal.sim.episodes, seeded with --seed) -- soccer: robot and ball anywhere on the field;
kitchen: tables, robot and cups displaced as in the paper's figure 5 -- mapped onto the planning
belief by subgoal.run.episode_belief. --example plans the built-in example belief instead
(soccer: the paper's running example of section III-B).

models: if DIR/<world>-<action type>.sgmt exists (e.g. models/soccer-goto_pose.sgmt) it is
attached to the chain and the predicted durations at the default free values are printed.
"""


def _models(world: str, directory: Path) -> dict[str, ModelTable | None]:
    out: dict[str, ModelTable | None] = {}
    for sch in WORLDS[world].schemas.values():
        path = directory / f"{world}-{sch.action_type}.sgmt"
        if path.exists():
            table = ModelTable.load(path)
            if table.n_features != action_type(sch.action_type).n_features:
                raise ValueError(f"{path}: {table.n_features} features, but action type "
                                 f"{sch.action_type} has {action_type(sch.action_type).n_features}")
            out[sch.action_type] = table
    return out


def _run(args: argparse.Namespace) -> int:
    try:
        return _plan(args)
    except (PlannerError, ValueError) as exc:
        print(f"subgoal plan: error: {exc}", file=sys.stderr)
        return 1


def _plan(args: argparse.Namespace) -> int:
    if args.scenario not in SCENARIOS[args.world]:
        raise ValueError(f"world {args.world} has scenarios "
                         f"{', '.join(map(str, SCENARIOS[args.world]))}, not {args.scenario}")
    if args.example:
        belief = example_belief(args.world, args.scenario)
        source = f"built-in example belief of {args.world} scenario {args.scenario}"
    else:
        if args.episode < 0:
            raise ValueError(f"--episode must be >= 0, got {args.episode}")
        name = "soccer" if args.world == "soccer" else f"kitchen{args.scenario}"
        belief = belief_from_episode(episode(name, args.episode, args.seed))
        source = (f"simulator episode {args.episode} of scenario {name} (seed {args.seed})")
    models = _models(args.world, Path(args.models))
    result = plan_chain(args.world, belief, models, time_limit=args.time_limit)
    if args.write_problem:
        Path(args.write_problem).write_text(result.anchoring.problem_text())
    if args.chain_out:
        out = Path(args.chain_out)
        spec = result.instantiation.to_chain_dict(out.resolve().parent)
        out.write_text(json.dumps(spec, indent=1) + "\n")
    print(f"subgoal plan: {source}")
    print(f"planner: pyperplan (bfs), {len(result.plan.steps)} steps in "
          f"{result.plan.seconds:.2f} s\n")
    if args.show_problem:
        print(result.anchoring.problem_text())
    print(result.report())
    chain = result.chain
    if models and len(models) == len({a.type.name for a in chain.actions}):
        x = result.instantiation.default_x()
        total, per = chain.cost(x)
        print(f"\npredicted durations with the default strategy's free values "
              f"(models from {args.models}):")
        print(chain.listing(x))
        for i, (a, t) in enumerate(zip(chain.actions, per), 1):
            print(f"  {i:>2}: {a.label:<14} {t:8.3f} s")
        print(f"  total {total:.3f} s")
    elif models:
        print(f"\n(models in {args.models} cover only {', '.join(sorted(models))}: no prediction)")
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("plan", help="plan a scenario and print the abstract plan, causal links "
                                    "and the executable chain with free parameters",
                       description=__doc__, epilog=EPILOG,
                       formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--world", required=True, choices=sorted(SCENARIOS))
    p.add_argument("--scenario", type=int, default=1,
                   help="scenario number (soccer: 1; kitchen: 1 one cup, 2 two cups)")
    p.add_argument("--episode", type=int, default=0,
                   help="episode K of the simulator's episode generator (default 0)")
    p.add_argument("--seed", type=int, default=0, help="seed of the episode generator (default 0)")
    p.add_argument("--example", action="store_true",
                   help="plan the built-in example belief instead of a simulator episode")
    p.add_argument("--time-limit", type=float, default=30.0,
                   help="planner time limit in seconds (default 30)")
    p.add_argument("--models", default=str(default_models_dir()),
                   help="directory with <world>-<action type>.sgmt tables (default: models/)")
    p.add_argument("--write-problem", metavar="FILE", help="also write the PDDL problem here")
    p.add_argument("--chain-out", metavar="FILE",
                   help="also write the chain as JSON (for `subgoal cost FILE`)")
    p.add_argument("--show-problem", action="store_true", help="print the PDDL problem too")
    p.set_defaults(run=_run)

"""`subgoal plan`: plan with PDDL, derive causal links and print the executable action chain with
its bound and free parameters (the paper's listing, section III-B): of a built-in scenario's
belief state, or of a user's own domain, problem and bindings file (docs/own-domain.md)."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:       # heavy imports happen in the run function: `subgoal --help` stays fast
    from subgoal.core.tables import ModelTable
    from subgoal.planning import PlanResult

EPILOG = """\
what to plan: either
  --scenario soccer|kitchen1|kitchen2   a built-in scenario (subgoal.sim.episodes); its belief
      state is episode K (--episode, default 0) of the simulator's episode generator, seeded
      with --seed (soccer: robot and ball anywhere on the field; kitchen: tables, robot and
      cups displaced as in the paper's figure 5), mapped onto the planning belief by
      subgoal.run.episode_belief; --example plans the built-in example belief instead (soccer:
      the paper's running example of section III-B);
  or --domain D.pddl --problem P.pddl --bindings B.toml   a user's own domain: the bindings file
      maps operators to action types and predicates to continuous meanings, and gives the
      objects' attributes and the start state (docs/own-domain.md; examples/warehouse/).

models: if DIR/<world>-<action type>.sgmt exists (e.g. models/soccer-goto_pose.sgmt) it is
attached to the chain, and when every action has one the predicted durations at the default
free values are printed. DIR: --models, else the bindings file's `models` folder, else models/.
"""


def _models(world: str, types: list[str], directory: Path) -> dict[str, ModelTable | None]:
    from subgoal.core.catalogue import action_type
    from subgoal.core.tables import ModelTable
    out: dict[str, ModelTable | None] = {}
    for name in types:
        path = directory / f"{world}-{name}.sgmt"
        if path.exists():
            table = ModelTable.load(path)
            if table.n_features != action_type(name).n_features:
                raise ValueError(f"{path}: {table.n_features} features, but action type "
                                 f"{name} has {action_type(name).n_features}")
            out[name] = table
    return out


def _named_folder(path: str | Path | None, what: str) -> Path | None:
    """A models folder the user named must exist (the default one may be absent)."""
    if path is None:
        return None
    if not Path(path).is_dir():
        raise ValueError(f"{what}: {path}: no such folder")
    return Path(path)


def _run(args: argparse.Namespace) -> int:
    """Planner, bindings and OS errors become one line in subgoal.cli.main, as for every
    command."""
    return _plan(args)


def _builtin(args: argparse.Namespace) -> tuple[PlanResult, str, Path]:
    from subgoal.planning import plan_chain
    from subgoal.planning.examples import example_belief
    from subgoal.planning.instantiate import WORLDS
    from subgoal.run.episode_belief import belief_from_episode
    from subgoal.run.scenarios import default_models_dir, sim_world
    from subgoal.sim.episodes import SCENARIOS, episode
    plannable = [s for s in SCENARIOS if sim_world(s) in WORLDS]
    if args.scenario not in plannable:
        raise ValueError(f"--scenario {args.scenario}: planning knows the scenarios "
                         f"{', '.join(plannable)}")
    world = sim_world(args.scenario)
    number = int(args.scenario[-1]) if args.scenario[-1].isdigit() else 1
    if args.example:
        belief = example_belief(world, number)
        source = f"built-in example belief of scenario {args.scenario}"
    else:
        if args.episode < 0:
            raise ValueError(f"--episode must be >= 0, got {args.episode}")
        belief = belief_from_episode(episode(args.scenario, args.episode, args.seed))
        source = f"simulator episode {args.episode} of scenario {args.scenario} (seed {args.seed})"
    directory = _named_folder(args.models, "--models") or default_models_dir()
    types = sorted({s.action_type for s in WORLDS[world].schemas.values()})
    models = _models(world, types, directory)
    return plan_chain(world, belief, models, time_limit=args.time_limit), source, directory


def _own(args: argparse.Namespace) -> tuple[PlanResult, str, Path]:
    from subgoal.planning import plan_bindings
    from subgoal.planning.bindings import load_bindings
    from subgoal.run.scenarios import default_models_dir
    b = load_bindings(args.bindings, args.domain, args.problem)
    directory = _named_folder(args.models, "--models") or \
        _named_folder(b.models, f"{args.bindings}: top level models") or default_models_dir()
    types = sorted({s.action_type for s in b.world.schemas.values()})
    models = _models(b.world.name, types, directory)
    result = plan_bindings(b, models, time_limit=args.time_limit)
    return result, f"{args.problem} in {args.domain} with {args.bindings}", directory


def _plan(args: argparse.Namespace) -> int:
    own = [args.domain, args.problem, args.bindings]
    if args.scenario and any(own):
        raise ValueError("give either --scenario or --domain/--problem/--bindings, not both")
    if any(own) and not all(own):
        raise ValueError("a user's domain needs all three of --domain, --problem and --bindings")
    if not args.scenario and not any(own):
        raise ValueError("nothing to plan: give --scenario NAME, or --domain D.pddl "
                         "--problem P.pddl --bindings B.toml (see subgoal plan --help)")
    if any(own) and args.example:
        raise ValueError("--example belongs to --scenario")
    from subgoal.paths import check_output_file
    check_output_file(args.write_problem, "--write-problem")
    check_output_file(args.chain_out, "--chain-out")
    result, source, directory = _own(args) if any(own) else _builtin(args)
    if args.write_problem:
        Path(args.write_problem).write_text(result.anchoring.problem_text())
    if args.chain_out:
        out = Path(args.chain_out)
        spec: dict[str, Any] = result.instantiation.to_chain_dict(out.resolve().parent)
        out.write_text(json.dumps(spec, indent=1) + "\n")
    for warning in result.plan.domain.warnings:
        print(warning, file=sys.stderr)
    print(f"subgoal plan: {source}")
    print(f"planner: pyperplan ({result.plan.search}), {len(result.plan.steps)} steps in "
          f"{result.plan.seconds:.2f} s\n")
    if args.show_problem:
        print(result.anchoring.problem_text())
    print(result.report())
    chain = result.chain
    with_model = {a.type.name for a in chain.actions if a.model is not None}
    if with_model and with_model == {a.type.name for a in chain.actions}:
        x = result.instantiation.default_x()
        total, per = chain.cost(x)
        print(f"\npredicted durations with the default strategy's free values "
              f"(models from {directory}):")
        print(chain.listing(x))
        for i, (a, t) in enumerate(zip(chain.actions, per), 1):
            print(f"  {i:>2}: {a.label:<14} {t:8.3f} s")
        print(f"  total {total:.3f} s")
    elif with_model:
        print(f"\n(models in {directory} cover only {', '.join(sorted(with_model))}: "
              f"no prediction)")
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("plan", help="plan a scenario or your own PDDL domain and print the "
                                    "abstract plan, causal links and the executable chain "
                                    "with free parameters",
                       description=__doc__, epilog=EPILOG,
                       formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--scenario", metavar="NAME",
                   help="a built-in scenario: soccer, kitchen1 (one cup) or kitchen2 (two cups)")
    p.add_argument("--episode", type=int, default=0,
                   help="episode K of the simulator's episode generator (default 0)")
    p.add_argument("--seed", type=int, default=0, help="seed of the episode generator (default 0)")
    p.add_argument("--example", action="store_true",
                   help="plan the scenario's built-in example belief instead of an episode")
    p.add_argument("--domain", metavar="D.pddl",
                   help="your own PDDL domain (the subset of docs/planning.md)")
    p.add_argument("--problem", metavar="P.pddl", help="your own PDDL problem of that domain")
    p.add_argument("--bindings", metavar="B.toml",
                   help="your bindings file: operators -> action types, predicates -> "
                        "continuous meanings, objects, start state (docs/own-domain.md)")
    p.add_argument("--time-limit", type=float, default=30.0,
                   help="planner time limit in seconds (default 30)")
    p.add_argument("--models", metavar="DIR",
                   help="directory with <world>-<action type>.sgmt tables (default: the "
                        "bindings file's `models`, else models/)")
    p.add_argument("--write-problem", metavar="FILE", help="also write the PDDL problem here")
    p.add_argument("--chain-out", metavar="FILE",
                   help="also write the chain as JSON (for `subgoal cost FILE` and "
                        "`subgoal refine FILE`)")
    p.add_argument("--show-problem", action="store_true", help="print the PDDL problem too")
    p.set_defaults(run=_run)

"""`subgoal run`: plan an episode, refine its free parameters with a strategy, and execute it in
the simulator with receding horizon (after each action the measured state is bound into the
chain and the rest re-refined); prints predicted and executed times per step and draws the path."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from subgoal.run.execute import STRATEGIES, RunResult, execute_chain
from subgoal.planning.planner import PlannerError
from subgoal.run.scenarios import build, default_models_dir, load_models, sim_world

EPILOG = """\
scenarios: --world soccer (scenario 1: approachBall, dribbleBall), --world kitchen (scenario 1:
one cup from table A to table B; 2: two cups), --world arm2 (scenario F, W, A or M: draw the
letter; a chain of reach actions, no planner). Episode K of the simulator's episode generator
(subgoal.sim.episodes, --seed) fixes the start state.

strategies: default (the hand-coded choice: speed 0 and heading 0 at way-points, 0.6 m from a
table, the arm still while driving, joint speed 0 at way-points), greedy (each action's own free
parameters for that action alone), refined (the current and the next action, horizon 1 as in the
paper). All run on libsubgoal's sg_refine.

models: DIR/<world>-<action type>.sgmt (default: $SUBGOAL_MODELS or models/).
"""


def scenario_name(world: str, scenario: str) -> str:
    if world == "soccer":
        if scenario not in ("1", "soccer"):
            raise ValueError(f"soccer has scenario 1, not {scenario}")
        return "soccer"
    if world == "kitchen":
        if scenario not in ("1", "2"):
            raise ValueError(f"kitchen has scenarios 1 and 2, not {scenario}")
        return f"kitchen{scenario}"
    if world == "arm2":
        letter = scenario.upper()
        if letter not in ("F", "W", "A", "M"):
            raise ValueError(f"arm2 scenarios are the letters F, W, A, M, not {scenario}")
        return f"arm_{letter}"
    raise ValueError(f"unknown world {world!r}")


def print_run(r: RunResult, out=sys.stdout) -> None:  # type: ignore[no-untyped-def]
    print(f"{r.scenario} episode {r.episode} (seed {r.seed}), strategy {r.strategy}: "
          f"predicted {r.predicted_total:.2f} s before the first action", file=out)
    print(f"  {'step':>4}  {'action':<14} {'predicted':>9} {'rest pred.':>10} {'executed':>9} "
          f"{'end speed':>9}  outcome", file=out)
    for s in r.steps:
        outcome = "ok" if s.success else f"FAILED {s.failure}: {s.detail}"
        print(f"  {s.index:>4}  {s.label:<14} {s.predicted:8.2f}s {s.predicted_rest:9.2f}s "
              f"{s.duration:8.2f}s {s.end_speed:9.3f}  {outcome}", file=out)
    status = "success" if r.success else f"FAILED ({r.failure})"
    print(f"  total executed {r.total_time:.2f} s, {status}; squared jerk "
          f"{r.jerk:.3g}", file=out)


def _run(args: argparse.Namespace) -> int:
    try:
        name = scenario_name(args.world, str(args.scenario))
        models = load_models(sim_world(name), args.models)
        sc = build(name, args.episode, args.seed, models)
    except (ValueError, FileNotFoundError, PlannerError) as exc:
        print(f"subgoal run: error: {exc}", file=sys.stderr)
        return 1
    if args.listing:
        print(sc.chain.listing())
        print()
    r = execute_chain(sc, args.strategy, budget=args.budget, seed=1 + args.episode)
    print_run(r)
    if args.plot:
        from subgoal.reports.figures import plot_runs
        path = plot_runs([r], Path(args.plot), title=f"{name} episode {args.episode}, "
                                                     f"{args.strategy}")
        print(f"path drawn into {path}")
    return 0 if r.success else 3


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("run", help="plan, refine and execute an episode in the simulator "
                                   "(receding horizon)",
                       description=__doc__, epilog=EPILOG,
                       formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--world", required=True, choices=("soccer", "kitchen", "arm2"))
    p.add_argument("--scenario", default="1",
                   help="soccer: 1; kitchen: 1 or 2; arm2: F, W, A or M (default 1)")
    p.add_argument("--episode", type=int, default=0, help="episode K (default 0)")
    p.add_argument("--seed", type=int, default=0, help="seed of the episode generator (default 0)")
    p.add_argument("--strategy", choices=STRATEGIES, default="refined",
                   help="how the free parameters are chosen (default refined)")
    p.add_argument("--budget", type=int, default=None,
                   help="cost evaluations per sg_refine call (default: sg_refine_defaults of libsubgoal)")
    p.add_argument("--models", default=str(default_models_dir()),
                   help="directory of the model tables (default: $SUBGOAL_MODELS or models/)")
    p.add_argument("--listing", action="store_true", help="print the planned chain first")
    p.add_argument("--plot", metavar="PNG", help="draw the executed path into this file")
    p.set_defaults(run=_run)


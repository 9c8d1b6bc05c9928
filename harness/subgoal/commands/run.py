"""`subgoal run`: plan an episode, refine its free parameters with a strategy, and execute it in
the simulator with receding horizon (after each action the measured state is bound into the
chain and the rest re-refined); prints predicted and executed times per step and draws the path."""

from __future__ import annotations

import argparse
import sys
from typing import TYPE_CHECKING

from subgoal.commands._lazy import LazyChoices
from subgoal.paths import check_output_file
from subgoal.errors import UsageError

if TYPE_CHECKING:
    from subgoal.run.execute import RunResult

EPILOG = """\
scenarios (subgoal.sim.episodes.SCENARIOS; the simulator world follows from the name):
  soccer            approachBall, dribbleBall (world soccer)
  kitchen1          one cup from table A to table B (world kitchen)
  kitchen2          two cups (world kitchen)
  arm_F ... arm_M   draw the letter F, W, A or M: a chain of reach actions, no planner (arm2)
Episode K of the simulator's episode generator (subgoal.sim.episodes, --seed) fixes the start
state. The same names are used by `subgoal lcm-run`, `subgoal plan` and `subgoal reproduce`.

strategies: default (the hand-coded choice: speed 0 and heading 0 at way-points, 0.6 m from a
table, the arm still while driving, joint speed 0 at way-points), greedy (each action's own free
parameters for that action alone), refined (the current and the next action, horizon 1 as in the
paper). All run on libsubgoal's sg_refine.

models: DIR/<world>-<action type>.sgmt (default: $SUBGOAL_MODELS or models/).
"""

#: the canonical scenario names, read from subgoal.sim.episodes when used
SCENARIO_NAMES = LazyChoices("subgoal.sim.episodes.SCENARIOS")


def print_run(r: RunResult, out=None) -> None:  # type: ignore[no-untyped-def]
    out = out or sys.stdout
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
    from subgoal.run.execute import execute_chain
    from subgoal.run.scenarios import build, load_models, sim_world

    if args.episode < 0:
        raise UsageError(f"--episode {args.episode}: must be >= 0")
    if args.budget is not None and args.budget < 1:
        raise UsageError(f"--budget {args.budget}: must be >= 1")
    check_output_file(args.plot, "--plot")
    name = args.scenario
    models = load_models(sim_world(name), args.models)
    sc = build(name, args.episode, args.seed, models)
    if args.listing:
        print(sc.chain.listing())
        print()
    r = execute_chain(sc, args.strategy, budget=args.budget, seed=1 + args.episode)
    print_run(r)
    if args.plot:
        from pathlib import Path

        from subgoal.reports.figures import plot_runs
        path = plot_runs([r], Path(args.plot), title=f"{name} episode {args.episode}, "
                                                     f"{args.strategy}")
        print(f"path drawn into {path}")
    return 0 if r.success else 3


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("run", help="plan, refine and execute an episode in the simulator "
                                   "(receding horizon)",
                       description=__doc__ + "\nExit status 3 when the episode failed.",
                       epilog=EPILOG,
                       formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--scenario", required=True, choices=SCENARIO_NAMES, metavar="NAME",
                   help="one of %(choices)s (below)")
    p.add_argument("--episode", type=int, default=0, help="episode K (default 0)")
    p.add_argument("--seed", type=int, default=0, help="seed of the episode generator (default 0)")
    p.add_argument("--strategy", choices=LazyChoices("subgoal.run.execute.STRATEGIES"),
                   metavar="NAME", default="refined",
                   help="how the free parameters are chosen: %(choices)s (default %(default)s)")
    p.add_argument("--budget", type=int, default=None,
                   help="cost evaluations per sg_refine call (default: sg_refine_defaults of libsubgoal)")
    p.add_argument("--models", default=None,
                   help="directory of the model tables (default: $SUBGOAL_MODELS or models/)")
    p.add_argument("--listing", action="store_true", help="print the planned chain first")
    p.add_argument("--plot", metavar="PNG", help="draw the executed path into this file")
    p.set_defaults(run=_run)


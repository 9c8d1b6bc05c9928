"""`subgoal refine CHAIN.json`: the three strategies of the paper on a chain file, side by side."""

from __future__ import annotations

import argparse
import json
import math
from typing import TYPE_CHECKING

from subgoal.commands._lazy import LazyChoices
from subgoal.paths import check_output_file
from subgoal.errors import UsageError

if TYPE_CHECKING:
    from subgoal.core.refine import RefineResult

HELP = """\
Refine the free parameters of a chain file (docs/chain-format.md) with libsubgoal's onboard
optimiser and print the predicted cost of the three strategies of the paper:
  default  free parameters at their defaults (e.g. speed 0 at way-points)
  greedy   each action's own free parameters optimised for that action alone, in order
  refined  the sum over the current and the next HORIZON actions (default: the whole chain)
with the chosen values. docs/refine.md describes the modes and their guarantees.
"""


def _row(name: str, r: RefineResult, n_actions: int) -> str:
    per = " ".join(f"{c:8.3f}" for c in r.per_action[:n_actions])
    cert = "  certified" if r.certified else ""
    return f"{name:<8} {r.total:10.4f}   {per}   {r.evaluations:7d} evals{cert}"


def _run(args: argparse.Namespace) -> int:
    from subgoal.core.chain import ActionChain
    from subgoal.core.refine import defaults, refine
    from subgoal.learn.csvio import atomic_write_text

    check_output_file(args.json, "--json")
    if args.budget is not None and args.budget < 1:
        raise UsageError(f"--budget {args.budget}: must be >= 1 cost evaluation")
    if args.accept_fraction is not None and not (math.isfinite(args.accept_fraction)
                                                 and args.accept_fraction >= 0):
        raise UsageError(f"--accept-fraction {args.accept_fraction}: must be a number >= 0")
    chain = ActionChain.from_json(args.chain)
    # libsubgoal checks every free range against the catalogue's domains (bound values are
    # givens, not checked: docs/chain-format.md)
    chain.validate()
    if not 0 <= args.first_action < len(chain.actions):
        raise UsageError(f"--first-action {args.first_action}: the chain has actions "
                         f"0..{len(chain.actions) - 1}")
    if args.budget is None:
        args.budget = defaults().budget
    if args.accept_fraction is None:
        args.accept_fraction = defaults().accept_fraction
    kw = dict(budget=args.budget, seed=args.seed, mode=args.mode, first_action=args.first_action,
              black_box=args.black_box, accept_fraction=args.accept_fraction)
    results = {
        "default": refine(chain, strategy="default", **kw),
        "greedy": refine(chain, strategy="greedy", **kw),
        "refined": refine(chain, strategy="refined", horizon=args.horizon, **kw),
    }
    n = len(chain.actions)
    labels = " ".join(f"{a.label[:8]:>8}" for a in chain.actions)
    print(f"{args.chain}: {n} actions, {chain.n_free} free parameters; mode {args.mode}, "
          f"budget {args.budget}, seed {args.seed}, horizon "
          f"{'all' if args.horizon is None else args.horizon}, accept fraction "
          f"{args.accept_fraction:g}")
    print(f"{'strategy':<8} {'total [s]':>10}   {labels}")
    for name, r in results.items():
        print(_row(name, r, n))
    g, rf = results["greedy"].total, results["refined"].total
    if g != 0:
        print(f"refined vs greedy: {100.0 * (g - rf) / abs(g):+.2f} % "
              f"(positive: refined is faster)")
    print("chosen free values (id: default / greedy / refined):")
    for k, i in enumerate(chain.free_ids):
        _, lo, hi, ang = chain.free_info(k)
        vals = " / ".join(f"{results[s].x[k]:.4g}" for s in results)
        print(f"  {i:>4}: {vals}    range [{lo:.4g}, {hi:.4g}]{' angular' if ang else ''}")
    if args.listing:
        print(chain.listing(results["refined"].x))
    if args.json:
        out = {s: {"total": r.total, "per_action": r.per_action.tolist(), "x": r.x.tolist(),
                   "evaluations": r.evaluations, "certified": r.certified,
                   "lower_bound": r.lower_bound, "status": r.status, "reverted": r.reverted}
               for s, r in results.items()}
        out["free_ids"] = chain.free_ids
        atomic_write_text(args.json, json.dumps(out, indent=2) + "\n")
        print(f"wrote {args.json}")
    return 0


def _horizon(text: str) -> int | None:
    if text == "all":
        return None
    value = int(text)
    if value < 0:
        raise argparse.ArgumentTypeError("horizon must be >= 0 or 'all'")
    return value


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("refine", help="default / greedy / refined costs and values of a chain file",
                       description=HELP, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("chain", help="chain file (JSON, docs/chain-format.md)")
    p.add_argument("--mode", choices=LazyChoices("subgoal.core.refine.MODES"), metavar="MODE",
                   default="default",
                   help="%(choices)s. default: branch and bound when every action is structured (direct<n>, "
                        "reach with bound way-points), iterated local search otherwise; ga: the "
                        "paper's genetic algorithm; exact: certified optimum (structured only)")
    p.add_argument("--budget", type=int, default=None, help="cost evaluations (default: sg_refine_defaults of libsubgoal)")
    p.add_argument("--seed", type=int, default=1, help="PRNG seed (default 1)")
    p.add_argument("--horizon", type=_horizon, default=None,
                   help="refined: number of following actions in each objective, or 'all' "
                        "(default; 1 is the paper's)")
    p.add_argument("--first-action", type=int, default=0,
                   help="the current action, counted from 0 (receding horizon: earlier ones "
                        "are done)")
    p.add_argument("--black-box", action="store_true",
                   help="ignore the structure of structured actions (for comparisons)")
    p.add_argument("--accept-fraction", type=float, default=None, metavar="F",
                   help="the acceptance rule: a change must gain more than F x the summed "
                        "resolutions of the objective's models (default: sg_refine_defaults' "
                        "0.1; 0 turns the rule off); docs/refine.md")
    p.add_argument("--listing", action="store_true", help="print the refined chain as a listing")
    p.add_argument("--json", help="also write the results to this JSON file")
    p.set_defaults(run=_run)

"""`subgoal babble` (motor babbling into a CSV file) and `subgoal learn` (babble in rounds until
the held-out error stabilises, then write models/<world>-<action>.sgmt)."""

from __future__ import annotations

import argparse
from pathlib import Path

from subgoal.commands._lazy import LazyChoices
from subgoal.paths import check_output_dir, check_output_file
from subgoal.errors import UsageError, require_at_least
from subgoal.paths import build_dir, models_dir


def _check_counts(args: argparse.Namespace, *names: str) -> None:
    require_at_least(1, **{name: getattr(args, name) for name in names})


def _babble(args: argparse.Namespace) -> int:
    from subgoal.sim.babble import babble_to_csv, read_babble_csv

    _check_counts(args, "episodes", "workers")
    check_output_file(args.out, "--out")
    new = babble_to_csv(args.out, args.world, args.action, args.episodes, args.seed,
                        processes=args.workers, progress=not args.quiet, fresh=args.fresh)
    data = read_babble_csv(args.out).head(args.episodes)
    ok = int(data.success.sum())
    print(f"wrote {args.out}: {len(data)} episodes ({new} new), {ok} successful, simulated "
          f"{data.sim_seconds:.1f} s")
    return 0


def _learn(args: argparse.Namespace) -> int:
    from subgoal.learn.action_models import LearnConfig, learn
    from subgoal.learn.specs import PAPER_TABLE1, spec_for

    _check_counts(args, "workers", "first_round", "min_rounds", "max_rounds", "patience", "val")
    if args.min_rounds > args.max_rounds:
        raise UsageError(f"--min-rounds {args.min_rounds} is more than --max-rounds "
                         f"{args.max_rounds}")
    if not args.growth > 1:
        raise UsageError(f"--growth {args.growth}: must be > 1 (each round larger)")
    if not args.rel_tol >= 0:
        raise UsageError(f"--rel-tol {args.rel_tol}: must be >= 0")
    spec = spec_for(args.world, args.action)
    seed = args.seed if args.seed is not None else (spec.seed if spec else 0)
    cfg = LearnConfig(first_round=args.first_round, growth=args.growth,
                      min_rounds=args.min_rounds, max_rounds=args.max_rounds,
                      rel_tol=args.rel_tol, patience=args.patience, n_val=args.val,
                      workers=args.workers)
    out_dir = Path(args.out).parent if args.out else models_dir()
    if args.out and Path(args.out).name != f"{args.world}-{args.action}.sgmt":
        raise ValueError(f"--out {args.out}: the file must be named "
                         f"{args.world}-{args.action}.sgmt (the planner finds models by name)")
    if args.out:
        check_output_file(args.out, "--out")
    check_output_dir(args.data, "--data")
    check_output_dir(args.plot_dir, "--plot-dir")
    paper = PAPER_TABLE1[spec.paper].mae if spec else None
    learn(args.world, args.action, seed, cfg, out_dir, Path(args.data),
          Path(args.plot_dir), progress=not args.quiet, fresh=args.fresh, paper_mae=paper)
    return 0


def _common(p: argparse.ArgumentParser) -> None:
    p.add_argument("--world", required=True, choices=LazyChoices("subgoal.sim.world.WORLDS"),
                   metavar="WORLD", help="the simulator world: %(choices)s")
    p.add_argument("--action", required=True,
                   help="soccer: goto_pose, dribble_ball; kitchen: goto_pose, goto_pose_arm, "
                        "grip, put; arm2: reach")
    p.add_argument("--workers", type=int, default=2, help="worker processes (default 2); the "
                   "results do not depend on it")
    p.add_argument("--fresh", action="store_true", help="discard existing data files first")
    p.add_argument("--quiet", action="store_true", help="no progress bar")


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "babble", help="motor babbling: run an action for random parameters into a CSV file",
        description="Execute an action in the simulator for random parameterisations covering "
                    "its operating range (see subgoal.sim.babble). Rows: k, parameters, C "
                    "features (f_*), duration, success, failure. Episode k depends only on "
                    "(seed, k); an interrupted run continues where it stopped when rerun with "
                    "the same arguments.")
    _common(p)
    p.add_argument("--episodes", type=int, required=True, help="episodes 0..N-1")
    p.add_argument("--seed", type=int, default=0, help="data seed (default 0)")
    p.add_argument("--out", required=True, help="CSV file (with a sidecar FILE.json); "
                   "`subgoal fit-tree --train FILE --features 'f_*' --target duration` learns "
                   "from it")
    p.set_defaults(run=_babble)

    p = sub.add_parser(
        "learn", help="babble in rounds until the held-out MAE stabilises; write the model",
        description="Learn an action's duration model: babble training episodes in geometric "
                    "rounds (250, 500, 1000, ...), fit an M5' model tree on the successful ones, "
                    "stop when the validation MAE improves by less than --rel-tol per round "
                    "in each of --patience rounds (after --min-rounds). Writes "
                    "models/<world>-<action>.sgmt, its .json sidecar (n, MAE, seeds, simulated "
                    "data-gathering time, every learner parameter and the learner's version, "
                    "the sha256 of the data, the fit's input and the table: what rebuilds it "
                    "byte for byte, docs/models.md) and a learning-curve PNG. The test MAE uses n/3 "
                    "further episodes from a fresh seed.")
    _common(p)
    p.add_argument("--seed", type=int, default=None,
                   help="training data seed (default: the fixed seed of `make models`); "
                        "validation uses seed+1, the test set seed+2")
    p.add_argument("--out", help="model file (default models/<world>-<action>.sgmt)")
    p.add_argument("--data", default=str(build_dir() / "models-data"),
                   help="directory of the babble files (default build/models-data)")
    p.add_argument("--plot-dir", default=str(build_dir() / "reports" / "learning"),
                   help="learning-curve PNG directory (default build/reports/learning)")
    p.add_argument("--first-round", type=int, default=250, help="episodes of round 1 (250)")
    p.add_argument("--growth", type=float, default=2.0, help="round size factor (2)")
    p.add_argument("--min-rounds", type=int, default=3, help="at least this many rounds (3)")
    p.add_argument("--max-rounds", type=int, default=6, help="at most this many rounds (6)")
    p.add_argument("--rel-tol", type=float, default=0.03,
                   help="stop when the validation MAE improves by less than this (0.03)")
    p.add_argument("--patience", type=int, default=2,
                   help="... in each of this many consecutive rounds (2)")
    p.add_argument("--val", type=int, default=1000, help="validation episodes (1000)")
    p.set_defaults(run=_learn)

"""`subgoal reproduce table1`: the paper's Table I (action model accuracy) for our simulator.

For every model of subgoal.learn.specs.MODEL_SPECS: the training episodes n, the
simulated data-gathering duration (the sum of the simulated durations of those n episodes,
failed ones until they failed; h:mm), and the MAE on a separate test set of n/3 episodes from a
fresh seed of a model trained on the n training episodes only; next to the paper's figures.

By default the models in models/ are reused with their data: n, seed and learner settings come
from each model's JSON sidecar, the babble files in build/models-data/ are reused (or rebabbled,
identically, when missing) and the model is refitted. --relearn learns them anew (subgoal
learn's rounds)."""

from __future__ import annotations

import argparse
import json
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from subgoal.paths import build_dir, models_dir, reports_dir

if TYPE_CHECKING:  # imported where used: `subgoal reproduce` loads every report to register it
    from subgoal.learn.action_models import LearnConfig
    from subgoal.learn.specs import ModelSpec
    from subgoal.sim.babble import BabbleData


@dataclass
class Table1Row:
    robot: str
    action: str
    model: str
    n: int
    sim_duration_s: float
    duration: str
    test_mae: float
    n_test: int
    n_test_success: int
    mae_at_paper_n: float | None   # the same learner on the first paper_n training episodes
    paper_robot: str
    paper_action: str
    paper_n: int
    paper_duration: str
    paper_mae: float
    met: bool
    source: str


def evaluate(spec: ModelSpec, mdir: Path, ddir: Path, cfg: LearnConfig, relearn: bool,
             progress: bool) -> Table1Row:
    from subgoal.core.catalogue import action_type
    from subgoal.learn.action_models import (data_files, ensure_data, fit, hmm, learn, mae,
                                             read_sidecar, test_size, xy)
    from subgoal.learn.specs import PAPER_TABLE1
    from subgoal.sim.babble import BabbleFileError, sampler_version

    paper = PAPER_TABLE1[spec.paper]
    side = mdir / f"{spec.key}.json"
    files = data_files(ddir, spec.world, spec.action)
    if relearn or not side.exists():
        res = learn(spec.world, spec.action, spec.seed, cfg, mdir, ddir,
                    reports_dir() / "learning" if mdir.resolve() == models_dir().resolve()
                    else mdir, progress=progress, paper_mae=paper.mae)
        side = mdir / f"{spec.key}.json"
        learned = f"learned ({res.stop_reason})"
    else:
        learned = ""
    d = read_sidecar(side)
    if (d["world"], d["action"]) != (spec.world, spec.action):
        raise ValueError(f"{side}: is for {d['world']}/{d['action']}")
    if d.get("sampler_version") != sampler_version(spec.world):
        raise ValueError(f"{side}: learned from babbling sampler version "
                         f"{d.get('sampler_version')}, this is version {sampler_version(spec.world)}: "
                         f"run `make models` or use --relearn")
    n, seed = int(d["n_train"]), int(d["seed"])
    params = {k: v for k, v in d["learner"].items() if k != "class"}

    def data(path: Path, n_: int, seed_: int) -> BabbleData:
        try:
            return ensure_data(path, spec.world, spec.action, n_, seed_, cfg, progress, False)
        except BabbleFileError:  # data of another run: make this model's data again
            return ensure_data(path, spec.world, spec.action, n_, seed_, cfg, progress, True)

    train = data(files["train"], n, seed)
    n_test = test_size(n)
    test = data(files["test"], n_test, seed + 2)
    names = list(action_type(spec.action).feature_names)
    X, y = xy(train)
    Xt, yt = xy(test)
    test_mae_ = mae(fit(X, y, params, names).predict(Xt), yt)
    at_paper = None
    if n >= paper.n:  # the same learner on the paper's number of episodes, same test set
        Xp, yp = xy(train.head(paper.n))
        at_paper = mae(fit(Xp, yp, params, names).predict(Xt), yt)
    recorded = d.get("test_mae")
    same = recorded is not None and abs(recorded - test_mae_) <= 1e-6 * max(1.0, recorded)
    source = learned or f"{side.name} reused, refitted"
    if not same:
        source += f" (sidecar said {recorded}: DIFFERENT)"
    return Table1Row(spec.robot, spec.label, f"{spec.world}/{spec.action}", n,
                     train.sim_seconds, hmm(train.sim_seconds), test_mae_, n_test, int(len(yt)),
                     at_paper, paper.robot, paper.action, paper.n, paper.duration, paper.mae,
                     bool(test_mae_ <= paper.mae), source)


def table1(mdir: Path, ddir: Path, cfg: LearnConfig, relearn: bool = False,
           only: list[str] | None = None, progress: bool = True) -> list[Table1Row]:
    from subgoal.learn.specs import MODEL_SPECS

    specs = list(MODEL_SPECS)
    if only:
        known = {s.key for s in specs}
        bad = [k for k in only if k not in known]
        if bad:
            raise ValueError(f"--only: unknown model(s) {', '.join(bad)}; known: "
                             f"{', '.join(sorted(known))}")
        specs = [s for s in specs if s.key in only]
    return [evaluate(s, Path(mdir), Path(ddir), cfg, relearn, progress) for s in specs]


def to_markdown(rows: list[Table1Row]) -> str:
    out = ["# Table I: action model accuracy (simulated robots; paper's values alongside)", "",
           "n: training episodes; duration: simulated time of those episodes (h:mm; the "
           "paper's is real time); MAE: on a separate test set of n/3 episodes from a fresh "
           "seed, model trained on the n episodes. MAE at paper n: the same learner trained on "
           "the first n episodes of the paper's row, same test set.", "",
           "| robot | action (model) | n | duration | MAE | MAE at paper n | paper robot / "
           "action | paper n | paper duration | paper MAE | MAE <= paper |",
           "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        at = "-" if r.mae_at_paper_n is None else f"{r.mae_at_paper_n:.3f} s"
        out.append(f"| {r.robot} | {r.action} (`{r.model}`) | {r.n} | {r.duration} | "
                   f"{r.test_mae:.3f} s | {at} | {r.paper_robot} {r.paper_action} | "
                   f"{r.paper_n} | {r.paper_duration} | {r.paper_mae:.2f} s | "
                   f"{'yes' if r.met else '**no**'} |")
    out += ["", "Sources: " + "; ".join(f"`{r.model}`: {r.source}" for r in rows), ""]
    return "\n".join(out)


def _run(args: argparse.Namespace) -> int:
    from subgoal.paths import check_output_dir
    from subgoal.learn.action_models import LearnConfig

    check_output_dir(args.out_dir, "--out-dir")
    cfg = LearnConfig(first_round=args.first_round, min_rounds=args.min_rounds,
                      max_rounds=args.max_rounds, n_val=args.val, workers=args.workers)
    only = [s.strip() for s in args.only.split(",")] if args.only else None
    rows = table1(Path(args.models), Path(args.data), cfg, args.relearn, only,
                  progress=not args.quiet)
    out = Path(args.out_dir) if args.out_dir else reports_dir()
    out.mkdir(parents=True, exist_ok=True)
    md = to_markdown(rows)
    doc: dict[str, Any] = {"rows": [asdict(r) for r in rows],
                           "all_met": all(r.met for r in rows)}
    (out / "table1.md").write_text(md)
    (out / "table1.json").write_text(json.dumps(doc, indent=1) + "\n")
    print(md)
    print(f"wrote {out / 'table1.md'} and {out / 'table1.json'}")
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("table1", help="Table I: action model accuracy (n, data time, test MAE)",
                       description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--models", default=str(models_dir()),
                   help="model directory with <world>-<action>.json sidecars (default models/)")
    p.add_argument("--data", default=str(build_dir() / "models-data"),
                   help="babble files (default build/models-data)")
    p.add_argument("--out-dir", help="where table1.md and table1.json go (default build/reports)")
    p.add_argument("--relearn", action="store_true",
                   help="learn every model anew (writes into --models)")
    p.add_argument("--only", help="comma-separated models, e.g. soccer-goto_pose,arm2-reach")
    p.add_argument("--workers", type=int, default=2, help="babbling processes (default 2)")
    p.add_argument("--first-round", type=int, default=250, help="with --relearn: round 1 size")
    p.add_argument("--min-rounds", type=int, default=3, help="with --relearn")
    p.add_argument("--max-rounds", type=int, default=6, help="with --relearn")
    p.add_argument("--val", type=int, default=1000, help="with --relearn: validation episodes")
    p.add_argument("--quiet", action="store_true", help="no progress bars")
    p.set_defaults(run=_run)

"""`subgoal reproduce oracle`: the executed oracle of every episode of a seed (subgoal.run.oracle):
the best executed duration over a dense set of the free values, next to what default, greedy and
refined executed on the same episode with the same world seed, and where the best came from.
Writes build/reports/oracle.{md,json}; Table II runs the same oracle (`--oracle-seeds`)."""

from __future__ import annotations

import argparse
import json
import math
import multiprocessing as mp
import time
from collections import Counter
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from subgoal.paths import reports_dir
from subgoal.reports import stats
from subgoal.reports.episodes import GROUPS, Outcome, parse_groups, run_outcomes


def summarise(group: str, outcomes: Sequence[Outcome]) -> dict[str, Any]:
    by: dict[tuple[str, int], dict[str, Outcome]] = {}
    for o in outcomes:
        by.setdefault((o.scenario, o.k), {})[o.strategy] = o
    ok = [k for k, v in sorted(by.items())
          if all(v[s].success for s in ("greedy", "refined", "oracle"))]
    t = {s: [by[k][s].time for k in ok] for s in ("default", "greedy", "refined", "oracle")}
    return {
        "scenario": group, "n": len(by), "n_ok": len(ok),
        **{f"t_{s}": float(np.mean(v)) if v else math.nan for s, v in t.items()},
        "oracle_gain_over_greedy": stats.improvement(t["greedy"], t["oracle"]) if ok else math.nan,
        "refined_gain_over_greedy": stats.improvement(t["greedy"], t["refined"]) if ok else math.nan,
        "efficiency": stats.efficiency(t["greedy"], t["refined"], t["oracle"]) if ok else math.nan,
        "best_from": dict(Counter(by[k]["oracle"].source for k in ok)),
        "runs_per_episode": float(np.mean([by[k]["oracle"].runs for k in ok])) if ok else 0.0,
        "episodes": [{"scenario": k[0], "k": k[1],
                      **{s: by[k][s].time for s in ("default", "greedy", "refined", "oracle")},
                      "x_oracle": by[k]["oracle"].x, "x_refined": by[k]["refined"].x}
                     for k in ok],
    }


def markdown(rows: Sequence[dict[str, Any]], meta: dict[str, Any]) -> str:
    lines = ["# The executed oracle", "",
             f"Seed {meta['seed']}, {meta['episodes']} episodes per scenario (manipulation "
             f"{meta['per_letter']} per letter), models `{meta['models']}`. The oracle of an "
             f"episode is the best executed run over the strategies' own values, a dense grid "
             f"(two free parameters) and a coordinate pattern search over executed durations "
             f"(subgoal.run.oracle); every candidate runs the whole chain at fixed values with "
             f"the measured state bound, the same world seed and noise as the strategies. Wall "
             f"time {meta['seconds']:.0f} s on {meta['processes']} processes.", "",
             "| Scenario | n | t_default | t_greedy | t_refined | t_oracle | oracle gain | "
             "refined gain | efficiency | best from | runs per episode |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        src = ", ".join(f"{k} {v}" for k, v in sorted(r["best_from"].items()))
        lines.append(f"| {r['scenario']} | {r['n_ok']} | {r['t_default']:.2f} | "
                     f"{r['t_greedy']:.2f} | {r['t_refined']:.2f} | {r['t_oracle']:.2f} | "
                     f"{100 * r['oracle_gain_over_greedy']:.1f} % | "
                     f"{100 * r['refined_gain_over_greedy']:.1f} % | {r['efficiency']:.2f} | "
                     f"{src} | {r['runs_per_episode']:.0f} |")
    return "\n".join(lines) + "\n"


def reproduce(episodes: int = 100, per_letter: int = 20, seed: int = 0,
              models: str | None = None, processes: int = 2, out_dir: Path | None = None,
              groups: Sequence[str] = tuple(GROUPS),
              progress: bool = True) -> tuple[list[dict[str, Any]], Path, Path]:
    from subgoal.core.refine import defaults
    from subgoal.run.scenarios import default_models_dir
    models = str(models or default_models_dir())
    jobs = [(sc, k, seed, True) for g in groups for sc in GROUPS[g]
            for k in range(per_letter if g == "manipulation" else episodes)]
    t0 = time.time()
    outcomes = run_outcomes(jobs, models, defaults().budget, processes, progress,
                            desc="oracle episodes")
    rows = [summarise(g, [o for o in outcomes if o.scenario in GROUPS[g]]) for g in groups]
    meta = {"seed": seed, "episodes": episodes, "per_letter": per_letter, "models": models,
            "processes": processes, "seconds": time.time() - t0}
    out_dir = Path(out_dir) if out_dir is not None else reports_dir()
    out_dir.mkdir(parents=True, exist_ok=True)
    md, js = out_dir / "oracle.md", out_dir / "oracle.json"
    md.write_text(markdown(rows, meta))
    js.write_text(json.dumps({"run": meta, "scenarios": rows}, indent=1, default=float) + "\n")
    return rows, md, js


def _run(args: argparse.Namespace) -> int:
    from subgoal.errors import require_at_least

    require_at_least(1, episodes=args.episodes, per_letter=args.per_letter,
                     processes=args.processes)
    groups = parse_groups(args.scenarios)
    rows, md, js = reproduce(args.episodes, args.per_letter, args.seed, args.models,
                             args.processes, groups=groups)
    print(md.read_text())
    print(f"written: {md}, {js}")
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("oracle", help="the executed oracle: the best executed run over a dense "
                                      "set of the free values, per episode",
                       description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--episodes", type=int, default=100,
                   help="episodes of soccer and of each kitchen scenario (default 100)")
    p.add_argument("--per-letter", type=int, default=20,
                   help="manipulation episodes per letter (default 20)")
    p.add_argument("--seed", type=int, default=0, help="episode seed (default 0)")
    p.add_argument("--models", default=None,
                   help="directory of the model tables (default: $SUBGOAL_MODELS or models/)")
    p.add_argument("--scenarios", default="",
                   help="comma-separated rows: soccer, kitchen1, kitchen2 (the scenarios of "
                        "subgoal run) and manipulation (arm_F, arm_W, arm_A, arm_M together); "
                        "default: all")
    p.add_argument("--processes", type=int, default=min(2, mp.cpu_count()),
                   help="worker processes over episodes (default: 2 or the cores)")
    p.set_defaults(run=_run)

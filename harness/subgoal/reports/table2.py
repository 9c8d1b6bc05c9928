"""`subgoal reproduce table2`: the paper's Table II -- greedy, refined and default on the same
episodes of soccer, kitchen scenario 1, kitchen scenario 2 and manipulation (letters F, W, A, M),
executed in the simulator with receding horizon. Writes build/reports/table2.{md,json}.

Per scenario: n (episodes), mean executed time per strategy over the episodes where greedy and
refined both succeeded, improvement 1 - t_refined / t_greedy, p-value of the paired t-test
(scipy.stats.ttest_rel, two-sided), failures per strategy, and smoothness (mean speed at the
action transitions; integral of squared jerk of the recorded velocities), next to the paper's
values."""

from __future__ import annotations

import argparse
import json
import math
import multiprocessing as mp
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Sequence

import numpy as np
from tqdm import tqdm

from subgoal.paths import reports_dir

#: the paper's Table II (simulated soccer; kitchen scenarios; manipulation)
PAPER = {
    "soccer": dict(label="Soccer (Simu.)", n=100, t_greedy=9.8, t_refined=9.1, improvement=0.066,
                   p_value="0.00"),
    "kitchen1": dict(label="Kitchen (Sc. 1)", n=100, t_greedy=46.5, t_refined=41.5,
                     improvement=0.100, p_value="0.00"),
    "kitchen2": dict(label="Kitchen (Sc. 2)", n=100, t_greedy=91.7, t_refined=85.4,
                     improvement=0.066, p_value="0.00"),
    "manipulation": dict(label="Manipulation", n=4, t_greedy=10.6, t_refined=10.0,
                         improvement=0.057, p_value="0.08"),
}
GROUPS: dict[str, tuple[str, ...]] = {
    "soccer": ("soccer",), "kitchen1": ("kitchen1",), "kitchen2": ("kitchen2",),
    "manipulation": ("arm_F", "arm_W", "arm_A", "arm_M"),
}
STRATS = ("greedy", "refined", "default")


@dataclass
class Outcome:
    """One episode under one strategy (picklable summary of a RunResult)."""
    scenario: str
    k: int
    strategy: str
    success: bool
    failure: str
    time: float
    predicted: float
    transition_speeds: list[float]
    jerk: float
    refine_ms: float
    waypoint_miss: float = math.nan


_MODELS: dict[str, Any] = {}


def _work(job: tuple[str, int, int, str, int, str]) -> list[Outcome]:
    from subgoal.run.execute import execute_chain
    from subgoal.run.scenarios import build, load_models, sim_world
    scenario, k, seed, models_dir, budget, strategies = job
    world = sim_world(scenario)
    key = f"{world}:{models_dir}"
    if key not in _MODELS:
        _MODELS[key] = load_models(world, models_dir)
    out = []
    for strategy in strategies.split(","):
        sc = build(scenario, k, seed, _MODELS[key])   # a fresh chain per strategy
        r = execute_chain(sc, strategy, budget=budget, seed=1 + k)
        out.append(Outcome(scenario, k, strategy, r.success, r.failure, r.total_time,
                           r.predicted_total, r.transition_speeds, r.jerk,
                           1e3 * sum(s.refine_seconds for s in r.steps), r.waypoint_miss))
    return out


def run_outcomes(jobs: Sequence[tuple[str, int]], seed: int, models_dir: str, budget: int,
                 processes: int, progress: bool = True) -> list[Outcome]:
    work = [(sc, k, seed, models_dir, budget, ",".join(STRATS)) for sc, k in jobs]
    out: list[Outcome] = []
    bar = tqdm(total=len(work), desc="table2 episodes", unit="ep", disable=not progress)
    if processes <= 1:
        for w in work:
            out += _work(w)
            bar.update(1)
    else:
        with mp.get_context("fork").Pool(processes) as pool:
            for part in pool.imap_unordered(_work, work, chunksize=2):
                out += part
                bar.update(1)
    bar.close()
    return out


def _mean(xs: Sequence[float]) -> float:
    return float(np.mean(xs)) if len(xs) else math.nan


def summarise(group: str, outcomes: Sequence[Outcome]) -> dict[str, Any]:
    """The Table II row of one scenario group."""
    from scipy.stats import ttest_rel
    by: dict[tuple[str, int], dict[str, Outcome]] = {}
    for o in outcomes:
        by.setdefault((o.scenario, o.k), {})[o.strategy] = o
    keys = sorted(by)
    both = [key for key in keys if by[key]["greedy"].success and by[key]["refined"].success]
    tg = np.array([by[key]["greedy"].time for key in both])
    tr = np.array([by[key]["refined"].time for key in both])
    all3 = [key for key in both if by[key]["default"].success]
    row: dict[str, Any] = {"scenario": group, "n": len(keys), "n_paired": len(both)}
    row["t_greedy"] = _mean(tg)
    row["t_refined"] = _mean(tr)
    row["t_default"] = _mean([by[key]["default"].time for key in all3])
    row["t_greedy_same_as_default"] = _mean([by[key]["greedy"].time for key in all3])
    row["improvement"] = 1.0 - row["t_refined"] / row["t_greedy"] if len(both) else math.nan
    if len(both) >= 2 and np.any(tg != tr):
        row["p_value"] = float(ttest_rel(tr, tg).pvalue)
    else:
        row["p_value"] = math.nan
    row["refined_faster"] = int(np.sum(tr < tg - 1e-9))
    row["refined_slower"] = int(np.sum(tr > tg + 1e-9))
    for s in STRATS:
        fails = [by[key][s] for key in keys if not by[key][s].success]
        row[f"failures_{s}"] = len(fails)
        reasons: dict[str, int] = {}
        for f in fails:
            why = f.failure.split(": ")[-1]
            reasons[why] = reasons.get(why, 0) + 1
        row[f"failure_reasons_{s}"] = reasons
        ok = [by[key][s] for key in both]
        speeds = [v for o in ok for v in o.transition_speeds]
        row[f"transition_speed_{s}"] = _mean(speeds)
        row[f"jerk_{s}"] = _mean([o.jerk for o in ok if math.isfinite(o.jerk)])
        row[f"predicted_{s}"] = _mean([o.predicted for o in ok])
        row[f"refine_ms_{s}"] = _mean([o.refine_ms for o in ok])
    if group == "manipulation":
        row["per_letter"] = {}
        for sc in GROUPS[group]:
            ks = [key for key in both if key[0] == sc]
            g = _mean([by[key]["greedy"].time for key in ks])
            r = _mean([by[key]["refined"].time for key in ks])
            d = _mean([by[key]["default"].time for key in ks if by[key]["default"].success])
            row["per_letter"][sc[-1]] = {"n": len(ks), "t_greedy": g, "t_refined": r,
                                         "t_default": d}
        for s in STRATS:
            row[f"waypoint_miss_{s}"] = _mean([by[key][s].waypoint_miss for key in both])
    row["paper"] = PAPER[group]
    return row


def _fmt_p(p: float) -> str:
    if not math.isfinite(p):
        return "-"
    return f"{p:.2g}" if p >= 1e-4 else f"{p:.1e}"


def markdown(rows: Sequence[dict[str, Any]], meta: dict[str, Any]) -> str:
    lines = ["# Table II: subgoal refinement results (reproduced in the ODE simulator)", "",
             f"Episodes per scenario as listed (manipulation: {meta['per_letter']} per letter, "
             f"F W A M), episode seed {meta['seed']}, models from `{meta['models']}`, "
             f"sg_refine budget {meta['budget']} per call, receding horizon (re-refined after "
             f"every action from the measured state). Times are executed (simulated) seconds "
             f"of the whole sequence, means over the episodes where greedy and refined both "
             f"succeeded (n paired); p: paired t-test (scipy.stats.ttest_rel). "
             f"Wall time {meta['seconds']:.0f} s on {meta['processes']} processes.", "",
             "| Scenario | n | t_g | t_s | 1 - t_s/t_g | p | fail g / s / d | t_default |"
             " paper n | paper t_g | paper t_s | paper impr. | paper p |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        pp = r["paper"]
        lines.append(
            f"| {pp['label']} | {r['n']} ({r['n_paired']}) | {r['t_greedy']:.2f} s | "
            f"{r['t_refined']:.2f} s | {100 * r['improvement']:.1f} % | {_fmt_p(r['p_value'])} | "
            f"{r['failures_greedy']} / {r['failures_refined']} / {r['failures_default']} | "
            f"{r['t_default']:.2f} s | {pp['n']} | {pp['t_greedy']} s | {pp['t_refined']} s | "
            f"{100 * pp['improvement']:.1f} % | {pp['p_value']} |")
    lines += ["", "Refined faster / slower than greedy (episodes): " +
              ", ".join(f"{r['paper']['label']} {r['refined_faster']} / {r['refined_slower']}"
                        for r in rows), "",
              "## Smoothness (same episodes)", "",
              "Speed at the transitions between actions (m/s for the bases, joint speed norm "
              "rad/s for the arm; mean over transitions) and the integral of the squared jerk "
              "of the recorded velocity (planar base velocity, or joint velocities; "
              "Savitzky-Golay derivative over 0.2 s; mean over episodes).", "",
              "| Scenario | transition speed g | s | d | squared jerk g | s | d |",
              "|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['paper']['label']} | {r['transition_speed_greedy']:.3f} | "
                     f"{r['transition_speed_refined']:.3f} | {r['transition_speed_default']:.3f} | "
                     f"{r['jerk_greedy']:.3g} | {r['jerk_refined']:.3g} | {r['jerk_default']:.3g} |")
    lines += ["", "## Predictions and failures", "",
              "| Scenario | predicted g | s | d | failure reasons g | s | d | refine ms/episode s |",
              "|---|---|---|---|---|---|---|---|"]
    for r in rows:
        fr = [", ".join(f"{k} {v}" for k, v in r[f"failure_reasons_{s}"].items()) or "-"
              for s in STRATS]
        lines.append(f"| {r['paper']['label']} | {r['predicted_greedy']:.2f} | "
                     f"{r['predicted_refined']:.2f} | {r['predicted_default']:.2f} | {fr[0]} | "
                     f"{fr[1]} | {fr[2]} | {r['refine_ms_refined']:.1f} |")
    man = [r for r in rows if "per_letter" in r]
    if man:
        lines += ["", "## Manipulation per letter", "", "| letter | n | t_g | t_s | t_default |",
                  "|---|---|---|---|---|"]
        for letter, v in man[0]["per_letter"].items():
            lines.append(f"| {letter} | {v['n']} | {v['t_greedy']:.2f} | {v['t_refined']:.2f} | "
                         f"{v['t_default']:.2f} |")
        m = man[0]
        lines += ["", "Mean distance by which the executed path misses the inner way-points "
                      "(joint space, rad): greedy "
                      f"{m['waypoint_miss_greedy']:.3f}, refined {m['waypoint_miss_refined']:.3f}, "
                      f"default {m['waypoint_miss_default']:.3f}."]
    return "\n".join(lines) + "\n"


def reproduce(episodes: int = 100, per_letter: int = 5, seed: int = 0,
              models: str | None = None, budget: int | None = None, processes: int = 2,
              out_dir: Path | None = None, groups: Sequence[str] = tuple(GROUPS),
              progress: bool = True) -> tuple[list[dict[str, Any]], Path, Path]:
    from subgoal.run.scenarios import default_models_dir
    models = str(models or default_models_dir())
    jobs: list[tuple[str, int]] = []
    for g in groups:
        n = per_letter if g == "manipulation" else episodes
        jobs += [(sc, k) for sc in GROUPS[g] for k in range(n)]
    t0 = time.time()
    if budget is None:
        from subgoal.core.refine import defaults
        budget = defaults().budget
    outcomes = run_outcomes(jobs, seed, models, budget, processes, progress)
    rows = [summarise(g, [o for o in outcomes if o.scenario in GROUPS[g]]) for g in groups]
    meta = {"episodes": episodes, "per_letter": per_letter, "seed": seed, "models": models,
            "budget": budget, "processes": processes, "seconds": time.time() - t0}
    out_dir = Path(out_dir) if out_dir is not None else reports_dir()
    out_dir.mkdir(parents=True, exist_ok=True)
    md, js = out_dir / "table2.md", out_dir / "table2.json"
    md.write_text(markdown(rows, meta))
    js.write_text(json.dumps([{**r, "run": meta} for r in rows], indent=1, default=float) + "\n")
    return rows, md, js


def _run(args: argparse.Namespace) -> int:
    from subgoal.planning.planner import PlannerError
    try:
        groups = tuple(args.scenarios.split(",")) if args.scenarios else tuple(GROUPS)
        unknown = [g for g in groups if g not in GROUPS]
        if unknown:
            raise ValueError(f"unknown scenario(s) {', '.join(unknown)}: expected "
                             f"{', '.join(GROUPS)}")
        rows, md, js = reproduce(args.episodes, args.per_letter, args.seed, args.models,
                                 args.budget, args.processes, groups=groups)
    except (FileNotFoundError, ValueError, PlannerError) as exc:
        print(f"subgoal reproduce table2: error: {exc}")
        return 1
    print(md.read_text())
    print(f"written: {md}, {js}")
    return 0


@dataclass
class _Defaults:
    processes: int = field(default_factory=lambda: min(2, mp.cpu_count()))


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("table2", help="Table II: greedy vs refined (and default) in every scenario",
                       description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--episodes", type=int, default=100,
                   help="episodes of soccer and of each kitchen scenario (default 100)")
    p.add_argument("--per-letter", type=int, default=5,
                   help="manipulation episodes per letter F, W, A, M (default 5)")
    p.add_argument("--seed", type=int, default=0, help="episode seed (default 0)")
    p.add_argument("--models", default=None,
                   help="directory of the model tables (default: $SUBGOAL_MODELS or models/)")
    p.add_argument("--budget", type=int, default=None,
                   help="cost evaluations per sg_refine call (default: sg_refine_defaults of libsubgoal)")
    p.add_argument("--scenarios", default="",
                   help="comma-separated subset of soccer,kitchen1,kitchen2,manipulation "
                        "(default: all)")
    p.add_argument("--processes", type=int, default=_Defaults().processes,
                   help="worker processes over episodes (default: 2 or the cores)")
    p.set_defaults(run=_run)

"""`subgoal reproduce table2`: the paper's Table II -- default, greedy and refined on the same
episodes of soccer, kitchen scenario 1, kitchen scenario 2 and manipulation (letters F, W, A, M),
executed in the simulator with receding horizon through libsubgoal's executive, over several
episode seeds, next to the executed oracle of each episode. Writes build/reports/table2.{md,json}.

Per scenario: episodes and seeds; the mean executed time of each strategy and of the oracle over
the episodes where greedy and refined both succeeded (the oracle and efficiency over those of
them it ran on); the improvement 1 - t_refined / t_greedy with its 95 % bootstrap interval and
the paired t-test (per seed and pooled); the refinement efficiency (t_greedy - t_refined) /
(t_greedy - t_oracle); failures per strategy; smoothness; the paper's figures; and whether the
scenario meets the paper and the goals (p < 0.01 on every seed, efficiency >= 0.9, the paper's
improvement where the oracle leaves that much to gain)."""

from __future__ import annotations

import argparse
import json
import math
import multiprocessing as mp
import time
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from subgoal.paths import reports_dir
from subgoal.reports import stats
from subgoal.reports.episodes import GROUPS, STRATS, Outcome, parse_groups, run_outcomes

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
P_GOAL = 0.01
EFFICIENCY_GOAL = 0.9


def _mean(xs: Sequence[float]) -> float:
    return float(np.mean(xs)) if len(xs) else math.nan


def _by_episode(outcomes: Sequence[Outcome]) -> dict[tuple[int, str, int], dict[str, Outcome]]:
    by: dict[tuple[int, str, int], dict[str, Outcome]] = {}
    for o in outcomes:
        by.setdefault((o.seed, o.scenario, o.k), {})[o.strategy] = o
    return by


def _failures(by: dict, keys: list, row: dict[str, Any]) -> None:
    for s in STRATS:
        fails = [by[key][s] for key in keys if not by[key][s].success]
        row[f"failures_{s}"] = len(fails)
        reasons: dict[str, int] = {}
        for f in fails:
            why = f.failure.split(": ")[-1]
            reasons[why] = reasons.get(why, 0) + 1
        row[f"failure_reasons_{s}"] = reasons


def _smoothness(by: dict, both: list, row: dict[str, Any]) -> None:
    for s in STRATS:
        ok = [by[key][s] for key in both]
        row[f"transition_speed_{s}"] = _mean([v for o in ok for v in o.transition_speeds])
        row[f"jerk_{s}"] = _mean([o.jerk for o in ok if math.isfinite(o.jerk)])
        row[f"predicted_{s}"] = _mean([o.predicted for o in ok])
        row[f"refine_ms_{s}"] = _mean([o.refine_ms for o in ok])


def _oracle(by: dict, both: list, row: dict[str, Any]) -> None:
    """The oracle columns over the paired episodes that have an oracle run."""
    orc = [key for key in both if "oracle" in by[key] and by[key]["oracle"].success]
    tg = [by[key]["greedy"].time for key in orc]
    tr = [by[key]["refined"].time for key in orc]
    to = [by[key]["oracle"].time for key in orc]
    row["n_oracle"] = len(orc)
    row["t_oracle"] = _mean(to)
    row["t_greedy_oracle_episodes"] = _mean(tg)
    row["t_refined_oracle_episodes"] = _mean(tr)
    row["oracle_gain"] = stats.improvement(tg, to) if orc else math.nan
    row["efficiency"] = stats.efficiency(tg, tr, to) if orc else math.nan
    row["oracle_runs"] = _mean([by[key]["oracle"].runs for key in orc])


def summarise(group: str, outcomes: Sequence[Outcome]) -> dict[str, Any]:
    """The Table II row of one scenario group, over every seed in the outcomes."""
    by = _by_episode(outcomes)
    keys = sorted(by)
    both = [key for key in keys if by[key]["greedy"].success and by[key]["refined"].success]
    tg = [by[key]["greedy"].time for key in both]
    tr = [by[key]["refined"].time for key in both]
    seeds = sorted({key[0] for key in keys})
    row: dict[str, Any] = {"scenario": group, "seeds": seeds, "n": len(keys),
                           "n_paired": len(both)}
    row["t_greedy"], row["t_refined"] = _mean(tg), _mean(tr)
    all3 = [key for key in both if by[key]["default"].success]
    row["t_default"] = _mean([by[key]["default"].time for key in all3])
    row["improvement"] = stats.improvement(tg, tr) if both else math.nan
    row["improvement_ci"] = list(stats.improvement_ci(tg, tr))
    row["p_value"] = stats.paired_p(tg, tr)
    row["per_seed"] = {}
    for s in seeds:
        ks = [key for key in both if key[0] == s]
        g, r = [by[k]["greedy"].time for k in ks], [by[k]["refined"].time for k in ks]
        row["per_seed"][str(s)] = {"n": len(ks), "improvement": stats.improvement(g, r)
                                   if ks else math.nan, "p_value": stats.paired_p(g, r)}
    row["refined_faster"] = int(np.sum(np.array(tr) < np.array(tg) - 1e-9))
    row["refined_slower"] = int(np.sum(np.array(tr) > np.array(tg) + 1e-9))
    _failures(by, keys, row)
    _smoothness(by, both, row)
    _oracle(by, both, row)
    if group == "manipulation":
        row["per_letter"] = {}
        for sc in GROUPS[group]:
            ks = [key for key in both if key[1] == sc]
            row["per_letter"][sc[-1]] = {
                "n": len(ks), "t_greedy": _mean([by[k]["greedy"].time for k in ks]),
                "t_refined": _mean([by[k]["refined"].time for k in ks]),
                "t_default": _mean([by[k]["default"].time for k in ks if by[k]["default"].success]),
                "t_oracle": _mean([by[k]["oracle"].time for k in ks
                                   if "oracle" in by[k] and by[k]["oracle"].success])}
        for s in STRATS:
            row[f"waypoint_miss_{s}"] = _mean([by[key][s].waypoint_miss for key in both])
    row["paper"] = PAPER[group]
    row["verdict"] = verdict(row)
    return row


def verdict(row: dict[str, Any]) -> dict[str, Any]:
    """Whether the row meets the paper and the goals, in words and flags."""
    paper = row["paper"]["improvement"]
    ps = [v["p_value"] for v in row["per_seed"].values()]
    v: dict[str, Any] = {
        "p_below_goal_every_seed": bool(ps) and all(math.isfinite(p) and p < P_GOAL for p in ps)
        and all(s["improvement"] > 0 for s in row["per_seed"].values()),
        "efficiency_meets_goal": math.isfinite(row["efficiency"])
        and row["efficiency"] >= EFFICIENCY_GOAL,
        "meets_paper_improvement": row["improvement"] >= paper,
        "oracle_leaves_paper_improvement": row["oracle_gain"] >= paper
        if math.isfinite(row["oracle_gain"]) else None,
    }
    if v["meets_paper_improvement"]:
        text = f"meets the paper's {100 * paper:.1f} %"
    elif v["oracle_leaves_paper_improvement"] is False:
        text = (f"below the paper's {100 * paper:.1f} %, and so is the oracle's "
                f"{100 * row['oracle_gain']:.1f} %: this simulator leaves less to gain")
    else:
        text = (f"below the paper's {100 * paper:.1f} % although the oracle gains "
                f"{100 * row['oracle_gain']:.1f} %: refinement leaves gain on the table")
    v["text"] = text
    return v


def _fmt_p(p: float) -> str:
    if not math.isfinite(p):
        return "-"
    return f"{p:.2g}" if p >= 1e-4 else f"{p:.1e}"


def _pct(x: float) -> str:
    return f"{100 * x:.1f} %" if math.isfinite(x) else "-"


def _main_table(rows: Sequence[dict[str, Any]]) -> list[str]:
    lines = ["| Scenario | n (paired) | seeds | t_default | t_greedy | t_refined | t_oracle | "
             "1 - t_r/t_g [95 % CI] | p | efficiency | fail d / g / r | paper t_g / t_r, impr. |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        pp, ci = r["paper"], r["improvement_ci"]
        lines.append(
            f"| {pp['label']} | {r['n']} ({r['n_paired']}) | {len(r['seeds'])} | "
            f"{r['t_default']:.2f} s | {r['t_greedy']:.2f} s | {r['t_refined']:.2f} s | "
            f"{r['t_oracle']:.2f} s ({r['n_oracle']}) | {_pct(r['improvement'])} "
            f"[{_pct(ci[0])}, {_pct(ci[1])}] | {_fmt_p(r['p_value'])} | "
            f"{r['efficiency']:.2f} | {r['failures_default']} / {r['failures_greedy']} / "
            f"{r['failures_refined']} | {pp['t_greedy']} / {pp['t_refined']} s, "
            f"{100 * pp['improvement']:.1f} % |")
    return lines


def _verdicts(rows: Sequence[dict[str, Any]]) -> list[str]:
    lines = ["", "## Against the paper and the goals", "",
             "| Scenario | per seed: improvement, p | oracle gain over greedy | verdict |",
             "|---|---|---|---|"]
    for r in rows:
        seeds = "; ".join(f"{s}: {_pct(v['improvement'])}, {_fmt_p(v['p_value'])}"
                          for s, v in r["per_seed"].items())
        v = r["verdict"]
        goals = (f"p < {P_GOAL} on every seed: {'yes' if v['p_below_goal_every_seed'] else 'no'}"
                 f"; efficiency >= {EFFICIENCY_GOAL}: "
                 f"{'yes' if v['efficiency_meets_goal'] else 'no'}")
        lines.append(f"| {r['paper']['label']} | {seeds} | {_pct(r['oracle_gain'])} | "
                     f"{v['text']}; {goals} |")
    return lines


def _details(rows: Sequence[dict[str, Any]]) -> list[str]:
    lines = ["", "## Smoothness, predictions and failures (paired episodes)", "",
             "| Scenario | transition speed d / g / r | squared jerk d / g / r | predicted d / g / "
             "r | failure reasons d; g; r | refine ms per episode (r) |",
             "|---|---|---|---|---|---|"]
    for r in rows:
        fr = "; ".join(", ".join(f"{k} {v}" for k, v in r[f"failure_reasons_{s}"].items()) or "-"
                       for s in ("default", "greedy", "refined"))
        lines.append(
            f"| {r['paper']['label']} | " + " / ".join(f"{r[f'transition_speed_{s}']:.3f}"
                                                        for s in ("default", "greedy", "refined"))
            + " | " + " / ".join(f"{r[f'jerk_{s}']:.3g}" for s in ("default", "greedy", "refined"))
            + " | " + " / ".join(f"{r[f'predicted_{s}']:.2f}"
                                 for s in ("default", "greedy", "refined"))
            + f" | {fr} | {r['refine_ms_refined']:.1f} |")
    man = [r for r in rows if "per_letter" in r]
    if man:
        lines += ["", "Manipulation per letter: " + "; ".join(
            f"{letter} (n {v['n']}) default {v['t_default']:.2f}, greedy {v['t_greedy']:.2f}, "
            f"refined {v['t_refined']:.2f}, oracle {v['t_oracle']:.2f} s"
            for letter, v in man[0]["per_letter"].items())
            + f". Mean miss of the inner way-points (rad): greedy "
              f"{man[0]['waypoint_miss_greedy']:.3f}, refined {man[0]['waypoint_miss_refined']:.3f}."]
    return lines


def markdown(rows: Sequence[dict[str, Any]], meta: dict[str, Any]) -> str:
    lines = ["# Table II: subgoal refinement results (reproduced in the ODE simulator)", "",
             f"Episodes {meta['episodes']} per seed and scenario (manipulation: "
             f"{meta['per_letter']} per letter F W A M), episode seeds {meta['seeds']}, models "
             f"from `{meta['models']}`, refinement budget {meta['budget']} per call and the "
             f"default acceptance rule, receding horizon through libsubgoal's executive. Times "
             f"are executed (simulated) seconds of the whole sequence, means over the episodes "
             f"where greedy and refined both succeeded; the oracle (the best executed run over "
             f"a dense set of the free values, subgoal.run.oracle; number of episodes in "
             f"brackets) on the episodes of seeds {meta['oracle_seeds']}, efficiency over "
             f"those. p: paired t-test (two-sided), pooled over the seeds; CI: percentile "
             f"bootstrap over the paired episodes. Wall time {meta['seconds']:.0f} s on "
             f"{meta['processes']} processes.", ""]
    lines += _main_table(rows) + _verdicts(rows) + _details(rows)
    return "\n".join(lines) + "\n"


def _jobs(groups: Sequence[str], episodes: int, per_letter: int, seeds: Sequence[int],
          oracle_seeds: Sequence[int]) -> list[tuple[str, int, int, bool]]:
    jobs = []
    for g in groups:
        n = per_letter if g == "manipulation" else episodes
        jobs += [(sc, k, s, s in oracle_seeds) for s in seeds for sc in GROUPS[g]
                 for k in range(n)]
    return jobs


def reproduce(episodes: int = 100, per_letter: int = 20, seeds: Sequence[int] = (0, 1, 2),
              oracle_seeds: Sequence[int] = (0,), models: str | None = None,
              budget: int | None = None, processes: int = 2, out_dir: Path | None = None,
              groups: Sequence[str] = tuple(GROUPS),
              progress: bool = True) -> tuple[list[dict[str, Any]], Path, Path]:
    from subgoal.core.refine import defaults
    from subgoal.run.scenarios import default_models_dir
    models = str(models or default_models_dir())
    budget = defaults().budget if budget is None else budget
    t0 = time.time()
    outcomes = run_outcomes(_jobs(groups, episodes, per_letter, seeds, oracle_seeds), models,
                            budget, processes, progress, desc="table2 episodes")
    rows = [summarise(g, [o for o in outcomes if o.scenario in GROUPS[g]]) for g in groups]
    meta = {"episodes": episodes, "per_letter": per_letter, "seeds": list(seeds),
            "oracle_seeds": list(oracle_seeds), "models": models, "budget": budget,
            "processes": processes, "seconds": time.time() - t0}
    out_dir = Path(out_dir) if out_dir is not None else reports_dir()
    out_dir.mkdir(parents=True, exist_ok=True)
    md, js = out_dir / "table2.md", out_dir / "table2.json"
    md.write_text(markdown(rows, meta))
    js.write_text(json.dumps([{**r, "run": meta} for r in rows], indent=1, default=float) + "\n")
    return rows, md, js


def _ints(text: str) -> tuple[int, ...]:
    try:
        return tuple(int(v) for v in text.split(",") if v.strip())
    except ValueError:
        raise ValueError(f"expected comma-separated integers, got {text!r}") from None


def _run(args: argparse.Namespace) -> int:
    from subgoal.errors import require_at_least

    require_at_least(1, episodes=args.episodes, per_letter=args.per_letter,
                     processes=args.processes, budget=args.budget)
    groups = parse_groups(args.scenarios)  # errors: one line from subgoal.cli
    rows, md, js = reproduce(args.episodes, args.per_letter, _ints(args.seeds),
                             _ints(args.oracle_seeds), args.models, args.budget,
                             args.processes, groups=groups)
    print(md.read_text())
    print(f"written: {md}, {js}")
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("table2", help="Table II: default, greedy, refined and the executed "
                                      "oracle in every scenario, over several seeds",
                       description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--episodes", type=int, default=100,
                   help="episodes per seed of soccer and of each kitchen scenario (default 100)")
    p.add_argument("--per-letter", type=int, default=20,
                   help="manipulation episodes per seed and letter F, W, A, M (default 20)")
    p.add_argument("--seeds", default="0,1,2", help="episode seeds (default 0,1,2)")
    p.add_argument("--oracle-seeds", default="0",
                   help="seeds whose episodes also get the executed oracle (default 0; '' none)")
    p.add_argument("--models", default=None,
                   help="directory of the model tables (default: $SUBGOAL_MODELS or models/)")
    p.add_argument("--budget", type=int, default=None,
                   help="cost evaluations per sg_refine call (default: sg_refine_defaults of "
                        "libsubgoal)")
    p.add_argument("--scenarios", default="",
                   help="comma-separated rows: soccer, kitchen1, kitchen2 (the scenarios of "
                        "subgoal run) and manipulation (arm_F, arm_W, arm_A, arm_M together); "
                        "default: all")
    p.add_argument("--processes", type=int, default=min(2, mp.cpu_count()),
                   help="worker processes over episodes (default: 2 or the cores)")
    p.set_defaults(run=_run)

"""`subgoal demo` (what `make demo` runs): the soccer scenario end to end. For a handful of the
simulator's soccer episodes: plan (anchoring, pyperplan, causal links, instantiation), refine
the free approach angle and speed (greedy vs refined, sg_refine), execute in the ODE simulator
with receding horizon, and compare; then draw Figures 1 and 3 into build/reports/."""

from __future__ import annotations

import argparse
import time

from subgoal.errors import require_at_least


def _run(args: argparse.Namespace) -> int:
    import numpy as np

    from subgoal.paths import reports_dir
    from subgoal.run.execute import execute_chain
    from subgoal.run.scenarios import build, default_models_dir, load_models

    require_at_least(1, episodes=args.episodes)
    t0 = time.time()
    models = load_models("soccer", args.models)
    src = args.models or default_models_dir()
    print(f"subgoal demo: the soccer scenario (approachBall, dribbleBall), models from {src}\n")
    first = build("soccer", 0, args.seed, models)
    print("episode 0 planned (subgoal plan --scenario soccer --episode 0 prints the whole listing):")
    print(first.plan.plan_text() if first.plan else "")
    print(first.chain.listing())
    print()
    print(f"{'episode':>7}  {'greedy':>8} {'refined':>8} {'default':>8}   refined vs greedy")
    times: dict[str, list[float]] = {"greedy": [], "refined": [], "default": []}
    fails = {s: 0 for s in times}
    for k in range(args.episodes):
        row = {}
        for s in ("greedy", "refined", "default"):
            r = execute_chain(build("soccer", k, args.seed, models), s, seed=1 + k)
            row[s] = r.total_time if r.success else float("nan")
            if not r.success:
                fails[s] += 1
        ok = all(np.isfinite(v) for v in row.values())
        if ok:
            for s in times:
                times[s].append(row[s])
        gain = f"{100 * (1 - row['refined'] / row['greedy']):+.1f} %" if ok else "(failure)"
        cells = " ".join(f"{row[s]:7.2f}s" if np.isfinite(row[s]) else f"{'failed':>8}"
                         for s in ("greedy", "refined", "default"))
        print(f"{k:>7}  {cells}   {gain}")
    g, r, d = (float(np.mean(times[s])) if times[s] else float("nan")
               for s in ("greedy", "refined", "default"))
    print(f"\nmean over {len(times['greedy'])} episodes: greedy {g:.2f} s, refined {r:.2f} s, "
          f"default {d:.2f} s; refined is {100 * (1 - r / g):.1f} % faster than greedy "
          f"(paper, simulated soccer: 9.8 s vs 9.1 s, 6.6 %)")
    print(f"failures: greedy {fails['greedy']}, refined {fails['refined']}, "
          f"default {fails['default']}")
    print("(a handful of episodes; over 100, `subgoal reproduce table2`, docs/execution.md)")
    if not args.no_figures:
        from subgoal.reports.fig1 import figure1
        from subgoal.reports.fig3 import figure3
        p1 = figure1(tuple(range(min(4, args.episodes))), args.seed, args.models)
        p3, v3 = figure3(None, args.seed, args.models)
        print(f"\nfigures: {p1} (paths, greedy vs refined), {p3} (predicted durations over the "
              f"approach angle, episode {int(v3['episode'])}: the first where greedy and refined "
              f"headings differ)")
    print(f"more: `subgoal reproduce table2` (Table II, all scenarios), `subgoal reproduce fig6`, "
          f"`subgoal run --help`; reports go to {reports_dir()}")
    print(f"demo took {time.time() - t0:.1f} s")
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("demo", help="the soccer scenario end to end: plan, refine, execute "
                                    "greedy vs refined, compare",
                       description=__doc__)
    p.add_argument("--episodes", type=int, default=20, help="soccer episodes (default 20)")
    p.add_argument("--seed", type=int, default=0, help="episode seed (default 0)")
    p.add_argument("--models", default=None,
                   help="directory of the model tables (default: $SUBGOAL_MODELS or models/)")
    p.add_argument("--no-figures", action="store_true", help="skip Figures 1 and 3")
    p.set_defaults(run=_run)

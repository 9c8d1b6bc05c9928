"""`subgoal reproduce fig3`: the paper's Figure 3 -- the predicted duration of action 1
(approachBall), action 2 (dribbleBall) and their sum over the approach angle, for a soccer
episode, with the greedy and the refined choice marked. The curves are at the goal speed the
refined choice uses; the greedy marker is at greedy's own (angle, speed).

Which episode: by default the first episode of the seed whose greedy and refined approach
headings differ by more than MIN_HEADING_GAP_DEG (computed when the figure is drawn, over the
first SEARCH_EPISODES episodes): where both choose the same heading the figure has nothing to
show. --episode K draws episode K instead. The title names the episode and the rule."""

from __future__ import annotations

import argparse
import math
from pathlib import Path

from typing import Any

from subgoal.paths import reports_dir

#: the default episode is the first whose greedy and refined headings differ by more than this
MIN_HEADING_GAP_DEG = 30.0
#: ... searched among the first this many episodes of the seed
SEARCH_EPISODES = 50


def _choices(episode: int, seed: int, models: Any, budget: int | None) -> tuple[Any, Any, Any]:
    """The chain of a soccer episode and its greedy and refined refinements (horizon 1)."""
    from subgoal.core.refine import refine
    from subgoal.run.scenarios import build

    chain = build("soccer", episode, seed, models).chain
    if chain.free_ids != [13, 14]:
        raise ValueError(f"expected the free approach angle 13 and speed 14, got "
                         f"{chain.free_ids}")
    g = refine(chain, strategy="greedy", budget=budget, seed=1)
    r = refine(chain, strategy="refined", budget=budget, seed=1, horizon=1)
    return chain, g, r


def heading_gap(g_angle: float, r_angle: float) -> float:
    """|refined - greedy| approach heading in degrees, wrapped into [0, 180]."""
    return abs(math.degrees(math.remainder(r_angle - g_angle, 2.0 * math.pi)))


def first_differing_episode(seed: int, models: Any, budget: int | None = None) -> int:
    """The first episode of `seed` whose greedy and refined headings differ by more than
    MIN_HEADING_GAP_DEG (a ValueError when none of the first SEARCH_EPISODES does)."""
    for k in range(SEARCH_EPISODES):
        _, g, r = _choices(k, seed, models, budget)
        if heading_gap(g.x[0], r.x[0]) > MIN_HEADING_GAP_DEG:
            return k
    raise ValueError(f"no episode among the first {SEARCH_EPISODES} of seed {seed} has greedy "
                     f"and refined headings more than {MIN_HEADING_GAP_DEG:g} deg apart: "
                     f"pass --episode K")


def figure3(episode: int | None = None, seed: int = 0, models: str | None = None,
            out: Path | None = None, budget: int | None = None) -> tuple[Path, dict[str, float]]:
    """Figure 3 for `episode`, or (None) for the first episode of the rule above."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    from subgoal.run.scenarios import load_models

    tables = load_models("soccer", models)
    chosen = episode is None
    if episode is None:
        episode = first_differing_episode(seed, tables, budget)
    chain, g, r = _choices(episode, seed, tables, budget)
    angles = np.linspace(-math.pi, math.pi, 721)
    per = np.array([chain.cost(np.array([a, r.x[1]]))[1] for a in angles])
    fig, ax = plt.subplots(figsize=(7.5, 5.4))
    deg = np.degrees(angles)
    ax.plot(deg, per[:, 0], color="tab:green", label="action 1: approachBall")
    ax.plot(deg, per[:, 1], color="tab:orange", label="action 2: dribbleBall")
    ax.plot(deg, per.sum(axis=1), color="tab:blue", lw=2, label="sum")
    tg, pg = chain.cost(g.x)
    tr, pr = chain.cost(r.x)
    ax.plot(math.degrees(g.x[0]), pg[0], "v", color="tab:green", ms=9,
            label=f"greedy: {math.degrees(g.x[0]):.0f} deg, {g.x[1]:.2f} m/s -> "
                  f"{pg[0]:.2f} + {pg[1]:.2f} = {tg:.2f} s")
    ax.plot(math.degrees(g.x[0]), tg, "v", color="tab:green", ms=9, mfc="none")
    ax.plot(math.degrees(r.x[0]), tr, "o", color="tab:blue", ms=9,
            label=f"refined: {math.degrees(r.x[0]):.0f} deg, {r.x[1]:.2f} m/s -> "
                  f"{pr[0]:.2f} + {pr[1]:.2f} = {tr:.2f} s")
    ax.set_xlabel("approach angle (goal heading of approachBall) [deg]")
    ax.set_ylabel("predicted duration [s]")
    ax.set_xlim(-180, 180)
    ax.set_xticks(range(-180, 181, 45))
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.13), ncol=2)
    why = (f"the first where greedy and refined headings differ by > {MIN_HEADING_GAP_DEG:g} "
           f"deg; " if chosen else "")
    ax.set_title(f"Figure 3: soccer episode {episode} of seed {seed}\n({why}curves at goal "
                 f"speed {r.x[1]:.2f} m/s)", fontsize=10)
    fig.tight_layout()
    out = Path(out) if out is not None else reports_dir() / "fig3.png"
    fig.savefig(out, dpi=120)
    plt.close(fig)
    return out, {"episode": float(episode), "greedy_angle": float(g.x[0]), "greedy_speed": float(g.x[1]),
                 "greedy_total": tg, "refined_angle": float(r.x[0]),
                 "refined_speed": float(r.x[1]), "refined_total": tr}


def _run(args: argparse.Namespace) -> int:
    from subgoal.errors import require_at_least

    require_at_least(0, episode=args.episode)
    path, v = figure3(args.episode, args.seed, args.models)  # errors: one line from subgoal.cli
    print(f"soccer episode {int(v['episode'])} of seed {args.seed}"
          + ("" if args.episode is not None else
             f" (the first whose headings differ by more than {MIN_HEADING_GAP_DEG:g} deg)"))
    print(f"greedy: angle {math.degrees(v['greedy_angle']):.1f} deg, speed "
          f"{v['greedy_speed']:.2f} m/s, predicted sum {v['greedy_total']:.2f} s")
    print(f"refined: angle {math.degrees(v['refined_angle']):.1f} deg, speed "
          f"{v['refined_speed']:.2f} m/s, predicted sum {v['refined_total']:.2f} s")
    print(f"written: {path}")
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("fig3", help="Figure 3: predicted durations over the approach angle",
                       description=__doc__)
    p.add_argument("--episode", type=int, default=None,
                   help=f"soccer episode (default: the first whose greedy and refined headings "
                        f"differ by more than {MIN_HEADING_GAP_DEG:g} deg)")
    p.add_argument("--seed", type=int, default=0, help="episode seed (default 0)")
    p.add_argument("--models", default=None,
                   help="directory of the model tables (default: $SUBGOAL_MODELS or models/)")
    p.set_defaults(run=_run)

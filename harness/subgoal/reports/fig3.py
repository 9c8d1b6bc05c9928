"""`subgoal reproduce fig3`: the paper's Figure 3 -- the predicted duration of action 1
(approachBall), action 2 (dribbleBall) and their sum over the approach angle, for a soccer
episode, with the greedy and the refined choice marked. The curves are at the goal speed the
refined choice uses; the greedy marker is at greedy's own (angle, speed)."""

from __future__ import annotations

import argparse
import math
from pathlib import Path

import numpy as np

from subgoal.paths import reports_dir


def figure3(episode: int = 0, seed: int = 0, models: str | None = None,
            out: Path | None = None, budget: int | None = None) -> tuple[Path, dict[str, float]]:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from subgoal.core.refine import refine
    from subgoal.run.scenarios import build, load_models
    sc = build("soccer", episode, seed, load_models("soccer", models))
    chain = sc.chain
    ids = chain.free_ids
    if ids != [13, 14]:
        raise ValueError(f"expected the free approach angle 13 and speed 14, got {ids}")
    g = refine(chain, strategy="greedy", budget=budget, seed=1)
    r = refine(chain, strategy="refined", budget=budget, seed=1, horizon=1)
    angles = np.linspace(-math.pi, math.pi, 721)
    per = np.array([chain.cost(np.array([a, r.x[1]]))[1] for a in angles])
    fig, ax = plt.subplots(figsize=(7.5, 4.6))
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
    ax.legend(fontsize=8, loc="upper right")
    ax.set_title(f"Figure 3: soccer episode {episode} (curves at goal speed {r.x[1]:.2f} m/s)")
    fig.tight_layout()
    out = Path(out) if out is not None else reports_dir() / "fig3.png"
    fig.savefig(out, dpi=120)
    plt.close(fig)
    return out, {"greedy_angle": float(g.x[0]), "greedy_speed": float(g.x[1]),
                 "greedy_total": tg, "refined_angle": float(r.x[0]),
                 "refined_speed": float(r.x[1]), "refined_total": tr}


def _run(args: argparse.Namespace) -> int:
    try:
        path, v = figure3(args.episode, args.seed, args.models)
    except (FileNotFoundError, ValueError) as exc:
        print(f"subgoal reproduce fig3: error: {exc}")
        return 1
    print(f"greedy: angle {math.degrees(v['greedy_angle']):.1f} deg, speed "
          f"{v['greedy_speed']:.2f} m/s, predicted sum {v['greedy_total']:.2f} s")
    print(f"refined: angle {math.degrees(v['refined_angle']):.1f} deg, speed "
          f"{v['refined_speed']:.2f} m/s, predicted sum {v['refined_total']:.2f} s")
    print(f"written: {path}")
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("fig3", help="Figure 3: predicted durations over the approach angle",
                       description=__doc__)
    p.add_argument("--episode", type=int, default=0, help="soccer episode (default 0)")
    p.add_argument("--seed", type=int, default=0, help="episode seed (default 0)")
    p.add_argument("--models", default=None,
                   help="directory of the model tables (default: $SUBGOAL_MODELS or models/)")
    p.set_defaults(run=_run)

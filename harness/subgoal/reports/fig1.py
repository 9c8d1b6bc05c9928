"""`subgoal reproduce fig1`: the paper's Figure 1 -- soccer paths, greedy versus refined, top
view, for a few episodes executed in the simulator (approachBall, then dribbleBall to the pose in
front of the goal; dots and arrows: where each action ended, and the heading there)."""

from __future__ import annotations

import argparse
from pathlib import Path

from subgoal.paths import reports_dir


def figure1(episodes: tuple[int, ...] = (0, 1, 2, 3), seed: int = 0, models: str | None = None,
            out: Path | None = None, budget: int | None = None) -> Path:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from subgoal.run.execute import execute_chain
    from subgoal.reports.figures import draw_run, draw_scene
    from subgoal.run.scenarios import build, load_models
    m = load_models("soccer", models)
    cols = min(2, len(episodes))
    rows = (len(episodes) + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(6.2 * cols, 4.6 * rows), squeeze=False)
    for ax, k in zip(axes.flat, episodes):
        runs = [execute_chain(build("soccer", k, seed, m), s, budget=budget, seed=1 + k)
                for s in ("greedy", "refined")]
        draw_scene(ax, runs[0])
        for r in runs:
            draw_run(ax, r)
        ax.set_title(f"episode {k}")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, loc="best")
    for ax in list(axes.flat)[len(episodes):]:
        ax.axis("off")
    fig.suptitle("Figure 1: approachBall + dribbleBall, greedy (dashed) vs refined (solid)")
    fig.tight_layout()
    out = Path(out) if out is not None else reports_dir() / "fig1.png"
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out


def _run(args: argparse.Namespace) -> int:
    from subgoal.errors import require_at_least

    require_at_least(0, episodes=min(args.episodes))
    path = figure1(tuple(args.episodes), args.seed, args.models)  # errors: one line from subgoal.cli
    print(f"written: {path}")
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("fig1", help="Figure 1: soccer paths, greedy vs refined (top view)",
                       description=__doc__)
    p.add_argument("--episodes", type=int, nargs="+", default=[0, 1, 2, 3],
                   help="soccer episodes to draw (default 0 1 2 3)")
    p.add_argument("--seed", type=int, default=0, help="episode seed (default 0)")
    p.add_argument("--models", default=None,
                   help="directory of the model tables (default: $SUBGOAL_MODELS or models/)")
    p.set_defaults(run=_run)

"""`subgoal reproduce fig6`: the paper's Figure 6 -- the arm drawing the letters F, W, A, M in
joint space, with the joint velocities at the way-points zero (default strategy, green dashed)
and refined (blue solid), executed in the simulator."""

from __future__ import annotations

import argparse
from pathlib import Path

from subgoal.paths import reports_dir


def figure6(episode: int = 0, seed: int = 0, models: str | None = None,
            out: Path | None = None, budget: int | None = None) -> tuple[Path, dict[str, tuple[float, float]]]:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from subgoal.run.execute import execute_chain
    from subgoal.reports.figures import draw_scene
    from subgoal.run.scenarios import build, load_models
    m = load_models("arm2", models)
    fig, axes = plt.subplots(1, 4, figsize=(15, 4.4))
    times: dict[str, tuple[float, float]] = {}
    for ax, letter in zip(axes, "FWAM"):
        sc_name = f"arm_{letter}"
        runs = {s: execute_chain(build(sc_name, episode, seed, m), s, budget=budget,
                                 seed=1 + episode) for s in ("default", "refined")}
        draw_scene(ax, runs["default"])
        for s, style in (("default", dict(color="tab:green", ls="--")),
                         ("refined", dict(color="tab:blue", ls="-"))):
            r = runs[s]
            tr = r.trajectory
            label = f"{'zero' if s == 'default' else 'refined'}: {r.total_time:.2f} s" + \
                ("" if r.success else " (failed)")
            if tr:
                ax.plot(tr["q1"], tr["q2"], lw=1.6, label=label, **style)
        times[letter] = (runs["default"].total_time, runs["refined"].total_time)
        ax.set_title(f"letter {letter}")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, loc="lower center")
    fig.suptitle("Figure 6: drawing letters with way-point velocities zero (green, dashed) and "
                 "refined (blue, solid)")
    fig.tight_layout()
    out = Path(out) if out is not None else reports_dir() / "fig6.png"
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out, times


def _run(args: argparse.Namespace) -> int:
    from subgoal.errors import require_at_least

    require_at_least(0, episode=args.episode)
    path, times = figure6(args.episode, args.seed, args.models)  # errors: one line from subgoal.cli
    for letter, (d, r) in times.items():
        print(f"{letter}: zero velocities {d:.2f} s, refined {r:.2f} s")
    print(f"written: {path}")
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("fig6", help="Figure 6: the letters in joint space, zero vs refined "
                                    "way-point velocities", description=__doc__)
    p.add_argument("--episode", type=int, default=0, help="episode of each letter (default 0)")
    p.add_argument("--seed", type=int, default=0, help="episode seed (default 0)")
    p.add_argument("--models", default=None,
                   help="directory of the model tables (default: $SUBGOAL_MODELS or models/)")
    p.set_defaults(run=_run)

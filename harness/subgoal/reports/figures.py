"""Figures of executed episodes (matplotlib, Agg): top view for the bases (path, ball, tables,
cups, where each action ended), joint space for the arm (path, way-points)."""

from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING, Sequence

if TYPE_CHECKING:  # matplotlib is imported where a figure is drawn: `subgoal reproduce` loads
    from matplotlib.axes import Axes  # every report module to register it

    from subgoal.run.execute import RunResult

STYLE = {"default": dict(color="0.45", ls=":"), "greedy": dict(color="tab:green", ls="--"),
         "refined": dict(color="tab:blue", ls="-")}


def draw_run(ax: Axes, r: RunResult, label: str | None = None, marks: bool = True,
             step_names: bool = False) -> None:
    """One run into an axis: top view (bases) or joint space (arm); `marks`: a dot (and for the
    bases an arrow of the heading) where each action ended; `step_names`: each dot named by
    its step and action (for a figure of one run)."""
    tr = r.trajectory
    style = STYLE.get(r.strategy, {})
    text = label if label is not None else f"{r.strategy}: {r.total_time:.2f} s" + \
        ("" if r.success else " (failed)")
    if not tr:
        return
    if r.scenario.startswith("arm_"):
        ax.plot(tr["q1"], tr["q2"], lw=1.6, label=text, **style)
        if marks:
            for s, step in zip(r.steps, range(1, len(r.steps) + 1)):
                i = max(0, int((tr["step"] <= step).sum()) - 1)
                ax.plot(tr["q1"][i], tr["q2"][i], "o", ms=3, color=style.get("color", "k"))
        return
    ax.plot(tr["x"], tr["y"], lw=1.6, label=text, **style)
    if marks:
        names: list[tuple[float, float, list[str]]] = []  # actions ending at one place share
        for step, s in zip(range(1, len(r.steps) + 1), r.steps):
            sel = tr["step"] == step
            if sel.any():
                i = int(sel.nonzero()[0][-1])
                x, y = float(tr["x"][i]), float(tr["y"][i])
                ax.plot(x, y, "o", ms=4, color=style.get("color", "k"),
                        label="end of an action, heading" if step == 1 and step_names else None)
                if names and math.hypot(x - names[-1][0], y - names[-1][1]) < 0.05:
                    names[-1][2].append(f"{step}: {s.label}")
                else:
                    names.append((x, y, [f"{step}: {s.label}"]))
                ax.annotate("", (tr["x"][i] + 0.3 * math.cos(tr["phi"][i]),
                                 tr["y"][i] + 0.3 * math.sin(tr["phi"][i])),
                            (tr["x"][i], tr["y"][i]),
                            arrowprops=dict(arrowstyle="->", color=style.get("color", "k")))
        for x, y, texts in names if step_names else []:
            ax.annotate(", ".join(texts), (x, y), textcoords="offset points", xytext=(6, -12),
                        fontsize=8, color=style.get("color", "k"))


def draw_scene(ax: Axes, r: RunResult) -> None:
    """Static parts: the ball and the goal pose (soccer), tables and cups (kitchen), the
    way-points (arm)."""
    from matplotlib.patches import Circle, Rectangle

    s = r.start
    if r.scenario.startswith("arm_"):
        from subgoal.sim.episodes import episode
        wps = episode(r.scenario, r.episode, r.seed).goal["waypoints"]
        ax.plot([w[0] for w in wps], [w[1] for w in wps], "s", color="0.3", ms=5, mfc="none",
                label="way-points")
        ax.set_xlabel("q1 (yaw) [rad]")
        ax.set_ylabel("q2 (pitch) [rad]")
        ax.set_aspect("equal", adjustable="datalim")
        return
    if s is None:
        return
    if r.scenario == "soccer":
        ax.add_patch(Circle(s.ball, 0.11, color="orange", zorder=3, label="ball"))
        ax.plot([s.x], [s.y], "k^", ms=7, label="start")
        ax.annotate("", (s.x + 0.4 * math.cos(s.phi), s.y + 0.4 * math.sin(s.phi)), (s.x, s.y),
                    arrowprops=dict(arrowstyle="->", color="k"))
        ax.plot([6, 6], [-1, 1], "k-", lw=4)
        ax.plot([4.5], [0.0], "kx", ms=8, label="dribble goal")
    else:  # kitchen: tables A, B, ... in the simulator's order (subgoal.sim.episodes)
        for n, t in enumerate(s.tables):
            ax.add_patch(Rectangle((t.x - t.sx / 2, t.y - t.sy / 2), t.sx, t.sy, color="0.85",
                                   label="tables" if n == 0 else None))
            ax.annotate(f"table {chr(ord('A') + n)}", (t.x, t.y), ha="center", va="center",
                        fontsize=9, color="0.35")
        for n, c in enumerate(s.cups):
            ax.plot(c.x, c.y, "o", color="brown", ms=6, label="cups at the start" if n == 0
                    else None)
        ax.add_patch(Circle((s.x, s.y), 0.26, fill=False, color="k", ls=":",
                            label="robot at the start"))
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_aspect("equal", adjustable="datalim")


def plot_runs(runs: Sequence[RunResult], path: Path, title: str = "") -> Path:
    """Runs of one episode (e.g. greedy and refined) in one figure; returns the path."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 5.5))
    draw_scene(ax, runs[0])
    for r in runs:
        draw_run(ax, r, step_names=len(runs) == 1)
    ax.grid(alpha=0.3)
    ax.legend(loc="best", fontsize=8)
    ax.set_title(title or f"{runs[0].scenario} episode {runs[0].episode}")
    fig.tight_layout()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path

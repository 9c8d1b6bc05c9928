"""Figures of one executed action: top view for the bases (path, headings, ball, tables, cups),
joint space for the arm (path and the profile generator's reference), and speeds over time."""

from __future__ import annotations

import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.patches import Circle, Rectangle  # noqa: E402

from subgoal.sim.world import Result, State  # noqa: E402


def plot_result(result: Result, world: str, path: str | Path, start: State | None = None,
                title: str = "") -> Path:
    if result.trajectory is None:
        raise ValueError("the result has no trajectory: execute with trajectory=True")
    tr = result.trajectory
    fig, (ax, axs) = plt.subplots(1, 2, figsize=(11, 4.8), gridspec_kw={"width_ratios": [3, 2]})
    if world == "arm2":
        ax.plot(tr["q1"], tr["q2"], "b-", label="joints")
        ax.plot(tr["ref1"], tr["ref2"], "g--", lw=1, label="profile reference")
        ax.plot(tr["q1"][0], tr["q2"][0], "ko", label="start")
        ax.set_xlabel("q1 (yaw) [rad]")
        ax.set_ylabel("q2 (pitch) [rad]")
        axs.plot(tr["t"], tr["dq1"], label="dq1")
        axs.plot(tr["t"], tr["dq2"], label="dq2")
        axs.set_ylabel("joint speed [rad/s]")
    else:
        fs = result.final_state
        for n, t in enumerate(fs.tables):
            ax.add_patch(Rectangle((t.x - t.sx / 2, t.y - t.sy / 2), t.sx, t.sy, color="0.8",
                                   label="tables" if n == 0 else None))
        for n, c in enumerate(fs.cups):
            ax.plot(c.x, c.y, "o", color="brown", ms=6, label="cups at the end" if n == 0 else None)
        if start is not None:
            for n, c in enumerate(start.cups):
                ax.plot(c.x, c.y, "o", mfc="none", color="brown", ms=6,
                        label="cups at the start" if n == 0 else None)
        ax.plot(tr["x"], tr["y"], "b-", label="robot")
        if world == "kitchen":  # base outline at the start and the end, and the final arm
            for i, style, what in ((0, ":", "base at the start"), (-1, "-", "base at the end")):
                ax.add_patch(Circle((tr["x"][i], tr["y"][i]), 0.26, fill=False, ls=style,
                                    color="b", label=what))
            x0, y0, ph = fs.x, fs.y, fs.phi
            sx, sy = x0 + 0.20 * math.cos(ph), y0 + 0.20 * math.sin(ph)
            ex, ey = sx + 0.50 * math.cos(ph + fs.q[0]), sy + 0.50 * math.sin(ph + fs.q[0])
            tx = ex + 0.45 * math.cos(ph + fs.q[0] + fs.q[1])
            ty = ey + 0.45 * math.sin(ph + fs.q[0] + fs.q[1])
            ax.plot([sx, ex, tx], [sy, ey, ty], "-o", color="purple", ms=3, label="arm (end)")
        step = max(1, len(tr["x"]) // 25)
        ax.quiver(tr["x"][::step], tr["y"][::step], [math.cos(p) for p in tr["phi"][::step]],
                  [math.sin(p) for p in tr["phi"][::step]], scale=30, width=0.003, color="b")
        if world == "soccer" and (abs(tr["ball_x"]).max() > 0 or abs(tr["ball_y"]).max() > 0):
            ax.plot(tr["ball_x"], tr["ball_y"], "-", color="orange", label="ball")
        ax.set_aspect("equal", adjustable="datalim")
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        axs.plot(tr["t"], tr["v"], label="v [m/s]")
        axs.plot(tr["t"], tr["omega"], label="omega [rad/s]")
        if world == "kitchen":
            axs.plot(tr["t"], tr["q1"], "--", label="q1 [rad]")
            axs.plot(tr["t"], tr["q2"], "--", label="q2 [rad]")
    ax.legend(loc="best", fontsize=8)
    ax.grid(alpha=0.3)
    axs.set_xlabel("t [s]")
    axs.legend(loc="best", fontsize=8)
    axs.grid(alpha=0.3)
    status = "success" if result.success else f"FAILED: {result.failure}"
    fig.suptitle(title or f"{world} {result.action}: {result.duration:.2f} s, {status}")
    fig.tight_layout()
    out = Path(path)
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out

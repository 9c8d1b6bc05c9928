"""Figures of a fitted model (matplotlib, Agg backend): predicted against actual values and the
residuals, for the training rows and, when given, held-out rows."""

from __future__ import annotations

from pathlib import Path

import numpy as np


def fit_figure(path: str | Path, y_train: np.ndarray, p_train: np.ndarray,
               y_test: np.ndarray | None = None, p_test: np.ndarray | None = None,
               title: str = "", unit: str = "") -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    sets = [("training", y_train, p_train, "tab:blue")]
    if y_test is not None and p_test is not None and len(y_test):
        sets.append(("test", y_test, p_test, "tab:orange"))
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4.6))
    lo = min(float(np.min(s[1])) for s in sets)
    hi = max(float(np.max(s[1])) for s in sets)
    ax1.plot([lo, hi], [lo, hi], color="0.5", lw=1, label="ideal")
    for label, y, p, color in sets:
        mae = float(np.mean(np.abs(p - y)))
        ax1.scatter(y, p, s=4, alpha=0.4, color=color, label=f"{label}: MAE {mae:.4g}")
        ax2.hist(p - y, bins=60, alpha=0.6, color=color, label=label, density=True)
    u = f" [{unit}]" if unit else ""
    ax1.set_xlabel(f"actual{u}")
    ax1.set_ylabel(f"predicted{u}")
    ax1.legend(loc="upper left", markerscale=3)
    ax1.set_title("predicted vs actual")
    ax2.set_xlabel(f"predicted - actual{u}")
    ax2.set_ylabel("density")
    ax2.legend()
    ax2.set_title("residuals")
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    path = Path(path)
    tmp = path.with_name(f".{path.name}.tmp.png")
    fig.savefig(tmp, dpi=110)
    plt.close(fig)
    tmp.replace(path)

"""Writes logs/*.csv: a SYNTHETIC stand-in for the warehouse robot's execution log.

We have no warehouse robot. These rows come from the documented timing model below with
Gaussian noise, seeded, so that `subgoal fit-tree` has something with the physics of such a
robot to learn from. A user replaces them by their own robot's log: one row per executed
action, the action type's features (as its C feature map computes them) and the measured
duration. Rerun with

    .venv/bin/python examples/warehouse/make_log.py [--out DIR]   # needs `make build` (the .so)

The timing model (every constant below; durations in s):
  drive (goto_pose; a differential-drive base): it turns on the spot towards the goal at
      TURN_RATE, drives the straight line with a trapezoidal speed profile (acceleration
      ACCEL, top speed TOP_SPEED, from its start speed v to its goal speed vg), then turns on
      the spot to its goal heading; plus DRIVE_SETTLE.
  pick, drop (the user types of warehouse_types.c): the turret turns from the base's heading
      to the face of the shelf or conveyor at TURRET_RATE (slower than the base turns), the
      lift travels to the level and back at LIFT_SPEED, plus a fixed grasp (PICK_FIXED) or
      release (DROP_FIXED) time.
  noise: N(0, NOISE_SD) on every duration.
The durations are computed here from the raw parameters; the feature columns come from the
types' C feature maps (the harness's catalogue), as they would for a real log.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

import numpy as np

from subgoal.core.catalogue import action_type, load_user_types

HERE = Path(__file__).resolve().parent
TYPES_SO = HERE / "../../build/examples/warehouse/libwarehouse_types.so"
SEED = 16
ROWS = {"goto_pose": 3000, "pick": 300, "drop": 300}
TEST_ROWS = 200

TURN_RATE = 0.9      # rad/s, the base turning on the spot
ACCEL = 0.5          # m/s^2
TOP_SPEED = 1.0      # m/s
DRIVE_SETTLE = 0.3   # s
TURRET_RATE = 0.5    # rad/s
LIFT_SPEED = 0.4     # m/s
PICK_FIXED = 1.5     # s, close the gripper
DROP_FIXED = 0.8     # s, open it
NOISE_SD = 0.05      # s
FLOOR = ((0.0, 7.0), (0.0, 5.0))   # m, where the base drives


def wrap(a: np.ndarray) -> np.ndarray:
    return (a + math.pi) % (2 * math.pi) - math.pi


def straight_time(d: np.ndarray, v0: np.ndarray, vg: np.ndarray) -> np.ndarray:
    """Time of a trapezoidal (or triangular) profile over d from v0 to vg."""
    peak = np.sqrt((2 * ACCEL * d + v0 ** 2 + vg ** 2) / 2)
    capped = np.minimum(peak, TOP_SPEED)
    ramps = (2 * capped - v0 - vg) / ACCEL
    ramp_dist = (2 * capped ** 2 - v0 ** 2 - vg ** 2) / (2 * ACCEL)
    t = ramps + np.maximum(d - ramp_dist, 0.0) / TOP_SPEED
    # too short to reach vg from v0 at ACCEL: constant acceleration the whole way
    short = peak < np.maximum(v0, vg)
    return np.where(short, 2 * d / np.maximum(v0 + vg, 1e-9), t)


def drive_rows(rng: np.random.Generator, n: int) -> tuple[np.ndarray, np.ndarray]:
    (x0, x1), (y0, y1) = FLOOR
    x, xg = rng.uniform(x0, x1, (2, n))
    y, yg = rng.uniform(y0, y1, (2, n))
    phi, phig = rng.uniform(-math.pi, math.pi, (2, n))
    # half the drives start or end standing, as in front of a shelf
    v = np.where(rng.random(n) < 0.5, 0.0, rng.uniform(0.0, TOP_SPEED, n))
    vg = np.where(rng.random(n) < 0.5, 0.0, rng.uniform(0.0, TOP_SPEED, n))
    line = np.arctan2(yg - y, xg - x)
    d = np.hypot(xg - x, yg - y)
    t = (np.abs(wrap(line - phi)) + np.abs(wrap(phig - line))) / TURN_RATE \
        + straight_time(d, v, vg) + DRIVE_SETTLE
    return np.column_stack([x, y, phi, v, xg, yg, phig, vg]), t


def handle_rows(rng: np.random.Generator, n: int, fixed: float) -> tuple[np.ndarray, np.ndarray]:
    phi = rng.uniform(-math.pi, math.pi, n)
    face = rng.uniform(-math.pi, math.pi, n)
    height = rng.uniform(0.1, 1.8, n)
    t = fixed + np.abs(wrap(phi - face)) / TURRET_RATE + 2 * height / LIFT_SPEED
    return np.column_stack([phi, face, height]), t


def write(path: Path, names: tuple[str, ...], features: np.ndarray, t: np.ndarray) -> None:
    lines = [",".join((*names, "duration"))]
    lines += [",".join(f"{v:.6f}" for v in (*row, d)) for row, d in zip(features, t)]
    path.write_text("\n".join(lines) + "\n")


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", type=Path, default=HERE / "logs", help="folder (default: logs/)")
    out = ap.parse_args(argv).out
    load_user_types(TYPES_SO)
    rng = np.random.default_rng(SEED)
    out.mkdir(parents=True, exist_ok=True)
    for name, n in ROWS.items():
        for part, rows in (("train", n), ("test", TEST_ROWS)):
            if name == "goto_pose":
                params, t = drive_rows(rng, rows)
            else:
                params, t = handle_rows(rng, rows, PICK_FIXED if name == "pick" else DROP_FIXED)
            t = t + rng.normal(0.0, NOISE_SD, rows)
            typ = action_type(name)
            write(out / f"{name}-{part}.csv", typ.feature_names, typ.features(params), t)
    print(f"make_log: wrote {', '.join(sorted(p.name for p in out.glob('*.csv')))} in {out}")


if __name__ == "__main__":
    main()

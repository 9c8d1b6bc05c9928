"""Episode generators for the paper's scenarios (section IV, figure 5).

`episode(scenario, k, seed)` returns the `Episode` for episode k of seed s: the same (scenario,
k, seed) always gives the same episode, independent of which other episodes were drawn.

Scenarios and their goal dicts:

soccer   world "soccer": robot anywhere on the 12 x 8 m field (x in [-6, 6], y in [-4, 4]) with
         random heading, at rest; the ball elsewhere on the field (>= 1 m from the robot).
         goal = {"ball": (bx, by), "goal_pose": (4.5, 0.0, 0.0, 0.0)}: be at the ball, then be in
         front of the opponent goal (x = 6) facing it, with the ball (x, y, phi, v).
kitchen1 world "kitchen": table A (0.8 x 1.2 m) displaced along x, table B (1.2 x 0.8 m)
kitchen2 displaced along x, robot start displaced along y, cup(s) on table A displaced along
         A's y axis (the arrows of figure 5). Cups are gripped over A's -x edge (the robot faces
         +x) and put over B's -y edge (the robot faces +y).
         goal = {"deliveries": [{"cup": i, "table": 1, "place": (x, y)}, ...],
                 "grip_table": 0, "grip_edge": "-x", "put_table": 1, "put_edge": "-y"}
         kitchen1 has one cup, kitchen2 two (both to table B).
arm_F, arm_W, arm_A, arm_M
         world "arm2": way-points in joint space (q1 yaw, q2 pitch, rad) of the letter, shifted
         as a whole by a random offset (+-0.1 rad per joint); the arm starts at rest at the
         first way-point. goal = {"letter": "F", "waypoints": [(q1, q2), ...],
         "vc": (1.0, 1.0), "acc": (2.0, 2.0)} (default cruise speed and acceleration per joint).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from subgoal.sim.world import Cup, State, Table, World

SCENARIOS = ("soccer", "kitchen1", "kitchen2", "arm_F", "arm_W", "arm_A", "arm_M")

FIELD_X, FIELD_Y = 6.0, 4.0
TABLE_H = 0.72
CUP_H = 0.12

#: letters as joint-space way-points (q1 = yaw, left-right; q2 = pitch, up-down), rad
LETTERS: dict[str, list[tuple[float, float]]] = {
    "F": [(-0.4, -0.3), (-0.4, 0.3), (0.2, 0.3), (-0.4, 0.3), (-0.4, 0.9), (0.4, 0.9)],
    "W": [(-0.6, 0.9), (-0.3, -0.3), (0.0, 0.5), (0.3, -0.3), (0.6, 0.9)],
    "A": [(-0.5, -0.3), (0.0, 0.9), (0.5, -0.3), (0.25, 0.3), (-0.25, 0.3)],
    "M": [(-0.5, -0.3), (-0.5, 0.9), (0.0, 0.2), (0.5, 0.9), (0.5, -0.3)],
}


@dataclass
class Episode:
    scenario: str
    world: str
    index: int
    seed: int
    state: State
    goal: dict[str, Any]


def _rng(scenario: str, k: int, seed: int) -> np.random.Generator:
    tag = sum((i + 1) * ord(c) for i, c in enumerate(scenario))
    return np.random.default_rng([int(seed), int(k), tag])


def soccer_episode(k: int, seed: int) -> Episode:
    rng = _rng("soccer", k, seed)
    s = World.default_state("soccer")
    s.x, s.y = rng.uniform(-5.0, 5.0), rng.uniform(-3.5, 3.5)
    s.phi = rng.uniform(-math.pi, math.pi)
    s.v = s.omega = 0.0
    while True:
        bx, by = rng.uniform(-4.5, 4.5), rng.uniform(-3.0, 3.0)
        if math.hypot(bx - s.x, by - s.y) >= 1.0:
            break
    s.ball_present = True
    s.ball = (bx, by)
    s.ball_v = (0.0, 0.0)
    return Episode("soccer", "soccer", k, seed, s,
                   {"ball": (bx, by), "goal_pose": (4.5, 0.0, 0.0, 0.0)})


def kitchen_episode(k: int, seed: int, n_cups: int = 1) -> Episode:
    name = f"kitchen{n_cups}"
    rng = _rng(name, k, seed)
    s = World.default_state("kitchen")
    a = Table(2.0 + rng.uniform(-0.3, 0.3), 0.0, 0.8, 1.2, TABLE_H)
    b = Table(rng.uniform(-0.5, 0.5), 2.5, 1.2, 0.8, TABLE_H)
    s.tables = [a, b]
    s.x, s.y, s.phi = -0.5, rng.uniform(-1.0, 0.0), 0.0
    s.v = s.omega = 0.0
    s.held_cup = -1
    # cups 0.15 m in from A's -x edge, displaced along A's y axis (>= 0.25 m apart)
    ys: list[float] = []
    while len(ys) < n_cups:
        y = rng.uniform(-0.45, 0.45)
        if all(abs(y - o) >= 0.25 for o in ys):
            ys.append(y)
    s.cups = [Cup(a.x - 0.5 * a.sx + 0.15, a.y + y, TABLE_H + 0.5 * CUP_H) for y in ys]
    offsets = (-0.2, 0.2) if n_cups == 2 else (0.0,)
    places = [(b.x + dx, b.y - 0.5 * b.sy + 0.15) for dx in offsets]
    goal = {"deliveries": [{"cup": i, "table": 1, "place": p} for i, p in enumerate(places)],
            "grip_table": 0, "grip_edge": "-x", "put_table": 1, "put_edge": "-y"}
    return Episode(name, "kitchen", k, seed, s, goal)


def arm_episode(letter: str, k: int, seed: int) -> Episode:
    if letter not in LETTERS:
        raise ValueError(f"unknown letter {letter!r}: expected one of {', '.join(LETTERS)}")
    rng = _rng(f"arm_{letter}", k, seed)
    off = rng.uniform(-0.1, 0.1, size=2)
    wps = [(q1 + off[0], q2 + off[1]) for q1, q2 in LETTERS[letter]]
    s = World.default_state("arm2")
    s.q = wps[0]
    s.dq = (0.0, 0.0)
    return Episode(f"arm_{letter}", "arm2", k, seed, s,
                   {"letter": letter, "waypoints": wps, "vc": (1.0, 1.0), "acc": (2.0, 2.0)})


def episode(scenario: str, k: int, seed: int = 0) -> Episode:
    """Episode k of seed `seed` of a scenario (one of SCENARIOS)."""
    if scenario == "soccer":
        return soccer_episode(k, seed)
    if scenario in ("kitchen1", "kitchen2"):
        return kitchen_episode(k, seed, n_cups=int(scenario[-1]))
    if scenario.startswith("arm_"):
        return arm_episode(scenario[4:], k, seed)
    raise ValueError(f"unknown scenario {scenario!r}: expected one of {', '.join(SCENARIOS)}")

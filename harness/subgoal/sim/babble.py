"""Motor babbling: random parameterisations of an action, executed in the simulator, in parallel
processes. Each episode k of a seed is independent of the others (its own world seed and random
parameters), so results do not depend on the number of processes."""

from __future__ import annotations

import math
import multiprocessing as mp
from dataclasses import dataclass

import numpy as np
from tqdm import tqdm

from subgoal.sim.world import World

#: the actions babbling knows, per world
BABBLE_ACTIONS = {"soccer": ("goto_pose", "dribble_ball"), "arm2": ("reach",),
                  "kitchen": ("goto_pose", "goto_pose_arm", "grip", "put")}


@dataclass
class BabbleRow:
    k: int
    params: list[float]
    duration: float
    success: bool
    failure: str


def random_params(world: str, action: str, rng: np.random.Generator) -> list[float]:
    """Random parameters of an action within the region the robot works in."""
    u = rng.uniform
    if world == "soccer" and action in ("goto_pose", "dribble_ball"):
        x, y = u(-5, 5), u(-3.5, 3.5)
        while True:
            xg, yg = u(-5, 5), u(-3.5, 3.5)
            if math.hypot(xg - x, yg - y) > 0.3:
                break
        if action == "goto_pose":
            return [x, y, u(-math.pi, math.pi), u(0, 2.0), xg, yg, u(-math.pi, math.pi), u(0, 0.5)]
        return [x, y, u(-math.pi, math.pi), u(0, 0.3), xg, yg, u(-math.pi, math.pi), u(0, 0.5)]
    if world == "arm2" and action == "reach":
        vc = [u(0.3, 2.0), u(0.3, 2.0)]
        return [u(-1, 1), u(-0.5, 1.0), u(-0.5, 0.5) * vc[0], u(-0.5, 0.5) * vc[1], vc[0], vc[1],
                u(-1, 1), u(-0.5, 1.0), u(-0.6, 0.6) * vc[0], u(-0.6, 0.6) * vc[1],
                u(1, 5), u(1, 5)]
    if world == "kitchen" and action in ("goto_pose", "goto_pose_arm"):
        # the open floor of the default kitchen, west of table A and south of table B
        p = [u(-1.5, 1.0), u(-1.5, 1.5), u(-math.pi, math.pi), u(0, 0.6),
             u(-1.5, 1.0), u(-1.5, 1.5), u(-math.pi, math.pi), u(0, 0.4)]
        if action == "goto_pose_arm":
            p += [u(-1.5, 1.5), u(-2.4, 0), u(-1.5, 1.5), u(-2.4, 0)]
        return p
    if world == "kitchen" and action in ("grip", "put"):
        return [u(0.40, 0.80), u(0.08, 0.35), u(-0.45, 0.45), u(-1.5, 1.5), u(-2.4, 0.0)]
    raise ValueError(f"no babbling for {action!r} in the {world} world")


def _setup(world: World, action: str) -> None:
    if world.name == "soccer" and action == "goto_pose":  # babble navigation without the ball
        s = world.state()
        s.ball_present = False
        world.set_state(s)


def babble_one(world: World, action: str, k: int, seed: int) -> BabbleRow:
    rng = np.random.default_rng([seed, k, 7])
    world.reset(seed=(seed * 1_000_003 + k) & 0xFFFFFFFF)
    _setup(world, action)
    p = random_params(world.name, action, rng)
    r = world.execute(action, p)
    return BabbleRow(k, p, r.duration, r.success, r.failure)


def _work(args: tuple[str, str, int, int, int, dict]) -> list[BabbleRow]:
    world_name, action, seed, lo, hi, options = args
    w = World(world_name, seed=seed, **options)
    return [babble_one(w, action, k, seed) for k in range(lo, hi)]


def babble(world: str, action: str, n: int, seed: int = 0, processes: int = 1,
           progress: bool = False, **options: float) -> list[BabbleRow]:
    """n random episodes of an action, in `processes` worker processes (rows in k order)."""
    chunk = 25
    jobs = [(world, action, seed, lo, min(n, lo + chunk), options) for lo in range(0, n, chunk)]
    rows: list[BabbleRow] = []
    bar = tqdm(total=n, desc=f"babble {world}/{action}", disable=not progress, unit="ep")
    if processes <= 1:
        for j in jobs:
            part = _work(j)
            rows += part
            bar.update(len(part))
    else:
        with mp.get_context("fork").Pool(processes) as pool:
            for part in pool.imap(_work, jobs):
                rows += part
                bar.update(len(part))
    bar.close()
    return rows

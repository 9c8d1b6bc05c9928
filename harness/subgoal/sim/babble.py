"""Motor babbling: random parameterisations of an action, executed in the simulator, in parallel
processes. Each episode k of a seed is independent of the others (its own world seed and random
parameters drawn from (seed, k) alone), so results do not depend on the number of processes.

The parameters cover the action's *operating range*: the ranges the planner
(subgoal.planning.instantiate) and the paper's episodes (subgoal.sim.episodes) use.

- soccer goto_pose (approachBall): start anywhere on the field (|x| <= 5, |y| <= 3.5), any
  heading, v in [0, 0.5]; goal: the ball, at rest >= 1 m away (|x| <= 4.5, |y| <= 3, as the
  episodes), any goal heading, goal speed in [0, 0.3] (slow, for dribbleBall).
- soccer dribble_ball: start in the ball's region, any heading, v in [0, 0.3]; goal anywhere on
  the field >= 0.5 m away, facing onward (goal heading within +-pi/2 of the start-goal line, as
  every goal in front of the opponent goal and the paper's example), goal speed in [0, 0.3].
- kitchen goto_pose_arm: start and goal on the kitchen floor (x, y in [-1.5, 2]), any headings,
  at rest (probability 3/4: grip and put need a standing base) or moving (v <= 0.6, goal
  v <= 0.4); arm start and goal postures in the planner's range q1 [-1.5, 1.5], q2 [-2.6, 0].
  kitchen goto_pose: the same without the arm.
- kitchen grip, put: the base at rest facing +x in front of table 0's -x edge (the default
  kitchen's table), on the line through the table's centre, at a distance d in [0.40, 0.80] from
  the edge; the target (the cup for grip, the place point for put) 0.08-0.35 m behind the edge
  and within +-0.30 m laterally; arm start posture as above. The parameters are world-frame
  (x, y, phi, tx, ty, q1, q2; docs/actions.md); they are drawn as (d, cx, cy, q1, q2) and mapped
  onto table 0 (`_kitchen_grip_params`), as the simulator placed them before grip and put were
  world-frame (sampler version 3), so the episodes are the same.
- arm2 reach: way-points q1 in [-0.9, 0.9], q2 in [-0.6, 1.2] (the letters +-0.2 rad),
  way-point velocities in [-vc, vc], cruise speeds vc in [0.5, 1.5] rad/s, accelerations in
  [1, 3] rad/s^2 per joint.

Kitchen (sampler version 4): grip and put with world-frame parameters (the same episodes as
version 3, which drew the table-frame layout d, cx, cy, q1, q2).

Soccer (sampler version 4): with probability SITUATED_FRACTION an episode is situated as the
soccer scenario instead (`situated_soccer`: approachBall from rest with free goal heading and
speed over their full ranges; dribbleBall from the state such an approach leaves, to the
scenario's goal pose), drawn from the babbling seed, never from the evaluation episodes.

The kitchen's navigation is babbled on the open floor (tables and cups removed): the controller
does not avoid obstacles, a duration model is for collision-free paths, and the planner places
the base in front of tables, not into them.

Files: `babble_to_csv` appends one CSV row per finished episode (k, parameters, the C features
of `subgoal.core.catalogue`, duration, success, failure) and flushes it; a sidecar FILE.json records
world, action, seed and the sampler version. Re-running with the same arguments continues after
the last complete row (a torn last line from a crash is dropped), so an interrupted run followed
by a rerun gives the same file as one uninterrupted run."""

from __future__ import annotations

import csv
import json
import math
import multiprocessing as mp
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from typing import Iterator

import numpy as np
from tqdm import tqdm

from subgoal.sim.world import Result, SimError, State, World

#: the actions babbling knows, per world
BABBLE_ACTIONS = {"soccer": ("goto_pose", "dribble_ball"), "arm2": ("reach",),
                  "kitchen": ("goto_pose", "goto_pose_arm", "grip", "put")}

#: changes whenever random_params or the episode set-up changes (files of another version are
#: not continued); a world listed in SAMPLER_VERSIONS has its own version
SAMPLER_VERSION = 3
#: soccer 4: half of the episodes situated as in the soccer scenario (see situated_soccer);
#: kitchen 4: grip and put parameters in the world frame (the same episodes as version 3)
SAMPLER_VERSIONS = {"soccer": 4, "kitchen": 4}
SITUATED_FRACTION = 0.5       # soccer: share of episodes drawn as in the soccer scenario
SOCCER_GOAL_POSE = (4.5, 0.0, 0.0, 0.0)   # episodes.soccer_episode's goal_pose


def sampler_version(world: str) -> int:
    """The babbling sampler version of a world's files and models."""
    return SAMPLER_VERSIONS.get(world, SAMPLER_VERSION)

FIELD = (5.0, 3.5)            # soccer: robot region (|x|, |y|), as subgoal.sim.episodes
BALL_REGION = (4.5, 3.0)      # soccer: ball region, as subgoal.sim.episodes
SLOW = 0.3                    # m/s, dribbleBall's start speed bound (anchoring.SLOW_MAX)
KITCHEN_FLOOR = ((-1.5, 2.0), (-1.5, 2.0))
KITCHEN_Q1 = (-1.5, 1.5)      # rad, instantiate.KITCHEN_Q1
KITCHEN_Q2 = (-2.6, 0.0)      # rad, instantiate.KITCHEN_Q2
NEAR_TABLE = (0.40, 0.80)     # m, instantiate.NEAR_TABLE
ARM2_Q1 = (-0.9, 0.9)         # rad: the letters' way-points +- 0.2
ARM2_Q2 = (-0.6, 1.2)


@dataclass
class BabbleRow:
    k: int
    params: list[float]
    duration: float
    success: bool
    failure: str


def _pose_pair(rng: np.random.Generator, start: tuple[float, float],
               goal: tuple[float, float], min_dist: float) -> tuple[float, float, float, float]:
    u = rng.uniform
    x, y = u(-start[0], start[0]), u(-start[1], start[1])
    while True:
        xg, yg = u(-goal[0], goal[0]), u(-goal[1], goal[1])
        if math.hypot(xg - x, yg - y) >= min_dist:
            return x, y, xg, yg


def _wrap(a: float) -> float:
    """The sampler's own wrap of a drawn heading (part of the sampler's definition: changing
    it would change the babbled data; the library's wrap is sg_wrap_angle)."""
    return (a + math.pi) % (2 * math.pi) - math.pi


def _maybe_rest(rng: np.random.Generator, vmax: float) -> float:
    """At rest with probability 3/4 (the planner's usual case), else uniform in [0, vmax]."""
    moving, v = rng.uniform() < 0.25, rng.uniform(0.0, vmax)
    return v if moving else 0.0


def random_params(world: str, action: str, rng: np.random.Generator) -> list[float]:
    """Random parameters of an action within its operating range (table in the module doc)."""
    u = rng.uniform
    pi = math.pi
    if world == "soccer" and action == "goto_pose":
        x, y, xg, yg = _pose_pair(rng, FIELD, BALL_REGION, 1.0)
        return [x, y, u(-pi, pi), u(0, 0.5), xg, yg, u(-pi, pi), u(0, SLOW)]
    if world == "soccer" and action == "dribble_ball":
        x, y, xg, yg = _pose_pair(rng, BALL_REGION, FIELD, 0.5)
        line = math.atan2(yg - y, xg - x)
        phig = _wrap(line + u(-0.5 * pi, 0.5 * pi))  # facing onward: |goal_heading_rel| <= pi/2
        return [x, y, u(-pi, pi), u(0, SLOW), xg, yg, phig, u(0, SLOW)]
    if world == "arm2" and action == "reach":
        vc = [u(0.5, 1.5), u(0.5, 1.5)]
        acc = [u(1.0, 3.0), u(1.0, 3.0)]
        q0 = [u(*ARM2_Q1), u(*ARM2_Q2)]
        dq0 = [u(-1, 1) * vc[0], u(-1, 1) * vc[1]]
        qg = [u(*ARM2_Q1), u(*ARM2_Q2)]
        dqg = [u(-1, 1) * vc[0], u(-1, 1) * vc[1]]
        return [*q0, *dq0, *vc, *qg, *dqg, *acc]
    if world == "kitchen" and action in ("goto_pose", "goto_pose_arm"):
        (x0, x1), (y0, y1) = KITCHEN_FLOOR
        p = [u(x0, x1), u(y0, y1), u(-pi, pi), _maybe_rest(rng, 0.6)]
        while True:
            xg, yg = u(x0, x1), u(y0, y1)
            if math.hypot(xg - p[0], yg - p[1]) >= 0.2:
                break
        p += [xg, yg, u(-pi, pi), _maybe_rest(rng, 0.4)]
        if action == "goto_pose_arm":
            p += [u(*KITCHEN_Q1), u(*KITCHEN_Q2), u(*KITCHEN_Q1), u(*KITCHEN_Q2)]
        return p
    if world == "kitchen" and action in ("grip", "put"):
        d = u(*NEAR_TABLE)
        cx = u(0.08, 0.35)
        cy = u(-0.30, 0.30)
        q1 = u(*KITCHEN_Q1)
        q2 = u(*KITCHEN_Q2)
        return _kitchen_grip_params(d, cx, cy, q1, q2)
    raise ValueError(f"no babbling for {action!r} in the {world} world; known: "
                     + "; ".join(f"{w}: {', '.join(a)}" for w, a in BABBLE_ACTIONS.items()))


@lru_cache(maxsize=1)
def _kitchen_table0() -> tuple[float, float, float]:
    """Table 0 of the default kitchen (x, y, sx): where grip and put are babbled."""
    t = World.default_state("kitchen").tables[0]
    return t.x, t.y, t.sx


def _kitchen_grip_params(d: float, cx: float, cy: float, q1: float, q2: float) -> list[float]:
    """grip/put parameters (x, y, phi, tx, ty, q1, q2) of a base facing +x at distance d before
    table 0's -x edge on the line through its centre, and a target cx behind the edge, cy to the
    left. The operations are those (in that order) with which the simulator placed base and cup
    from the old table-frame parameters, so the world built is bit-identical."""
    tx0, ty0, sx = _kitchen_table0()
    return [tx0 - 0.5 * sx - d, ty0, 0.0, tx0 - 0.5 * sx + cx, ty0 + cy, q1, q2]


def _setup(world: World, action: str, params: list[float]) -> None:
    s = world.state()
    if world.name == "soccer" and action == "goto_pose":  # approachBall: the ball at the goal
        s.ball_present = True
        s.ball = (params[4], params[5])
        s.ball_v = (0.0, 0.0)
    elif world.name == "kitchen" and action in ("goto_pose", "goto_pose_arm"):  # open floor
        s.tables, s.cups, s.held_cup = [], [], -1
    else:
        return
    world.set_state(s)


def episode_seed(seed: int, k: int) -> int:
    """The simulator's noise seed of episode k."""
    return (seed * 1_000_003 + k) & 0xFFFFFFFF


def _situated_approach(rng: np.random.Generator) -> list[float]:
    """approachBall as in the soccer scenario: robot at rest anywhere in the episodes' region,
    any heading, the ball >= 1 m away in the ball region; the free goal heading over its full
    range and the free goal speed in [0, SLOW] (SLOW itself with probability 1/4: the refined
    and greedy choices lie mostly there)."""
    u = rng.uniform
    x, y, xg, yg = _pose_pair(rng, FIELD, BALL_REGION, 1.0)
    edge, vg = rng.uniform() < 0.25, u(0.0, SLOW)
    return [x, y, u(-math.pi, math.pi), 0.0, xg, yg, u(-math.pi, math.pi), SLOW if edge else vg]


def situated_soccer(world: World, action: str, rng: np.random.Generator
                    ) -> tuple[list[float], Result | None, str]:
    """One soccer episode as the scenario runs it (no evaluation episode: the draws come from
    the babbling seed). goto_pose: the approach of `_situated_approach`. dribble_ball: that
    approach is executed first, then dribbleBall from the world's state after it (ball in the
    dribbler as the approach left it, the measured pose and speed) to the scenario's goal pose;
    the row's parameters are that measured start and the goal. Returns the parameters, the
    result (None: the approach failed, so the dribble could not start) and a failure name."""
    a = _situated_approach(rng)
    world.set_state(_with_ball(world.state(), a[4], a[5]))
    if action == "goto_pose":
        return a, world.execute("goto_pose", a), ""
    ra = world.execute("goto_pose", a)
    end = world.state()
    p = [end.x, end.y, end.phi, min(max(end.v, 0.0), SLOW), *SOCCER_GOAL_POSE]
    if not ra.success:
        return p, None, f"approach_{ra.failure}"
    try:
        return p, world.execute("dribble_ball", p, from_current=True), ""
    except SimError:       # a start state dribble_ball refuses (ball not in the dribbler)
        return p, None, "precondition"


def _with_ball(s: State, bx: float, by: float) -> State:
    s.ball_present = True
    s.ball = (bx, by)
    s.ball_v = (0.0, 0.0)
    return s


def babble_one(world: World, action: str, k: int, seed: int) -> BabbleRow:
    rng = np.random.default_rng([seed, k, 7])
    world.reset(seed=episode_seed(seed, k))
    if world.name == "soccer" and rng.uniform() < SITUATED_FRACTION:
        p, r, why = situated_soccer(world, action, rng)
        if r is None:
            return BabbleRow(k, p, 0.0, False, why)
        return BabbleRow(k, p, r.duration, r.success, r.failure)
    p = random_params(world.name, action, rng)
    _setup(world, action, p)
    r = world.execute(action, p)
    return BabbleRow(k, p, r.duration, r.success, r.failure)


_WORLDS: dict[tuple[str, tuple[tuple[str, float], ...]], World] = {}


def _work(args: tuple[str, str, int, int, int, dict]) -> list[BabbleRow]:
    world_name, action, seed, lo, hi, options = args
    key = (world_name, tuple(sorted(options.items())))
    if key not in _WORLDS:  # one world per process, reset for every episode
        _WORLDS[key] = World(world_name, seed=seed, **options)
    w = _WORLDS[key]
    return [babble_one(w, action, k, seed) for k in range(lo, hi)]


def iter_babble(world: str, action: str, start: int, stop: int, seed: int = 0,
                processes: int = 1, chunk: int = 8, **options: float) -> Iterator[list[BabbleRow]]:
    """Episodes start..stop-1 in k order, in chunks as they finish (in `processes` processes)."""
    random_params(world, action, np.random.default_rng(0))  # unknown action: fail here
    jobs = [(world, action, seed, lo, min(stop, lo + chunk), options)
            for lo in range(start, stop, chunk)]
    if processes <= 1 or len(jobs) <= 1:
        for j in jobs:
            yield _work(j)
        return
    with mp.get_context("fork").Pool(processes) as pool:
        yield from pool.imap(_work, jobs)


def babble(world: str, action: str, n: int, seed: int = 0, processes: int = 1,
           progress: bool = False, **options: float) -> list[BabbleRow]:
    """n random episodes of an action, in `processes` worker processes (rows in k order)."""
    rows: list[BabbleRow] = []
    bar = tqdm(total=n, desc=f"babble {world}/{action}", disable=not progress, unit="ep")
    for part in iter_babble(world, action, 0, n, seed, processes, chunk=25, **options):
        rows += part
        bar.update(len(part))
    bar.close()
    return rows


# --- CSV files that survive interruption --------------------------------------------------------

class BabbleFileError(ValueError):
    """A babble file that cannot be continued or read (names the file and line)."""


def csv_columns(action: str) -> list[str]:
    from subgoal.core.catalogue import action_type

    t = action_type(action)
    return (["k"] + list(t.param_names) + [f"f_{f}" for f in t.feature_names]
            + ["duration", "success", "failure"])


def _row_line(action: str, row: BabbleRow) -> str:
    from subgoal.core.catalogue import action_type

    f = action_type(action).features(np.asarray(row.params, dtype=np.float64))
    cells = [str(row.k)] + [repr(float(v)) for v in row.params] + [repr(float(v)) for v in f]
    cells += [repr(float(row.duration)), "1" if row.success else "0", row.failure]
    return ",".join(cells) + "\n"


@dataclass
class BabbleData:
    """The rows of a babble file as arrays (features from the file, computed by C)."""

    path: Path
    world: str
    action: str
    seed: int
    k: np.ndarray
    params: np.ndarray
    features: np.ndarray
    duration: np.ndarray
    success: np.ndarray
    failure: list[str]
    feature_names: list[str]

    def __len__(self) -> int:
        return len(self.k)

    def head(self, n: int) -> "BabbleData":
        return BabbleData(self.path, self.world, self.action, self.seed, self.k[:n],
                          self.params[:n], self.features[:n], self.duration[:n],
                          self.success[:n], self.failure[:n], self.feature_names)

    @property
    def sim_seconds(self) -> float:
        """Simulated time of all episodes (failed ones until they failed)."""
        return float(self.duration.sum())


def meta_path(path: str | Path) -> Path:
    p = Path(path)
    return p.with_name(p.name + ".json")


def _expected_meta(world: str, action: str, seed: int, options: dict[str, float]) -> dict:
    return {"world": world, "action": action, "seed": int(seed), "sampler": sampler_version(world),
            "options": {k: float(v) for k, v in sorted(options.items())},
            "columns": csv_columns(action)}


def _complete_rows(path: Path, columns: list[str]) -> int:
    """Number of complete rows of an existing file; drops a torn last line; checks order."""
    with open(path, "rb") as f:
        data = f.read()
    if not data:
        return -1
    end = data.rfind(b"\n") + 1
    if end < len(data):  # a crash in the middle of a row: drop the torn tail
        with open(path, "r+b") as f:
            f.truncate(end)
        data = data[:end]
    lines = data.decode().splitlines()
    if not lines:
        return -1
    if lines[0].split(",") != columns:
        raise BabbleFileError(f"{path}:1: header does not match {columns[1:]}...; "
                              f"use another --out or delete the file")
    for i, line in enumerate(lines[1:]):
        k = line.split(",", 1)[0]
        if k != str(i) or line.count(",") != len(columns) - 1:
            raise BabbleFileError(f"{path}:{i + 2}: expected episode {i} with {len(columns)} "
                                  f"cells; the file is not a babble file of this run")
    return len(lines) - 1


def babble_to_csv(path: str | Path, world: str, action: str, n: int, seed: int = 0,
                  processes: int = 1, progress: bool = True, fresh: bool = False,
                  **options: float) -> int:
    """Make `path` hold episodes 0..n-1 of (world, action, seed): continue an existing file of
    the same run, append and flush every finished chunk. Returns the number of new episodes."""
    path = Path(path)
    if n < 0:
        raise ValueError(f"--episodes must be >= 0, got {n}")
    if processes < 1:
        raise ValueError(f"--workers must be >= 1, got {processes}")
    random_params(world, action, np.random.default_rng(0))  # unknown world/action: fail early
    meta = _expected_meta(world, action, seed, options)
    columns = meta["columns"]
    mp_ = meta_path(path)
    if fresh:
        for p in (path, mp_):
            p.unlink(missing_ok=True)
    done = -1
    if path.exists():
        if not mp_.exists():
            raise BabbleFileError(f"{path}: exists but has no {mp_.name}; not a babble file "
                                  f"(delete it or use --fresh)")
        old = json.loads(mp_.read_text())
        if old != meta:
            diff = [k for k in meta if old.get(k) != meta[k]]
            raise BabbleFileError(f"{path}: made by another run (differs in {', '.join(diff)}: "
                                  f"{', '.join(f'{k}={old.get(k)!r}' for k in diff)}); use "
                                  f"another --out or --fresh")
        done = _complete_rows(path, columns)
    path.parent.mkdir(parents=True, exist_ok=True)
    if done < 0:
        tmp = mp_.with_name(mp_.name + ".tmp")
        tmp.write_text(json.dumps(meta, indent=1) + "\n")
        tmp.replace(mp_)
        with open(path, "w") as f:
            f.write(",".join(columns) + "\n")
        done = 0
    if done >= n:
        return 0
    bar = tqdm(total=n, initial=done, desc=f"babble {world}/{action}", disable=not progress,
               unit="ep", smoothing=0.1)
    with open(path, "a") as f:
        for part in iter_babble(world, action, done, n, seed, processes, **options):
            f.write("".join(_row_line(action, r) for r in part))
            f.flush()
            bar.update(len(part))
    bar.close()
    return n - done


def read_babble_csv(path: str | Path) -> BabbleData:
    """Read a babble file written by babble_to_csv (with its sidecar)."""
    path = Path(path)
    mp_ = meta_path(path)
    if not path.exists():
        raise BabbleFileError(f"{path}: no such file")
    if not mp_.exists():
        raise BabbleFileError(f"{path}: no sidecar {mp_.name}; not a babble file")
    meta = json.loads(mp_.read_text())
    action = meta["action"]
    columns = csv_columns(action)
    from subgoal.core.catalogue import action_type

    t = action_type(action)
    npar, nf = t.n_params, t.n_features
    ks, P, F, dur, ok, fail = [], [], [], [], [], []
    with open(path, newline="") as f:
        reader = csv.reader(f)
        header = next(reader, None)
        if header != columns:
            raise BabbleFileError(f"{path}:1: header does not match the {action} layout")
        for line_no, cells in enumerate(reader, start=2):
            if len(cells) != len(columns):
                raise BabbleFileError(f"{path}:{line_no}: {len(cells)} cells, expected "
                                      f"{len(columns)}")
            try:
                nums = [float(c) for c in cells[:-1]]
            except ValueError as exc:
                raise BabbleFileError(f"{path}:{line_no}: {exc}") from None
            ks.append(int(nums[0]))
            P.append(nums[1:1 + npar])
            F.append(nums[1 + npar:1 + npar + nf])
            dur.append(nums[1 + npar + nf])
            ok.append(nums[2 + npar + nf] == 1.0)
            fail.append(cells[-1])
    return BabbleData(path, meta["world"], action, int(meta["seed"]), np.array(ks, dtype=int),
                      np.array(P, dtype=np.float64).reshape(-1, npar),
                      np.array(F, dtype=np.float64).reshape(-1, nf), np.array(dur),
                      np.array(ok, dtype=bool), fail, list(t.feature_names))

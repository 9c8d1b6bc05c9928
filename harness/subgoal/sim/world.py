"""`World`: one simulated robot world (arm2, soccer or kitchen) driven through libsim_ode.

    from subgoal.sim import World
    w = World("soccer", seed=0)
    r = w.execute("goto_pose", [0, 0, 0, 0, 3, 1, 0, 0], trajectory=True)
    r.duration, r.success, r.failure, r.final_state.x, r.trajectory["x"]

Parameter layouts are the catalogue's (`subgoal actions`). By default an action first sets the
robot to the start state its parameters describe; `from_current=True` starts from the world's
current state instead (for chains of actions)."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Any, Sequence

import numpy as np

from subgoal.core._native import ffi
from subgoal.core._native import sim_lib as lib

WORLDS = ("arm2", "soccer", "kitchen")
FROM_CURRENT = 1

#: option names accepted by World(**options), with their meaning (sim_options in sim.h)
OPTIONS = {
    "dt": "physics and control step, s",
    "time_limit": "per-action time limit, s (0 = the action's default)",
    "noise_scale": "multiplies every noise standard deviation (0 = noiseless)",
    "gain_scale": "multiplies the arm PID gains",
    "torque_scale": "multiplies the motor torque limits (arm joints, wheels, dribbler)",
    "dribble_v_max": "dribble controller: top speed, m/s",
    "dribble_acc": "dribble controller: acceleration and braking, m/s^2",
    "dribble_lat_acc": "dribble controller: lateral acceleration bound, m/s^2",
    "dribble_omega_max": "dribble controller: turn-rate limit, rad/s",
    "solver_iterations": "ODE quickstep iterations",
    "exact_solver": "1: exact LCP solver (dWorldStep), 0: quickstep",
}

SAMPLE_FIELDS = ("t", "x", "y", "phi", "v", "omega", "q1", "q2", "dq1", "dq2", "ball_x", "ball_y",
                 "ref1", "ref2")


class SimError(Exception):
    """A libsim_ode call failed: `code` is the sim_status, `detail` the world's last error."""

    def __init__(self, code: int, message: str, detail: str = "", context: str = "") -> None:
        self.code = code
        self.detail = detail
        text = message + (f" ({detail})" if detail else "")
        super().__init__(f"{context}: {text}" if context else text)


class SimParamError(SimError, ValueError):
    """Bad action parameters or precondition (a ValueError, so the CLI reports it plainly)."""


@dataclass
class Table:
    x: float
    y: float
    sx: float
    sy: float
    h: float = 0.72


@dataclass
class Cup:
    x: float
    y: float
    z: float


@dataclass
class State:
    """The full state of a world (fields the world lacks are zero). Soccer (x, y) is the
    ball-holding point 0.30 m ahead of the axle centre; kitchen (x, y) is the base centre."""

    t: float = 0.0
    x: float = 0.0
    y: float = 0.0
    phi: float = 0.0
    v: float = 0.0
    omega: float = 0.0
    q: tuple[float, float] = (0.0, 0.0)
    dq: tuple[float, float] = (0.0, 0.0)
    lift: float = 0.0
    grip: float = 0.0
    ball_present: bool = False
    ball: tuple[float, float] = (0.0, 0.0)
    ball_v: tuple[float, float] = (0.0, 0.0)
    tables: list[Table] = field(default_factory=list)
    cups: list[Cup] = field(default_factory=list)
    held_cup: int = -1

    @classmethod
    def from_c(cls, s: Any) -> "State":
        return cls(t=s.t, x=s.x, y=s.y, phi=s.phi, v=s.v, omega=s.omega, q=(s.q[0], s.q[1]),
                   dq=(s.dq[0], s.dq[1]), lift=s.lift, grip=s.grip,
                   ball_present=bool(s.ball_present), ball=(s.ball[0], s.ball[1]),
                   ball_v=(s.ball_v[0], s.ball_v[1]),
                   tables=[Table(t.x, t.y, t.sx, t.sy, t.h) for t in s.tables[0:s.n_tables]],
                   cups=[Cup(c.x, c.y, c.z) for c in s.cups[0:s.n_cups]], held_cup=s.held_cup)

    def to_c(self) -> Any:
        s = ffi.new("sim_state *")
        for name in ("t", "x", "y", "phi", "v", "omega", "lift", "grip"):
            setattr(s, name, float(getattr(self, name)))
        s.q = list(map(float, self.q))
        s.dq = list(map(float, self.dq))
        s.ball_present = int(bool(self.ball_present))
        s.ball = list(map(float, self.ball))
        s.ball_v = list(map(float, self.ball_v))
        if len(self.tables) > 2 or len(self.cups) > 4:
            raise ValueError("at most 2 tables and 4 cups")
        s.n_tables = len(self.tables)
        for i, t in enumerate(self.tables):
            s.tables[i] = (t.x, t.y, t.sx, t.sy, t.h)
        s.n_cups = len(self.cups)
        for i, c in enumerate(self.cups):
            s.cups[i] = (c.x, c.y, c.z)
        s.held_cup = int(self.held_cup)
        return s

    def copy(self) -> "State":
        return dataclasses.replace(self, tables=[dataclasses.replace(t) for t in self.tables],
                                   cups=[dataclasses.replace(c) for c in self.cups])


@dataclass
class Result:
    """How one action ended. `failure` is "none" on success, else timeout, ball_lost,
    collision, blowup, unreachable, grasp or joint_limit; `detail` says more."""

    action: str
    success: bool
    failure: str
    duration: float
    steps: int
    max_speed: float
    max_joint_speed: tuple[float, float]
    final_state: State
    detail: str = ""
    trajectory: dict[str, np.ndarray] | None = None


def _status_text(code: int) -> str:
    return ffi.string(lib().sim_strerror(code)).decode()


class World:
    """A simulated world. `options` are the sim_options fields (see OPTIONS)."""

    def __init__(self, world: str = "soccer", seed: int = 0, **options: float) -> None:
        L = lib()
        if world not in WORLDS:
            raise ValueError(f"unknown world {world!r}: expected one of {', '.join(WORLDS)}")
        self.name = world
        self.kind = WORLDS.index(world)
        opt = ffi.new("sim_options *")
        L.sim_options_default(self.kind, opt)
        for k, v in options.items():
            if k not in OPTIONS:
                raise ValueError(f"unknown sim option {k!r}: expected one of {', '.join(OPTIONS)}")
            setattr(opt, k, v)
        self._opt = opt
        out = ffi.new("sim_world **")
        code = L.sim_world_create(self.kind, opt, seed & 0xFFFFFFFFFFFFFFFF, out)
        if code != 0:
            raise SimError(code, _status_text(code), "", f"creating the {world} world")
        self._w = ffi.gc(out[0], L.sim_world_destroy)
        self.seed = seed

    # --- state -------------------------------------------------------------------------------
    @property
    def dt(self) -> float:
        return float(lib().sim_world_dt(self._w))

    @property
    def options(self) -> dict[str, float]:
        return {k: getattr(self._opt, k) for k in OPTIONS}

    def _check(self, code: int, context: str) -> None:
        if code == 0:
            return
        detail = ffi.string(lib().sim_last_error(self._w)).decode()
        cls = SimParamError if code in (3, 4, 5, 6, 7, 8) else SimError
        raise cls(code, _status_text(code), detail, context)

    def reset(self, seed: int | None = None) -> None:
        """Back to the default state (clears a failure); a new seed if given."""
        if seed is not None:
            self.seed = seed
        self._check(lib().sim_world_reset(self._w, self.seed & 0xFFFFFFFFFFFFFFFF), "reset")

    def reseed(self, seed: int) -> None:
        self.seed = seed
        self._check(lib().sim_world_seed(self._w, seed & 0xFFFFFFFFFFFFFFFF), "reseed")

    def state(self) -> State:
        s = ffi.new("sim_state *")
        self._check(lib().sim_world_get_state(self._w, s), "state")
        return State.from_c(s)

    def set_state(self, state: State) -> None:
        self._check(lib().sim_world_set_state(self._w, state.to_c()), "set_state")

    @staticmethod
    def default_state(world: str) -> State:
        s = ffi.new("sim_state *")
        lib().sim_default_state(WORLDS.index(world), s)
        return State.from_c(s)

    def n_params(self, action: str) -> int:
        n = ffi.new("size_t *")
        code = lib().sim_action_param_count(self.kind, action.encode(), n)
        if code != 0:
            raise SimParamError(code, _status_text(code), f"{action!r} in the {self.name} world")
        return int(n[0])

    # --- actions -----------------------------------------------------------------------------
    def begin(self, action: str, params: Sequence[float], from_current: bool = False) -> None:
        """Start an action without running it (then `step` it; `state()` works in between)."""
        p = np.ascontiguousarray(params, dtype=np.float64)
        self._params = p  # keep alive while the action runs
        code = lib().sim_action_begin(self._w, action.encode(), ffi.cast("double *", p.ctypes.data),
                                      len(p), FROM_CURRENT if from_current else 0, ffi.NULL)
        self._check(code, f"{self.name} {action}")
        self._action = action

    def step(self, seconds: float) -> bool:
        """Advance the running action by about `seconds` of simulated time; True while it runs."""
        running = ffi.new("int *")
        n = max(1, int(round(seconds / self.dt)))
        self._check(lib().sim_action_step(self._w, n, running), "step")
        return bool(running[0])

    def advance(self, seconds: float) -> None:
        """Let idle time pass between actions (the base brakes to rest, the arm holds)."""
        n = max(1, int(round(seconds / self.dt)))
        self._check(lib().sim_world_advance(self._w, n), "advance")

    def abort(self) -> None:
        """End the running action now (it reports a timeout)."""
        self._check(lib().sim_action_abort(self._w), "abort")

    def result(self) -> Result:
        """The result of the last action that ended."""
        L = lib()
        res = ffi.new("sim_result *")
        self._check(L.sim_action_result(self._w, res), "result")
        return Result(action=getattr(self, "_action", ""), success=bool(res.success),
                      failure=ffi.string(L.sim_failure_name(res.failure)).decode(),
                      duration=res.duration, steps=int(res.steps), max_speed=res.max_speed,
                      max_joint_speed=(res.max_joint_speed[0], res.max_joint_speed[1]),
                      final_state=State.from_c(res.final_state),
                      detail=ffi.string(L.sim_last_error(self._w)).decode())

    def execute(self, action: str, params: Sequence[float], from_current: bool = False,
                trajectory: bool = False, sample_period: float = 0.02,
                max_samples: int = 20000) -> Result:
        """Execute one action to its end. With trajectory=True the result carries the samples as
        numpy arrays (keys SAMPLE_FIELDS; t counts from the action's start)."""
        L = lib()
        p = np.ascontiguousarray(params, dtype=np.float64)
        traj = ffi.NULL
        buf = None
        if trajectory:
            buf = ffi.new("sim_sample[]", max_samples)
            traj = ffi.new("sim_traj *")
            traj.samples = buf
            traj.capacity = max_samples
            traj.period = sample_period
        res = ffi.new("sim_result *")
        code = L.sim_execute(self._w, action.encode(), ffi.cast("double *", p.ctypes.data), len(p),
                             FROM_CURRENT if from_current else 0, traj, res)
        self._check(code, f"{self.name} {action}")
        self._action = action
        out = self.result()
        if trajectory and buf is not None:
            n = int(traj.count)
            raw = np.frombuffer(ffi.buffer(buf, n * ffi.sizeof("sim_sample")), dtype=np.float64)
            raw = raw.reshape(n, len(SAMPLE_FIELDS)).copy()
            out.trajectory = {k: raw[:, i] for i, k in enumerate(SAMPLE_FIELDS)}
        return out

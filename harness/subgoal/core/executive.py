"""The C executive of libsubgoal (subgoal/executive.h) driven from Python, exactly as the onboard
controller drives it: from the bytes of a chain request, through the same decoder, chain builder
and options mapping (sg_msg_decode_chain_request, sg_msg_build_chain, sg_msg_refine_options),
so an in-process run and an LCM run of the same request send the same action requests.

    ex = Executive(request_bytes, models)          # models: model name -> ModelTable
    while ex.ready:
        step = ex.current()                        # index, action type, params, prediction
        ... execute step.params ...
        ex.report(step.index, succeeded, duration, state_of_world("soccer", world.state()))
    ex.summary(), ex.steps(), ex.result_message()
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Mapping, Sequence

from subgoal.core import _native
from subgoal.core._native import check, ffi
from subgoal.core.tables import ModelTable

PHASES = {0: "idle", 1: "ready", 2: "done"}
ENDS = {0: "running", 1: "succeeded", 2: "failed", 3: "timeout", 4: "aborted"}
STEP_STATUS = {0: "not run", 1: "succeeded", 2: "failed", 3: "sent"}


@dataclass(frozen=True)
class StepInfo:
    """One step as the executive handled it (sg_exec_step)."""
    index: int
    action: str
    status: str
    params: tuple[float, ...]
    predicted: float
    predicted_rest: float
    executed: float
    evaluations: int
    certified: bool
    n_bound: int
    n_clamped: int


@dataclass(frozen=True)
class Summary:
    end: str                  # "running", "succeeded", "failed", "timeout", "aborted"
    code: int                 # sg_status of the library (0: none)
    code_name: str
    failed_step: int          # -1: none
    n_steps: int
    steps_done: int
    predicted_total: float
    executed_total: float
    n_bound: int
    n_clamped: int


def state_of_world(world: str, s: Any) -> Any:
    """The measured state (sg_state) of a simulator State, as the sim_ode node reports it: the
    base always, the arm's joints except on the soccer robot (sim_node.c, publish_state)."""
    m = ffi.new("subgoal_robot_state_t *")
    L = _native.lib()
    L.sg_msg_init_robot_state(m)
    m.x, m.y, m.phi, m.v, m.omega = s.x, s.y, s.phi, s.v, s.omega
    if world != "soccer":
        m.n_joints = 2
        m.q[0], m.q[1], m.dq[0], m.dq[1] = s.q[0], s.q[1], s.dq[0], s.dq[1]
    out = ffi.new("sg_state *")
    L.sg_msg_state_of(m, out)
    return out


class Executive:
    """One chain request run by libsubgoal's executive (module doc). Memory is allocated once
    here, as firmware would keep it static."""

    def __init__(self, request: bytes, models: Mapping[str, ModelTable],
                 x0: Sequence[float] | None = None) -> None:
        """x0: the chain's decision vector to start from (its free ids in ascending order);
        with the default strategy, the values run at every step (an executed oracle's
        candidate), else the first refinement's warm start."""
        L = _native.lib()
        self._slots = ffi.new("const sg_action_type *[]", 32)
        self._reg = ffi.new("sg_registry *")
        check(L.sg_registry_init(self._reg, self._slots, 32), "registry")
        check(L.sg_registry_add_builtins(self._reg), "registry")
        self._req = ffi.new("subgoal_chain_request_t *")
        err = ffi.new("sg_msg_error *")
        self._request = bytes(request)
        check(L.sg_msg_decode_chain_request(self._request, len(self._request), self._reg,
                                            self._req, err),
              f"chain request: field {ffi.string(err.field).decode()}")
        self.request_id = int(self._req.request_id)
        self.strategy = int(self._req.strategy)
        self._models = dict(models)
        self._names = [ffi.new("char[]", name.encode()) for name in self._models]
        self._entries = ffi.new("sg_model_entry[]", max(1, len(self._models)))
        for i, (name, table) in enumerate(self._models.items()):
            self._entries[i].name = self._names[i]
            self._entries[i].model = table.c_view
        max_a, max_i = L.SG_MSG_MAX_ACTIONS, L.SG_MSG_MAX_IDS
        size = L.sg_chain_size(max_a, max_i)
        self._chain_mem = ffi.new("double[]", (size + 7) // 8)
        chain = ffi.new("sg_chain **")
        check(L.sg_chain_init(self._chain_mem, size, max_a, max_i, chain), "chain")
        self._chain = chain[0]
        check(L.sg_msg_build_chain(self._req, self._reg, self._entries, len(self._models),
                                   self._chain, err),
              f"chain request: field {ffi.string(err.field).decode()}[{err.index}]")
        self._opt = ffi.new("sg_refine_options *")
        L.sg_msg_refine_options(self._req, self._opt)
        self.n_free = int(L.sg_chain_n_free(self._chain))
        if x0 is not None:
            if len(x0) != self.n_free:
                raise ValueError(f"x0: {len(x0)} values for {self.n_free} free parameters")
            self._x0 = ffi.new("double[]", [float(v) for v in x0] or [0.0])
            self._opt.x0 = self._x0
        size = L.sg_exec_size(max_a, max_i, self._opt)
        if size == 0:
            raise ValueError("the chain request's refinement options are out of range")
        self._mem = ffi.new("double[]", (size + 7) // 8)
        ex = ffi.new("sg_executive **")
        check(L.sg_exec_init(self._mem, size, max_a, max_i, self._opt, ex), "executive")
        self._ex = ex[0]
        check(L.sg_exec_start(self._ex, self._chain, self._opt), "executive start")

    # --- the loop --------------------------------------------------------------------------------
    @property
    def phase(self) -> str:
        return PHASES[int(_native.lib().sg_exec_phase_of(self._ex))]

    @property
    def ready(self) -> bool:
        return self.phase == "ready"

    def current(self) -> StepInfo:
        rec, k = ffi.new("sg_exec_step *"), ffi.new("uint32_t *")
        check(_native.lib().sg_exec_current(self._ex, rec, k), "current step")
        return self._info(int(k[0]), rec)

    def report(self, step: int, succeeded: bool, duration: float, state: Any = None) -> None:
        """The final status of the current step; state: an sg_state * (state_of_world) or None."""
        r = ffi.new("sg_step_report *")
        r.step, r.succeeded, r.duration = int(step), int(bool(succeeded)), float(duration)
        r.state = state if state is not None else ffi.NULL
        check(_native.lib().sg_exec_report(self._ex, r), f"report of step {step + 1}")

    def abort(self, timeout: bool = True) -> None:
        check(_native.lib().sg_exec_abort(self._ex, 3 if timeout else 4, 0), "abort")

    # --- what happened ---------------------------------------------------------------------------
    def summary(self) -> Summary:
        s = ffi.new("sg_exec_summary *")
        check(_native.lib().sg_exec_get_summary(self._ex, s), "summary")
        name, _ = _native.status_text(int(s.code))
        return Summary(ENDS[int(s.end)], int(s.code), name, int(s.failed_step), int(s.n_steps),
                       int(s.steps_done), float(s.predicted_total), float(s.executed_total),
                       int(s.n_bound), int(s.n_clamped))

    def steps(self) -> list[StepInfo]:
        L = _native.lib()
        out = []
        for k in range(self.summary().n_steps):
            rec = ffi.new("sg_exec_step *")
            check(L.sg_exec_step_info(self._ex, k, rec), f"step {k + 1}")
            out.append(self._info(k, rec))
        return out

    def action_request_message(self, attempt: int = 0, utime: int = 0) -> bytes:
        """The encoded action request of the current step (sg_msg_exec_action_request), as the
        controller publishes it."""
        L = _native.lib()
        m = ffi.new("subgoal_action_request_t *")
        check(L.sg_msg_exec_action_request(self._ex, self.request_id, int(attempt), int(utime), m),
              "action request")
        buf, n = ffi.new("unsigned char[]", L.SG_MSG_MAX_BYTES), ffi.new("size_t *")
        check(L.sg_msg_encode_action_request(m, buf, L.SG_MSG_MAX_BYTES, n), "action request")
        return bytes(ffi.buffer(buf, n[0]))

    def result_message(self, utime: int = 0, text: str | None = None) -> bytes:
        """The encoded chain result (sg_msg_exec_result), as the controller publishes it."""
        L = _native.lib()
        m = ffi.new("subgoal_chain_result_t *")
        check(L.sg_msg_exec_result(self._ex, self.request_id, self.strategy, int(utime),
                                   text.encode() if text else ffi.NULL, m), "chain result")
        buf, n = ffi.new("unsigned char[]", L.SG_MSG_MAX_BYTES), ffi.new("size_t *")
        check(L.sg_msg_encode_chain_result(m, buf, L.SG_MSG_MAX_BYTES, n), "chain result")
        return bytes(ffi.buffer(buf, n[0]))

    @staticmethod
    def _info(k: int, rec: Any) -> StepInfo:
        n = int(rec.n_params)
        return StepInfo(k, ffi.string(rec.type.name).decode(), STEP_STATUS[int(rec.status)],
                        tuple(float(rec.params[j]) for j in range(n)), float(rec.predicted),
                        float(rec.predicted_rest), float(rec.executed), int(rec.evaluations),
                        bool(rec.certified), int(rec.n_bound), int(rec.n_clamped))

"""Does a chain result tell the truth? Checked against what the simulator really executed (the
sim_ode node's --log). Used by the fault tests and the fault benchmark (lcm_wrong_answers)."""

from __future__ import annotations

from typing import Any, Iterable

from subgoal.core.lcm_msgs import chain_result_t

R = chain_result_t


def contradictions(res: Any, executed: Iterable[dict[str, Any]]) -> list[str]:
    """What the result says that the simulator's log contradicts: a step reported succeeded or
    failed that did not run so, with other values or another duration; a step that ran twice;
    a step that ran although the result says it did not; a chain status that does not follow
    from its steps."""
    wrong: list[str] = []
    mine = [e for e in executed if e["chain"] == res.request_id]
    if res.status == R.STATUS_REJECTED:
        return [f"rejected, yet the simulator ran step {e['step'] + 1}" for e in mine
                if e["outcome"] in ("succeeded", "failed")]
    for s in range(res.n_steps):
        ran = [e for e in mine if e["step"] == s and e["outcome"] in ("succeeded", "failed")]
        refused = [e for e in mine if e["step"] == s and e["outcome"] == "refused"]
        where = f"chain {res.request_id} step {s + 1}"
        if len(ran) > 1:
            wrong.append(f"{where}: ran {len(ran)} times")
        status = res.step_status[s]
        if status == R.STEP_NOT_RUN:
            if ran:
                wrong.append(f"{where}: reported not run, but the simulator ran it")
            continue
        if status == R.STEP_SUCCEEDED:
            if not ran or ran[0]["outcome"] != "succeeded":
                wrong.append(f"{where}: reported succeeded, the simulator says "
                             f"{ran[0]['outcome'] if ran else 'it never ran'}")
                continue
        elif status == R.STEP_FAILED:
            if not ran and not refused:
                wrong.append(f"{where}: reported failed, but the simulator has no record of it")
                continue
            if ran and ran[0]["outcome"] != "failed":
                wrong.append(f"{where}: reported failed, but it succeeded in the simulator")
                continue
        e = (ran or refused)[0]
        if e["duration"] != res.executed_duration[s]:
            wrong.append(f"{where}: executed {res.executed_duration[s]!r} s reported, "
                         f"{e['duration']!r} s ran")
        if list(e["params"]) != list(res.params[s][: res.n_params[s]]):
            wrong.append(f"{where}: the values reported are not the ones that ran")
    steps = list(res.step_status[: res.n_steps])
    if res.status == R.STATUS_SUCCEEDED and any(s != R.STEP_SUCCEEDED for s in steps):
        wrong.append(f"chain {res.request_id}: succeeded with steps {steps}")
    if res.status != R.STATUS_SUCCEEDED and res.n_steps and all(s == R.STEP_SUCCEEDED
                                                               for s in steps):
        wrong.append(f"chain {res.request_id}: status {res.status} though every step succeeded")
    return wrong


def outcome(res: Any) -> tuple[Any, ...]:
    """What a chain result reports, for comparing runs: status, steps, durations, values."""
    return (res.status, tuple(res.step_status[: res.n_steps]),
            tuple(res.executed_duration[: res.n_steps]),
            tuple(tuple(res.params[s][: res.n_params[s]]) for s in range(res.n_steps)))

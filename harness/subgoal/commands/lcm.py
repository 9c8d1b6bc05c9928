"""LCM commands: `subgoal replay LOG` reads an LCM log (lcm-logger, or any lcm file:// writer) and
prints the chains it carries: each chain request, the action requests and statuses seen, and per
step the predicted and the executed duration (from the chain result, or from the requests and
statuses when the log holds no result)."""

from __future__ import annotations

import argparse
from dataclasses import dataclass, field
from pathlib import Path

from subgoal import lcm_io
from subgoal.errors import SubgoalError
from subgoal.lcm_msgs import (action_request_t, action_status_t, chain_request_t, chain_result_t,
                              robot_state_t)


@dataclass
class _Chain:
    request: chain_request_t | None = None
    action_requests: dict[int, action_request_t] = field(default_factory=dict)
    final_status: dict[int, action_status_t] = field(default_factory=dict)
    result: chain_result_t | None = None
    n_states: int = 0


def _fmt_event(t: float, channel: str, msg: object) -> str | None:
    if isinstance(msg, action_request_t):
        vals = ", ".join(f"{v:.4g}" for v in msg.params[: msg.n_params])
        return (f"{t:+9.3f} s  {channel:<22}  request {msg.request_id} step {msg.step + 1}/"
                f"{msg.n_steps} {lcm_io.unpack_name(msg.action_type)} predicted "
                f"{msg.predicted_duration:.3f} s ({vals})")
    if isinstance(msg, action_status_t):
        what = lcm_io.ACTION_STATUS_NAMES.get(msg.status, str(msg.status))
        if msg.status == action_status_t.STATUS_FAILED:
            text = lcm_io.unpack_name(msg.reason_text)
            reason = lcm_io.REASON_NAMES.get(msg.reason, str(msg.reason))
            what += f" ({reason}{': ' + text if text else ''})"
        return (f"{t:+9.3f} s  {channel:<22}  request {msg.request_id} step {msg.step + 1} {what} "
                f"after {msg.duration:.3f} s")
    if isinstance(msg, chain_request_t):
        return f"{t:+9.3f} s  {channel:<22}  request {msg.request_id}: {msg.n_actions} actions"
    if isinstance(msg, chain_result_t):
        return (f"{t:+9.3f} s  {channel:<22}  request {msg.request_id}: "
                f"{lcm_io.CHAIN_STATUS_NAMES.get(msg.status, msg.status)}")
    return None


def _table_from_events(ch: _Chain) -> str:
    rows = [f"{'step':>4}  {'action':<14} {'predicted s':>11} {'executed s':>10} {'status':<10}"]
    pred_total = exec_total = 0.0
    for step in sorted(ch.action_requests):
        ar = ch.action_requests[step]
        st = ch.final_status.get(step)
        status = lcm_io.ACTION_STATUS_NAMES.get(st.status, "?") if st else "no answer"
        executed = f"{st.duration:>10.3f}" if st else f"{'-':>10}"
        pred_total += ar.predicted_duration
        exec_total += st.duration if st else 0.0
        rows.append(f"{step + 1:>4}  {lcm_io.unpack_name(ar.action_type):<14} "
                    f"{ar.predicted_duration:>11.3f} {executed} {status}")
    rows.append(f"{'':>4}  {'total':<14} {pred_total:>11.3f} {exec_total:>10.3f}")
    return "\n".join(rows)


def replay(path: Path, show_events: bool = True) -> tuple[str, int]:
    """The report of a log and the number of events that failed to decode."""
    import lcm  # the PyPI lcm module (harness dependency)

    if not path.is_file():
        raise FileNotFoundError(f"{path}: no such log file")
    chains: dict[int, _Chain] = {}
    lines: list[str] = []
    bad = other = n_events = idle_states = 0
    t0: int | None = None
    try:
        log = lcm.EventLog(str(path), "r")
    except (IOError, OSError, ValueError) as exc:
        raise ValueError(f"{path}: not a readable LCM log: {exc}") from None
    for event in log:
        n_events += 1
        t0 = event.timestamp if t0 is None else t0
        t = (event.timestamp - t0) / 1e6
        if event.channel not in lcm_io.CHANNEL_TYPES:
            other += 1
            continue
        try:
            msg = lcm_io.decode(event.channel, event.data)
        except SubgoalError as exc:
            bad += 1
            lines.append(f"{t:+9.3f} s  {event.channel:<22}  event {event.eventnum}: "
                         f"rejected: {exc}")
            continue
        if isinstance(msg, robot_state_t) and msg.request_id == 0:
            idle_states += 1  # state published while no chain runs
            continue
        ch = chains.setdefault(msg.request_id, _Chain())
        if isinstance(msg, chain_request_t):
            ch.request = msg
        elif isinstance(msg, action_request_t):
            ch.action_requests[msg.step] = msg
        elif isinstance(msg, action_status_t):
            if msg.status in (action_status_t.STATUS_SUCCEEDED, action_status_t.STATUS_FAILED):
                ch.final_status[msg.step] = msg
        elif isinstance(msg, chain_result_t):
            ch.result = msg
        elif isinstance(msg, robot_state_t):
            ch.n_states += 1
        if show_events:
            text = _fmt_event(t, event.channel, msg)
            if text:
                lines.append(text)
    log.close()
    if n_events == 0:
        raise ValueError(f"{path}: no LCM events in the file (not an LCM log, or empty)")
    out = [f"{path}: {n_events} events, {len(chains)} chain(s)"
           + (f", {other} events on other channels" if other else "")
           + (f", {idle_states} robot states outside any chain" if idle_states else "")
           + (f", {bad} rejected events" if bad else "")]
    if show_events and lines:
        out += ["", "events:"] + lines
    for rid, ch in chains.items():
        out.append("")
        out.append(lcm_io.request_listing(ch.request) if ch.request
                   else f"request {rid}: (no chain request in the log)")
        if ch.n_states:
            out.append(f"  {ch.n_states} robot states")
        if ch.result is not None:
            out.append(lcm_io.result_table(ch.result))
        elif ch.action_requests:
            out.append("(no chain result in the log; from the action requests and statuses)")
            out.append(_table_from_events(ch))
    return "\n".join(out), bad


def _replay(args: argparse.Namespace) -> int:
    text, bad = replay(Path(args.log), show_events=not args.summary)
    print(text)
    return 1 if bad and args.strict else 0


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "replay", help="print the chains of an LCM log: requests, statuses, predicted and executed "
                       "durations per step",
        description="Read an LCM log (lcm-logger output, read with lcm.EventLog) and print every "
                    "chain it carries: the chain request, the action requests and statuses as a "
                    "timeline, and per step the predicted and the executed duration. Events on "
                    "other channels are counted and skipped; malformed events are reported.")
    p.add_argument("log", help="LCM log file (e.g. from `lcm-logger --lcm-url URL FILE`)")
    p.add_argument("--summary", action="store_true", help="only the per-chain tables, no timeline")
    p.add_argument("--strict", action="store_true",
                   help="exit 1 if any event on a subgoal channel fails to decode")
    p.set_defaults(run=_replay)

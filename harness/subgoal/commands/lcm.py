"""LCM commands.

`subgoal replay LOG` reads an LCM log (lcm-logger, or any lcm file:// writer) and prints the chains
it carries: each chain request, the action requests and statuses seen, and per step the predicted
and the executed duration (from the chain result, or from the requests and statuses when the log
holds no result).

`subgoal lcm-run --scenario NAME --episode K --lcm-url URL` plans an episode of the
simulator's scenarios into a chain, publishes the episode's world (for the sim_ode node) and the
chain request, waits for the chain result of sg_controller and prints it as a table.

`subgoal quick-models --world W --out DIR` babbles and fits small model tables for loop tests."""

from __future__ import annotations

import argparse
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

from subgoal.commands._lazy import LazyChoices, attribute_default, resolve
from subgoal.paths import check_output_file, check_output_dir
from subgoal.errors import UsageError

if TYPE_CHECKING:
    from subgoal.core.lcm_msgs import (action_request_t, action_status_t, chain_request_t,
                                       chain_result_t, robot_state_t)


@dataclass
class _Chain:
    request: chain_request_t | None = None
    action_requests: dict[int, action_request_t] = field(default_factory=dict)
    final_status: dict[int, action_status_t] = field(default_factory=dict)
    result: chain_result_t | None = None
    n_states: int = 0
    states: list[robot_state_t] = field(default_factory=list)


def _fmt_event(t: float, channel: str, msg: object) -> str | None:
    from subgoal.core import lcm_io
    from subgoal.core.lcm_msgs import (action_request_t, action_status_t, chain_request_t,
                                       chain_result_t)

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
    from subgoal.core import lcm_io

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


@dataclass
class Replay:
    """What `replay` found: the report, the events that failed to decode, and the byte offset
    where an incomplete final record starts (None when the log ends with a complete one)."""
    text: str
    bad: int
    truncated_at: int | None


def replay(path: Path, show_events: bool = True, plot: Path | None = None) -> Replay:
    """The report of a log, its undecodable events and a truncated end; with `plot`, also a
    figure of the robot's path per chain (from the robot states)."""
    import lcm  # the PyPI lcm module (harness dependency)

    from subgoal.core import lcm_io
    from subgoal.core.lcm_msgs import (action_request_t, action_status_t, chain_request_t,
                                       chain_result_t, robot_state_t)
    from subgoal.errors import SubgoalError

    if path.is_dir():
        raise IsADirectoryError(21, "Is a directory", str(path))
    if not path.is_file():
        raise FileNotFoundError(2, "No such file or directory", str(path))
    size = path.stat().st_size
    chains: dict[int, _Chain] = {}
    lines: list[str] = []
    bad = other = n_events = idle_states = 0
    t0: int | None = None
    try:
        log = lcm.EventLog(str(path), "r")
    except (IOError, OSError, ValueError) as exc:
        raise ValueError(f"{path}: not a readable LCM log: {exc}") from None
    end = 0  # the byte after the last complete record (lcm.EventLog.tell after each event)
    while (event := log.read_next_event()) is not None:
        end = log.tell()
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
            ch.states.append(msg)
        if show_events:
            text = _fmt_event(t, event.channel, msg)
            if text:
                lines.append(text)
    log.close()
    if n_events == 0:
        raise ValueError(f"{path}: no LCM events in the file (not an LCM log, or empty)")
    truncated = end if end < size else None
    out = [f"{path}: {n_events} events, {len(chains)} chain(s)"
           + (f", {other} events on other channels" if other else "")
           + (f", {idle_states} robot states outside any chain" if idle_states else "")
           + (f", {bad} rejected events" if bad else "")]
    if truncated is not None:
        out.append(f"warning: {path}: truncated: an incomplete final record at byte offset "
                   f"{truncated} ({size - truncated} of {size} bytes)")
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
    if plot is not None:
        out.append("")
        out.append(f"figure: {plot_chains(chains, plot)}")
    return Replay("\n".join(out), bad, truncated)


def plot_chains(chains: dict[int, _Chain], path: Path) -> Path:
    """Top view of each chain's robot states (base x, y), coloured by step, with the objects of
    its first state (ball, tables, cups) and the executed durations in the legend."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from subgoal.core import lcm_io

    shown = [(rid, ch) for rid, ch in chains.items() if ch.states][:6]
    if not shown:
        raise ValueError("no robot states of any chain in the log: nothing to plot")
    fig, axes = plt.subplots(1, len(shown), figsize=(5.5 * len(shown), 4.8), squeeze=False)
    for ax, (rid, ch) in zip(axes[0], shown):
        steps = sorted({s.step for s in ch.states})
        for step in steps:
            pts = [(s.x, s.y) for s in ch.states if s.step == step]
            ar = ch.action_requests.get(step)
            st = ch.final_status.get(step)
            label = (f"{step + 1}: {lcm_io.unpack_name(ar.action_type) if ar else '?'}"
                     + (f" {st.duration:.2f} s" if st else ""))
            ax.plot([p[0] for p in pts], [p[1] for p in pts], "-", lw=2, label=label)
            ax.plot(pts[-1][0], pts[-1][1], "k.", ms=6)
        first = ch.states[0]
        ax.plot(first.x, first.y, "k^", ms=7)
        ax.annotate("start", (first.x, first.y), textcoords="offset points", xytext=(4, -10),
                    fontsize=8)
        for k in range(first.n_objects):
            name = lcm_io.unpack_name(first.object_name[k])
            x, y, _ = first.object_pos[k]
            ax.plot(x, y, "o" if name == "ball" else "s", color="tab:orange" if name == "ball"
                    else "tab:gray", ms=8 if name == "ball" else 6)
            ax.annotate(f"{name} (at start)", (x, y), textcoords="offset points", xytext=(4, 4),
                        fontsize=8)
        status = (lcm_io.CHAIN_STATUS_NAMES.get(ch.result.status, "?") if ch.result
                  else "no result")
        ax.set_title(f"request {rid}: {status}")
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        ax.set_aspect("equal", adjustable="datalim")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8, loc="best")
    fig.tight_layout()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def _replay(args: argparse.Namespace) -> int:
    check_output_file(args.plot, "--plot")
    r = replay(Path(args.log), show_events=not args.summary,
               plot=Path(args.plot) if args.plot else None)
    print(r.text)
    if args.strict and r.truncated_at is not None:
        raise UsageError(f"{args.log}: truncated: an incomplete final record at byte offset "
                         f"{r.truncated_at} (--strict)")
    if args.strict and r.bad:
        raise UsageError(f"{args.log}: {r.bad} event(s) on subgoal channels failed to decode "
                         f"(--strict)")
    return 0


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
    p.add_argument("--plot", metavar="PNG", default="",
                   help="also draw each chain's path (from its robot states) into this figure")
    p.add_argument("--strict", action="store_true",
                   help="exit 1 if any event on a subgoal channel fails to decode or the log "
                        "ends in an incomplete record (the error names its byte offset)")
    p.set_defaults(run=_replay)
    register_lcm_run(sub)


def _lcm_run(args: argparse.Namespace) -> int:
    import lcm  # the PyPI lcm module (harness dependency)

    from subgoal.core import lcm_io
    from subgoal.run import lcm_run
    from subgoal.run.scenarios import sim_world

    horizon = int(resolve(args.horizon))
    if horizon < 0:
        raise UsageError(f"--horizon {horizon}: must be >= 0 (0 = all remaining actions)")
    if args.budget is not None and args.budget < 1:
        raise UsageError(f"--budget {args.budget}: must be >= 1")
    if not args.timeout > 0:
        raise UsageError(f"--timeout {args.timeout}: must be > 0 seconds")
    run = lcm_run.prepare(args.scenario, args.episode, seed=args.seed)
    print(f"{args.scenario} is in the {sim_world(args.scenario)} world: start `build/bin/sim_ode "
          f"--world {sim_world(args.scenario)}` for it")
    request_id = args.request_id or (lcm_io.now_utime() & 0x7FFFFFFF) or 1
    req = lcm_run.chain_request_of(run, request_id, args.strategy, horizon, args.budget,
                                   args.opt_seed)
    print(f"episode {args.episode} of {args.scenario} (seed {args.seed}): plan")
    print(run.plan_text)
    print(lcm_io.request_listing(req))
    lc = lcm.LCM(args.lcm_url) if args.lcm_url else lcm.LCM()
    res = lcm_run.run_over_lcm(lc, run, request_id, args.strategy, horizon, args.budget,
                               args.opt_seed, timeout=args.timeout,
                               set_world_first=not args.no_set_world)
    print(lcm_io.result_table(res))
    return 0 if res.status == res.STATUS_SUCCEEDED else 1


def _quick_models(args: argparse.Namespace) -> int:
    from subgoal.learn.quick import write_quick_models

    if args.n < 1:
        raise UsageError(f"-n {args.n}: must be >= 1 episode per action")
    check_output_dir(args.out, "--out")
    for path in write_quick_models(args.world, args.out, n=args.n, seed=args.seed,
                                   processes=args.processes):
        print(path)
    return 0


#: the scenarios (subgoal.sim.episodes.SCENARIOS) and the simulator's worlds, read when used
SCENARIO_NAMES = LazyChoices("subgoal.sim.episodes.SCENARIOS")
WORLD_NAMES = LazyChoices("subgoal.sim.world.WORLDS")


def register_lcm_run(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "lcm-run", help="run one episode over LCM: plan it, send the chain request, print the "
                        "chain result",
        description="Plan episode K of a scenario (subgoal.sim.episodes) into an executable chain "
                    "(subgoal.planning), publish the episode's world on SUBGOAL_SIM_STATE (for "
                    "the sim_ode node) and the chain request on SUBGOAL_CHAIN_REQUEST (both "
                    "retransmitted until acknowledged), wait for the final chain result of "
                    "sg_controller and print it. Start `build/bin/sim_ode "
                    "--world W --lcm-url URL` (W: the scenario's world, soccer, kitchen or arm2) "
                    "and `build/bin/sg_controller --lcm-url URL --models DIR` first. Exit "
                    "status 0 iff the chain succeeded.")
    p.add_argument("--scenario", required=True, choices=SCENARIO_NAMES, metavar="NAME",
                   help="one of %(choices)s (the world follows from it)")
    p.add_argument("--episode", type=int, default=0, help="episode index K (default 0)")
    p.add_argument("--seed", type=int, default=0, help="episode seed (default 0)")
    p.add_argument("--lcm-url", default="", help="LCM URL, e.g. udpm://239.255.76.67:7667?ttl=0 "
                                                 "(default: LCM's default)")
    p.add_argument("--strategy", choices=LazyChoices("subgoal.core.lcm_io.STRATEGIES"),
                   metavar="NAME", default="refined", help="one of %(choices)s (default "
                                                           "%(default)s)")
    p.add_argument("--horizon", type=int, default=attribute_default("subgoal.core.lcm_io."
                                                                    "PAPER_HORIZON"),
                   help="actions refined together (0 = all remaining; default %(default)s, "
                        "the current and the next, as the paper and `subgoal run`)")
    p.add_argument("--budget", type=int, default=None,
                   help="cost evaluations per refinement (default: sg_refine_defaults of libsubgoal)")
    p.add_argument("--opt-seed", type=int, default=1, help="seed of the optimiser")
    p.add_argument("--request-id", type=int, default=0, help="request id (default: from the clock)")
    p.add_argument("--timeout", type=float, default=120.0,
                   help="seconds to wait for the chain result (default 120)")
    p.add_argument("--no-set-world", action="store_true",
                   help="do not publish the episode's world on SUBGOAL_SIM_STATE")
    p.set_defaults(run=_lcm_run)

    q = sub.add_parser(
        "quick-models", help="babble and fit small model tables <world>-<action>.sgmt (tests)",
        description="Babble N episodes per action of a world and fit an M5' model tree to each "
                    "with subgoal.learn (subgoal.learn.quick): valid tables from few samples, "
                    "to exercise the LCM loop. The models of record come from `make models`.")
    q.add_argument("--world", required=True, choices=WORLD_NAMES, metavar="WORLD",
                   help="the simulator world: %(choices)s")
    q.add_argument("--out", required=True, help="output directory (created if missing)")
    q.add_argument("-n", type=int, default=300, help="episodes per action (default 300)")
    q.add_argument("--seed", type=int, default=0, help="babbling seed (default 0)")
    q.add_argument("--processes", type=int, default=1, help="worker processes (default 1)")
    q.set_defaults(run=_quick_models)

"""The full LCM loop on three networks joined by the fault relay, for tests and the benchmark.

    with FaultyLoop(work, "soccer", models, drop={"*": 0.1}, seed=3) as loop:
        res = loop.run(run, request_id=7, strategy="refined", budget=300)
    loop.executed()                    # the sim_ode node's --log: what it really ran
    loop.controller_stats, loop.relay_stats

The host (this process, `subgoal.run.lcm_run`) is on network H, sg_controller on C, the sim_ode node
on E; build/bin/sg_lcm_relay forwards every channel between them and injects the faults:
chain requests H -> C, results C -> H, action requests C -> E, statuses and states E -> C,
the episode's world (SUBGOAL_SIM_STATE) H -> E and the node's acknowledging states E -> H.
Every datagram of the protocol passes the relay, so every fault of a real network can hit it."""

from __future__ import annotations

import itertools
import json
import signal
import subprocess
import time
from pathlib import Path
from typing import Any, Mapping

from relay_fixture import Relay, Setting, udpm_url

from subgoal.paths import build_dir

SIM = build_dir() / "bin" / "sim_ode"
CONTROLLER = build_dir() / "bin" / "sg_controller"
CHANNELS_H_TO_C = ("SUBGOAL_CHAIN_REQUEST",)
CHANNELS_C_TO_H = ("SUBGOAL_CHAIN_RESULT",)
CHANNELS_C_TO_E = ("SUBGOAL_ACTION_REQUEST",)
CHANNELS_E_TO_C = ("SUBGOAL_ACTION_STATUS", "SUBGOAL_STATE")
CHANNELS_H_TO_E = ("SUBGOAL_SIM_STATE",)
CHANNELS_E_TO_H = ("SUBGOAL_STATE",)
_ports = itertools.count(7600, 3)


class NodeError(AssertionError):
    pass


def _start(args: list[str], log: Path, ready: str, timeout: float = 15.0) -> subprocess.Popen:
    f = open(log, "w")
    p = subprocess.Popen(args, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=f)
    end = time.monotonic() + timeout
    while ready not in log.read_text():
        if p.poll() is not None or time.monotonic() > end:
            p.kill()
            p.wait()
            raise NodeError(f"{args[0]} did not start: {log.read_text()}")
        time.sleep(0.02)
    return p


def _stop(p: subprocess.Popen, what: str, log: Path) -> None:
    if p.poll() is None:
        p.send_signal(signal.SIGINT)
        try:
            p.wait(timeout=20)
        except subprocess.TimeoutExpired:
            p.kill()
            p.wait()
            raise NodeError(f"{what} ignored SIGINT: {log.read_text()[-2000:]}")
    if p.returncode != 0:
        raise NodeError(f"{what} exited {p.returncode}: {log.read_text()[-2000:]}")


class FaultyLoop:
    """sim_ode + sg_controller + relay (module doc). Faults as for relay_fixture.Relay.start."""

    def __init__(self, work: Path, world: str, models: Path, *, seed: int = 0,
                 sim_seed: int = 3, timeout: float = 10.0,
                 drop: Mapping[str, Setting] | None = None,
                 dup: Mapping[str, Setting] | None = None,
                 delay: Mapping[str, Setting] | None = None,
                 reorder: Mapping[str, Setting] | None = None, name: str = "loop",
                 controller_args: tuple[str, ...] = ()) -> None:
        base = next(_ports)
        self.work = Path(work)
        self.work.mkdir(parents=True, exist_ok=True)
        self.name = name
        self.sim_seed = sim_seed
        self.host, self.ctl_url, self.exe_url = (udpm_url(base + i) for i in range(3))
        self.sim_log = self.work / f"{name}-sim.jsonl"
        self.sim_err, self.ctl_err = self.work / f"{name}-sim.err", self.work / f"{name}-ctl.err"
        self.ctl_stats_path = self.work / f"{name}-ctl.json"
        for p in (self.sim_log, self.ctl_stats_path):
            p.unlink(missing_ok=True)
        self.relay = Relay.start(
            [(self.host, self.ctl_url, CHANNELS_H_TO_C), (self.ctl_url, self.host, CHANNELS_C_TO_H),
             (self.ctl_url, self.exe_url, CHANNELS_C_TO_E),
             (self.exe_url, self.ctl_url, CHANNELS_E_TO_C),
             (self.host, self.exe_url, CHANNELS_H_TO_E), (self.exe_url, self.host, CHANNELS_E_TO_H)],
            seed=seed, drop=drop, dup=dup, delay=delay, reorder=reorder, workdir=self.work,
            name=f"{name}-relay")
        self.sim = self.ctl = None
        try:
            self.sim = _start([str(SIM), "--world", world, "--lcm-url", self.exe_url, "--seed",
                               str(sim_seed), "--log", str(self.sim_log)], self.sim_err,
                              f"sim_ode: {world} world")
            self.ctl = _start([str(CONTROLLER), "--lcm-url", self.ctl_url, "--models",
                               str(models), "--world", world, "--timeout", str(timeout),
                               "--stats", str(self.ctl_stats_path), *controller_args],
                              self.ctl_err, "sg_controller: ")
            end = time.monotonic() + 10
            while "models, chain" not in self.ctl_err.read_text():
                if time.monotonic() > end:
                    raise NodeError(f"sg_controller did not start: {self.ctl_err.read_text()}")
                time.sleep(0.02)
        except BaseException:
            self.close()
            raise
        import lcm
        self.lc = lcm.LCM(self.host)
        self.controller_stats: dict[str, Any] = {}
        self.relay_stats: dict[str, Any] = {}

    def run(self, run: Any, request_id: int, **kw: Any) -> Any:
        """One episode over the loop (subgoal.run.lcm_run.run_over_lcm)."""
        from subgoal.run import lcm_run
        return lcm_run.run_over_lcm(self.lc, run, request_id, **kw)

    def close(self) -> None:
        """Stops everything (each must exit 0) and reads the stats."""
        errors = []
        for p, what, log in ((self.ctl, "sg_controller", self.ctl_err),
                             (self.sim, "sim_ode", self.sim_err)):
            if p is not None:
                try:
                    _stop(p, what, log)
                except NodeError as exc:
                    errors.append(str(exc))
        self.ctl = self.sim = None
        if self.relay is not None:
            self.relay_stats = self.relay.stop()
            self.relay = None
        if self.ctl_stats_path.exists():
            self.controller_stats = json.loads(self.ctl_stats_path.read_text())
        if errors:
            raise NodeError("; ".join(errors))

    def executed(self) -> list[dict[str, Any]]:
        """The sim_ode node's log: one record per action request it started or refused."""
        if not self.sim_log.exists():
            return []
        out = []
        for line in self.sim_log.read_text().splitlines():
            rec = json.loads(line)
            if "chain" in rec:
                out.append(rec)
        return out

    def __enter__(self) -> "FaultyLoop":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

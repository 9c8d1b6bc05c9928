"""Helpers to run build/bin/sg_lcm_relay (lcm_relay/README.md) from tests and benchmarks.

    relay = Relay.start([(url_a, url_b, "CHAN")], drop={"*": 0.1}, seed=3)
    ...                       # publish on url_a, receive on url_b (Collector)
    stats = relay.stop()      # SIGINT, requires exit 0, returns the --stats JSON

Also: Collector (receives raw messages on one URL in a thread), publish_counters (8-byte counters
at a moderate rate, so the kernel's UDP buffers never drop any themselves), and predicted_draw /
predicted_drops, the relay's documented decision function re-implemented independently of its C
code (a test compares the two)."""

from __future__ import annotations

import json
import signal
import struct
import subprocess
import tempfile
import threading
import time
from pathlib import Path
from typing import Iterable, Mapping, Sequence, Union

from subgoal.paths import build_dir

READY = "sg_lcm_relay: ready"

#: a setting per channel name or "*": P for drop; P or (P, MAX_MS) for dup and reorder;
#: MS or (MIN, MAX) for delay
Setting = Union[float, tuple[float, float]]
Route = tuple[str, str, Union[str, Sequence[str]]]


def relay_binary() -> Path:
    return build_dir() / "bin" / "sg_lcm_relay"


def udpm_url(port: int, recv_buf_size: int = 2 << 20) -> str:
    """A udpm URL on loopback: each port is a separate LCM network. The receive buffer (liblcm's
    recv_buf_size, SO_RCVBUF; the kernel caps it at net.core.rmem_max) is large so that a node
    descheduled for a moment on a loaded machine loses nothing: a 16 KiB message is 12 datagrams."""
    return f"udpm://239.255.76.67:{port}?ttl=0&recv_buf_size={recv_buf_size}"


def _value(v: Setting) -> str:
    if isinstance(v, tuple):
        return f"{v[0]!r}:{v[1]!r}"
    return repr(float(v))


def relay_args(routes: Iterable[Route], *, seed: int = 0,
               drop: Mapping[str, Setting] | None = None,
               dup: Mapping[str, Setting] | None = None,
               delay: Mapping[str, Setting] | None = None,
               reorder: Mapping[str, Setting] | None = None,
               stats: Path | None = None, extra: Sequence[str] = ()) -> list[str]:
    """The command line of the relay (without the binary)."""
    args: list[str] = []
    for src, dst, chans in routes:
        names = chans if isinstance(chans, str) else ",".join(chans)
        args += ["--route", src, dst, names]
    args += ["--seed", str(seed)]
    for opt, table in (("--drop", drop), ("--dup", dup), ("--delay", delay),
                       ("--reorder", reorder)):
        for chan, v in (table or {}).items():
            args += [opt, f"{chan}={_value(v)}"]
    if stats is not None:
        args += ["--stats", str(stats)]
    return args + list(extra)


class RelayError(AssertionError):
    pass


class Relay:
    """A running sg_lcm_relay with its stderr in a file; use start() to make one."""

    running: list["Relay"] = []  # started and not yet stopped (kill_all cleans up after a failure)

    def __init__(self, proc: subprocess.Popen, log: Path, stats: Path, args: list[str]) -> None:
        self.proc, self.log, self.stats_path, self.args = proc, log, stats, args

    @classmethod
    def start(cls, routes: Iterable[Route], *, seed: int = 0,
              drop: Mapping[str, Setting] | None = None,
              dup: Mapping[str, Setting] | None = None,
              delay: Mapping[str, Setting] | None = None,
              reorder: Mapping[str, Setting] | None = None,
              workdir: Path | None = None, name: str = "relay", extra: Sequence[str] = (),
              ready_timeout: float = 10.0) -> "Relay":
        """Starts the relay and returns once it says it is subscribed."""
        work = Path(workdir) if workdir is not None else Path(tempfile.mkdtemp(prefix="sg_relay"))
        stats, log = work / f"{name}.json", work / f"{name}.err"
        args = [str(relay_binary())] + relay_args(routes, seed=seed, drop=drop, dup=dup,
                                                  delay=delay, reorder=reorder, stats=stats,
                                                  extra=extra)
        stats.unlink(missing_ok=True)
        with open(log, "w") as err:
            proc = subprocess.Popen(args, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                                    stderr=err)
        relay = cls(proc, log, stats, args)
        cls.running.append(relay)
        end = time.monotonic() + ready_timeout
        while READY not in relay.log_text():
            if proc.poll() is not None or time.monotonic() > end:
                relay.kill()
                raise RelayError(f"sg_lcm_relay did not start (exit {proc.returncode}): "
                                 f"{relay.log_text().strip()}")
            time.sleep(0.01)
        return relay

    def log_text(self) -> str:
        return self.log.read_text() if self.log.exists() else ""

    def stop(self, sig: int = signal.SIGINT, timeout: float = 10.0) -> dict:
        """Stops the relay with sig, requires exit 0 and returns its stats JSON."""
        if self.proc.poll() is None:
            self.proc.send_signal(sig)
            try:
                self.proc.wait(timeout=timeout)
            except subprocess.TimeoutExpired:
                self.kill()
                raise RelayError(f"sg_lcm_relay ignored signal {sig}")
        if self in Relay.running:
            Relay.running.remove(self)
        if self.proc.returncode != 0:
            raise RelayError(f"sg_lcm_relay exited {self.proc.returncode}: {self.log_text()}")
        return json.loads(self.stats_path.read_text())

    def kill(self) -> None:
        if self.proc.poll() is None:
            self.proc.kill()
            self.proc.wait()
        if self in Relay.running:
            Relay.running.remove(self)

    @classmethod
    def kill_all(cls) -> None:
        for relay in list(cls.running):
            relay.kill()

    def __enter__(self) -> "Relay":
        return self

    def __exit__(self, *exc: object) -> None:
        self.kill()


def run_relay(args: Sequence[str], timeout: float = 10.0) -> subprocess.CompletedProcess:
    """Runs the relay to completion (for --help and usage errors): stdout and stderr as text."""
    return subprocess.run([str(relay_binary()), *args], capture_output=True, text=True,
                          timeout=timeout, stdin=subprocess.DEVNULL)


class Collector:
    """Receives every message on the given channels of one URL in a background thread, as
    (channel, data, time.monotonic()) in arrival order. Subscribed when the constructor returns."""

    def __init__(self, url: str, channels: Iterable[str]) -> None:
        import lcm

        self.lc = lcm.LCM(url)
        self.messages: list[tuple[str, bytes, float]] = []
        self._lock = threading.Lock()
        for chan in channels:
            # liblcm keeps only 30 queued messages per subscription by default
            self.lc.subscribe(chan, self._on).set_queue_capacity(100000)
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)
        self._thread.start()

    def _on(self, channel: str, data: bytes) -> None:
        with self._lock:
            self.messages.append((channel, data, time.monotonic()))

    def _run(self) -> None:
        while not self._stop.is_set():
            self.lc.handle_timeout(20)

    def count(self, channel: str | None = None) -> int:
        with self._lock:
            return sum(1 for m in self.messages if channel is None or m[0] == channel)

    def snapshot(self) -> list[tuple[str, bytes, float]]:
        with self._lock:
            return list(self.messages)

    def data(self, channel: str) -> list[bytes]:
        with self._lock:
            return [m[1] for m in self.messages if m[0] == channel]

    def wait(self, count: int | None = None, quiet: float = 0.3, timeout: float = 10.0) -> None:
        """Returns once at least count messages arrived (any number when None) and then nothing
        more for quiet seconds (a late copy would still come in), or at timeout."""
        end = time.monotonic() + timeout
        last_n, last_change = self.count(), time.monotonic()
        while time.monotonic() < end:
            time.sleep(0.01)
            n, now = self.count(), time.monotonic()
            if n != last_n:
                last_n, last_change = n, now
            elif now - last_change >= quiet and (count is None or n >= count):
                return

    def close(self) -> None:
        self._stop.set()
        self._thread.join(timeout=5)

    def __enter__(self) -> "Collector":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def counter(i: int) -> bytes:
    return struct.pack(">Q", i)


def uncounter(data: bytes) -> int:
    return struct.unpack(">Q", data)[0]


def publish_counters(url: str, channel: str | Sequence[str], n: int, *, start: int = 0,
                     batch: int = 10, pause: float = 0.001) -> None:
    """Publishes the 8-byte counters start..start+n-1 (on each channel in turn when given several),
    pausing every batch messages so that neither the relay's nor the receiver's socket buffer can
    overflow."""
    import lcm

    lc = lcm.LCM(url)
    chans = [channel] if isinstance(channel, str) else list(channel)
    k = 0
    for i in range(start, start + n):
        for chan in chans:
            lc.publish(chan, counter(i))
            k += 1
            if k % batch == 0:
                time.sleep(pause)


# --- the relay's decision function (lcm_relay/README.md, "Reproducibility") ----------------------

_M64 = (1 << 64) - 1
DRAW_DROP, DRAW_DELAY, DRAW_REORDER, DRAW_REORDER_MS, DRAW_DUP, DRAW_DUP_MS = range(6)


def _mix64(z: int) -> int:
    z = (z + 0x9E3779B97F4A7C15) & _M64
    z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & _M64
    z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & _M64
    return z ^ (z >> 31)


def _fnv1a(name: str) -> int:
    h = 0xCBF29CE484222325
    for b in name.encode():
        h = ((h ^ b) * 0x100000001B3) & _M64
    return h


def predicted_draw(seed: int, channel: str, index: int, dest: int, kind: int) -> float:
    """The uniform number in [0, 1) the relay draws for (seed, channel, index, destination,
    kind)."""
    h = _mix64(seed & _M64)
    h = _mix64(h ^ _fnv1a(channel))
    h = _mix64(h ^ index)
    h = _mix64(h ^ ((dest << 8) | kind))
    return (h >> 11) / float(1 << 53)


def predicted_drops(seed: int, channel: str, n: int, p: float, dest: int = 0) -> set[int]:
    """Indices among the first n messages on channel that the relay drops with --drop p."""
    return {i for i in range(n) if predicted_draw(seed, channel, i, dest, DRAW_DROP) < p}

"""Writes a seed corpus for fuzz_executive (python make_executive_seeds.py DIR): whole chains of
reports that succeed near the plan, for both chains, every strategy and both modes, plus a few
with failures, bad durations, non-finite states, wrong steps and aborts. Plain Python (no
harness needed): the format is the one tests/fuzz/fuzz_executive.c reads."""

import random
import struct
import sys
from pathlib import Path


def report(rng: random.Random, kind: str = "ok") -> bytes:
    """One report record: flags, [step], duration, valid bits, 8 values."""
    flags = 0x00
    body = b""
    if kind == "abort":
        return bytes([0xE0 | rng.randrange(4)])
    if kind == "wrong-step":
        flags |= 0x80
        body += bytes([rng.randrange(1, 6)])
    if kind == "failed":
        flags |= 0x40
    if kind in ("bad-duration", "huge-duration"):
        flags |= 0x20
        if kind == "bad-duration":
            body += bytes([0xC0]) + struct.pack(">d", float("nan"))
        else:
            body += bytes([0x80 | 11])  # 1.7e308
    else:
        body += bytes([rng.randrange(256)])
    body += bytes([0, 0])  # valid: all state variables (flag 0x10 clear)
    if kind == "nan-state":
        flags |= 0x08
        for v in range(8):
            body += bytes([0xC0]) + struct.pack(">d", float("inf") if v == 2 else 0.5)
    elif kind == "special-state":
        flags |= 0x08
        for v in range(8):
            body += bytes([0x80 | rng.randrange(32)])
    else:
        body += bytes(rng.randrange(256) for _ in range(8))
    return bytes([flags]) + body


out = Path(sys.argv[1])
out.mkdir(parents=True, exist_ok=True)
rng = random.Random(11)
n = 0
for chain in (0, 1):
    for strategy in (0, 1, 2):
        for mode in (0, 1):
            head = chain | (strategy << 1) | (mode << 3)
            data = bytes([head, 20, 3, rng.randrange(4)])
            for _ in range(5):
                data += report(rng)
            (out / f"seed-{chain}-{strategy}-{mode}").write_bytes(data)
            n += 1
for i, kind in enumerate(["failed", "bad-duration", "huge-duration", "nan-state", "special-state",
                          "wrong-step", "abort"]):
    for chain in (0, 1):
        data = bytes([chain, 30, 5, i % 4]) + report(rng) + report(rng, kind)
        data += report(rng, "huge-duration") + report(rng)
        (out / f"seed-{kind}-{chain}").write_bytes(data)
        n += 1
print(f"wrote {n} executive fuzz seeds to {out}")

"""Merges the benchmark fragments that `make bench` wrote (build/bench/<part>.json) into
build/bench.json and prints a short table. Each fragment is {"metric": value, ...} plus an
optional "_notes" dict of metric -> text (goal, unit)."""

from __future__ import annotations

import json
import platform
import os
import sys
from pathlib import Path


def machine() -> dict[str, object]:
    cpu = "unknown"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    # the load average when the bench ends: figures measured beside other work read differently
    load = [round(x, 2) for x in os.getloadavg()] if hasattr(os, "getloadavg") else None
    return {"cpu": cpu, "cores": os.cpu_count(), "python": platform.python_version(),
            "system": platform.platform(), "load_1_5_15_min": load}


def merge(fragments: Path, out: Path) -> dict[str, object]:
    metrics: dict[str, object] = {}
    notes: dict[str, str] = {}
    for path in sorted(fragments.glob("*.json")):
        data = json.loads(path.read_text())
        notes.update(data.pop("_notes", {}))
        for key, value in data.items():
            if key in metrics:
                raise SystemExit(f"bench_report: metric {key!r} written twice ({path.name})")
            metrics[key] = value
    report = {"machine": machine(), "metrics": metrics, "notes": notes}
    out.write_text(json.dumps(report, indent=2, sort_keys=True) + "\n")
    return report


def print_table(report: dict[str, object]) -> None:
    metrics = report["metrics"]
    notes = report["notes"]
    assert isinstance(metrics, dict) and isinstance(notes, dict)
    width = max((len(k) for k in metrics), default=10)
    print(f"{'metric':<{width}}  {'value':>14}  note")
    for key in sorted(metrics):
        value = metrics[key]
        text = f"{value:.4g}" if isinstance(value, float) else str(value)
        if len(text) > 14:
            text = text[:11] + "..."
        print(f"{key:<{width}}  {text:>14}  {notes.get(key, '')}")


def main(argv: list[str]) -> int:
    fragments, out = Path(argv[0]), Path(argv[1])
    report = merge(fragments, out)
    print_table(report)
    m = report["machine"]
    assert isinstance(m, dict)
    print(f"written: {out}  (machine: {m['cpu']}, {m['cores']} cores, load {m['load_1_5_15_min']})")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

"""`python tests/bench/bench_cli.py OUT.json`: how long the `subgoal` CLI takes as a whole process.

cli_help_s: `subgoal --help` (interpreter start, parser of every command, help text), median of
HELP_RUNS runs with min and max: what a user waits for before anything happens.
fit_tree_process_s_3000x5: `subgoal fit-tree` on a 3000-row, 5-feature CSV made here with a fixed
seed (a piecewise-linear target with noise), median of FIT_RUNS runs with min and max: start,
reading, learning, the C loader's check and writing. When java and WEKA 3.8.7 are there
(tests/fixtures/weka/weka_classpath.sh finds it offline, as tests/bench/bench_learn.py does),
WEKA M5P's command line on the same file (-no-cv: no cross-validation, as fit-tree; -M 4, its
default, as fit-tree's --min-leaf) side by side as weka_m5p_process_s_3000x5."""

from __future__ import annotations

import json
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
FIX = ROOT / "tests" / "fixtures" / "weka"
HELP_RUNS = 7
FIT_RUNS = 3
ROWS, FEATURES, SEED = 3000, 5, 20261216


def subgoal_command() -> list[str]:
    """The console script next to this interpreter (what a user with .venv/bin on PATH runs),
    else the module."""
    script = Path(sys.executable).with_name("subgoal")
    return [str(script)] if script.exists() else [sys.executable, "-m", "subgoal.cli"]


def timed(cmd: list[str], runs: int) -> list[float]:
    times = []
    for _ in range(runs):
        t0 = time.perf_counter()
        r = subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        times.append(time.perf_counter() - t0)
        if r.returncode != 0:
            raise SystemExit(f"bench_cli: {' '.join(cmd)} failed: {r.stderr.strip()}")
    return times


def write_data(path: Path) -> None:
    """x0..x4 uniform in [0, 10]; y piecewise linear in them plus Gaussian noise (sd 0.3)."""
    rng = np.random.default_rng(SEED)
    X = rng.uniform(0.0, 10.0, size=(ROWS, FEATURES))
    y = np.where(X[:, 0] < 5.0, 2.0 * X[:, 1] + X[:, 2], 20.0 - 3.0 * X[:, 1] + 0.5 * X[:, 3])
    y = y + np.where(X[:, 4] > 7.0, 4.0, 0.0) + rng.normal(0.0, 0.3, ROWS)
    lines = [",".join([f"x{j}" for j in range(FEATURES)] + ["y"])]
    lines += [",".join(f"{v:.6f}" for v in row) for row in np.column_stack([X, y])]
    path.write_text("\n".join(lines) + "\n")


def weka_classpath() -> str | None:
    if not (shutil.which("java") and shutil.which("mvn")):
        return None
    cp = subprocess.run(["bash", str(FIX / "weka_classpath.sh"), "--offline"],
                        capture_output=True, text=True)
    return cp.stdout.strip() if cp.returncode == 0 and cp.stdout.strip() else None


def spread(metrics: dict[str, object], key: str, times: list[float]) -> None:
    metrics[key] = round(statistics.median(times), 4)
    metrics[f"{key}_min"] = round(min(times), 4)
    metrics[f"{key}_max"] = round(max(times), 4)


def main(argv: list[str]) -> int:
    if len(argv) != 1:
        print("usage: python tests/bench/bench_cli.py OUT.json", file=sys.stderr)
        return 2
    metrics: dict[str, object] = {}
    notes: dict[str, str] = {}
    cli = subgoal_command()
    timed(cli + ["--help"], 1)  # warm the file cache: the runs measure start-up, not the disk
    spread(metrics, "cli_help_s", timed(cli + ["--help"], HELP_RUNS))
    notes["cli_help_s"] = (f"s, median of {HELP_RUNS} runs of `subgoal --help` as a whole "
                           f"process (goal <= 0.3 s); _min, _max: their range")
    with tempfile.TemporaryDirectory() as tmp:
        data = Path(tmp) / "train.csv"
        write_data(data)
        fit = cli + ["fit-tree", "--train", str(data), "--target", "y", "--out",
                     str(Path(tmp) / "m.sgmt")]
        spread(metrics, "fit_tree_process_s_3000x5", timed(fit, FIT_RUNS))
        notes["fit_tree_process_s_3000x5"] = (
            f"s, median of {FIT_RUNS} runs of `subgoal fit-tree` as a whole process on "
            f"{ROWS} rows x {FEATURES} features (seed {SEED}); _min, _max: their range")
        cp = weka_classpath()
        if cp is not None:
            weka = ["java", "-cp", cp, "weka.classifiers.trees.M5P", "-M", "4", "-no-cv",
                    "-t", str(data)]
            spread(metrics, "weka_m5p_process_s_3000x5", timed(weka, FIT_RUNS))
            notes["weka_m5p_process_s_3000x5"] = (
                f"s, median of {FIT_RUNS} runs of WEKA 3.8.7 M5P's command line (java, -M 4 "
                f"-no-cv) on the same CSV as fit_tree_process_s_3000x5")
        else:
            notes["weka_m5p_process_s_3000x5"] = "not measured: java, mvn or WEKA 3.8.7 missing"
    metrics["_notes"] = notes
    Path(argv[0]).write_text(json.dumps(metrics, indent=1) + "\n")
    print(json.dumps({k: v for k, v in metrics.items() if k != "_notes"}))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

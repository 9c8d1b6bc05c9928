"""`make bench` step of the learner: fit time of 3000 x 5 rows and test MAE, side by side with
WEKA M5P (default options) on the same train/test splits (tests/fixtures/weka). WEKA runs live
when java, mvn and weka-stable 3.8.7 in the local Maven repository are there; otherwise the
figures recorded by make_fixtures.sh are used, and the output says which."""

from __future__ import annotations

import json
import shutil
import statistics
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

from subgoal.learn import ModelTreeRegressor
from subgoal.paths import REPO

FIX = REPO / "tests" / "fixtures" / "weka"
DATASETS = ["synthetic", "goto_pose_like"]


def load(name: str) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    tr = np.loadtxt(FIX / f"{name}_train.csv", delimiter=",", skiprows=1)
    te = np.loadtxt(FIX / f"{name}_test.csv", delimiter=",", skiprows=1)
    return tr[:, :-1], tr[:, -1], te[:, :-1], te[:, -1]


def fit_seconds(X: np.ndarray, y: np.ndarray, reps: int, **params: object) -> float:
    ModelTreeRegressor(**params).fit(X, y)  # warm-up (loads the shim)
    times = []
    for _ in range(reps):
        t0 = time.perf_counter()
        ModelTreeRegressor(**params).fit(X, y)
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def weka_live(workdir: Path) -> dict[str, dict[str, float]] | None:
    if not (shutil.which("java") and shutil.which("javac") and shutil.which("mvn")):
        return None
    cp = subprocess.run(["bash", str(FIX / "weka_classpath.sh"), "--offline"],
                        capture_output=True, text=True)
    if cp.returncode != 0:
        return None
    classpath = cp.stdout.strip()
    workdir.mkdir(parents=True, exist_ok=True)
    if subprocess.run(["javac", "-cp", classpath, "-d", str(workdir), str(FIX / "TimeM5P.java")],
                      capture_output=True).returncode != 0:
        return None
    out = {}
    for name in DATASETS:
        run = subprocess.run(["java", "-cp", f"{classpath}:{workdir}", "TimeM5P",
                              str(FIX / f"{name}_train.csv"), str(FIX / f"{name}_test.csv"), "30"],
                             capture_output=True, text=True)
        if run.returncode != 0:
            return None
        out[name] = json.loads(run.stdout.strip().splitlines()[-1])
    return out


def main(argv: list[str]) -> int:
    out_path = Path(argv[0])
    reps = int(argv[1]) if len(argv) > 1 else 15
    weka = weka_live(out_path.parent / "weka-classes")
    source = "live"
    if weka is None:
        weka = json.loads((FIX / "weka_results.json").read_text())["datasets"]
        source = "recorded by tests/fixtures/weka/make_fixtures.sh (java/WEKA not available now)"
    metrics: dict[str, object] = {}
    notes: dict[str, str] = {}
    print(f"learn bench: WEKA M5P figures {source}")
    print(f"{'data set':<16} {'ours MAE':>9} {'WEKA MAE':>9} {'ours -U':>9} {'WEKA -U':>9} "
          f"{'SDR/subtree':>11} {'ours fit s':>10} {'WEKA fit s':>10}")
    for name in DATASETS:
        X, y, Xt, yt = load(name)
        model = ModelTreeRegressor().fit(X, y)
        ours = float(np.mean(np.abs(model.predict(Xt) - yt)))
        plain = ModelTreeRegressor(smoothing=False).fit(X, y)
        ours_plain = float(np.mean(np.abs(plain.predict(Xt) - yt)))
        paper = ModelTreeRegressor(impurity_order=2.0, node_features="subtree").fit(X, y)
        ours_paper = float(np.mean(np.abs(paper.predict(Xt) - yt)))
        t = fit_seconds(X, y, reps)
        w = weka[name]
        metrics[f"learn_mae_{name}"] = ours
        metrics[f"learn_mae_{name}_unsmoothed"] = ours_plain
        metrics[f"learn_mae_{name}_weka"] = float(w["test_mae"])
        if "test_mae_unsmoothed" in w:
            metrics[f"learn_mae_{name}_unsmoothed_weka"] = float(w["test_mae_unsmoothed"])
            notes[f"learn_mae_{name}_unsmoothed"] = (f"goal <= learn_mae_{name}_unsmoothed_weka "
                                                     "(WEKA M5P -U); test MAE, smoothing off")
        metrics[f"learn_mae_{name}_sdr_subtree"] = ours_paper
        notes[f"learn_mae_{name}_sdr_subtree"] = ("test MAE with impurity_order=2 (Quinlan's SDR) "
                                                  "and node_features='subtree' (M5 as published)")
        metrics[f"learn_fit_s_{name}"] = t
        metrics[f"learn_fit_s_{name}_weka"] = float(w["fit_s_warm_median"])
        metrics[f"learn_leaves_{name}"] = model.n_leaves_
        metrics[f"learn_leaves_{name}_weka"] = int(w["rules"])
        notes[f"learn_mae_{name}"] = ("goal <= learn_mae_" + name + "_weka; test MAE, default "
                                      "options (smoothed), 3000 train / 1000 test rows")
        notes[f"learn_mae_{name}_weka"] = f"WEKA 3.8.7 M5P default options, same split ({source})"
        notes[f"learn_fit_s_{name}_weka"] = f"s, median of 20 warm JVM builds ({source})"
        print(f"{name:<16} {ours:>9.4f} {w['test_mae']:>9.4f} {ours_plain:>9.4f} "
              f"{w.get('test_mae_unsmoothed', float('nan')):>9.4f} {ours_paper:>11.4f} "
              f"{t:>10.4f} {w['fit_s_warm_median']:>10.4f}")
    metrics["learn_fit_s_3000x5"] = metrics["learn_fit_s_synthetic"]
    notes["learn_fit_s_3000x5"] = ("goal < learn_fit_s_synthetic_weka (WEKA M5P warm); s, median "
                                   f"of {reps} fits of 3000 rows x 5 features")
    metrics["learn_weka_live"] = 1 if source == "live" else 0
    metrics["_notes"] = notes
    out_path.parent.mkdir(parents=True, exist_ok=True)
    out_path.write_text(json.dumps(metrics, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

"""`make bench` step of the learner: fit time of 3000 x 5 rows and test MAE, side by side with
WEKA M5P (default options) on the same train/test splits (tests/fixtures/weka). WEKA runs live
when java, mvn and weka-stable 3.8.7 in the local Maven repository are there; otherwise the
figures recorded by make_fixtures.sh are used, and the output says which.

Also real babbling data (BABBLE_SETS: soccer goto_pose, kitchen grip), babbled in the simulator
at bench time with fixed seeds (deterministic; not committed). `--record` after the output path
stores WEKA's live figures on them, with the data's sha256, in weka_results.json ("babble"), the
fallback when WEKA is not available and the regenerated data are the same."""

from __future__ import annotations

import hashlib
import importlib.util
import json
import shutil
import statistics
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
from tqdm import tqdm

from subgoal.learn import ModelTreeRegressor
from subgoal.paths import REPO

FIX = REPO / "tests" / "fixtures" / "weka"
DATASETS = ["synthetic", "goto_pose_like"]
#: real babbling data from the simulator: (world, action, babbling seed); successful episodes
#: only, the first BABBLE_TRAIN of them train, the next BABBLE_TEST test
BABBLE_SETS = [("soccer", "goto_pose", 501), ("kitchen", "grip", 502),
               ("soccer", "dribble_ball", 503), ("kitchen", "goto_pose_arm", 504),
               ("kitchen", "put", 505), ("arm2", "reach", 506)]
BABBLE_TRAIN, BABBLE_TEST = 3000, 1000


def fit_seconds(X: np.ndarray, y: np.ndarray, reps: int, **params: object) -> float:
    ModelTreeRegressor(**params).fit(X, y)  # warm-up (loads the shim)
    times = []
    for _ in range(reps):
        t0 = time.perf_counter()
        ModelTreeRegressor(**params).fit(X, y)
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def sha256(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def babble_split(data_dir: Path, world: str, action: str, seed: int) -> str:
    """Babble (world, action, seed) in the simulator until BABBLE_TRAIN + BABBLE_TEST episodes
    succeeded (the raw file is continued, not redone, on later runs), and write NAME_train.csv /
    NAME_test.csv: the C features as the babble rows carry them, then the duration. Returns NAME.
    Deterministic: episode k depends on (seed, k) only."""
    from subgoal.sim.babble import BabbleFileError, babble_to_csv, read_babble_csv

    name = f"babble_{world}_{action}"
    raw = data_dir / f"{name}_raw.csv"
    need = BABBLE_TRAIN + BABBLE_TEST
    n = need + need // 10
    while True:
        try:
            babble_to_csv(raw, world, action, n, seed=seed, processes=2)
        except BabbleFileError:  # a raw file of another sampler version: babble afresh
            babble_to_csv(raw, world, action, n, seed=seed, processes=2, fresh=True)
        data = read_babble_csv(raw)
        if int(data.success.sum()) >= need or n >= 4 * need:
            break
        n += need // 4
    ok = np.flatnonzero(data.success)
    if len(ok) < need:
        raise RuntimeError(f"{raw}: only {len(ok)} of {n} episodes succeeded, need {need}")
    header = ",".join(data.feature_names + ["duration"])
    for part, rows in (("train", ok[:BABBLE_TRAIN]), ("test", ok[BABBLE_TRAIN:need])):
        lines = [",".join(repr(float(v)) for v in (*data.features[r], data.duration[r]))
                 for r in rows]
        (data_dir / f"{name}_{part}.csv").write_text(header + "\n" + "\n".join(lines) + "\n")
    return name


def weka_live(workdir: Path, sets: dict[str, Path], reps: dict[str, int]) -> dict[str, dict] | None:
    """Run WEKA M5P (TimeM5P) on each set; None if java, mvn or the jar are missing."""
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
    for name, folder in tqdm(sets.items(), desc="WEKA M5P", unit="set", leave=False):
        run = subprocess.run(["java", "-cp", f"{classpath}:{workdir}", "TimeM5P",
                              str(folder / f"{name}_train.csv"), str(folder / f"{name}_test.csv"),
                              str(reps.get(name, 1))], capture_output=True, text=True)
        if run.returncode != 0:
            return None
        out[name] = json.loads(run.stdout.strip().splitlines()[-1])
    return out


def main(argv: list[str]) -> int:
    record = "--record" in argv  # write WEKA's babble figures into weka_results.json
    argv = [a for a in argv if a != "--record"]
    out_path = Path(argv[0])
    reps = int(argv[1]) if len(argv) > 1 else 15
    data_dir = out_path.parent / "learn-data"
    data_dir.mkdir(parents=True, exist_ok=True)
    spec = importlib.util.spec_from_file_location("make_data", FIX / "make_data.py")
    make_data = importlib.util.module_from_spec(spec)  # type: ignore[arg-type]
    spec.loader.exec_module(make_data)  # type: ignore[union-attr]
    extra = make_data.write_sets(data_dir, extra=True)
    babbled = [babble_split(data_dir, *b) for b in tqdm(BABBLE_SETS, desc="babble data",
                                                        unit="set", leave=False)]
    sets = {name: FIX for name in DATASETS} | {name: data_dir for name in extra}
    recorded = json.loads((FIX / "weka_results.json").read_text())
    weka = weka_live(out_path.parent / "weka-classes",
                     sets | {name: data_dir for name in babbled},
                     {name: 30 for name in DATASETS + babbled})
    source = "live"
    babble_source = "live"
    if weka is not None and record:
        recorded["babble"] = {name: weka[name] | {
            "sha256_train": sha256(data_dir / f"{name}_train.csv"),
            "sha256_test": sha256(data_dir / f"{name}_test.csv")} for name in babbled}
        (FIX / "weka_results.json").write_text(json.dumps(recorded, indent=2) + "\n")
        print(f"learn bench: recorded WEKA's babble figures in {FIX / 'weka_results.json'}")
    if weka is None:
        source = "recorded by tests/fixtures/weka/make_fixtures.sh (java/WEKA not available now)"
        babble_source = ("recorded by `python tests/bench/bench_learn.py OUT --record` (java/WEKA "
                         "not available now)")
        weka = dict(recorded["datasets"])
        for name in babbled:
            rec = recorded.get("babble", {}).get(name)
            if rec and rec["sha256_train"] == sha256(data_dir / f"{name}_train.csv") and \
                    rec["sha256_test"] == sha256(data_dir / f"{name}_test.csv"):
                weka[name] = rec
            else:
                print(f"learn bench: {name}: babbled data differ from the recorded; no WEKA "
                      "figure for it")
        for name in extra:
            rec = recorded.get("extra_splits", {}).get(name)
            if rec and rec["sha256_train"] == sha256(data_dir / f"{name}_train.csv") and \
                    rec["sha256_test"] == sha256(data_dir / f"{name}_test.csv"):
                weka[name] = rec
            else:
                print(f"learn bench: {name}: regenerated data differ from the recorded; no WEKA "
                      "figure for it")
    metrics: dict[str, object] = {}
    notes: dict[str, str] = {}
    print(f"learn bench: WEKA M5P figures {source}")
    print(f"{'split':<18} {'ours MAE':>9} {'WEKA MAE':>9} {'ours -U':>9} {'WEKA -U':>9} "
          f"{'subtree':>11}")
    per_kind: dict[str, list[tuple[float, float, float, float]]] = {k: [] for k in DATASETS}
    pairs: dict[str, tuple[float, float]] = {}  # split -> (ours, WEKA's) test MAE
    for name, folder in sets.items():
        tr = np.loadtxt(folder / f"{name}_train.csv", delimiter=",", skiprows=1)
        te = np.loadtxt(folder / f"{name}_test.csv", delimiter=",", skiprows=1)
        X, y, Xt, yt = tr[:, :-1], tr[:, -1], te[:, :-1], te[:, -1]

        def test_mae(**params: object) -> float:
            model = ModelTreeRegressor(**params).fit(X, y)
            return float(np.mean(np.abs(model.predict(Xt) - yt)))

        ours, ours_plain = test_mae(), test_mae(smoothing=False)
        ours_paper = test_mae(node_features="subtree")
        w = weka.get(name)
        w_mae = float(w["test_mae"]) if w else float("nan")
        w_plain = float(w.get("test_mae_unsmoothed", float("nan"))) if w else float("nan")
        kind = next(k for k in DATASETS if name == k or name.startswith(k + "_s"))
        per_kind[kind].append((ours, w_mae, ours_plain, w_plain))
        pairs[name] = (ours, w_mae)
        print(f"{name:<18} {ours:>9.4f} {w_mae:>9.4f} {ours_plain:>9.4f} {w_plain:>9.4f} "
              f"{ours_paper:>11.4f}")
        if name in DATASETS:
            metrics[f"learn_mae_{name}"] = ours
            metrics[f"learn_mae_{name}_weka"] = w_mae
            metrics[f"learn_mae_{name}_unsmoothed"] = ours_plain
            metrics[f"learn_mae_{name}_unsmoothed_weka"] = w_plain
            metrics[f"learn_mae_{name}_subtree"] = ours_paper
            notes[f"learn_mae_{name}"] = (f"goal <= learn_mae_{name}_weka; test MAE, default "
                                          "options (smoothed), committed split 3000/1000 rows")
            notes[f"learn_mae_{name}_unsmoothed"] = f"goal <= learn_mae_{name}_unsmoothed_weka (M5P -U)"
            notes[f"learn_mae_{name}_subtree"] = ("test MAE with node_features='subtree' (node "
                                                  "models as published)")
    for kind, rows in per_kind.items():
        arr = np.array(rows)
        n = len(rows)
        metrics[f"learn_mae_{kind}_mean{n}"] = float(np.mean(arr[:, 0]))
        metrics[f"learn_mae_{kind}_mean{n}_weka"] = float(np.nanmean(arr[:, 1]))
        metrics[f"learn_mae_{kind}_unsmoothed_mean{n}"] = float(np.mean(arr[:, 2]))
        metrics[f"learn_mae_{kind}_unsmoothed_mean{n}_weka"] = float(np.nanmean(arr[:, 3]))
        notes[f"learn_mae_{kind}_mean{n}"] = (f"goal <= learn_mae_{kind}_mean{n}_weka; mean test "
                                              f"MAE over {n} splits (committed + make_data --extra)")
    for name in DATASETS:
        tr = np.loadtxt(FIX / f"{name}_train.csv", delimiter=",", skiprows=1)
        t = fit_seconds(tr[:, :-1], tr[:, -1], reps)
        metrics[f"learn_fit_s_{name}"] = t
        metrics[f"learn_fit_s_{name}_weka"] = float(weka[name]["fit_s_warm_median"])
        notes[f"learn_fit_s_{name}_weka"] = f"s, median of 20 warm JVM builds ({source})"
        print(f"fit {name}: ours {t:.4f} s, WEKA {weka[name]['fit_s_warm_median']:.4f} s (warm)")
    print(f"{'babbled split':<26} {'ours MAE':>9} {'WEKA MAE':>9} {'ours -U':>9} {'WEKA -U':>9} "
          f"{'ours fit s':>10} {'WEKA fit s':>10}")
    for name in babbled:
        tr = np.loadtxt(data_dir / f"{name}_train.csv", delimiter=",", skiprows=1)
        te = np.loadtxt(data_dir / f"{name}_test.csv", delimiter=",", skiprows=1)
        model = ModelTreeRegressor().fit(tr[:, :-1], tr[:, -1])
        ours = float(np.mean(np.abs(model.predict(te[:, :-1]) - te[:, -1])))
        plain = ModelTreeRegressor(smoothing=False).fit(tr[:, :-1], tr[:, -1])
        ours_plain = float(np.mean(np.abs(plain.predict(te[:, :-1]) - te[:, -1])))
        t = fit_seconds(tr[:, :-1], tr[:, -1], reps)
        w = weka.get(name)
        w_mae = float(w["test_mae"]) if w else float("nan")
        w_t = float(w["fit_s_warm_median"]) if w else float("nan")
        w_plain = float(w["test_mae_unsmoothed"]) if w else float("nan")
        print(f"{name:<26} {ours:>9.4f} {w_mae:>9.4f} {ours_plain:>9.4f} {w_plain:>9.4f} "
              f"{t:>10.4f} {w_t:>10.4f}")
        world, action, seed = next(b for b in BABBLE_SETS if name == f"babble_{b[0]}_{b[1]}")
        pairs[name] = (ours, w_mae)
        metrics[f"learn_mae_{name}"] = ours
        metrics[f"learn_mae_{name}_weka"] = w_mae
        metrics[f"learn_mae_{name}_unsmoothed"] = ours_plain
        metrics[f"learn_mae_{name}_unsmoothed_weka"] = w_plain
        metrics[f"learn_fit_s_{name}"] = t
        metrics[f"learn_fit_s_{name}_weka"] = w_t
        notes[f"learn_mae_{name}_unsmoothed"] = (f"goal <= learn_mae_{name}_unsmoothed_weka "
                                                 "(smoothing=False vs M5P -U)")
        notes[f"learn_mae_{name}"] = (
            f"goal <= learn_mae_{name}_weka (M5P default options, {babble_source}); s, test MAE "
            f"of the duration, default options; {world} {action} babbled in the simulator (seed "
            f"{seed}), successful episodes only, {BABBLE_TRAIN}/{BABBLE_TEST} rows, C features")
        notes[f"learn_fit_s_{name}"] = f"s, median of {reps} fits ({BABBLE_TRAIN} rows)"
        notes[f"learn_fit_s_{name}_weka"] = f"s, median of 20 warm JVM builds ({babble_source})"
    # one figure for the accuracy goal over every split: ours / WEKA's test MAE
    ratios = {name: ours_mae / w_mae for name, (ours_mae, w_mae) in pairs.items()
              if np.isfinite(w_mae)}
    if ratios:
        r = np.array(list(ratios.values()))
        metrics["learn_mae_ratio_gmean"] = float(np.exp(np.mean(np.log(r))))
        metrics["learn_mae_ratio_max"] = float(r.max())
        metrics["learn_splits_no_worse_than_weka"] = int((r <= 1.0).sum())
        metrics["learn_splits_compared"] = int(r.size)
        worst = max(ratios, key=ratios.__getitem__)
        notes["learn_mae_ratio_gmean"] = ("geometric mean over the compared splits of ours / WEKA "
                                          "M5P test MAE, default options both; < 1 is better")
        notes["learn_mae_ratio_max"] = f"worst split: {worst}; goal <= 1"
        print(f"accuracy vs WEKA M5P (default options): ours no worse on "
              f"{metrics['learn_splits_no_worse_than_weka']}/{r.size} splits, MAE ratio geometric "
              f"mean {metrics['learn_mae_ratio_gmean']:.3f}, worst {r.max():.3f} ({worst})")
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

"""make bench: subgoal refinement on 100 random 10-D problems (build/bench/refine.json).

Problems: subgoal.refine.random_problem with a fixed seed: 3 direct5 actions, 10 free
parameters in [0, 1], random model trees of 16..32 leaves. Reference optimum: the exact mode
(branch and bound, certified) with a very large budget, cross-checked against a 200 000
evaluation black-box multi-start search and against every DE / CMA-ES run (a lower value than
the reference would be counted in refine_reference_violations).

Side by side on the same problems and the same cost function (sg_chain_cost through cffi):
libsubgoal's modes at their default budget, scipy's differential_evolution and pycma's CMA-ES
with (BIPOP) restarts, each until it reaches the success gap (0.1 % above the reference) or
its evaluation cap. "evals95" is the number of evaluations after which 95 % of the problems
have reached the gap (inf if fewer did within the cap).

Usage: bench_refine.py OUT.json [--quick]
"""

from __future__ import annotations

import json
import math
import sys
import time
from pathlib import Path
from typing import Any, Callable

import numpy as np
from tqdm import tqdm as _tqdm

from subgoal import _native
from subgoal.refine import Refiner, options, random_problem, relative_gap

SEED = 20261212
N_PROBLEMS = 100
SUCCESS_GAP = 1e-3
REPEATS = 7
CAP = 20000  # DE / CMA-ES evaluation cap per problem


def tqdm(it: Any, **kw: Any) -> Any:
    """Progress bars on a terminal only (make bench logs stay readable)."""
    return _tqdm(it, disable=not sys.stderr.isatty(), mininterval=0.5, **kw)


class Reached(Exception):
    pass


def median_us(r: Refiner, repeats: int = REPEATS) -> float:
    times = []
    for _ in range(repeats):
        t = time.perf_counter_ns()
        r.call()
        times.append(time.perf_counter_ns() - t)
    return float(np.median(times)) / 1e3


def run_mode(problems: list[Any], refs: np.ndarray, label: str, **kw: Any) -> dict[str, Any]:
    gaps, evals, us = [], [], []
    for ch, ref in zip(tqdm(problems, desc=label, leave=False), refs):
        r = Refiner(ch, **kw)
        us.append(median_us(r))
        res = r.run()
        gaps.append(relative_gap(res.total, ref))
        evals.append(res.evaluations)
    g = np.array(gaps)
    return {"success": float(np.mean(g <= SUCCESS_GAP)), "gap_p95": float(np.percentile(g, 95)),
            "gap_max": float(g.max()), "evals_median": float(np.median(evals)),
            "evals_max": int(max(evals)), "us_median": float(np.median(us)),
            "us_p95": float(np.percentile(us, 95))}


def success_curve(problems: list[Any], refs: np.ndarray, budgets: list[int], label: str,
                  **kw: Any) -> list[float]:
    out = []
    for b in tqdm(budgets, desc=label, leave=False):
        ok = 0
        for ch, ref in zip(problems, refs):
            res = Refiner(ch, budget=b, **kw).run()
            ok += relative_gap(res.total, ref) <= SUCCESS_GAP
        out.append(ok / len(problems))
    return out


def evals95(curve_budgets: list[int], curve: list[float]) -> float:
    for b, s in zip(curve_budgets, curve):
        if s >= 0.95:
            return float(b)
    return math.inf


def to_target(make_run: Callable[[Callable[[np.ndarray], float]], None],
              cost: Callable[[np.ndarray], float], target: float) -> tuple[int, float, float]:
    """Runs an optimiser until the cost reaches target: (evaluations, seconds, best)."""
    state = {"n": 0, "best": math.inf, "t_hit": math.nan}
    t0 = time.perf_counter()

    def f(x: np.ndarray) -> float:
        v = cost(np.clip(np.asarray(x, dtype=float), 0.0, 1.0))
        state["n"] += 1
        if v < state["best"]:
            state["best"] = v
        if v <= target:
            state["t_hit"] = time.perf_counter() - t0
            raise Reached
        return v

    try:
        make_run(f)
    except Reached:
        return int(state["n"]), float(state["t_hit"]), float(state["best"])
    return -1, math.nan, float(state["best"])


def run_de(ch: Any, ref: float, seed: int) -> tuple[int, float, float]:
    from scipy.optimize import differential_evolution
    bounds = ch.bounds()
    pop = 15

    def go(f: Callable[[np.ndarray], float]) -> None:
        differential_evolution(f, bounds, popsize=pop, maxiter=CAP // (pop * len(bounds)) - 1,
                               tol=0.0, atol=0.0, polish=False, seed=seed, init="latinhypercube")

    return to_target(go, lambda x: ch.cost(x)[0], ref * (1.0 + SUCCESS_GAP))


def run_cma(ch: Any, ref: float, seed: int) -> tuple[int, float, float]:
    import cma
    n = ch.n_free
    rng = np.random.default_rng(seed)

    def go(f: Callable[[np.ndarray], float]) -> None:
        cma.fmin(f, lambda: rng.uniform(0.0, 1.0, n), 0.3,
                 options={"bounds": [0.0, 1.0], "maxfevals": CAP, "verbose": -9,
                          "seed": seed + 1, "tolfun": 0.0, "tolx": 1e-12},
                 restarts=50, bipop=True)

    return to_target(go, lambda x: ch.cost(x)[0], ref * (1.0 + SUCCESS_GAP))


def baseline(problems: list[Any], refs: np.ndarray, name: str,
             fn: Callable[[Any, float, int], tuple[int, float, float]]) -> dict[str, Any]:
    evals, secs, bests = [], [], []
    for i, (ch, ref) in enumerate(zip(tqdm(problems, desc=name, leave=False), refs)):
        n, s, b = fn(ch, float(ref), i)
        evals.append(n)
        secs.append(s)
        bests.append(b)
    reached = np.array([e >= 0 for e in evals])
    ev = np.array([e if e >= 0 else math.inf for e in evals], dtype=float)
    budgets = sorted(set(int(e) for e in ev if math.isfinite(e)))
    curve_x = [250, 500, 1000, 2000, 4000, 8000, 16000, CAP]
    return {"success_cap": float(reached.mean()),
            "evals_median": float(np.median(ev)),
            "evals95": float(np.sort(ev)[int(math.ceil(0.95 * len(ev))) - 1]),
            "ms_median": float(np.nanmedian(np.where(reached, np.array(secs), np.nan)) * 1e3)
            if reached.any() else math.nan,
            "curve": [float(np.mean(ev <= b)) for b in curve_x], "curve_x": curve_x,
            "violations": int(sum(b < r * (1 - 1e-9) for b, r in zip(bests, refs))),
            "budgets_seen": len(budgets)}


def figure(path: Path, curves: dict[str, tuple[list[int], list[float]]]) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(7, 4.2))
    for name, (xs, ys) in curves.items():
        ax.plot(xs, [100 * y for y in ys], marker="o", label=name)
    ax.axhline(95, color="grey", ls="--", lw=0.8)
    ax.set_xscale("log")
    ax.set_xlabel("cost evaluations per problem (budget or cap)")
    ax.set_ylabel("problems within 0.1 % of the optimum [%]")
    ax.set_title("Subgoal refinement, 100 random 10-D problems (3 actions, 16-32 leaves)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def main(argv: list[str]) -> int:
    out = Path(argv[0])
    quick = "--quick" in argv
    n_problems = 20 if quick else N_PROBLEMS
    rng = np.random.default_rng(SEED)
    problems = [random_problem(rng) for _ in range(n_problems)]

    # --- the reference optimum ------------------------------------------------------------
    t = time.perf_counter()
    ref_res = [Refiner(ch, mode="exact", budget=5_000_000, max_depth=4096).run()
               for ch in tqdm(problems, desc="reference (exact)", leave=False)]
    t_ref = time.perf_counter() - t
    refs = np.array([r.total for r in ref_res])
    certified = sum(r.certified for r in ref_res)
    big = [Refiner(ch, budget=200_000, stall=0, black_box=True, seed=99).run().total
           for ch in tqdm(problems, desc="cross-check (200k black box)", leave=False)]
    violations = sum(b < r * (1 - 1e-9) for b, r in zip(big, refs))
    print(f"reference: {certified}/{n_problems} certified in {t_ref:.1f} s; black-box 200k "
          f"search below it on {violations} problems; 200k search within the gap on "
          f"{np.mean([relative_gap(b, r) <= SUCCESS_GAP for b, r in zip(big, refs)]):.0%}")

    # --- libsubgoal's modes at the default budget ------------------------------------------
    modes = {
        "default": run_mode(problems, refs, "DEFAULT", mode="default"),
        "exact": run_mode(problems, refs, "EXACT", mode="exact"),
        "blackbox": run_mode(problems, refs, "DEFAULT black box", mode="default", black_box=True),
        "ga": run_mode(problems, refs, "GA", mode="ga"),
        "ga20k": run_mode(problems, refs, "GA 20000", mode="ga", budget=20000),
    }
    cx_default = [8, 16, 32, 64, 128, 256, 512, 1024, 4000]
    cx_bb = [250, 500, 1000, 2000, 4000, 8000, 16000, 32000]
    cx_ga = [1000, 4000, 16000, 32000]
    curve_default = success_curve(problems, refs, cx_default, "curve DEFAULT", mode="default")
    curve_bb = success_curve(problems, refs, cx_bb, "curve black box", mode="default",
                             black_box=True, stall=0)
    curve_ga = success_curve(problems, refs, cx_ga, "curve GA", mode="ga")

    # --- scipy DE and pycma CMA-ES on the same cost function ----------------------------------
    de = baseline(problems, refs, "scipy DE", run_de)
    cm = baseline(problems, refs, "pycma CMA-ES (BIPOP restarts)", run_cma)

    L = _native.lib()
    ws = {m: int(L.sg_refine_workspace_size(10, options(mode=m))) for m in ("default", "ga", "exact")}
    d = modes["default"]
    metrics: dict[str, Any] = {
        "refine_us_10d": d["us_median"],
        "refine_us_10d_p95": d["us_p95"],
        "refine_gap_10d_p95": d["gap_p95"],
        "refine_success_10d": d["success"],
        "refine_workspace_bytes": ws["default"],
        "refine_workspace_bytes_ga": ws["ga"],
        "refine_evals_10d": d["evals_median"],
        "refine_evals95_10d": evals95(cx_default, curve_default),
        "refine_exact_us_10d": modes["exact"]["us_median"],
        "refine_exact_success_10d": modes["exact"]["success"],
        "refine_blackbox_us_10d": modes["blackbox"]["us_median"],
        "refine_blackbox_success_10d": modes["blackbox"]["success"],
        "refine_blackbox_gap_10d_p95": modes["blackbox"]["gap_p95"],
        "refine_blackbox_evals95_10d": evals95(cx_bb, curve_bb),
        "refine_ga_us_10d": modes["ga"]["us_median"],
        "refine_ga_success_10d": modes["ga"]["success"],
        "refine_ga_gap_10d_p95": modes["ga"]["gap_p95"],
        "refine_ga20k_success_10d": modes["ga20k"]["success"],
        "refine_ga20k_gap_10d_p95": modes["ga20k"]["gap_p95"],
        "refine_ga20k_us_10d": modes["ga20k"]["us_median"],
        "refine_de_success_10d": de["success_cap"],
        "refine_de_evals_median_10d": de["evals_median"],
        "refine_de_evals95_10d": de["evals95"],
        "refine_de_ms_to_gap_10d": de["ms_median"],
        "refine_cma_success_10d": cm["success_cap"],
        "refine_cma_evals_median_10d": cm["evals_median"],
        "refine_cma_evals95_10d": cm["evals95"],
        "refine_cma_ms_to_gap_10d": cm["ms_median"],
        "refine_reference_certified": certified / n_problems,
        "refine_reference_violations": int(violations + de["violations"] + cm["violations"]),
    }
    metrics = {k: (v if not (isinstance(v, float) and math.isinf(v)) else 1e30)
               for k, v in metrics.items()}
    metrics["_notes"] = {
        "refine_us_10d": "goal <= 1000; median us per refinement at the default budget 4000 "
                         "(DEFAULT mode: branch and bound on these direct-type problems; median "
                         "of 7 runs per problem, median over problems; includes ~1 us of cffi)",
        "refine_gap_10d_p95": "p95 relative gap to the reference optimum (DEFAULT mode)",
        "refine_success_10d": "goal >= 0.95; share within 0.1 % of the reference (DEFAULT)",
        "refine_workspace_bytes": "goal <= 32768; sg_refine_workspace_size(10, defaults)",
        "refine_evals_10d": "median evaluations used by DEFAULT (bound computations count)",
        "refine_evals95_10d": "smallest budget (of 8..4000) at which DEFAULT reaches 95 %",
        "refine_blackbox_success_10d": "DEFAULT with SG_REFINE_FLAG_BLACK_BOX (iterated local "
                                       "search, structure unused) at budget 4000",
        "refine_blackbox_evals95_10d": "budget at which the black-box search reaches 95 % "
                                       "(1e30: not within 32000)",
        "refine_ga_success_10d": "the paper's GA baseline at budget 4000",
        "refine_ga20k_success_10d": "the paper's GA baseline at budget 20000",
        "refine_de_evals95_10d": f"scipy differential_evolution: evaluations until 95 % of the "
                                 f"problems are within 0.1 % (1e30: not within {CAP})",
        "refine_cma_evals95_10d": f"pycma CMA-ES, BIPOP restarts: as for DE (cap {CAP})",
        "refine_de_ms_to_gap_10d": "median wall ms to reach the gap (Python-driven, where "
                                   "reached)",
        "refine_cma_ms_to_gap_10d": "median wall ms to reach the gap (Python-driven, where "
                                    "reached)",
        "refine_reference_certified": "share of reference optima with a branch-and-bound "
                                      "certificate",
        "refine_reference_violations": "runs (200k search, DE, CMA-ES) that beat the reference "
                                       "(must be 0)",
    }
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(metrics, indent=2) + "\n")
    detail = {"modes": modes, "curves": {"default": [cx_default, curve_default],
                                         "blackbox": [cx_bb, curve_bb], "ga": [cx_ga, curve_ga],
                                         "de": [de["curve_x"], de["curve"]],
                                         "cma": [cm["curve_x"], cm["curve"]]},
              "de": de, "cma": cm, "workspace": ws, "reference_seconds": t_ref}
    (out.parent / "refine_detail.json.txt").write_text(json.dumps(detail, indent=2) + "\n")
    figure(out.parent / "refine_success.png", {
        "libsubgoal DEFAULT (structure)": (cx_default, curve_default),
        "libsubgoal black box (ILS)": (cx_bb, curve_bb),
        "libsubgoal GA (paper)": (cx_ga, curve_ga),
        "scipy DE": (de["curve_x"], de["curve"]),
        "pycma CMA-ES + restarts": (cm["curve_x"], cm["curve"]),
    })
    for name, m in modes.items():
        print(f"{name:>9}: success {m['success']:.0%}, gap p95 {m['gap_p95']:.2e}, "
              f"evals median {m['evals_median']:.0f}, {m['us_median']:.0f} us median")
    for name, b in (("DE", de), ("CMA-ES", cm)):
        print(f"{name:>9}: reached the gap on {b['success_cap']:.0%} within {CAP}, evals median "
              f"{b['evals_median']:.0f}, evals95 {b['evals95']}, {b['ms_median']:.1f} ms median")
    print(f"wrote {out}, {out.parent / 'refine_success.png'}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

"""make bench: subgoal refinement on 100 random 10-D problems (build/bench/refine.json).

Problems: tests/python/refine_problems.py random_problem with a fixed seed: 3 direct5 actions, 10 free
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

from subgoal.core import _native
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "python"))
from random_trees import random_tree  # noqa: E402  (tests/python/random_trees.py)
from refine_problems import (affine_optimum, affine_problem, random_problem,  # noqa: E402
                             relative_gap)

from subgoal.core.refine import Refiner, commit, options  # noqa: E402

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


def soccer_problem(rng: np.random.Generator) -> Any:
    """A soccer-like chain of non-direct types (the paper's Figure 1): approachBall (goto_pose
    from a random start to the ball) then dribbleBall to a pose before the goal; free: the
    approach heading (full circle, periodic) and speed in [0, 0.3]; random trees of 16..32
    leaves over the 5 goto_pose features."""

    from subgoal.core.chain import ActionChain
    from subgoal.core.tables import ModelTable

    chain = ActionChain(max_actions=2, max_ids=16)
    start = rng.uniform([-4.0, -3.0, -math.pi], [4.0, 3.0, math.pi])
    ball = rng.uniform([-3.0, -2.0], [3.0, 2.0])
    for i, v in ((1, start[0]), (2, start[1]), (3, start[2]), (4, 0.0), (11, ball[0]),
                 (12, ball[1]), (21, 4.5), (22, 0.0), (23, 0.0), (24, 0.0)):
        chain.bind(i, float(v))
    chain.set_free(13, -math.pi, math.pi, angular=True)
    chain.set_free(14, 0.0, 0.3)
    for k, (name, ids) in enumerate((("goto_pose", [1, 2, 3, 4, 11, 12, 13, 14]),
                                     ("dribble_ball", [11, 12, 13, 14, 21, 22, 23, 24]))):
        tree = random_tree(rng, 5, int(rng.integers(16, 33)), (0.0, 3.2), name=name,
                           coef_scale=0.3, intercept=3.0)
        chain.add(name, ids, ModelTable(tree.to_bytes(), f"{name} {k}"), name)
    return chain


def soccer_bench(n: int) -> dict[str, Any]:
    rng = np.random.default_rng(SEED + 1)
    problems = [soccer_problem(rng) for _ in range(n)]
    refs = []
    grid = np.array([(a, v) for a in np.linspace(-math.pi, math.pi, 721)
                     for v in np.linspace(0.0, 0.3, 31)])
    for ch in tqdm(problems, desc="soccer reference (grid + 100k search)", leave=False):
        g = min(ch.cost(x)[0] for x in grid)
        b = Refiner(ch, budget=100_000, stall=0, seed=99).run().total
        refs.append(min(g, b))
    refs_a = np.array(refs)
    return {"default": run_mode(problems, refs_a, "soccer DEFAULT", mode="default"),
            "ga": run_mode(problems, refs_a, "soccer GA", mode="ga")}


def _bind_waypoints(chain: Any, q: np.ndarray, vmax: float) -> None:
    """Six way-points of a reach chain: joint angles bound (ids 10k+1, 10k+2), the joint
    velocities (10k+3, 10k+4) at rest at both ends and free in [-vmax, vmax] in between."""
    for k in range(6):
        chain.bind(10 * k + 1, float(q[k, 0]))
        chain.bind(10 * k + 2, float(q[k, 1]))
        for j in (3, 4):
            if k in (0, 5):
                chain.bind(10 * k + j, 0.0)
            else:
                chain.set_free(10 * k + j, -vmax, vmax)


def reach_problem(rng: np.random.Generator) -> Any:
    """Manipulation (the paper's letters): five reach actions of the 2-joint arm through six
    bound way-points; free: the joint velocities at the four inner way-points (in [-1, 1]) and
    two cruise speeds (in [0.5, 2]), 10 in all; random trees of 16..32 leaves over the 10 reach
    features. Structured (affine features), so DEFAULT uses the branch and bound."""
    from subgoal.core.chain import ActionChain

    from subgoal.core.tables import ModelTable

    chain = ActionChain(max_actions=5, max_ids=64)
    q = rng.uniform(-1.5, 1.5, (6, 2))
    _bind_waypoints(chain, q, 1.0)
    for k in range(5):
        for j in (0, 1):
            if (k, j) in ((1, 0), (3, 1)):
                chain.set_free(100 + 2 * k + j, 0.5, 2.0)
            else:
                chain.bind(100 + 2 * k + j, 1.0)
    chain.bind(200, 2.0)
    chain.bind(201, 3.0)
    for k in range(5):
        tree = random_tree(rng, 10, int(rng.integers(16, 33)), (-1.0, 2.0), name="reach",
                           intercept=3.0, coef_scale=0.5)
        ids = [10 * k + 1, 10 * k + 2, 10 * k + 3, 10 * k + 4, 100 + 2 * k, 101 + 2 * k,
               10 * (k + 1) + 1, 10 * (k + 1) + 2, 10 * (k + 1) + 3, 10 * (k + 1) + 4, 200, 201]
        chain.add("reach", ids, ModelTable(tree.to_bytes(), f"reach {k}"), f"r{k + 1}")
    return chain


def reach_bench(n: int) -> dict[str, Any]:
    rng = np.random.default_rng(SEED + 2)
    problems = [reach_problem(rng) for _ in range(n)]
    ref = [Refiner(ch, mode="exact", budget=5_000_000, max_depth=4096).run()
           for ch in tqdm(problems, desc="reach reference (exact)", leave=False)]
    refs = np.array([r.total for r in ref])
    out = {"default": run_mode(problems, refs, "reach DEFAULT", mode="default"),
           "blackbox": run_mode(problems, refs, "reach black box", mode="default",
                                black_box=True),
           "ga": run_mode(problems, refs, "reach GA", mode="ga"),
           "certified": float(np.mean([r.certified for r in ref]))}
    return out


def real_soccer_bench(n: int) -> dict[str, Any] | None:
    """The paper's soccer chain (approachBall, dribbleBall) with the learned models of
    models/soccer-*.sgmt over random episodes (start pose, ball, target pose)."""
    from subgoal.paths import models_dir
    from paper_chain import soccer_example_chain
    from subgoal.core.tables import ModelTable
    try:
        ga_m = ModelTable.load(models_dir() / "soccer-goto_pose.sgmt")
        db_m = ModelTable.load(models_dir() / "soccer-dribble_ball.sgmt")
    except (FileNotFoundError, OSError):
        return None
    rng = np.random.default_rng(SEED + 3)
    problems = []
    while len(problems) < n:
        start = rng.uniform([-3.0, -2.0, -math.pi], [3.0, 2.0, math.pi])
        ball = rng.uniform([-3.0, -2.0], [3.0, 2.0])
        goal = rng.uniform([-3.0, -2.0, -math.pi], [3.0, 2.0, math.pi])
        if min(np.hypot(*(ball - start[:2])), np.hypot(*(goal[:2] - ball))) < 1.2:
            continue
        problems.append(soccer_example_chain(ga_m, db_m, (*start, 0.0), tuple(ball), tuple(goal)))
    grid = np.array([(a, v) for a in np.linspace(-math.pi, math.pi, 721)
                     for v in np.linspace(0.0, 0.3, 31)])
    refs, gains = [], []
    for ch in tqdm(problems, desc="real soccer reference", leave=False):
        g = min(ch.cost(x)[0] for x in grid)
        b = Refiner(ch, budget=100_000, stall=0, seed=99).run().total
        refs.append(min(g, b))
        greedy = Refiner(ch, strategy="greedy").run().total
        refined = Refiner(ch).run().total
        gains.append(100.0 * (greedy - refined) / greedy)
    refs_a = np.array(refs)
    return {"default": run_mode(problems, refs_a, "real soccer DEFAULT", mode="default"),
            "ga": run_mode(problems, refs_a, "real soccer GA", mode="ga"),
            "gain_vs_greedy_pct": float(np.mean(gains))}


def real_arm_chain(rng: np.random.Generator, model: Any) -> Any:
    """A chain of 5 reach actions of the 2-joint arm with the learned model through 6 random
    way-points; free: the joint velocities at the 4 inner way-points (8, in [-1.4, 1.4],
    inside the model's training ranges). Structured: branch and bound."""
    from subgoal.core.chain import ActionChain
    chain = ActionChain(max_actions=5, max_ids=64)
    q = np.zeros((6, 2))
    q[0] = rng.uniform(-0.8, 0.8, 2)
    for k in range(1, 6):
        q[k] = np.clip(q[k - 1] + rng.uniform(-0.8, 0.8, 2), -1.2, 1.2)
    _bind_waypoints(chain, q, 1.4)
    chain.bind(100, 1.0)
    chain.bind(101, 1.0)
    chain.bind(200, 2.0)
    chain.bind(201, 2.0)
    for k in range(5):
        ids = [10 * k + 1, 10 * k + 2, 10 * k + 3, 10 * k + 4, 100, 101, 10 * (k + 1) + 1,
               10 * (k + 1) + 2, 10 * (k + 1) + 3, 10 * (k + 1) + 4, 200, 201]
        chain.add("reach", ids, model, f"reach{k + 1}")
    return chain


def arm_model() -> Any:
    """models/arm2-reach.sgmt, or None when it is missing."""
    from subgoal.paths import models_dir
    from subgoal.core.tables import ModelTable
    try:
        return ModelTable.load(models_dir() / "arm2-reach.sgmt")
    except (FileNotFoundError, OSError):
        return None


def real_arm_bench(n: int) -> dict[str, Any] | None:
    """real_arm_chain with the learned models/arm2-reach.sgmt (481 leaves), n chains."""
    model = arm_model()
    if model is None:
        return None
    rng = np.random.default_rng(SEED + 4)
    problems = [real_arm_chain(rng, model) for _ in range(n)]
    ref = [Refiner(ch, mode="exact", budget=20_000_000, max_depth=4096).run()
           for ch in tqdm(problems, desc="real arm reference (exact)", leave=False)]
    refs = np.array([r.total for r in ref])
    return {"default": run_mode(problems, refs, "real arm DEFAULT", mode="default"),
            "blackbox": run_mode(problems, refs, "real arm black box", mode="default",
                                 black_box=True),
            "ga": run_mode(problems, refs, "real arm GA", mode="ga"),
            "certified": float(np.mean([r.certified for r in ref])),
            "certified_default": float(np.mean([Refiner(ch).run().certified for ch in problems]))}


AFFINE_PROBLEMS = 200
AFFINE_GAP = 1e-9  # "finds the enumerated optimum": within rounding of the numpy reference


def affine_bench(n: int) -> dict[str, Any]:
    """refine_problems.affine_problem (10 free ids over ranges across 0, affine references with
    offset 0.5, angles among them) at the default options against the exact optimum by
    enumeration (affine_optimum, numpy's predictor)."""
    rng = np.random.default_rng(SEED + 12)
    gaps, evals, us, cert = [], [], [], []
    for _ in tqdm(range(n), desc="affine 10-D", leave=False):
        chain, trees, kinds = affine_problem(rng)
        ref = affine_optimum(trees, kinds)
        r = Refiner(chain)
        us.append(median_us(r))
        res = r.run()
        gaps.append(relative_gap(res.total, ref))
        evals.append(res.evaluations)
        cert.append(res.certified)
    g = np.array(gaps)
    return {"n": n, "success": float(np.mean(g <= AFFINE_GAP)), "certified": float(np.mean(cert)),
            "gap_max": float(g.max()), "evals_median": float(np.median(evals)),
            "evals_min": int(min(evals)), "us_median": float(np.median(us)),
            "us_p95": float(np.percentile(us, 95))}


def receding(make: Callable[[], Any], warm: bool,
             noise_seed: int) -> list[tuple[int, float, np.ndarray, bool, float]]:
    """The executive's loop on a chain of direct types (subgoal/executive.h), by hand: refine
    from step k with seed 1 + k, commit step k's values, bind them as measured (+ N(0, 0.02),
    clipped into the free range; direct types have no state roles, so this stands in for the
    measured state), and refine the rest warm-started with the remaining decision vector (the
    executive's warm start) or from the default values (cold, SG_REFINE_FLAG_COLD_START).
    Returns (evaluations, median us, x, certified, total) of every re-refinement after step 0.
    """
    chain = make()
    noise = np.random.default_rng(noise_seed)
    x: np.ndarray | None = None
    out = []
    for k in range(len(chain.actions)):
        if chain.n_free == 0:
            break
        r = Refiner(chain, first_action=k, seed=1 + k)
        r.set_arrays(x0=x if warm or k == 0 else None)
        us = median_us(r)
        res = r.run()
        if k > 0:
            out.append((res.evaluations, us, res.x.copy(), res.certified, res.total))
        before = {chain.free_info(i)[0]: (res.x[i], chain.free_info(i)[1:3])
                  for i in range(chain.n_free)}
        x = commit(chain, k, res.x)
        for i in set(before) - set(chain.free_ids):
            v, (lo, hi) = before[i]
            chain.bind(i, float(np.clip(v + noise.normal(0.0, 0.02), lo, hi)))
    return out


def warm_start_bench(n: int, n_arm: int) -> dict[str, Any]:
    """Warm vs cold re-refinement in the receding-horizon loop (receding) on n random_problem
    and n affine_problem chains (3 direct5 actions) and n_arm real_arm_chain chains (5 reach
    actions, the learned 481-leaf model), all branch and bound, the same noise both ways."""
    out: dict[str, Any] = {}
    model = arm_model()
    families: list[tuple[str, Callable[[np.random.Generator], Any], int, int]] = [
        ("random", lambda rng: random_problem(rng), SEED + 100, n),
        ("affine", lambda rng: affine_problem(rng)[0], SEED + 400, n)]
    if model is not None:
        families.append(("arm", lambda rng: real_arm_chain(rng, model), SEED + 700, n_arm))
    for label, gen, base, count in families:
        ev: dict[bool, list[int]] = {True: [], False: []}
        us: dict[bool, list[float]] = {True: [], False: []}
        differ = steps = 0
        cert = {True: 0, False: 0}
        # relative excess of warm's total over cold's at step 1, the one problem both ways see
        # (later ones differ once a committed value differs)
        worse: list[float] = []
        for i in tqdm(range(count), desc=f"warm vs cold {label}", leave=False):
            res = {w: receding(lambda: gen(np.random.default_rng(base + i)), w, i)
                   for w in (True, False)}
            for j, ((ew, uw, xw, cw, tw), (ec, uc, xc, cc, tc)) in enumerate(
                    zip(res[True], res[False])):
                cert[True] += cw
                cert[False] += cc
                if j == 0:
                    worse.append((tw - tc) / abs(tc))
                ev[True].append(ew)
                ev[False].append(ec)
                us[True].append(uw)
                us[False].append(uc)
                steps += 1
                differ += xw.shape != xc.shape or not np.array_equal(xw, xc)
        out[label] = {"evals_ratio": float(np.sum(ev[True]) / max(1, np.sum(ev[False]))),
                      "evals_median_warm": float(np.median(ev[True])),
                      "evals_median_cold": float(np.median(ev[False])),
                      "us_p50_warm": float(np.percentile(us[True], 50)),
                      "us_p99_warm": float(np.percentile(us[True], 99)),
                      "us_p50_cold": float(np.percentile(us[False], 50)),
                      "us_p99_cold": float(np.percentile(us[False], 99)),
                      "steps": steps, "steps_differ": differ,
                      "certified_warm": cert[True] / max(1, steps),
                      "certified_cold": cert[False] / max(1, steps),
                      "total_rel_warm_minus_cold_min": float(min(worse)),
                      "total_rel_warm_minus_cold_max": float(max(worse))}
    return out


LEAF_COUNTS = (8, 64, 512, 4096)


def per_eval_bench(n: int) -> dict[str, Any]:
    """The cost of one evaluation against the trees' size: random_problem with every tree of
    exactly L leaves, at the default budget; us per evaluation = the call's median time over
    its evaluations, for the branch and bound (an evaluation is a box bound over the trees'
    reachable leaves, or a point) and the black-box local search (a point evaluation). The
    worst case of a call is about budget x the largest cost per evaluation."""
    rng = np.random.default_rng(SEED + 13)
    out: dict[str, Any] = {}
    for leaves in tqdm(LEAF_COUNTS, desc="cost per evaluation", leave=False):
        problems = [random_problem(rng, n_leaves=(leaves, leaves)) for _ in range(n)]
        for label, kw in (("bnb", {}), ("ils", {"black_box": True})):
            per, evals, us, cert = [], [], [], []
            for ch in problems:
                r = Refiner(ch, **kw)
                t = median_us(r)
                res = r.run()
                per.append(t / max(1, res.evaluations))
                evals.append(res.evaluations)
                us.append(t)
                cert.append(res.certified)
            out[f"{label}_{leaves}"] = {
                "us_per_eval_median": float(np.median(per)), "us_per_eval_max": float(max(per)),
                "evals_median": float(np.median(evals)), "us_median": float(np.median(us)),
                "us_max": float(max(us)), "certified": float(np.mean(cert))}
    return out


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

    # --- the soccer-like chain of non-direct types (2 free parameters, black box) -------------
    soccer = soccer_bench(10 if quick else 50)
    reach = reach_bench(10 if quick else 50)
    real_soccer = real_soccer_bench(10 if quick else 50)
    real_arm = real_arm_bench(10 if quick else 50)
    affine = affine_bench(20 if quick else AFFINE_PROBLEMS)
    per_eval = per_eval_bench(3 if quick else 10)
    warm = warm_start_bench(10 if quick else 100, 5 if quick else 30)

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
        "refine_soccer_success": soccer["default"]["success"],
        "refine_soccer_gap_p95": soccer["default"]["gap_p95"],
        "refine_soccer_us": soccer["default"]["us_median"],
        "refine_soccer_evals": soccer["default"]["evals_median"],
        "refine_soccer_ga_success": soccer["ga"]["success"],
        "refine_reach_success": reach["default"]["success"],
        "refine_reach_us": reach["default"]["us_median"],
        "refine_reach_evals": reach["default"]["evals_median"],
        "refine_reach_blackbox_success": reach["blackbox"]["success"],
        "refine_reach_ga_success": reach["ga"]["success"],
        "refine_reach_reference_certified": reach["certified"],
        "refine_affine_success_10d": affine["success"],
        "refine_affine_certified_10d": affine["certified"],
        "refine_affine_evals_10d": affine["evals_median"],
        "refine_affine_us_10d": affine["us_median"],
        **{f"refine_us_per_eval_{k.split('_')[0]}_leaves_{k.split('_')[1]}":
           v["us_per_eval_median"] for k, v in per_eval.items()},
        **{f"refine_us_max_bnb_leaves_{n}": per_eval[f"bnb_{n}"]["us_max"] for n in LEAF_COUNTS},
        **{f"refine_receding_{k}_{label}": v[k] for label, v in warm.items()
           for k in ("evals_ratio", "us_p50_warm", "us_p99_warm", "us_p50_cold", "us_p99_cold")},
        **{f"refine_receding_steps_differ_{label}": v["steps_differ"] / max(1, v["steps"])
           for label, v in warm.items()},
        "refine_reference_certified": certified / n_problems,
        "refine_reference_violations": int(violations + de["violations"] + cm["violations"]),
    }
    if real_soccer:
        metrics.update({
            "refine_real_soccer_success": real_soccer["default"]["success"],
            "refine_real_soccer_us": real_soccer["default"]["us_median"],
            "refine_real_soccer_evals": real_soccer["default"]["evals_median"],
            "refine_real_soccer_ga_success": real_soccer["ga"]["success"],
            "refine_real_soccer_gain_vs_greedy_pct": real_soccer["gain_vs_greedy_pct"]})
    if real_arm:
        metrics.update({
            "refine_real_arm_success": real_arm["default"]["success"],
            "refine_real_arm_certified": real_arm["certified_default"],
            "refine_real_arm_us": real_arm["default"]["us_median"],
            "refine_real_arm_us_p95": real_arm["default"]["us_p95"],
            "refine_real_arm_evals": real_arm["default"]["evals_median"],
            "refine_real_arm_blackbox_success": real_arm["blackbox"]["success"],
            "refine_real_arm_ga_success": real_arm["ga"]["success"]})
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
        "refine_soccer_success": "soccer-like chains of goto_pose + dribble_ball (non-direct, "
                                 "2 free incl. a periodic angle, random trees): DEFAULT (iterated "
                                 "local search) within 0.1 % of a 721x31 grid + 100k search",
        "refine_soccer_us": "median us per soccer refinement (stops after 24 stalled rounds)",
        "refine_reach_success": "manipulation chains of 5 reach actions, 10 free (way-point "
                                "velocities, cruise speeds), random trees: DEFAULT (branch and "
                                "bound: reach features are affine in them) vs certified optimum",
        "refine_reach_us": "median us per reach-chain refinement",
        "refine_reach_blackbox_success": "the same with SG_REFINE_FLAG_BLACK_BOX",
        "refine_real_soccer_success": "the paper's soccer chain with the learned models "
                                      "(models/soccer-*.sgmt), 50 random episodes: DEFAULT within "
                                      "0.1 % of a 721x31 grid + 100k search",
        "refine_real_soccer_gain_vs_greedy_pct": "mean predicted gain of refined over greedy "
                                                 "(paper, measured: 6.6 %)",
        "refine_real_arm_success": "5 reach actions with the learned models/arm2-reach.sgmt "
                                   "(481 leaves), 8 free way-point velocities, 50 chains: "
                                   "DEFAULT vs certified optimum",
        "refine_real_arm_certified": "share certified at the default budget",
        "refine_reference_certified": "share of reference optima with a branch-and-bound "
                                      "certificate",
        "refine_affine_success_10d": f"goal 1.0; {affine['n']} generated 10-D problems, free "
                                     "ranges across 0 ([-pi, pi] as theta/2pi + 0.5, [-0.5, 0.5] "
                                     "as x + 0.5; tests/python/refine_problems.py affine_problem): "
                                     "share where the default refine is within 1e-9 of the exact "
                                     "optimum by enumeration",
        "refine_affine_certified_10d": "share of those certified by the branch and bound",
        "refine_us_per_eval_bnb_leaves_8": "us per evaluation of the default mode's branch and "
                                           "bound (a box bound or a point), 3 trees of exactly 8 "
                                           "leaves, 10 problems, median (also _64, _512, _4096); "
                                           "_ils_: the black-box local search (points)",
        "refine_us_max_bnb_leaves_8": "the slowest of those calls at the default budget, us",
        "refine_receding_evals_ratio_random": "the executive's warm start in its receding loop "
                                              "(bench_refine.py receding: 3 direct5 actions, "
                                              "commit, measured values = plan + N(0, 0.02)), "
                                              "100 chains: evaluations of the re-refinements "
                                              "warm over cold; _affine: affine_problem chains; "
                                              "_arm: 30 real_arm_chain (learned reach model)",
        "refine_receding_us_p50_warm_random": "us per re-refinement, warm (median of 7 calls "
                                              "per step; p50/p99 over steps; _cold: from the "
                                              "default values)",
        "refine_receding_steps_differ_random": "share of re-refinements whose x differs bit for "
                                               "bit between warm and cold",
        "refine_reference_violations": "runs (200k search, DE, CMA-ES) that beat the reference "
                                       "(must be 0)",
    }
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(metrics, indent=2) + "\n")
    detail = {"modes": modes, "soccer": soccer, "reach": reach, "real_soccer": real_soccer,
              "affine": affine, "per_eval": per_eval, "warm_start": warm,
              "real_arm": real_arm, "curves": {"default": [cx_default, curve_default],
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
    for name in ("default", "blackbox", "ga"):
        m = reach[name]
        print(f"reach {name:>8}: success {m['success']:.0%}, gap p95 {m['gap_p95']:.2e}, "
              f"evals median {m['evals_median']:.0f}, {m['us_median']:.0f} us median")
    for label, res in (("real soccer", real_soccer), ("real arm", real_arm)):
        for name in ("default", "blackbox", "ga"):
            if res and name in res:
                m = res[name]
                print(f"{label} {name:>8}: success {m['success']:.0%}, gap p95 "
                      f"{m['gap_p95']:.2e}, evals median {m['evals_median']:.0f}, "
                      f"{m['us_median']:.0f} us median")
    print(f"affine 10-D: {affine['success']:.1%} optimal, {affine['certified']:.1%} certified "
          f"({affine['n']}), evals median {affine['evals_median']:.0f} (min "
          f"{affine['evals_min']}), {affine['us_median']:.0f} us median")
    for label, v in warm.items():
        print(f"receding {label}: warm/cold evaluations {v['evals_ratio']:.3f} (median "
              f"{v['evals_median_warm']:.0f} vs {v['evals_median_cold']:.0f}), us p50 "
              f"{v['us_p50_warm']:.1f} vs {v['us_p50_cold']:.1f}, p99 {v['us_p99_warm']:.1f} vs "
              f"{v['us_p99_cold']:.1f}; x differs on {v['steps_differ']} of {v['steps']} steps; "
              f"certified {v['certified_warm']:.0%} vs {v['certified_cold']:.0%}; total warm - "
              f"cold at step 1 in [{v['total_rel_warm_minus_cold_min']:.2e}, "
              f"{v['total_rel_warm_minus_cold_max']:.2e}] relative")
    for k, v in per_eval.items():
        print(f"per evaluation {k:>9}: {v['us_per_eval_median']:.3f} us (max "
              f"{v['us_per_eval_max']:.3f}), evals median {v['evals_median']:.0f}, call median "
              f"{v['us_median']:.0f} us, max {v['us_max']:.0f} us, certified {v['certified']:.0%}")
    for name, m in soccer.items():
        print(f"soccer {name:>7}: success {m['success']:.0%}, gap p95 {m['gap_p95']:.2e}, "
              f"evals median {m['evals_median']:.0f}, {m['us_median']:.0f} us median")
    for name, b in (("DE", de), ("CMA-ES", cm)):
        print(f"{name:>9}: reached the gap on {b['success_cap']:.0%} within {CAP}, evals median "
              f"{b['evals_median']:.0f}, evals95 {b['evals95']}, {b['ms_median']:.1f} ms median")
    print(f"wrote {out}, {out.parent / 'refine_success.png'}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

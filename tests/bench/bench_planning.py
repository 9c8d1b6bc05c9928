"""`python tests/bench/bench_planning.py OUT.json`: how long planning takes.

- per scenario's built-in example: the whole plan_chain (anchoring, planner, causal links,
  instantiation), the planner request alone, and our own part (links + instantiation), as
  medians of repeated runs, side by side;
- plan_warm_ms: solve() on kitchen scenario 2 (the biggest shipped problem) once the planner
  worker runs, median and p90, beside plan_cold_ms, the first call with a fresh worker (starting
  it and importing pyperplan) and plan_oneshot_ms, a `python -m pyperplan` process per call;
- plan_s_kitchen_20_cups: the 20-cup kitchen (tests/python/test_planner_scaling.py's
  kitchen_with_cups, anchored), warm, search="auto" (gbf + hFF at that size);
- plan_growth_kitchen: seconds and plan length by number of cups for breadth-first search and
  for gbf + hFF side by side (bfs stopped at BFS_LIMIT_S)."""

from __future__ import annotations

import json
import statistics
import sys
import time
from pathlib import Path

from subgoal.planning import plan_chain
from subgoal.planning.anchoring import anchor
from subgoal.planning.causal_links import causal_links
from subgoal.planning.examples import example_belief
from subgoal.planning.instantiate import instantiate
from subgoal.planning.planner import (PlannerTimeout, domain_path, solve, stop_worker)

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "python"))
from test_planner_scaling import kitchen_with_cups  # noqa: E402  (tests/python)

RUNS = 7
WARM_RUNS = 41
COLD_RUNS = 5
ONESHOT_RUNS = 5
GROWTH_CUPS = (2, 6, 10, 14, 20)
BFS_LIMIT_S = 3.0   # bfs at 14 cups takes 5-9 s here: past this the growth is shown
SCENARIOS = (("soccer", 1, "soccer"), ("kitchen", 1, "kitchen1"), ("kitchen", 2, "kitchen2"))


def timed(f) -> float:  # type: ignore[no-untyped-def]
    t0 = time.perf_counter()
    f()
    return time.perf_counter() - t0


def p90(xs: list[float]) -> float:
    return statistics.quantiles(xs, n=10, method="inclusive")[8]


def scenarios(metrics: dict[str, object], notes: dict[str, str]) -> None:
    for world, sc, key in SCENARIOS:
        belief = example_belief(world, sc)
        plan_chain(world, belief)           # the worker is running: these are warm figures
        total, planner, ours = [], [], []
        for _ in range(RUNS):
            t0 = time.perf_counter()
            r = plan_chain(world, belief)
            total.append(time.perf_counter() - t0)
            planner.append(r.plan.seconds)
            t1 = time.perf_counter()
            links = causal_links(r.plan.steps, r.plan.problem.init, r.plan.problem.goal)
            instantiate(world, r.plan.steps, links, r.anchoring)
            ours.append(time.perf_counter() - t1)
        metrics[f"plan_chain_s_{key}"] = round(statistics.median(total), 4)
        metrics[f"planner_process_s_{key}"] = round(statistics.median(planner), 4)
        metrics[f"links_instantiate_ms_{key}"] = round(1e3 * statistics.median(ours), 3)
        notes[f"plan_chain_s_{key}"] = (f"s, median of {RUNS} (warm planner): anchor + planner + "
                                        f"links + chain, {len(r.plan.steps)} steps, "
                                        f"{r.chain.n_free} free ids")
        notes[f"planner_process_s_{key}"] = ("s, median wall time of the request to the planner "
                                             "worker process")
        notes[f"links_instantiate_ms_{key}"] = "ms, median: causal links + instantiation"


def warm_and_cold(metrics: dict[str, object], notes: dict[str, str]) -> None:
    dom = domain_path("kitchen")
    text = anchor(example_belief("kitchen", 2)).problem_text()
    cold = []
    for _ in range(COLD_RUNS):
        stop_worker()
        cold.append(timed(lambda: solve(dom, text)))
    warm = [timed(lambda: solve(dom, text)) for _ in range(WARM_RUNS)]
    oneshot = [timed(lambda: solve(dom, text, warm=False)) for _ in range(ONESHOT_RUNS)]
    metrics["plan_warm_ms"] = round(1e3 * statistics.median(warm), 2)
    metrics["plan_warm_ms_p90"] = round(1e3 * p90(warm), 2)
    metrics["plan_warm_ms_max"] = round(1e3 * max(warm), 2)
    metrics["plan_cold_ms"] = round(1e3 * statistics.median(cold), 1)
    metrics["plan_oneshot_ms"] = round(1e3 * statistics.median(oneshot), 1)
    notes["plan_warm_ms"] = (f"ms, median of {WARM_RUNS} solve() calls on kitchen scenario 2 "
                             f"(11 steps, bfs) after the first (goal <= 20): our reading, the "
                             f"request to the kept-alive worker, replay")
    notes["plan_warm_ms_p90"] = f"ms, p90 of the same {WARM_RUNS} warm calls"
    notes["plan_warm_ms_max"] = f"ms, slowest of the same {WARM_RUNS} warm calls"
    notes["plan_cold_ms"] = (f"ms, median of {COLD_RUNS} first calls, each with a fresh worker "
                             f"(start Python, import pyperplan, plan); spread "
                             f"{1e3 * min(cold):.0f}-{1e3 * max(cold):.0f}")
    notes["plan_oneshot_ms"] = (f"ms, median of {ONESHOT_RUNS} calls with warm=False (a "
                                f"`python -m pyperplan` process per call, the path before the "
                                f"worker); spread {1e3 * min(oneshot):.0f}-"
                                f"{1e3 * max(oneshot):.0f}")


def twenty_cups(metrics: dict[str, object], notes: dict[str, str]) -> None:
    dom = domain_path("kitchen")
    text = anchor(kitchen_with_cups(20)).problem_text()
    plan = solve(dom, text)                 # warm the worker on this very problem's domain
    runs = [timed(lambda: solve(dom, text)) for _ in range(RUNS)]
    metrics["plan_s_kitchen_20_cups"] = round(statistics.median(runs), 4)
    notes["plan_s_kitchen_20_cups"] = (f"s, median of {RUNS} warm solve() calls, 20 cups "
                                       f"(search auto -> {plan.search}, {len(plan.steps)} steps, "
                                       f"replayed); spread {min(runs):.3f}-{max(runs):.3f} s "
                                       f"(goal < 1 s)")


def growth(metrics: dict[str, object], notes: dict[str, str]) -> None:
    dom = domain_path("kitchen")
    rows: dict[str, dict[str, object]] = {}
    stopped: set[str] = set()
    for n in GROWTH_CUPS:
        text = anchor(kitchen_with_cups(n)).problem_text()
        row: dict[str, object] = {}
        for search in ("bfs", "gbf"):
            if search in stopped:        # it grows with the cups: stopped before, stops again
                row[f"{search}_s"], row[f"{search}_steps"] = None, None
                continue
            t0 = time.perf_counter()
            try:
                plan = solve(dom, text, search=search, time_limit=BFS_LIMIT_S)
            except PlannerTimeout:
                row[f"{search}_s"], row[f"{search}_steps"] = None, None
                stopped.add(search)
                continue
            row[f"{search}_s"] = round(time.perf_counter() - t0, 4)
            row[f"{search}_steps"] = len(plan.steps)
        rows[str(n)] = row
    metrics["plan_growth_kitchen"] = rows
    notes["plan_growth_kitchen"] = (f"cups -> s and plan steps of one warm solve() with "
                                    f"search=bfs and with gbf + hFF (None: stopped at "
                                    f"{BFS_LIMIT_S:g} s, or not run after it stopped at fewer "
                                    f"cups); auto uses bfs up to 6 cups")


def main(argv: list[str]) -> int:
    if len(argv) != 1:
        print("usage: python tests/bench/bench_planning.py OUT.json", file=sys.stderr)
        return 2
    metrics: dict[str, object] = {}
    notes: dict[str, str] = {}
    warm_and_cold(metrics, notes)
    scenarios(metrics, notes)
    twenty_cups(metrics, notes)
    growth(metrics, notes)
    metrics["_notes"] = notes
    Path(argv[0]).write_text(json.dumps(metrics, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

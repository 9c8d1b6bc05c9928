"""`python tests/bench/bench_planning.py OUT.json`: how long planning takes, per scenario.

For each scenario's built-in example: the whole plan_chain (anchoring, pyperplan process, causal
links, instantiation), the pyperplan process alone, and our own part (links + instantiation),
as medians of repeated runs, side by side."""

from __future__ import annotations

import json
import statistics
import sys
import time
from pathlib import Path

from subgoal.planning import plan_chain
from subgoal.planning.causal_links import causal_links
from subgoal.planning.examples import example_belief
from subgoal.planning.instantiate import instantiate

RUNS = 7
SCENARIOS = (("soccer", 1, "soccer"), ("kitchen", 1, "kitchen1"), ("kitchen", 2, "kitchen2"))


def main(argv: list[str]) -> int:
    if len(argv) != 1:
        print("usage: python tests/bench/bench_planning.py OUT.json", file=sys.stderr)
        return 2
    metrics: dict[str, object] = {}
    notes: dict[str, str] = {}
    for world, sc, key in SCENARIOS:
        belief = example_belief(world, sc)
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
        notes[f"plan_chain_s_{key}"] = (f"s, median of {RUNS}: anchor + pyperplan process + "
                                        f"links + chain, {len(r.plan.steps)} steps, "
                                        f"{r.chain.n_free} free ids")
        notes[f"planner_process_s_{key}"] = "s, median wall time of the pyperplan process"
        notes[f"links_instantiate_ms_{key}"] = "ms, median: causal links + instantiation"
    metrics["_notes"] = notes
    Path(argv[0]).write_text(json.dumps(metrics, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

"""`subgoal demo`: the main job on the built-in default scenario (what `make demo` runs).

Until learned models and the optimiser land, it runs what exists: it loads the soccer model
tables from models/ (or, when there are none yet, clearly labelled synthetic tables), builds the
paper's approachBall/dribbleBall chain and compares the default choice with a scan over the free
approach angle, evaluated by libsubgoal."""

from __future__ import annotations

import argparse
import math

import numpy as np

from subgoal.model_format import random_tree
from subgoal.paths import models_dir
from subgoal.scenarios_paper import soccer_example_chain
from subgoal.tables import ModelTable


def _tables() -> tuple[ModelTable, ModelTable, str]:
    a, d = models_dir() / "soccer-goto_pose.sgmt", models_dir() / "soccer-dribble_ball.sgmt"
    if a.exists() and d.exists():
        return ModelTable.load(a), ModelTable.load(d), "learned models from models/"
    rng = np.random.default_rng(2007)
    box = (0.0, 3.2)
    tables = [ModelTable(random_tree(rng, 5, 16, box, name=n, clamp=True, coef_scale=0.3,
                                     intercept=4.0).to_bytes()) for n in ("goto_pose", "dribble_ball")]
    return tables[0], tables[1], "SYNTHETIC random tables (no learned models in models/ yet)"


def _run(args: argparse.Namespace) -> int:
    approach, dribble, source = _tables()
    chain = soccer_example_chain(approach, dribble)
    print(f"subgoal demo: the paper's soccer chain, {source}\n")
    print(chain.listing())
    x0 = chain.default_x()
    t0, per0 = chain.cost(x0)
    angles = np.linspace(-math.pi, math.pi, 721)
    best_first, best_sum = None, None
    for phi in angles:
        x = np.array([phi, x0[1]])
        total, per = chain.cost(x)
        if best_first is None or per[0] < best_first[1][0]:
            best_first = (x, per, total)
        if best_sum is None or total < best_sum[2]:
            best_sum = (x, per, total)
    assert best_first is not None and best_sum is not None
    print("\nstrategy   approach angle   action 1   action 2    total")
    for name, (x, per, total) in (("default", (x0, per0, t0)), ("greedy", best_first),
                                  ("refined", best_sum)):
        print(f"{name:<9} {math.degrees(x[0]):10.1f} deg  {per[0]:8.3f} s {per[1]:8.3f} s "
              f"{total:8.3f} s")
    print("\n(angle scan at the default goal speed; the optimiser of the refinement issue replaces it)")
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("demo", help="run the main job on the built-in default scenario")
    p.set_defaults(run=_run)

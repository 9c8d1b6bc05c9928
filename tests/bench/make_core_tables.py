"""Writes the benchmark's model tables: 32 leaves over 6 features, and 24 leaves over the 5
goto_pose features (python make_core_tables.py OUT6 OUT5)."""

import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "python"))
from random_trees import random_tree  # noqa: E402  (tests/python/random_trees.py)

rng = np.random.default_rng(30)
random_tree(rng, 6, 32, (0.0, 1.0), clamp=True, name="bench6").write(sys.argv[1])
# no type name: bench_core attaches this table to goto_pose and dribble_ball alike, which
# sg_model_check_type accepts on the feature count alone
random_tree(rng, 5, 24, (0.0, 3.2), clamp=True, coef_scale=0.3, intercept=3.0,
            name="").write(sys.argv[2])

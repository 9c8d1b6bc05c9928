"""Writes the benchmark's model tables: 32 leaves over 6 features, and 24 leaves over the 5
goto_pose features (python make_core_tables.py OUT6 OUT5)."""

import sys

import numpy as np

from subgoal.core.model_format import random_tree

rng = np.random.default_rng(30)
random_tree(rng, 6, 32, (0.0, 1.0), clamp=True, name="bench6").write(sys.argv[1])
random_tree(rng, 5, 24, (0.0, 3.2), clamp=True, coef_scale=0.3, intercept=3.0,
            name="goto_pose").write(sys.argv[2])

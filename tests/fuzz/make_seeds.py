"""Writes a seed corpus of valid model tables for the fuzzer (python make_seeds.py DIR)."""

import sys
from pathlib import Path

import numpy as np

from subgoal.core.model_format import random_tree

out = Path(sys.argv[1])
out.mkdir(parents=True, exist_ok=True)
rng = np.random.default_rng(7)
for i, (nf, nl, clamp) in enumerate([(1, 1, False), (2, 3, True), (5, 8, False), (6, 32, True),
                                     (3, 16, True), (10, 4, False)]):
    (out / f"seed-{i}.sgmt").write_bytes(random_tree(rng, nf, nl, clamp=clamp, name="seed").to_bytes())

"""Writes a seed corpus of valid model tables for the fuzzer (python make_seeds.py DIR): format
version 2 tables (72-byte header ending in the resolution, some of them non-zero) and two
version-1 tables (64-byte header), which the runtime still reads."""

import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "python"))
from random_trees import random_tree  # noqa: E402  (tests/python/random_trees.py)

out = Path(sys.argv[1])
out.mkdir(parents=True, exist_ok=True)
rng = np.random.default_rng(7)
for i, (nf, nl, clamp, res) in enumerate([(1, 1, False, 0.0), (2, 3, True, 0.05),
                                          (5, 8, False, 0.25), (6, 32, True, 0.1),
                                          (3, 16, True, 0.0), (10, 4, False, 1.5)]):
    tree = random_tree(rng, nf, nl, clamp=clamp, name="seed", resolution=res)
    (out / f"seed-{i}.sgmt").write_bytes(tree.to_bytes())
for i, (nf, nl, clamp) in enumerate([(2, 3, True), (4, 6, False)]):
    tree = random_tree(rng, nf, nl, clamp=clamp, name="seed-v1")
    (out / f"seed-v1-{i}.sgmt").write_bytes(tree.to_bytes(version=1))

"""Brings model tables to SGMT version 2 with their sidecar's validation MAE as the resolution,
without relearning (issue 15):

    .venv/bin/python tests/stamp_model_resolution.py [--check] [DIR]     (DIR: models/)

For every DIR/<key>.sgmt with a sidecar DIR/<key>.json (the learner's, with `val_mae`): the
table is read (version 1 or 2), its resolution set to table_resolution(val_mae) exactly as
`subgoal learn` writes it (subgoal/learn/action_models.py), and written as version 2; the
sidecar's `table_bytes` is updated to the new size (its only field that depends on the format),
so that a deterministic relearn (`make model-<key>`) gives the same bytes for both. The tree
itself is untouched: nodes, thresholds, coefficients and clamp ranges are copied bit for bit
(checked). --check only reports which files would change (exit 1 if any)."""

from __future__ import annotations

import json
import re
import sys
from pathlib import Path

import numpy as np

from subgoal.core.model_format import ModelTree
from subgoal.core.tables import ModelTable
from subgoal.learn.action_models import table_resolution
from subgoal.paths import models_dir


def stamped(table: bytes, sidecar: dict) -> bytes:
    tree = ModelTree.from_bytes(table)
    tree.resolution = table_resolution(sidecar["val_mae"])
    data = tree.to_bytes()
    again = ModelTree.from_bytes(data)  # the tree is copied bit for bit
    assert again.nodes == tree.nodes and np.array_equal(again.coefficients, tree.coefficients)
    assert (again.clamp is None) == (tree.clamp is None)
    assert again.clamp is None or np.array_equal(again.clamp, tree.clamp)
    ModelTable(data)  # the C loader accepts it
    return data


def main(argv: list[str]) -> int:
    check = "--check" in argv
    args = [a for a in argv if a != "--check"]
    directory = Path(args[0]) if args else models_dir()
    changed = 0
    for path in sorted(directory.glob("*.sgmt")):
        side_path = path.with_suffix(".json")
        if not side_path.exists():
            print(f"{path}: no sidecar {side_path.name}, left as it is")
            continue
        text = side_path.read_text()
        side = json.loads(text)
        old = path.read_bytes()
        data = stamped(old, side)
        new_text = re.sub(r'("table_bytes": )\d+', rf"\g<1>{len(data)}", text, count=1)
        if data == old and new_text == text:
            print(f"{path}: up to date (resolution {side['val_mae']} s)")
            continue
        changed += 1
        print(f"{path}: {len(old)} -> {len(data)} bytes, resolution {side['val_mae']} s"
              + (" (would change)" if check else ""))
        if not check:
            path.write_bytes(data)
            side_path.write_text(new_text)
    return 1 if check and changed else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

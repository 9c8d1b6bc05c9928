"""Core commands: inspect and export model tables, list the action catalogue, cost a chain."""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from subgoal.core.catalogue import builtin_types
from subgoal.core.chain import ActionChain
from subgoal.core.model_format import to_c_source
from subgoal.core.tables import ModelTable


def _inspect(args: argparse.Namespace) -> int:
    for path in args.models:
        t = ModelTable.load(path)
        print(f"{path}: action {t.name or '-'}; {t.n_features} features, {t.n_leaves} leaves, "
              f"{t.n_nodes} nodes, depth {t.depth}, clamp {'yes' if t.has_clamp else 'no'}, "
              f"resolution {t.resolution:.6g} s, {len(t.data)} bytes")
    return 0


def _export_c(args: argparse.Namespace) -> int:
    table = ModelTable.load(args.model)  # validate before exporting
    symbol = args.symbol or Path(args.model).stem.replace("-", "_").replace(".", "_")
    out = Path(args.out)
    tmp = out.with_name(out.name + ".tmp")
    tmp.write_text(to_c_source(table.data, symbol, f"From {Path(args.model).name}."))
    tmp.replace(out)
    print(f"wrote {out}: const unsigned char {symbol}[{len(table.data)}]")
    return 0


def _actions(args: argparse.Namespace) -> int:
    for t in builtin_types().values():
        print(f"{t.name}")
        for p in t.params:
            print(f"    param   {p.describe()}")
        print(f"    features {', '.join(t.feature_names)}")
    return 0


def _cost(args: argparse.Namespace) -> int:
    chain = ActionChain.from_json(args.chain)
    x = np.array([float(v) for v in args.x.split(",")]) if args.x else chain.default_x()
    total, per = chain.cost(x)
    print(chain.listing(x))
    for i, (a, c) in enumerate(zip(chain.actions, per), 1):
        print(f"action {i} {a.label:<14} {c:8.3f} s")
    print(f"total {total:.3f} s")
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("inspect", help="validate model tables (.sgmt) and print their header")
    p.add_argument("models", nargs="+", help=".sgmt files")
    p.set_defaults(run=_inspect)

    p = sub.add_parser("export-c", help="write a model table as a C source file for firmware")
    p.add_argument("model", help=".sgmt file")
    p.add_argument("--out", required=True, help="C file to write")
    p.add_argument("--symbol", help="array name (default: from the file name)")
    p.set_defaults(run=_export_c)

    p = sub.add_parser("actions", help="list the built-in action types, parameters and features")
    p.set_defaults(run=_actions)

    p = sub.add_parser("cost", help="predicted cost of a chain file (JSON) for given free values")
    p.add_argument("chain", help="chain file (docs/chain-format.md)")
    p.add_argument("--x", help="comma-separated free values in ascending id order (default: defaults)")
    p.set_defaults(run=_cost)

"""Core commands: inspect and export model tables, list the action catalogue, cost a chain."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import TYPE_CHECKING

from subgoal.paths import check_output_file
from subgoal.errors import UsageError

if TYPE_CHECKING:
    import numpy as np

    from subgoal.core.chain import ActionChain


def _inspect(args: argparse.Namespace) -> int:
    from subgoal.core.tables import ModelTable

    for path in args.models:
        t = ModelTable.load(path)
        print(f"{path}: action {t.name or '-'}; {t.n_features} features, {t.n_leaves} leaves, "
              f"{t.n_nodes} nodes, depth {t.depth}, clamp {'yes' if t.has_clamp else 'no'}, "
              f"resolution {t.resolution:.6g} s, {len(t.data)} bytes")
    return 0


def _export_c(args: argparse.Namespace) -> int:
    from subgoal.core.model_format import to_c_source
    from subgoal.core.tables import ModelTable
    from subgoal.learn.csvio import atomic_write_text

    check_output_file(args.out, "--out")
    table = ModelTable.load(args.model)  # validate before exporting
    symbol = args.symbol or Path(args.model).stem.replace("-", "_").replace(".", "_")
    atomic_write_text(args.out, to_c_source(table.data, symbol, f"From {Path(args.model).name}."))
    print(f"wrote {args.out}: const unsigned char {symbol}[{len(table.data)}]")
    return 0


def _actions(args: argparse.Namespace) -> int:
    from subgoal.core.catalogue import action_type, builtin_types, load_user_types

    types = list(builtin_types().values())
    for so in args.types or []:
        types += [action_type(name) for name in load_user_types(so)]
    for t in types:
        print(f"{t.name}")
        for p in t.params:
            print(f"    param   {p.describe()}")
        print(f"    features {', '.join(t.feature_names)}")
    return 0


def free_names(chain: ActionChain) -> list[str]:
    """Each free id as `id (label.param)`, in the chain's free order: the first action
    parameter that refers to it names it."""
    names: dict[int, str] = {}
    for a in chain.actions:
        for pname, (i, _, _) in zip(a.type.param_names, a.refs):
            names.setdefault(i, f"{a.label}.{pname}")
    return [f"{i} ({names.get(i, '?')})" for i in chain.free_ids]


def parse_free_values(text: str, chain: ActionChain, option: str = "--x") -> np.ndarray:
    """Comma-separated free values in the chain's free order, each inside its free range (the
    chain's own, sg_chain_free_info); errors name the expected count, ids and ranges."""
    import numpy as np

    ids = free_names(chain)
    expect = f"{len(ids)} value(s), for the free ids {', '.join(ids)}" if ids else \
        "no values (the chain has no free parameters)"
    cells = [c.strip() for c in text.split(",")] if text.strip() else []
    if len(cells) != len(ids):
        raise UsageError(f"{option} {text!r}: {len(cells)} value(s), expected {expect}")
    x = np.empty(len(cells))
    for k, cell in enumerate(cells):
        try:
            x[k] = float(cell)
        except ValueError:
            raise UsageError(f"{option}: value {k + 1} {cell!r} (id {ids[k]}) is not a "
                             f"number") from None
        _, lo, hi, _ = chain.free_info(k)
        if not (lo <= x[k] <= hi):  # also rejects NaN
            raise UsageError(f"{option}: value {k + 1} ({cell}) of id {ids[k]} is outside "
                             f"its free range [{lo:.6g}, {hi:.6g}]")
    return x


def _cost(args: argparse.Namespace) -> int:
    from subgoal.core.chain import ActionChain

    chain = ActionChain.from_json(args.chain)
    # libsubgoal checks every free range against the catalogue's domains (bound values are
    # givens, not checked: docs/chain-format.md)
    chain.validate()
    x = parse_free_values(args.x, chain) if args.x is not None else chain.default_x()
    total, per = chain.cost(x)
    print(chain.listing(x))
    for i, (a, c) in enumerate(zip(chain.actions, per), 1):
        print(f"action {i} {a.label:<14} {c:8.3f} s")
    print(f"total {total:.3f} s")
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("inspect", help="validate model tables (.sgmt) and print their header",
                       description="Load each table with libsubgoal's loader (every check of "
                                   "docs/model-format.md) and print its header.")
    p.add_argument("models", nargs="+", help=".sgmt files")
    p.set_defaults(run=_inspect)

    p = sub.add_parser("export-c", help="write a model table as a C source file for firmware",
                       description="Write a validated table as a const unsigned char array, to "
                                   "compile into firmware (docs/model-format.md).")
    p.add_argument("model", help=".sgmt file")
    p.add_argument("--out", required=True, help="C file to write")
    p.add_argument("--symbol", help="array name (default: from the file name)")
    p.set_defaults(run=_export_c)

    p = sub.add_parser("actions", help="list the built-in action types, parameters and features",
                       description="The action catalogue of libsubgoal: each type's parameters "
                                   "(role, unit, default, domain) and model features; with "
                                   "--types also a user's own types (docs/actions.md, \"Your own "
                                   "action types\").")
    p.add_argument("--types", action="append", metavar="SO",
                   help="also list the types of this shared object (it exports sg_user_types); "
                        "may be given more than once")
    p.set_defaults(run=_actions)

    p = sub.add_parser("cost", help="predicted cost of a chain file (JSON) for given free values",
                       description="Print a chain file's listing and the predicted duration of "
                                   "each action for the given free values (default: the "
                                   "chain's defaults). Every value must lie in its free range; "
                                   "libsubgoal checks every parameter against its domain in the "
                                   "action catalogue (`subgoal actions`).")
    p.add_argument("chain", help="chain file (docs/chain-format.md)")
    p.add_argument("--x", metavar="V1,V2,...",
                   help="comma-separated free values in the chain's free order (ascending id; "
                        "a wrong count lists the ids; a list starting with '-' needs --x=...)")
    p.set_defaults(run=_cost)

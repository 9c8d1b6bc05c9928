"""Learning commands for users' own data: fit a model tree to a CSV file, predict with a table,
and import a model that WEKA's M5P learned."""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from subgoal.learn import ModelTreeRegressor
from subgoal.learn.csvio import (DataError, read_csv, read_sidecar, write_model,
                                 write_predictions)
from subgoal.learn.weka import parse_m5p
from subgoal.core.model_format import NAME_BYTES
from subgoal.core.tables import ModelTable


def _check_name(name: str) -> str:
    if len(name.encode("ascii", "replace")) > NAME_BYTES or not name.isascii():
        raise DataError(f"--name {name!r}: at most {NAME_BYTES} ASCII characters")
    return name


def _check_resolution(value: float) -> float:
    if not (np.isfinite(value) and value >= 0.0):
        raise DataError(f"--resolution must be a finite number of seconds >= 0, got {value}")
    return float(value)


def _fit_tree(args: argparse.Namespace) -> int:
    name = _check_name(args.name)
    resolution = _check_resolution(args.resolution)
    if args.min_leaf < 1:
        raise DataError(f"--min-leaf must be at least 1, got {args.min_leaf}")
    table = read_csv(args.train)
    target = table.column(args.target)
    features = [n for k, n in enumerate(table.names) if k != target]
    if not features:
        raise DataError(f"{args.train}: no feature columns besides the target {args.target!r}")
    X = np.delete(table.data, target, axis=1)
    y = table.data[:, target]
    need = 2 * args.min_leaf
    if len(y) < need:
        raise DataError(f"{args.train}: {len(y)} data rows; a split needs at least {need} "
                        f"(2 x --min-leaf {args.min_leaf})")
    if np.ptp(y) == 0.0:
        raise DataError(f"{args.train}: column {args.target!r}: the target is constant "
                        f"({y[0]:g} in all {len(y)} rows); there is nothing to learn")
    if not (args.smoothing_constant >= 0 and np.isfinite(args.smoothing_constant)):
        raise DataError(f"--smoothing-constant must be a number >= 0, got "
                        f"{args.smoothing_constant}")
    if not (args.prune_multiplier >= 0 and np.isfinite(args.prune_multiplier)):
        raise DataError(f"--prune-multiplier must be a number >= 0, got {args.prune_multiplier}")
    model = ModelTreeRegressor(min_samples_leaf=args.min_leaf, smoothing=not args.no_smoothing,
                               smoothing_constant=args.smoothing_constant,
                               prune_multiplier=args.prune_multiplier)
    model.fit(X, y, feature_names=features)
    data = model.to_table(name=name, clamp=args.clamp, resolution=resolution)
    table_c = ModelTable(data, args.out)  # validate with the C loader before writing
    test_line = ""
    if args.test:  # read and check before anything is written
        test = read_csv(args.test)
        missing = [c for c in features + [args.target] if c not in test.names]
        if missing:
            raise DataError(f"{args.test}: missing column(s) {', '.join(map(repr, missing))}")
        Xt = test.data[:, [test.names.index(c) for c in features]]
        yt = test.data[:, test.names.index(args.target)]
        test_mae = float(np.mean(np.abs(table_c.predict(Xt) - yt))) if len(yt) else float("nan")
        test_line = f"test MAE {test_mae:.6g} on {len(yt)} rows of {args.test}"
    meta = {"features": features, "target": args.target, "train": str(args.train),
            "rows": int(len(y)), "min_leaf": args.min_leaf, "smoothing": not args.no_smoothing,
            "smoothing_constant": args.smoothing_constant,
            "prune_multiplier": args.prune_multiplier,
            "clamp": bool(args.clamp), "resolution": resolution, "learner": "subgoal M5'"}
    write_model(args.out, data, meta)
    train_mae = float(np.mean(np.abs(model.predict(X) - y)))
    print(f"wrote {args.out}: {len(features)} features ({', '.join(features)}), "
          f"{model.n_leaves_} leaves, depth {model.depth_}; training MAE {train_mae:.6g} "
          f"on {len(y)} rows")
    if test_line:
        print(test_line)
    if args.plot:
        from subgoal.learn.plots import fit_figure

        fit_figure(args.plot, y, table_c.predict(X), yt if args.test else None,
                   table_c.predict(Xt) if args.test else None,
                   title=f"{Path(args.out).name}: {args.target} from {', '.join(features)}")
        print(f"wrote {args.plot}")
    if args.text:
        print(model.to_text())
    return 0


def _input_matrix(args: argparse.Namespace, n_features: int) -> np.ndarray:
    table = read_csv(args.input)
    meta = read_sidecar(args.model)
    if meta is None:
        if len(table.names) != n_features:
            raise DataError(f"{args.input}: {len(table.names)} columns, but {args.model} has "
                            f"{n_features} features and no sidecar {args.model}.json naming "
                            f"them (columns are then used in file order)")
        return table.data
    features = [str(f) for f in meta["features"]]  # type: ignore[union-attr]
    if len(features) != n_features:
        raise DataError(f"{args.model}.json names {len(features)} features, the table has "
                        f"{n_features}")
    target = meta.get("target")
    extra = [n for n in table.names if n not in features and n != target]
    if extra:
        raise DataError(f"{args.input}: unknown column(s) {', '.join(map(repr, extra))}; the "
                        f"model's features are {', '.join(features)}")
    missing = [f for f in features if f not in table.names]
    if missing:
        raise DataError(f"{args.input}: missing feature column(s) "
                        f"{', '.join(map(repr, missing))}")
    return table.data[:, [table.names.index(f) for f in features]]


def _predict(args: argparse.Namespace) -> int:
    model = ModelTable.load(args.model)
    X = _input_matrix(args, model.n_features)
    pred = model.predict(X) if len(X) else np.empty(0)
    write_predictions(args.out, pred)
    print(f"wrote {args.out}: {len(pred)} predictions")
    return 0


def _import_weka(args: argparse.Namespace) -> int:
    name = _check_name(args.name)
    resolution = _check_resolution(args.resolution)
    path = Path(args.m5p_output)
    try:
        text = path.read_text(errors="replace")
    except FileNotFoundError:
        raise DataError(f"{path}: no such file") from None
    attributes = None
    if args.features:
        attributes = [a.strip() for a in args.features.split(",")]
    elif args.data:
        attributes = read_csv(args.data).names
    weka = parse_m5p(text, str(path), attributes)
    weka.tree.name = name
    weka.tree.resolution = resolution
    data = weka.tree.to_bytes()
    ModelTable(data, args.out)  # validate with the C loader before writing
    meta = {"features": weka.feature_names, "target": weka.target, "weka_output": str(path),
            "smoothed": weka.smoothed, "pruned": weka.pruned, "resolution": resolution,
            "learner": "WEKA M5P (imported)"}
    write_model(args.out, data, meta)
    print(f"wrote {args.out}: {len(weka.feature_names)} features "
          f"({', '.join(weka.feature_names)}), {weka.tree.n_leaves} leaves; target "
          f"{weka.target!r}")
    return 0


RESOLUTION_HELP = ("the model's resolution in seconds (>= 0), stored in the table: the smallest "
                   "difference of predicted durations it can be trusted to resolve, e.g. its MAE "
                   "on held-out data (subgoal learn writes its validation MAE); refinement "
                   "accepts a change only when it gains more than a fraction of it. Default 0 "
                   "(not known): the table then adds nothing to refinement's acceptance "
                   "threshold")


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "fit-tree", help="learn an M5' model tree from a CSV file and write it as a table",
        description="Learn an M5' model tree (Quinlan 1992, Wang & Witten 1997) from a numeric "
                    "CSV file with a header line. Every column except --target is a feature, in "
                    "file order. Writes MODEL.sgmt and MODEL.sgmt.json (the column names).")
    p.add_argument("--train", required=True, help="training data (CSV with a header line)")
    p.add_argument("--target", required=True, help="name of the column to predict")
    p.add_argument("--out", required=True, help=".sgmt file to write")
    p.add_argument("--min-leaf", type=int, default=4,
                   help="minimum rows per leaf (default 4, as WEKA M5P)")
    p.add_argument("--no-smoothing", action="store_true",
                   help="do not smooth leaf models with their ancestors' models")
    defaults = ModelTreeRegressor().get_params()  # one source for the learner's defaults
    p.add_argument("--smoothing-constant", type=float, default=defaults["smoothing_constant"],
                   metavar="K", help="k of M5's smoothing p' = (n p + k q) / (n + k); larger "
                   "smooths more (default %(default)g; M5 and WEKA use 15)")
    p.add_argument("--prune-multiplier", type=float, default=defaults["prune_multiplier"],
                   metavar="M", help="m of the pruning estimate (n + m v) / (n - v) x mean "
                   "|error|; larger prunes more (default %(default)g; Quinlan 1, WEKA 2)")
    p.add_argument("--clamp", action="store_true",
                   help="store the training box: features are clamped to it before prediction")
    p.add_argument("--name", default="", help="action type the model is for (stored in the table)")
    p.add_argument("--resolution", type=float, default=0.0, metavar="S", help=RESOLUTION_HELP)
    p.add_argument("--test", help="CSV file with the same columns: report the table's MAE on it")
    p.add_argument("--text", action="store_true", help="print the tree and its leaf models")
    p.add_argument("--plot", help="PNG to write: predicted vs actual and residuals (train, test)")
    p.set_defaults(run=_fit_tree)

    p = sub.add_parser(
        "predict", help="predict every row of a CSV file with a model table",
        description="Predict with a table through the C runtime. Columns are matched by name "
                    "when MODEL.sgmt.json exists (a column named as the training target is "
                    "ignored), otherwise used in file order. Writes one column 'pred'.")
    p.add_argument("--model", required=True, help=".sgmt file")
    p.add_argument("--input", required=True, help="CSV file with a header line")
    p.add_argument("--out", required=True, help="CSV file to write")
    p.set_defaults(run=_predict)

    p = sub.add_parser(
        "import-weka", help="convert WEKA M5P text output into a model table",
        description="Read the model that WEKA's M5P printed (tree with '|   ' indentation, "
                    "'LMk' leaves, 'LM num: k' equations) and write it as a table. The feature "
                    "order comes from --data (the training file's header), --features, or the "
                    "output's '=== Run information ===' attribute list.")
    p.add_argument("m5p_output", help="text file with WEKA's M5P output")
    p.add_argument("--out", required=True, help=".sgmt file to write")
    p.add_argument("--data", help="CSV file whose header lists the attributes in order")
    p.add_argument("--features", help="comma-separated attribute names in order")
    p.add_argument("--name", default="", help="action type the model is for (stored in the table)")
    p.add_argument("--resolution", type=float, default=0.0, metavar="S", help=RESOLUTION_HELP)
    p.set_defaults(run=_import_weka)


"""Learning commands for users' own data: fit a model tree to a CSV file, predict with a table,
and import a model that WEKA's M5P learned."""

from __future__ import annotations

import argparse
import fnmatch
from pathlib import Path
from typing import TYPE_CHECKING

from subgoal.commands._lazy import LazyDefault, resolve
from subgoal.paths import check_output_file
from subgoal.errors import UsageError

if TYPE_CHECKING:
    import numpy as np

    from subgoal.learn.csvio import Table, TextTable

#: babble files (subgoal.sim.babble) mark a failed episode in this column with any value but
#: the simulator's success value (subgoal.sim.world.Result.failure)
FAILURE_COLUMN, SUCCESS_VALUE = "failure", "none"


def _check_name(name: str) -> str:
    from subgoal.core.model_format import NAME_BYTES

    if len(name.encode("ascii", "replace")) > NAME_BYTES or not name.isascii():
        raise UsageError(f"--name {name!r}: at most {NAME_BYTES} ASCII characters")
    return name


def _check_resolution(value: float) -> float:
    import math

    if not (math.isfinite(value) and value >= 0.0):
        raise UsageError(f"--resolution must be a finite number of seconds >= 0, got {value}")
    return float(value)


def _learner_default(name: str) -> LazyDefault:
    """One source for the learner's defaults: ModelTreeRegressor's own parameters."""
    def compute() -> object:
        from subgoal.learn import ModelTreeRegressor

        return ModelTreeRegressor().get_params()[name]
    return LazyDefault(compute)


def pick_features(table: TextTable, target: str, patterns: str | None) -> tuple[list[str], list[str]]:
    """The feature columns (in file order) and the columns left out for being text.

    With --features: each comma-separated entry is a column name or a shell pattern (f_*),
    which must match at least one column; the target is never a feature. Without: every column
    but the target and the text columns (no cell a number: TextTable.is_text)."""
    table.column(target)
    if patterns is None:
        text = [n for n in table.names if n != target and table.is_text(n)]
        return [n for n in table.names if n != target and n not in text], text
    chosen: set[str] = set()
    for entry in (e.strip() for e in patterns.split(",")):
        if not entry:
            raise UsageError(f"--features {patterns!r}: an empty entry")
        hits = [n for n in table.names if fnmatch.fnmatchcase(n, entry)]
        if not hits:
            raise UsageError(f"--features: {entry!r} matches no column of {table.path} "
                             f"(columns: {', '.join(table.names)})")
        chosen.update(hits)
    if target in chosen:
        raise UsageError(f"--features: the target {target!r} cannot be a feature")
    return [n for n in table.names if n in chosen], []


def drop_failed(table: TextTable, keep_failed: bool) -> tuple[TextTable, int]:
    """Without --keep-failed, the rows whose `failure` column is not `none` (failed babble
    episodes: their duration is the time until the failure); the count of dropped rows."""
    if keep_failed or FAILURE_COLUMN not in table.names:
        return table, 0
    k = table.column(FAILURE_COLUMN)
    keep = [row[k] == SUCCESS_VALUE for row in table.cells]
    return table.where(keep), keep.count(False)


def _read_for_fit(path: str, target: str, features: list[str] | None, patterns: str | None,
                  keep_failed: bool) -> tuple[Table, list[str], list[str], int]:
    """Rows (failed ones dropped) with the feature columns then the target as numbers; the
    features, the text columns left out, and the number of dropped rows."""
    from subgoal.learn.csvio import read_text_table

    text = read_text_table(path)
    if features is None:
        features, ignored = pick_features(text, target, patterns)
    else:  # a test file: the training features by name
        missing = [c for c in features + [target] if c not in text.names]
        if missing:
            raise UsageError(f"{path}: missing column(s) {', '.join(map(repr, missing))}")
        ignored = []
    text.column(target)
    text, dropped = drop_failed(text, keep_failed)
    return text.numbers(features + [target]), features, ignored, dropped


def _fit_tree(args: argparse.Namespace) -> int:
    import numpy as np

    from subgoal.core.tables import ModelTable
    from subgoal.learn import ModelTreeRegressor
    from subgoal.learn.csvio import DataError, sidecar_path, write_model

    name = _check_name(args.name)
    resolution = _check_resolution(args.resolution)
    if args.min_leaf < 1:
        raise UsageError(f"--min-leaf must be at least 1, got {args.min_leaf}")
    smoothing_constant = float(resolve(args.smoothing_constant))
    prune_multiplier = float(resolve(args.prune_multiplier))
    if not (smoothing_constant >= 0 and np.isfinite(smoothing_constant)):
        raise UsageError(f"--smoothing-constant must be a number >= 0, got {smoothing_constant}")
    if not (prune_multiplier >= 0 and np.isfinite(prune_multiplier)):
        raise UsageError(f"--prune-multiplier must be a number >= 0, got {prune_multiplier}")
    check_output_file(args.out, "--out")
    sidecar = sidecar_path(args.out)
    check_output_file(args.plot, "--plot")
    data, features, ignored, dropped = _read_for_fit(args.train, args.target, None,
                                                     args.features, args.keep_failed)
    if ignored:
        print(f"note: {args.train}: column(s) {', '.join(ignored)} are not numbers and not "
              f"features: ignored (--features picks the columns)")
    if dropped:
        print(f"note: {args.train}: dropped {dropped} failed episode(s) ({FAILURE_COLUMN!r} is "
              f"not {SUCCESS_VALUE!r}; --keep-failed keeps them)")
    if not features:
        raise DataError(f"{args.train}: no feature columns besides the target {args.target!r}")
    X, y = data.data[:, :-1], data.data[:, -1]
    need = 2 * args.min_leaf
    if len(y) < need:
        raise DataError(f"{args.train}: {len(y)} data rows; a split needs at least {need} "
                        f"(2 x --min-leaf {args.min_leaf})")
    if np.ptp(y) == 0.0:
        raise DataError(f"{args.train}: column {args.target!r}: the target is constant "
                        f"({y[0]:g} in all {len(y)} rows); there is nothing to learn")
    test = None
    if args.test:  # read and check before the work and before anything is written
        test = _read_for_fit(args.test, args.target, features, None, args.keep_failed)[0]
    model = ModelTreeRegressor(min_samples_leaf=args.min_leaf, smoothing=not args.no_smoothing,
                               smoothing_constant=smoothing_constant,
                               prune_multiplier=prune_multiplier)
    model.fit(X, y, feature_names=features)
    table_bytes = model.to_table(name=name, clamp=args.clamp, resolution=resolution)
    table_c = ModelTable(table_bytes, args.out)  # validate with the C loader before writing
    test_line = ""
    if test is not None:
        Xt, yt = test.data[:, :-1], test.data[:, -1]
        test_mae = float(np.mean(np.abs(table_c.predict(Xt) - yt))) if len(yt) else float("nan")
        test_line = f"test MAE {test_mae:.6g} on {len(yt)} rows of {args.test}"
    from subgoal.learn.csvio import FEATURES_KEY
    from subgoal.learn.provenance import (LEARNER_VERSION, TABLE_DIGEST_KEY, VERSION_KEY,
                                          fit_digest, learner_params, sha256_hex)

    meta = {FEATURES_KEY: features, "target": args.target, "train": str(args.train),
            "rows": int(len(y)), "dropped_failed": dropped,
            "clamp": bool(args.clamp), "resolution": resolution, "learner": "subgoal M5'",
            # how to rebuild it: every learner parameter (as ModelTreeRegressor.save), the
            # learner's version, the digests of the fit's input and of the table
            # (subgoal.learn.provenance)
            VERSION_KEY: LEARNER_VERSION, "params": learner_params(model),
            "fit_sha256": fit_digest(X, y), TABLE_DIGEST_KEY: sha256_hex(table_bytes)}
    write_model(args.out, table_bytes, meta)
    train_mae = float(np.mean(np.abs(model.predict(X) - y)))
    print(f"wrote {args.out} and {sidecar}: {len(features)} features ({', '.join(features)}), "
          f"{model.n_leaves_} leaves, depth {model.depth_}; training MAE {train_mae:.6g} "
          f"on {len(y)} rows")
    if test_line:
        print(test_line)
    if args.plot:
        from subgoal.learn.plots import fit_figure

        fit_figure(args.plot, y, table_c.predict(X), yt if test is not None else None,
                   table_c.predict(Xt) if test is not None else None,
                   title=f"{Path(args.out).name}: {args.target} from {', '.join(features)}")
        print(f"wrote {args.plot}")
    if args.text:
        print(model.to_text())
    return 0


def _input_matrix(args: argparse.Namespace, n_features: int) -> np.ndarray:
    """The model's feature columns of --input: by name when the model has a sidecar (other
    columns are ignored with a note), else all columns in file order."""
    from subgoal.learn.csvio import FEATURES_KEY, DataError, read_sidecar, read_text_table, \
        sidecar_path

    table = read_text_table(args.input)
    meta = read_sidecar(args.model)
    if meta is None:
        if len(table.names) != n_features:
            raise DataError(f"{args.input}: {len(table.names)} columns, but {args.model} has "
                            f"{n_features} features and no sidecar {sidecar_path(args.model)} "
                            f"naming them (columns are then used in file order)")
        return table.numbers().data
    features = [str(f) for f in meta[FEATURES_KEY]]  # type: ignore[union-attr]
    if len(features) != n_features:
        raise DataError(f"{sidecar_path(args.model)} names {len(features)} features, the table "
                        f"has {n_features}")
    missing = [f for f in features if f not in table.names]
    if missing:
        raise DataError(f"{args.input}: missing feature column(s) "
                        f"{', '.join(map(repr, missing))}; the model's features are "
                        f"{', '.join(features)}")
    target = meta.get("target")
    extra = [n for n in table.names if n not in features and n != target]
    if extra:
        print(f"note: {args.input}: column(s) {', '.join(extra)} are not features of "
              f"{args.model}: ignored")
    return table.numbers(features).data


def _predict(args: argparse.Namespace) -> int:
    import numpy as np

    from subgoal.core.tables import ModelTable
    from subgoal.learn.csvio import write_predictions

    check_output_file(args.out, "--out")
    model = ModelTable.load(args.model)
    X = _input_matrix(args, model.n_features)
    pred = model.predict(X) if len(X) else np.empty(0)
    write_predictions(args.out, pred)
    print(f"wrote {args.out}: {len(pred)} predictions")
    return 0


def _import_weka(args: argparse.Namespace) -> int:
    from subgoal.core.tables import ModelTable
    from subgoal.learn.csvio import FEATURES_KEY, read_text_table, write_model
    from subgoal.learn.weka import parse_m5p

    name = _check_name(args.name)
    resolution = _check_resolution(args.resolution)
    check_output_file(args.out, "--out")
    path = Path(args.m5p_output)
    text = path.read_text(errors="replace")
    attributes = None
    if args.features:
        attributes = [a.strip() for a in args.features.split(",")]
    elif args.data:
        attributes = read_text_table(args.data).names
    weka = parse_m5p(text, str(path), attributes)
    weka.tree.name = name
    weka.tree.resolution = resolution
    data = weka.tree.to_bytes()
    ModelTable(data, args.out)  # validate with the C loader before writing
    meta = {FEATURES_KEY: weka.feature_names, "target": weka.target, "weka_output": str(path),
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
        description="Learn an M5' model tree (Quinlan 1992, Wang & Witten 1997) from a CSV "
                    "file with a header line, such as a `subgoal babble` file. The features are "
                    "--features, or else every column but --target whose cells are numbers "
                    "(text columns, with no number in them, are ignored with a note). Rows "
                    f"whose '{FAILURE_COLUMN}' column is not '{SUCCESS_VALUE}' (failed babble "
                    "episodes) are dropped and counted, unless --keep-failed. Writes MODEL.sgmt "
                    "and its sidecar MODEL.json (the feature and target names, options), the "
                    "convention of models/.",
        epilog="example: subgoal babble --world soccer --action goto_pose --episodes 300 --out "
               "g.csv; subgoal fit-tree --train g.csv --features 'f_*' --target duration "
               "--out g.sgmt")
    p.add_argument("--train", required=True, help="training data (CSV with a header line)")
    p.add_argument("--target", required=True, help="name of the column to predict")
    p.add_argument("--features", metavar="A,B,...",
                   help="feature columns: comma-separated names or shell patterns ('f_*': "
                        "babble's C features), in file order (default: every numeric column "
                        "but the target)")
    p.add_argument("--keep-failed", action="store_true",
                   help=f"keep the rows whose '{FAILURE_COLUMN}' column is not "
                        f"'{SUCCESS_VALUE}'")
    p.add_argument("--out", required=True, help=".sgmt file to write (and MODEL.json beside it)")
    p.add_argument("--min-leaf", type=int, default=4,
                   help="minimum rows per leaf (default 4, as WEKA M5P)")
    p.add_argument("--no-smoothing", action="store_true",
                   help="do not smooth leaf models with their ancestors' models")
    p.add_argument("--smoothing-constant", type=float,
                   default=_learner_default("smoothing_constant"),
                   metavar="K", help="k of M5's smoothing p' = (n p + k q) / (n + k); larger "
                   "smooths more (default %(default)s; M5 and WEKA use 15)")
    p.add_argument("--prune-multiplier", type=float, default=_learner_default("prune_multiplier"),
                   metavar="M", help="m of the pruning estimate (n + m v) / (n - v) x mean "
                   "|error|; larger prunes more (default %(default)s; Quinlan 1, WEKA 2)")
    p.add_argument("--clamp", action="store_true",
                   help="store the training box: features are clamped to it before prediction")
    p.add_argument("--name", default="", help="action type the model is for (stored in the table)")
    p.add_argument("--resolution", type=float, default=0.0, metavar="S", help=RESOLUTION_HELP)
    p.add_argument("--test", help="CSV file with the feature and target columns (by name): "
                   "report the table's MAE on it (failed rows dropped as for --train)")
    p.add_argument("--text", action="store_true", help="print the tree and its leaf models")
    p.add_argument("--plot", help="PNG to write: predicted vs actual and residuals (train, test)")
    p.set_defaults(run=_fit_tree)

    p = sub.add_parser(
        "predict", help="predict every row of a CSV file with a model table",
        description="Predict with a table through the C runtime. Columns are matched by name "
                    "when the sidecar MODEL.json exists (other columns, such as the training "
                    "target, are ignored with a note), otherwise used in file order. Writes one "
                    "column 'pred'.")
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


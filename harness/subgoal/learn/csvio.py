"""Numeric CSV files for the learner's command-line tools: strict reading with errors that name
the file, line and column, atomic writing, and the sidecar that remembers a model's columns.

A data file has one header line of unique column names and one row per line with a cell for
every column. The columns read as numbers must hold finite numbers in every cell (no empty
cells, no NaN); other columns (text, such as babble's `failure`) can be read as text. Lines are
counted from 1 (the header). A model MODEL.sgmt has its sidecar MODEL.json."""

from __future__ import annotations

import csv
import json
import math
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np


class DataError(ValueError):
    """Bad input data; the message names the file and, where it applies, line and column."""


def _column_index(path: str, names: list[str], name: str) -> int:
    """The index of column `name` of a CSV file's header, or a DataError listing the columns."""
    try:
        return names.index(name)
    except ValueError:
        raise DataError(f"{path}: unknown column {name!r} (columns: {', '.join(names)})") from None


@dataclass
class Table:
    path: str
    names: list[str]
    data: np.ndarray  # (rows, columns)

    def column(self, name: str) -> int:
        return _column_index(self.path, self.names, name)


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


@dataclass
class TextTable:
    """A CSV file's header and cells as text, before any column is read as numbers."""
    path: str
    names: list[str]
    cells: list[list[str]]  # stripped, one list per data row
    lines: list[int]        # the file line of each row

    def column(self, name: str) -> int:
        return _column_index(self.path, self.names, name)

    def is_text(self, name: str) -> bool:
        """No cell of the column is a number (a text column such as babble's `failure`); a
        column of numbers with a stray word in it is not text: reading it names the cell."""
        k = self.column(name)
        return bool(self.cells) and not any(_is_number(r[k]) for r in self.cells)

    def where(self, keep: list[bool]) -> "TextTable":
        return TextTable(self.path, self.names, [r for r, k in zip(self.cells, keep) if k],
                         [n for n, k in zip(self.lines, keep) if k])

    def numbers(self, columns: list[str] | None = None) -> Table:
        """The named columns (default: all) as numbers; a cell that is not a finite number is
        an error naming its line and column."""
        columns = list(self.names) if columns is None else columns
        index = [self.column(c) for c in columns]
        data = np.empty((len(self.cells), len(index)), dtype=np.float64)
        for r, (row, line) in enumerate(zip(self.cells, self.lines)):
            for j, k in enumerate(index):
                text = row[k]
                name = self.names[k]
                if not text:
                    raise DataError(f"{self.path}:{line}: column {k + 1} {name!r}: empty cell")
                try:
                    value = float(text)
                except ValueError:
                    raise DataError(f"{self.path}:{line}: column {k + 1} {name!r}: {text!r} is "
                                    f"not a number") from None
                if not math.isfinite(value):
                    raise DataError(f"{self.path}:{line}: column {k + 1} {name!r}: {text!r} is "
                                    f"not a finite number")
                data[r, j] = value
        return Table(self.path, columns, data)


def read_text_table(path: str | Path) -> TextTable:
    """The header (unique, non-numeric names) and the rows of a CSV file, each row with as many
    cells as the header; blank lines are skipped. OSErrors (no such file, a directory, no
    permission) propagate with the path."""
    path = str(path)
    try:
        f = open(path, newline="")
    except FileNotFoundError:
        raise DataError(f"{path}: no such file") from None
    with f:
        reader = csv.reader(f)
        try:
            header = next(reader)
        except StopIteration:
            raise DataError(f"{path}: empty file (expected a header line of column names)") from None
        except csv.Error as exc:
            raise DataError(f"{path}:1: {exc}") from None
        except UnicodeDecodeError as exc:
            raise DataError(f"{path}: not a text file ({exc.reason})") from None
        names = [h.strip() for h in header]
        for col, name in enumerate(names, 1):
            if not name:
                raise DataError(f"{path}:1: column {col} has an empty name")
            if _is_number(name):
                raise DataError(f"{path}:1: the first line must name the columns; column {col} "
                                f"is the number {name!r}")
        seen: dict[str, int] = {}
        for col, name in enumerate(names, 1):
            if name in seen:
                raise DataError(f"{path}:1: column name {name!r} appears twice (columns "
                                f"{seen[name]} and {col})")
            seen[name] = col
        rows: list[list[str]] = []
        lines: list[int] = []
        try:
            for cells in reader:
                line = reader.line_num
                if not cells or all(not c.strip() for c in cells):
                    if len(names) == 1 and cells:
                        raise DataError(f"{path}:{line}: column {names[0]!r}: empty cell")
                    continue  # blank line
                if len(cells) != len(names):
                    raise DataError(f"{path}:{line}: {len(cells)} cells, expected {len(names)} "
                                    f"({', '.join(names)})")
                rows.append([c.strip() for c in cells])
                lines.append(line)
        except csv.Error as exc:
            raise DataError(f"{path}:{reader.line_num}: {exc}") from None
        except UnicodeDecodeError as exc:
            raise DataError(f"{path}: not a text file ({exc.reason})") from None
    return TextTable(path, names, rows, lines)


def read_csv(path: str | Path) -> Table:
    """A CSV file of numbers only (every column)."""
    return read_text_table(path).numbers()


def atomic_write_bytes(path: str | Path, data: bytes) -> None:
    path = Path(path)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:
        tmp.write_bytes(data)
        tmp.replace(path)
    finally:
        if tmp.exists():
            tmp.unlink()


def atomic_write_text(path: str | Path, text: str) -> None:
    atomic_write_bytes(path, text.encode())


def write_predictions(path: str | Path, pred: np.ndarray) -> None:
    atomic_write_text(path, "pred\n" + "".join(f"{v:.17g}\n" for v in pred))


#: a model's sidecar key for its feature names, in the table's order (`subgoal learn`'s
#: sidecars in models/ and fit-tree's use the same one)
FEATURES_KEY = "feature_names"


def sidecar_path(model_path: str | Path) -> Path:
    """MODEL.sgmt -> MODEL.json: the feature and target names of a table (the .sgmt format
    itself stores no column names); the convention of the models in models/."""
    p = Path(model_path)
    if p.suffix == ".json":
        raise DataError(f"{p}: a model table's name must not end in .json (its sidecar is "
                        f"{p.stem}.json)")
    return p.with_suffix(".json")


def write_model(model_path: str | Path, table_bytes: bytes, meta: dict[str, object]) -> None:
    """Write a table and its sidecar, each atomically (sidecar first)."""
    atomic_write_text(sidecar_path(model_path), json.dumps(meta, indent=2) + "\n")
    atomic_write_bytes(model_path, table_bytes)


def read_sidecar(model_path: str | Path) -> dict[str, object] | None:
    """The sidecar of a table, or None when there is none (a sidecar of the old name
    MODEL.sgmt.json is an error saying to rename it)."""
    p = sidecar_path(model_path)
    if not p.exists():
        old = Path(model_path).with_name(Path(model_path).name + ".json")
        if old.exists():
            raise DataError(f"{old}: sidecars are now named {p.name} (as in models/); rename it")
        return None
    try:
        meta = json.loads(p.read_text())
    except json.JSONDecodeError as exc:
        raise DataError(f"{p}:{exc.lineno}: not valid JSON: {exc.msg}") from None
    if not isinstance(meta, dict) or not isinstance(meta.get(FEATURES_KEY), list):
        raise DataError(f"{p}: expected an object with a {FEATURES_KEY!r} list")
    return meta

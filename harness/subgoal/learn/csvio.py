"""Numeric CSV files for the learner's command-line tools: strict reading with errors that name
the file, line and column, atomic writing, and the sidecar that remembers a model's columns.

A data file has one header line of unique column names and one row of numbers per line; every
cell must be a finite number (no empty cells, no NaN). Lines are counted from 1 (the header)."""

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


@dataclass
class Table:
    path: str
    names: list[str]
    data: np.ndarray  # (rows, columns)

    def column(self, name: str) -> int:
        try:
            return self.names.index(name)
        except ValueError:
            raise DataError(f"{self.path}: unknown column {name!r} (columns: "
                            f"{', '.join(self.names)})") from None


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def read_csv(path: str | Path) -> Table:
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
        rows: list[list[float]] = []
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
                row = []
                for col, (name, cell) in enumerate(zip(names, cells), 1):
                    text = cell.strip()
                    if not text:
                        raise DataError(f"{path}:{line}: column {col} {name!r}: empty cell")
                    try:
                        value = float(text)
                    except ValueError:
                        raise DataError(f"{path}:{line}: column {col} {name!r}: {text!r} is not "
                                        f"a number") from None
                    if not math.isfinite(value):
                        raise DataError(f"{path}:{line}: column {col} {name!r}: {text!r} is not "
                                        f"a finite number")
                    row.append(value)
                rows.append(row)
        except csv.Error as exc:
            raise DataError(f"{path}:{reader.line_num}: {exc}") from None
    data = np.array(rows, dtype=np.float64).reshape(len(rows), len(names))
    return Table(path, names, data)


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


def sidecar_path(model_path: str | Path) -> Path:
    """MODEL.sgmt -> MODEL.sgmt.json: the feature and target names of a table (the .sgmt format
    itself stores no column names)."""
    p = Path(model_path)
    return p.with_name(p.name + ".json")


def write_model(model_path: str | Path, table_bytes: bytes, meta: dict[str, object]) -> None:
    """Write a table and its sidecar, each atomically (sidecar first)."""
    atomic_write_text(sidecar_path(model_path), json.dumps(meta, indent=2) + "\n")
    atomic_write_bytes(model_path, table_bytes)


def read_sidecar(model_path: str | Path) -> dict[str, object] | None:
    p = sidecar_path(model_path)
    if not p.exists():
        return None
    try:
        meta = json.loads(p.read_text())
    except json.JSONDecodeError as exc:
        raise DataError(f"{p}:{exc.lineno}: not valid JSON: {exc.msg}") from None
    if not isinstance(meta, dict) or not isinstance(meta.get("features"), list):
        raise DataError(f"{p}: expected an object with a 'features' list")
    return meta

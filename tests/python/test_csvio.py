"""The learner's CSV files (subgoal.learn.csvio) beyond the CLI tests: blank lines, spaces, an
empty table, line numbers after a quoted line break, errors naming line and column, atomic
writes that leave no temporary, the predictions' digits and the model sidecar."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from subgoal.learn.csvio import (DataError, atomic_write_bytes, read_csv, read_sidecar,
                                 sidecar_path, write_model, write_predictions)


def table(tmp_path: Path, text: str):
    p = tmp_path / "t.csv"
    p.write_text(text)
    return read_csv(p)


def test_reading(tmp_path: Path) -> None:
    t = table(tmp_path, "a,b\n1,2\n\n3,4e1\n")          # a blank line is skipped
    assert t.names == ["a", "b"] and t.data.tolist() == [[1.0, 2.0], [3.0, 40.0]]
    assert t.data.dtype == np.float64 and t.column("b") == 1 and t.path.endswith("t.csv")
    t = table(tmp_path, " a , b \n -1 , 2.5 \n")         # spaces around names and numbers
    assert t.names == ["a", "b"] and t.data.tolist() == [[-1.0, 2.5]]
    t = table(tmp_path, "a\n1\n\n2\n")                   # one column: blank lines still skip
    assert t.data.tolist() == [[1.0], [2.0]]
    t = table(tmp_path, "a,b\n")                         # a header alone: no rows
    assert t.data.shape == (0, 2)
    t = table(tmp_path, "a,b\n1,2\n,\n")                 # a line of empty cells is blank
    assert t.data.shape == (1, 2)
    with pytest.raises(DataError, match=r"t.csv: unknown column 'c' \(columns: a, b\)"):
        t.column("c")


@pytest.mark.parametrize("text,message", [
    ("a\n1\n,\n", r"t.csv:3: column 'a': empty cell"),
    ("a,\n1,2\n", r"t.csv:1: column 2 has an empty name"),
    ("x, 2\n1,2\n", r"t.csv:1: the first line must name the columns; column 2 is the number '2'"),
    ("a,b,a\n1,2,3\n", r"t.csv:1: column name 'a' appears twice \(columns 1 and 3\)"),
    ("a,b\n1,2\n3,4,5\n", r"t.csv:3: 3 cells, expected 2 \(a, b\)"),
    ("a,b\n1,2\n3\n", r"t.csv:3: 1 cells, expected 2"),
    ("a,b\n1,inf\n", r"t.csv:2: column 2 'b': 'inf' is not a finite number"),
    ("a,b\n1,-nan\n", r"t.csv:2: column 2 'b': '-nan' is not a finite number"),
    ("a,b\n1, \n", r"t.csv:2: column 2 'b': empty cell"),
    ("a,b\n 1x,2\n", r"t.csv:2: column 1 'a': '1x' is not a number"),
    ('"a\nb",c\n1,2\nx,3\n', r"t.csv:4: column 1 'a\\nb': 'x' is not a number"),
    ("", r"t.csv: empty file"),
])
def test_reading_errors(tmp_path: Path, text: str, message: str) -> None:
    with pytest.raises(DataError, match=message):
        table(tmp_path, text)


def test_missing_file(tmp_path: Path) -> None:
    with pytest.raises(DataError, match=r"nothing.csv: no such file"):
        read_csv(tmp_path / "nothing.csv")


def test_writing(tmp_path: Path) -> None:
    p = tmp_path / "p.csv"
    write_predictions(p, np.array([0.1, 1 / 3, 2.0, -1e-300]))
    assert p.read_text() == "pred\n0.10000000000000001\n0.33333333333333331\n2\n-1e-300\n"
    assert read_csv(p).data[:, 0].tolist() == [0.1, 1 / 3, 2.0, -1e-300]   # exact round trip
    atomic_write_bytes(p, b"new")
    assert p.read_bytes() == b"new" and sorted(x.name for x in tmp_path.iterdir()) == ["p.csv"]
    with pytest.raises(OSError):
        atomic_write_bytes(tmp_path / "no" / "dir" / "x", b"x")
    assert sorted(x.name for x in tmp_path.iterdir()) == ["p.csv"]   # no temporary left


def test_sidecar(tmp_path: Path) -> None:
    """MODEL.sgmt's sidecar is MODEL.json (the convention of models/), with a 'feature_names'
    list; one of the old name MODEL.sgmt.json is refused with a rename hint."""
    m = tmp_path / "m.sgmt"
    assert sidecar_path(m) == tmp_path / "m.json" and read_sidecar(m) is None
    write_model(m, b"SGMT...", {"feature_names": ["x0", "x1"], "target": "y"})
    assert m.read_bytes() == b"SGMT..."
    assert read_sidecar(m) == {"feature_names": ["x0", "x1"], "target": "y"}
    assert (tmp_path / "m.json").read_text().endswith("}\n")
    assert sorted(x.name for x in tmp_path.iterdir()) == ["m.json", "m.sgmt"]
    side = tmp_path / "m.json"
    side.write_text('{\n "a": 1,\n}')
    with pytest.raises(DataError, match=r"m.json:3: not valid JSON: Expecting property"):
        read_sidecar(m)
    for bad in ("[1]", '{"feature_names": 3}', '{"target": "y"}', '{"features": ["a"]}'):
        side.write_text(bad)
        with pytest.raises(DataError, match="expected an object with a 'feature_names' list"):
            read_sidecar(m)
    side.write_text(json.dumps({"feature_names": []}))
    assert read_sidecar(m) == {"feature_names": []}
    side.rename(tmp_path / "m.sgmt.json")
    with pytest.raises(DataError, match=r"m.sgmt.json: sidecars are now named m.json"):
        read_sidecar(m)
    with pytest.raises(DataError, match=r"x.json: a model table's name must not end in .json"):
        sidecar_path(tmp_path / "x.json")


def test_committed_models_sidecars_are_found() -> None:
    """The sidecars `subgoal learn` wrote into models/ are the ones predict reads."""
    from subgoal.paths import models_dir

    for table in sorted(models_dir().glob("*.sgmt")):
        meta = read_sidecar(table)
        assert meta is not None and meta["target"] == "duration", table


def test_csv_errors_of_the_csv_module_name_the_line(tmp_path: Path) -> None:
    """A field beyond the csv module's size limit is a csv.Error: in the header it is line 1,
    in a data row that row's line."""
    big = "a" * 200_000
    with pytest.raises(DataError, match=r"t.csv:1: field larger than field limit"):
        table(tmp_path, f"{big},b\n1,2\n")
    with pytest.raises(DataError, match=r"t.csv:3: field larger than field limit"):
        table(tmp_path, f"a,b\n1,2\n{big},3\n")


def test_one_column_lines_and_cell_counts(tmp_path: Path) -> None:
    """One column: an empty line is blank, a line of spaces is an empty cell (line 3); more
    columns: a short line names its count, a line of only empty cells is blank."""
    with pytest.raises(DataError, match=r"t.csv:3: column 'a': empty cell"):
        table(tmp_path, "a\n1\n  \n")
    with pytest.raises(DataError, match=r"t.csv:2: 3 cells, expected 2 \(a, b\)"):
        table(tmp_path, "a,b\n1,,2\n")
    assert table(tmp_path, "a,b\n , \n1,2\n").data.tolist() == [[1.0, 2.0]]
    assert table(tmp_path, "a , b,c\n1,2,3\n").names == ["a", "b", "c"]
    with pytest.raises(DataError, match=r"t.csv:1: column 1 has an empty name"):
        table(tmp_path, " ,b\n1,2\n")
    with pytest.raises(DataError, match=r"t.csv:2: column 1 'a': 'nan' is not a finite number"):
        table(tmp_path, "a,b\nnan,1\n")
    with pytest.raises(DataError, match=r"column 1 is the number '1e3'"):
        table(tmp_path, "1e3,b\n1,2\n")


def test_atomic_write_onto_a_directory_leaves_no_temporary(tmp_path: Path) -> None:
    """The temporary is written, the rename onto a directory fails: the error propagates and
    the temporary is removed (only the directory remains)."""
    (tmp_path / "d").mkdir()
    with pytest.raises(OSError):
        atomic_write_bytes(tmp_path / "d", b"x")
    assert [x.name for x in tmp_path.iterdir()] == ["d"] and not any((tmp_path / "d").iterdir())
    atomic_write_bytes(str(tmp_path / "s.bin"), b"\x00\x01")   # a str path works too
    assert (tmp_path / "s.bin").read_bytes() == b"\x00\x01"


def test_sidecar_text_and_order(tmp_path: Path) -> None:
    """The sidecar is the meta as JSON indented by 2 plus a newline, next to the table."""
    m = tmp_path / "m.sgmt"
    meta = {"feature_names": ["x0"], "params": {"k": 8}}
    write_model(str(m), b"T", meta)
    assert (tmp_path / "m.json").read_text() == json.dumps(meta, indent=2) + "\n"
    assert read_sidecar(str(m)) == meta and sidecar_path("a/b.sgmt") == Path("a/b.json")


def test_is_number_returns_a_bool() -> None:
    """The header check's helper answers True or False (its annotation), not something falsy."""
    from subgoal.learn.csvio import _is_number

    assert _is_number(" 1e3 ") is True and _is_number("-inf") is True
    assert _is_number("x1") is False and _is_number("") is False


def test_text_table_columns_as_numbers_or_text(tmp_path: Path) -> None:
    """A text table reads every cell as text; only the columns asked for must be numbers (in
    the order asked), a column is text when no cell of it is a number, `where` keeps rows with
    their file lines for later errors."""
    from subgoal.learn.csvio import read_text_table

    p = tmp_path / "b.csv"
    p.write_text("k,v,failure,mixed\n0,1.5,none,1\n1,2.5,timeout,x\n\n2,3.5,none,3\n")
    t = read_text_table(p)
    assert t.names == ["k", "v", "failure", "mixed"] and t.lines == [2, 3, 5]
    assert t.is_text("failure") and not t.is_text("mixed") and not t.is_text("v")
    assert t.numbers(["v", "k"]).data.tolist() == [[1.5, 0.0], [2.5, 1.0], [3.5, 2.0]]
    assert t.numbers(["v", "k"]).names == ["v", "k"]
    with pytest.raises(DataError, match=r"b.csv:3: column 4 'mixed': 'x' is not a number"):
        t.numbers(["mixed"])
    kept = t.where([True, False, True])
    assert kept.lines == [2, 5] and kept.numbers(["mixed"]).data[:, 0].tolist() == [1.0, 3.0]
    with pytest.raises(DataError, match=r"b.csv:3: column 3 'failure': 'timeout' is not a"):
        t.where([False, True, False]).numbers(["failure"])
    with pytest.raises(DataError, match=r"b.csv: unknown column 'w' \(columns: k, v, "):
        t.numbers(["w"])
    empty = tmp_path / "e.csv"
    empty.write_text("a,b\n")
    assert not read_text_table(empty).is_text("a")  # no rows: not text, nothing to ignore
    assert read_csv(empty).data.shape == (0, 2)


def test_a_binary_file_is_not_a_text_file(tmp_path: Path) -> None:
    """Bytes that are not UTF-8 (0xff never is) in the header or in a later line: one line
    naming the file and the decoder's reason, found while reading the header or the rows."""
    p = tmp_path / "b.csv"
    p.write_bytes(b"\xff\xfe\x00a,b\n1,2\n")
    with pytest.raises(DataError, match=r"b.csv: not a text file \(invalid start byte\)$"):
        read_csv(p)
    # the header decodes; the invalid byte comes after the reader's first buffer (8 KiB)
    p.write_bytes(b"a,b\n" + b"1,2\n" * 4096 + b"3,\xff\n")
    with pytest.raises(DataError, match=r"b.csv: not a text file \(invalid start byte\)$"):
        read_csv(p)

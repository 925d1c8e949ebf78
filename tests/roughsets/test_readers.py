"""Reading tables: label fidelity (issue 10, point 4), Parquet and Feather/Arrow files, data
frames, and one precise line for every bad input."""

import json
import os
from pathlib import Path

import numpy as np
import pandas as pd
import polars as pl
import pyarrow as pa
import pyarrow.feather as feather
import pyarrow.parquet as pq
import pytest

from roughnav.cli import main
from roughnav.errors import InputError
from roughnav.roughsets import DecisionTable


def read(tmp_path: Path, text: str, **kw) -> DecisionTable:
    p = tmp_path / "t.csv"
    p.write_text(text, encoding="utf-8")
    return DecisionTable.from_csv(p, **kw)


def refused(tmp_path: Path, text: str, **kw) -> str:
    with pytest.raises(InputError) as err:
        read(tmp_path, text, **kw)
    msg = str(err.value)
    assert "\n" not in msg and str(tmp_path / "t.csv") in msg
    return msg


# ------------------------------------------------------------------ point 4: no silent changes
def test_a_first_cell_starting_with_hash_is_data(tmp_path):
    t = read(tmp_path, "a,d\n#1,0\n2,1\n#3,1\n4,0\n")
    assert t.n_objects == 4 and t.labels[0] == ("#1", "#3", "2", "4")


def test_comment_lines_only_when_asked(tmp_path):
    text = "# a table\na,d\n1,0\n# more\n2,1\n"
    assert read(tmp_path, text, comment="#").n_objects == 2
    msg = refused(tmp_path, text)
    assert "line 2 has 2 fields, the header has 1" in msg and "--comment '#'" in msg


def test_numeric_texts_stay_distinct_labels(tmp_path):
    # 01, 1, 001 and 1.0 are four labels: the table stays consistent
    t = read(tmp_path, "a,d\n01,0\n1,1\n001,2\n1.0,3\n+1,4\n")
    assert t.labels[0] == ("+1", "001", "01", "1", "1.0")
    from roughnav.roughsets import is_consistent

    assert is_consistent(t)
    # a column of canonical integers is read as integers (lossless), sorted numerically
    t = read(tmp_path, "a,d\n10,0\n9,1\n-2,1\n")
    assert t.labels[0] == (-2, 9, 10) and t.dlabels == (0, 1)


def test_numbers_when_asked(tmp_path):
    t = read(tmp_path, "a,b,d\n01,x,0\n1,y,1\n1.0,x,1\n+2,y,0\n", labels="numbers")
    assert t.labels == ((1, 2), ("x", "y"))
    assert refused(tmp_path, "a,d\n1.5,0\n", labels="numbers").endswith(
        "line 2, column 'a': continuous value '1.5': attribute values must be discrete labels; "
        "discretise the column first")


def test_none_na_null_are_ordinary_labels(tmp_path):
    # the lenses data set has a class "none"
    t = read(tmp_path, "tears,class\nreduced,none\nnormal,soft\nna,null\nNaN,NA\n")
    assert set(t.dlabels) == {"none", "soft", "null", "NA"}
    assert t.labels[0] == ("NaN", "na", "normal", "reduced")


def test_missing_tokens_are_an_explicit_set(tmp_path):
    text = "a,b,d\n1,?,0\n2,x,1\n3,?,1\n"
    assert read(tmp_path, text).labels[1] == ("?", "x")  # '?' is a label unless listed
    msg = refused(tmp_path, text, na=["", "?"])
    assert "line 2, column 'b': missing value ('?'); 2 missing cells in 1 column (b: 2)" in msg
    assert "empty cell" in refused(tmp_path, "a,b,d\n1,,0\n")


def test_ragged_lines_name_the_physical_line(tmp_path):
    # blank lines and quoted line breaks are counted
    assert "line 5 has 2 fields, the header has 3" in refused(tmp_path, "a,b,d\n1,2,0\n\n\n1,2\n")
    assert "line 6 has 4 fields" in refused(tmp_path, 'a,b,d\n1,"x\ny",0\n\n1,2,0\n1,2,0,9\n')
    assert "line 3, column 'b': continuous value '0.5'" in refused(
        tmp_path, "a,b,d\n\n1,0.5,0\n")


def test_spaces_around_cells_and_other_separators(tmp_path):
    t = read(tmp_path, "a; b; d\n1; x ;0\n2;y ; 1\n")
    assert t.conditions == ("a", "b") and t.labels[1] == ("x", "y") and t.dlabels == (0, 1)
    t = read(tmp_path, "\ufeffa\tb\td\n1\t2\t3\n")
    assert t.conditions == ("a", "b")


def test_python_rows_follow_the_same_rules():
    t = DecisionTable.from_rows([("01", 1, "x"), ("1", 2, "none")], ["a", "b", "d"])
    assert t.labels == (("01", "1"), (1, 2)) and t.dlabels == ("none", "x")
    t = DecisionTable.from_rows([("7", 1.0, 0), (8, 2.0, 1)], ["a", "b", "d"])  # mixed: cell by cell
    assert t.labels == ((7, 8), (1, 2))
    with pytest.raises(InputError, match="row 2, column 'b': missing value"):
        DecisionTable.from_rows([(1, 2, 0), (1, None, 1)], ["a", "b", "d"])


@pytest.mark.parametrize("labels", [
    [0, 1, 2, 10],
    ["01", "1", "001", "1.0"],
    ["none", "na", "#x", "a,b", 'say "hi"', "é"],
])
def test_to_csv_reads_back(tmp_path, labels):
    rows = [(v, labels[(k + 1) % len(labels)], k % 2) for k, v in enumerate(labels)]
    t = DecisionTable.from_rows(rows, ["a", "b", "d"])
    t.to_csv(tmp_path / "out.csv")
    back = DecisionTable.from_csv(tmp_path / "out.csv", decision="d")
    assert back.labels == t.labels and back.dlabels == t.dlabels
    assert back.rows() == t.rows()


# ------------------------------------------------------------------ columnar files and frames
def _frame() -> pa.Table:
    return pa.table({"a": [1, 2, 2, 3], "b": ["x", "y", "x", "y"], "d": [0, 1, 1, 0]})


@pytest.mark.parametrize("suffix", [".parquet", ".feather", ".arrow"])
def test_columnar_files(tmp_path, suffix):
    p = tmp_path / f"t{suffix}"
    (pq.write_table if suffix == ".parquet" else feather.write_feather)(_frame(), p)
    t = DecisionTable.from_file(p, decision="d")
    assert t.n_objects == 4 and t.labels == ((1, 2, 3), ("x", "y")) and t.dlabels == (0, 1)
    assert t.rows() == DecisionTable.from_dataframe(_frame(), decision="d").rows()


def test_data_frames():
    df = pd.DataFrame({"a": [1, 2, 2], "b": ["x", "01", "1"], "c": pd.Categorical(["u", "v", "u"]),
                       "d": [0.0, 1.0, 1.0]})
    t = DecisionTable.from_dataframe(df, decision="d")
    assert t.labels == ((1, 2), ("01", "1", "x"), ("u", "v")) and t.dlabels == (0, 1)
    assert DecisionTable.from_dataframe(pl.from_pandas(df), decision="d").rows() == t.rows()
    mixed = pd.DataFrame({"a": [1, "x"], "d": [0, 1]})  # an object column of ints and strings
    assert DecisionTable.from_dataframe(mixed).labels == ((1, "x"),)
    with pytest.raises(InputError, match=r"row 2, column 'a': missing value \(NaN"):
        DecisionTable.from_dataframe(pd.DataFrame({"a": [1.0, np.nan], "d": [0, 1]}))
    with pytest.raises(InputError, match=r"row 1, column 'a': continuous value 0.5"):
        DecisionTable.from_dataframe(pl.DataFrame({"a": [0.5, 1.0], "d": [0, 1]}))


def _write(tmp_path: Path, name: str, data: bytes) -> Path:
    p = tmp_path / name
    p.write_bytes(data)
    return p


def _parquet_bytes(table: pa.Table) -> bytes:
    sink = pa.BufferOutputStream()
    pq.write_table(table, sink)
    return sink.getvalue().to_pybytes()


@pytest.mark.parametrize(("name", "make", "needle"), [
    ("t.parquet", lambda: _parquet_bytes(_frame())[:-30], "not a valid Parquet file"),
    ("t.parquet", lambda: _parquet_bytes(_frame())[:200], "not a valid Parquet file"),
    ("t.parquet", lambda: b"", "empty file"),
    ("t.feather", lambda: b"", "empty file"),
    ("t.feather", lambda: b"ARROW1\x00\x00garbage", "not a valid Feather/Arrow file"),
    ("t.parquet", lambda: _parquet_bytes(pa.table({"a": [1.0, float("nan")], "d": [0, 1]})),
     "row 2, column 'a': missing value (NaN"),
    ("t.parquet", lambda: _parquet_bytes(pa.table({"a": [1, None], "d": [0, 1]})),
     "row 2, column 'a': missing value (null"),
    ("t.parquet", lambda: _parquet_bytes(pa.table({"a": [1.0, 2.5], "d": [0, 1]})),
     "row 2, column 'a': continuous value 2.5"),
    ("t.parquet", lambda: _parquet_bytes(pa.table({"a": pa.array([1, 2], pa.timestamp("s")),
                                                   "d": [0, 1]})),
     "column 'a' has type timestamp[ms]: attribute values must be text, integers"),
    ("t.parquet", lambda: _parquet_bytes(pa.table({"a": [[1], [2]], "d": [0, 1]})),
     "column 'a' has type list<"),
    ("t.parquet", lambda: _parquet_bytes(pa.table({"a": pa.array([], pa.int64()),
                                                   "d": pa.array([], pa.int64())})),
     "the table is empty (no objects)"),
    ("t.csv", lambda: b"", "empty file (no header row)"),
    ("t.csv", lambda: b"\n\n  \n", "empty file (no header row)"),
    ("t.csv", lambda: b"a,d\n", "the table is empty (no objects)"),
    ("t.csv", lambda: b"a,d\n1,\xff\n", "line 2: not UTF-8 text (byte 6)"),
    ("t.csv", lambda: b"a,d\n1,0\n2,\x00\n", "line 3: not a text CSV file (contains a NUL byte)"),
    ("t.csv", lambda: b'"a\nb",d\n1,0\n', "has a control character in its name"),
])
def test_bad_files_are_one_precise_line(tmp_path, capsys, name, make, needle):
    p = _write(tmp_path, name, make())
    with pytest.raises(InputError) as err:
        DecisionTable.from_file(p, decision="d")
    msg = str(err.value)
    assert msg.startswith(f"{p}: ") and needle in msg and "\n" not in msg, msg
    with pytest.raises(SystemExit) as exc:
        main(["reduce", str(p), "-d", "d", "--out", str(tmp_path / "r.json")])
    e = capsys.readouterr().err
    assert exc.value.code == 2 and e.count("\n") == 1 and e.startswith("roughnav: error: ")
    assert not (tmp_path / "r.json").exists()


@pytest.mark.skipif(not os.path.exists("/dev/zero"), reason="needs /dev/zero")
def test_endless_streams_are_refused_at_once():
    with pytest.raises(InputError, match="not a regular file"):
        DecisionTable.from_file("/dev/zero")


def test_cli_reads_parquet_with_options(tmp_path, capsys):
    p = tmp_path / "t.parquet"
    pq.write_table(pa.table({"a": ["1", "?", "2"], "b": ["x", "y", "y"], "d": [0, 1, 1]}), p)
    with pytest.raises(SystemExit):
        main(["reduce", str(p), "-d", "d", "--na", "?", "--json"])
    assert "row 2, column 'a': missing value ('?'" in capsys.readouterr().err
    with pytest.raises(SystemExit) as exc:
        main(["reduce", str(p), "-d", "d", "--json", "--rules", "certain"])
    obj = json.loads(capsys.readouterr().out)
    assert exc.value.code == 0 and obj["rules_reduct"] == obj["reducts"][0]

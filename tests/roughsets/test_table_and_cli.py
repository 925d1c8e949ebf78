"""Decision-table validation and the `roughnav reduce` command."""

import contextlib
import json
import math
import subprocess
import sys

import pytest
from hypothesis import given
from hypothesis import strategies as st

from roughnav.cli import main
from roughnav.errors import InputError, RoughnavError
from roughnav.roughsets import DecisionTable, RuleSet


def run(args, capsys):
    with pytest.raises(SystemExit) as exc:
        main(args)
    out = capsys.readouterr()
    return exc.value.code, out.out, out.err


@pytest.mark.parametrize(
    ("text", "needle"),
    [
        ("", "empty file"),
        ("a,b,d\n", "empty (no objects)"),
        ("a,a,d\n1,2,3\n", "duplicate column 'a'"),
        ("a,b,d\n1,,0\n", "missing value"),
        ("a,b,d\n1,NaN,0\n", "missing value"),
        ("a,b,d\n1,0.5,0\n", "continuous value"),
        ("a,b,d\n1,2\n", "line 2 has 2 fields"),
        ("a,b,d\n1,inf,0\n", "continuous value"),
    ],
)
def test_bad_csv_is_one_clean_line(tmp_path, capsys, text, needle):
    p = tmp_path / "t.csv"
    p.write_text(text)
    with pytest.raises(InputError) as err:
        DecisionTable.from_csv(p, decision="d")
    assert needle in str(err.value)
    assert str(p) in str(err.value)
    code, out, errtxt = run(["reduce", str(p), "--decision", "d"], capsys)
    assert code == 2
    assert out == ""
    assert errtxt.count("\n") == 1 and errtxt.startswith("roughnav: error: ")
    assert "Traceback" not in errtxt


def test_column_errors(tmp_path):
    p = tmp_path / "t.csv"
    p.write_text("a,b,d\n1,2,0\n")
    with pytest.raises(InputError, match="decision column 'x' not found"):
        DecisionTable.from_csv(p, decision="x")
    with pytest.raises(InputError, match="condition column 'z' not found"):
        DecisionTable.from_csv(p, decision="d", conditions=["a", "z"])
    with pytest.raises(InputError, match="both a condition and the decision"):
        DecisionTable.from_csv(p, decision="d", conditions=["a", "d"])
    with pytest.raises(InputError, match="file not found"):
        DecisionTable.from_csv(tmp_path / "nope.csv")


def test_string_labels_and_dataframe_like():
    class Frame:
        columns = ("colour", "size", "ok")

        def itertuples(self, index=False, name=None):
            return iter([("red", "big", "yes"), ("blue", "big", "no"), ("red", "small", "yes")])

    t = DecisionTable.from_dataframe(Frame(), decision="ok")
    assert t.conditions == ("colour", "size") and t.n_objects == 3
    assert t.labels[0] == ("blue", "red")
    with pytest.raises(InputError, match="missing value"):
        DecisionTable.from_rows([(1, math.nan, 0)], ["a", "b", "d"])


@given(st.text(max_size=200))
def test_garbled_csv_never_raises_anything_else(tmp_path_factory, text):
    p = tmp_path_factory.mktemp("fuzz") / "t.csv"
    p.write_text(text, encoding="utf-8", errors="replace")
    with contextlib.suppress(RoughnavError):
        DecisionTable.from_csv(p)


def test_cli_json_schema(capsys):
    code, out, _ = run(["reduce", "--paper", "--json"], capsys)
    assert code == 0
    obj = json.loads(out)
    for key in (
        "consistent",
        "objects",
        "core",
        "reducts",
        "positive_region_size",
        "dependency",
        "rules",
    ):
        assert key in obj
    assert obj["consistent"] is False and obj["objects"] == 40
    assert obj["core"] == ["Disleft", "Disright"]
    assert obj["reducts"] == [["Disleft", "Disright"]]
    assert obj["positive_region_size"] == 4 and obj["dependency"] == pytest.approx(0.1)
    assert all(set(r) == {"if", "then", "support"} for r in obj["rules"])
    assert obj["paper_table3"]["sound"] and obj["paper_table3"]["complete"]


def test_cli_user_table_greedy_and_rule_file(tmp_path, capsys):
    p = tmp_path / "flu.csv"
    p.write_text(
        "Headache,Muscle-pain,Temperature,Flu\nyes,yes,normal,no\nyes,yes,high,yes\n"
        "yes,yes,very high,yes\nno,yes,normal,no\nno,no,high,no\nno,yes,very high,yes\n"
    )
    out_rules = tmp_path / "rules.json"
    code, out, _ = run(
        [
            "reduce",
            str(p),
            "--decision",
            "Flu",
            "--search",
            "greedy",
            "--json",
            "--rules",
            "certain",
            "--out",
            str(out_rules),
        ],
        capsys,
    )
    assert code == 0
    obj = json.loads(out)
    assert len(obj["reducts"]) == 1 and obj["reducts"][0] in (
        ["Headache", "Temperature"],
        ["Muscle-pain", "Temperature"],
    )
    rs = RuleSet.from_json(out_rules)
    assert rs.kind == "certain" and len(rs) >= 1
    code, out, _ = run(["reduce", str(p), "-d", "Flu", "--method", "gd"], capsys)
    assert code == 0 and "reducts (2)" in out


def test_cli_usage_errors_are_one_line(capsys):
    for args in (
        ["reduce"],
        ["reduce", "--paper", "--method", "nope"],
        ["nope"],
        ["reduce", "--paper", "--decision", "X"],
    ):
        code, _, err = run(args, capsys)
        assert code == 2, args
        assert err.count("\n") == 1 and err.startswith("roughnav: error:"), err


def test_bad_rule_files(tmp_path):
    cases = {
        "[]": "top level",
        "{": "invalid JSON",
        '{"attributes": ["a"], "rules": [{"if": {"b": 1}, "then": 0}]}': "not in 'attributes'",
        '{"attributes": ["a"], "rules": [{"if": {"a": 1}}]}': "missing 'then'",
        '{"attributes": ["a"], "rules": [], "extra": 1}': "unknown key 'extra'",
        '{"attributes": ["a"], "rules": [{"if": {"a": 1.5}, "then": 0}]}': "integer or a non-empty",
    }
    for text, needle in cases.items():
        p = tmp_path / "r.json"
        p.write_text(text)
        with pytest.raises(InputError, match=None) as err:
            RuleSet.from_json(p)
        assert needle in str(err.value), (text, str(err.value))


def test_console_script_runs():
    res = subprocess.run(
        [sys.executable, "-m", "roughnav", "--help"], capture_output=True, text=True
    )
    assert res.returncode == 0 and "reduce" in res.stdout

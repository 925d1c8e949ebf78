"""Decision-table validation and the `roughnav reduce` command."""

import contextlib
import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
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
        ("a,b,d\n1,?,0\n", "missing value"),
        ("a,b,d\n1,0.5,0\n", "continuous value"),
        ("a,b,d\n1,2\n", "line 2 has 2 fields"),
        ("a,b,d\n1,1e400,0\n", "continuous value"),
        ("a,b,d\n1,2\n\n1,2,3\n", "line 2 has 2 fields"),
    ],
)
def test_bad_csv_is_one_clean_line(tmp_path, capsys, text, needle):
    p = tmp_path / "t.csv"
    p.write_text(text)
    with pytest.raises(InputError) as err:
        DecisionTable.from_csv(p, decision="d", na=["", "?"])
    assert needle in str(err.value)
    assert str(p) in str(err.value)
    code, out, errtxt = run(["reduce", str(p), "--decision", "d", "--na", "", "--na", "?"], capsys)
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


def test_rules_none_and_the_big_table_skip(tmp_path, capsys, monkeypatch):
    import roughnav.cli.reduce as red

    p = tmp_path / "t.csv"
    rng = np.random.default_rng(0)
    rows = rng.integers(0, 3, size=(60, 4))
    p.write_text("a,b,c,d\n" + "\n".join(",".join(map(str, r)) for r in rows) + "\n")
    code, out, _ = run(["reduce", str(p), "--rules", "none", "--json"], capsys)
    obj = json.loads(out)
    assert code == 0 and obj["rules"] is None and obj["rules_reduct"] is None
    assert "rules_skipped" not in obj
    monkeypatch.setattr(red, "RULES_MAX_OBJECTS", 50)
    code, out, _ = run(["reduce", str(p), "--search", "greedy"], capsys)
    assert code == 0 and "over 50: rules were skipped (ask for them with --rules possible" in out
    code, out, _ = run(["reduce", str(p), "--json"], capsys)
    assert json.loads(out)["rules"] is None and "--rules" in json.loads(out)["rules_skipped"]
    code, out, _ = run(["reduce", str(p), "--json", "--rules", "certain"], capsys)
    obj = json.loads(out)
    assert obj["rules"] and obj["rules_reduct"] == obj["reducts"][0] and obj["rule_kind"] == "certain"
    code, _, err = run(["reduce", str(p), "--rules", "none", "--out", str(tmp_path / "r.json")],
                       capsys)
    assert code == 2 and "--out saves the rules" in err


def test_large_outputs_are_streamed_and_truncated(tmp_path, capsys, monkeypatch):
    import roughnav.cli.reduce as red

    rng = np.random.default_rng(1)
    rows = np.column_stack([rng.integers(0, 4, size=(400, 6)), rng.integers(0, 3, size=400)])
    p = tmp_path / "t.csv"
    p.write_text("a,b,c,e,f,g,d\n" + "\n".join(",".join(map(str, r)) for r in rows) + "\n")
    monkeypatch.setattr(red, "JSON_TABLE_ROWS", 30)
    out_file = tmp_path / "r.json"
    code, out, _ = run(["reduce", str(p), "--search", "greedy", "--json", "--cover", "all",
                        "--out", str(out_file)], capsys)
    obj = json.loads(out)
    assert code == 0 and len(obj["reduced_table"]) == 30 and obj["reduced_table_truncated"]
    assert obj["reduced_table_size"] > 30
    saved = RuleSet.from_json(out_file)
    assert len(saved) == len(obj["rules"]) > red.TEXT_RULES
    assert saved.to_dict()["rules"] == obj["rules"]
    code, out, _ = run(["reduce", str(p), "--search", "greedy", "--cover", "all"], capsys)
    assert "more rules (" in out and "more rows (--json lists 30)" in out


def test_paper_table_through_the_command_line_to_the_shield(tmp_path, capsys):
    """`roughnav reduce table1.csv --out r.json`, then the shield from r.json: the same forbidden
    table as the paper's rules (integer labels all the way)."""
    import numpy.testing as npt

    from roughnav.roughsets.paper import paper_table
    from roughnav.sim.shield import Shield

    table1 = tmp_path / "table1.csv"
    paper_table().to_csv(table1)
    packaged = Path(__file__).parents[2] / "src" / "roughnav" / "data" / "paper_table1.csv"
    expected = Shield.from_source("paper").forbidden
    conds = ["-c", "Disgoal,Disleft,Disright,Disahead"]  # the packaged file also numbers rows (U)
    for args in ([str(table1)], [str(packaged), "--comment", "#", *conds]):
        rules = tmp_path / "r.json"
        code, _, _ = run(["reduce", *args, "-d", "D", "--out", str(rules)], capsys)
        assert code == 0
        npt.assert_array_equal(Shield.from_source(str(rules)).forbidden, expected)
        npt.assert_array_equal(Shield.from_source(str(table1)).forbidden, expected)


@given(st.integers(0, 10_000), st.sampled_from(["pos", "gd"]), st.booleans())
def test_the_commands_fast_core_is_the_librarys(seed, method, greedy):
    from roughnav.cli import reduce as red
    from roughnav.roughsets import all_reducts, core, greedy_reduct

    rng = np.random.default_rng(seed)
    n, m = int(rng.integers(5, 80)), int(rng.integers(1, 6))
    x = rng.integers(0, int(rng.integers(1, 4)), size=(n, m))
    d = (x[:, 0] + rng.integers(0, 2, size=n)) % int(rng.integers(1, 4))
    t = DecisionTable.from_arrays(x, d)
    reduct = greedy_reduct(t, method) if greedy else all_reducts(t, method)[0]
    old = red.CORE_FAST_MIN_OBJECTS
    red.CORE_FAST_MIN_OBJECTS = 0
    try:
        assert red._core(t, method, reduct) == core(t, method)
    finally:
        red.CORE_FAST_MIN_OBJECTS = old


def test_the_limits_table_in_the_docs_is_the_code():
    import re

    from roughnav.cli import reduce as red
    from roughnav.roughsets import rules
    from roughnav.roughsets.io import read as tio

    doc = (Path(__file__).parents[2] / "docs" / "roughsets.md").read_text(encoding="utf-8")
    rows = {m.group(2): m.group(1) for m in re.finditer(r"\| ([0-9,/ GiB]+) \| `([^`]+)`", doc)}
    assert rows["cli.reduce.RULES_MAX_OBJECTS"] == f"{red.RULES_MAX_OBJECTS:,}"
    assert rows["rules.MAX_PATTERNS"] == f"{rules.MAX_PATTERNS:,}"
    assert rows["rules.MAX_CANDIDATES"] == f"{rules.MAX_CANDIDATES:,}"
    assert rows["rules.ESTIMATE_MIN_FACTS"] == f"{rules.ESTIMATE_MIN_FACTS:,}"
    assert rows["rules.ESTIMATE_SAMPLE"] == f"{rules.ESTIMATE_SAMPLE:,}"
    assert rows["cli.reduce.JSON_TABLE_ROWS"] == f"{red.JSON_TABLE_ROWS:,}"
    assert rows["cli.reduce.TEXT_TABLE_ROWS"] == f"{red.TEXT_TABLE_ROWS} / {red.TEXT_RULES}"
    assert rows["cli.reduce.CORE_FAST_MIN_OBJECTS"] == f"{red.CORE_FAST_MIN_OBJECTS:,}"
    assert rows["io.MAX_BYTES"] == f"{tio.MAX_BYTES >> 30} GiB"
    assert rows["io.PY_TEXTS_MAX"] == f"{tio.PY_TEXTS_MAX:,}"
    from roughnav.roughsets.preprocess import missing as missing

    assert rows["missing.MESSAGE_COLUMNS"] == f"{missing.MESSAGE_COLUMNS}"

"""`roughnav predict RULES.json DATA`: output, summary and one-line errors."""

import csv
import json

import pytest

from roughnav.cli import main
from roughnav.roughsets import DecisionTable
from roughnav.roughsets.classify.select import fit_rules


def run(args, capsys):
    with pytest.raises(SystemExit) as exc:
        main([str(a) for a in args])
    out = capsys.readouterr()
    return exc.value.code, out.out, out.err


@pytest.fixture
def flu_files(tmp_path):
    data = tmp_path / "flu.csv"
    data.write_text("Headache,Muscle-pain,Temperature,Flu\nyes,yes,normal,no\nyes,yes,high,yes\n"
                    "yes,yes,very high,yes\nno,yes,normal,no\nno,no,high,no\nno,yes,very high,yes\n")
    rules = tmp_path / "rules.json"
    fit_rules(DecisionTable.from_file(data, decision="Flu")).to_json(rules)
    new = tmp_path / "new.csv"  # an unseen value, a missing cell, columns in another order
    new.write_text("Temperature,Headache,Muscle-pain\nvery high,no,no\nfreezing,yes,no\n,no,yes\n")
    return data, rules, new


def test_predictions_file_and_summary(flu_files, tmp_path, capsys):
    data, rules, new = flu_files
    out = tmp_path / "p.csv"
    code, stdout, _ = run(["predict", rules, data, "--out", out, "--quiet"], capsys)
    assert code == 0
    assert "accuracy 100.00% (6/6) against column 'Flu'" in stdout
    rows = list(csv.DictReader(out.open()))
    assert [r["Flu"] for r in rows] == ["no", "yes", "yes", "no", "no", "yes"]
    assert {r["by"] for r in rows} == {"rules"} and rows[0]["row"] == "1"
    code, stdout, err = run(["predict", rules, new, "--proba", "--quiet"], capsys)
    assert code == 0 and "3 rows:" in err and "accuracy" not in err
    got = list(csv.DictReader(stdout.splitlines()))
    assert list(got[0]) == ["row", "Flu", "by", "p(no)", "p(yes)"]
    assert got[0]["Flu"] == "yes" and got[0]["by"] == "rules"  # Temperature=very high
    assert got[1]["Flu"] == "no"  # Muscle-pain=no
    assert all(abs(float(r["p(no)"]) + float(r["p(yes)"]) - 1) < 1e-6 for r in got)
    code, stdout, _ = run(["predict", rules, new, "--no-partial", "--default", "yes", "--quiet"],
                          capsys)
    assert [r["by"] for r in csv.DictReader(stdout.splitlines())][2] == "default"


def test_version_1_rules_from_reduce_predict(tmp_path, capsys):
    rules = tmp_path / "r.json"
    table = tmp_path / "t.csv"
    table.write_text("a,b,d\n1,1,x\n1,2,y\n2,1,y\n2,2,y\n")
    code, _, _ = run(["reduce", table, "-d", "d", "--rules", "certain", "--out", rules], capsys)
    assert code == 0 and json.loads(rules.read_text())["version"] == 1
    code, _, err = run(["predict", rules, table, "--quiet"], capsys)
    assert code == 0 and "accuracy 100.00% (4/4)" in err


@pytest.mark.parametrize(("setup", "needle"), [
    (lambda d, r, n: ["predict", r, n.with_name("nope.csv")], "nope.csv: file not found"),
    (lambda d, r, n: ["predict", d, n], "invalid JSON"),
    (lambda d, r, n: ["predict", r, _write(n, "Headache,Temperature\nyes,high\n")],
     "lack column 'Muscle-pain'"),
    (lambda d, r, n: ["predict", r, n, "--default", "maybe"], "default class 'maybe' is not a class"),
    (lambda d, r, n: ["predict", r, n, "--voting", "loud"], "Invalid value for '--voting'"),
    (lambda d, r, n: ["predict", r, _write(n, "")], "empty"),
])
def test_errors_are_one_line_and_write_nothing(flu_files, tmp_path, capsys, setup, needle):
    data, rules, new = flu_files
    out = tmp_path / "out.csv"
    code, _, err = run([*setup(data, rules, new), "--out", out], capsys)
    assert code == 2 and needle in err and len(err.strip().splitlines()) == 1
    assert not out.exists()


def _write(path, text):
    path.write_text(text)
    return path

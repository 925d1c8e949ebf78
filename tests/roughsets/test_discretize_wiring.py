"""Discretisation between reading and encoding (issue 11, point 1): tables, `roughnav discretize`,
`roughnav reduce --discretize/--cuts`, and pandas intervals as labels."""

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from roughnav.cli import main
from roughnav.errors import ConfigError, InputError
from roughnav.roughsets import DecisionTable, Discretizer, is_consistent
from roughnav.roughsets.io.load import fit_cuts

IRIS = Path(__file__).parent / "data" / "iris.csv"


def run(args, capsys):
    with pytest.raises(SystemExit) as exc:
        main(args)
    out = capsys.readouterr()
    return exc.value.code, out.out, out.err


def test_a_table_read_through_fitted_cuts():
    d = Discretizer("md_global")
    t = DecisionTable.from_file(IRIS, decision="species", discretizer=d)
    assert [c.tolist() for c in d.cuts_] == [[6.05], [2.25, 3.05], [2.45, 4.95], [1.65, 1.75]]
    assert t.labels[2] == ("(-inf, 2.45)", "[2.45, 4.95)", "[4.95, inf)")
    assert is_consistent(t)
    # reapplied, the saved cuts give the same table
    again = DecisionTable.from_file(IRIS, decision="species", discretizer=Discretizer.from_dict(
        d.to_dict()))
    assert again.rows() == t.rows()


def test_label_columns_nominal_columns_and_missing_cells(tmp_path):
    p = tmp_path / "t.csv"
    p.write_text("x,colour,n,d\n0.5,red,1,a\n1.5,blue,2,b\n2.5,red,1,a\n,blue,2,b\n3.5,red,1,b\n")
    d = Discretizer("equal_width", bins=2)
    with pytest.raises(InputError, match="line 5, column 'x': missing value \\(empty cell\\)"):
        DecisionTable.from_file(p, decision="d", discretizer=d)
    t = DecisionTable.from_file(p, decision="d", discretizer=d, nominal=["n"], missing="delete")
    assert d.attributes_ == ("x",) and d.cuts_[0].tolist() == [2.0]  # fitted on 4 known values
    assert t.labels == (("(-inf, 2)", "[2, inf)"), ("blue", "red"), (1, 2)) and t.n_objects == 4
    with pytest.raises(InputError, match="nominal column 'z' is not a condition"):
        DecisionTable.from_file(p, decision="d", discretizer=Discretizer(), nominal=["z"])
    cuts = Discretizer.from_dict({"format": "roughnav-cuts", "version": 1, "method": "md_global",
                                  "attributes": [{"name": "colour", "cuts": [1.0]}]})
    with pytest.raises(InputError, match="column 'colour' holds labels that are not numbers"):
        DecisionTable.from_file(p, decision="d", discretizer=cuts, missing="delete")
    cuts = Discretizer.from_dict({**cuts.to_dict(), "attributes": [{"name": "w", "cuts": [1.0]}]})
    with pytest.raises(InputError, match="the cuts name attribute 'w', which is not a condition"):
        DecisionTable.from_file(p, decision="d", discretizer=cuts)
    p.write_text("x,d\n1e400,a\n2,b\n")
    with pytest.raises(InputError, match="line 2, column 'x': infinite value inf"):
        DecisionTable.from_file(p, discretizer=Discretizer())
    p.write_text("x,d\nlow,a\nhigh,b\n")
    with pytest.raises(InputError, match="no condition column holds numbers only"):
        fit_cuts(p, Discretizer())


def test_pandas_intervals_are_labels():
    x = pd.Series([4.3, 5.0, 5.8, 6.4, 7.9, np.nan])
    df = pd.DataFrame({"q": pd.qcut(x, 2), "w": pd.cut(x, [4, 6, 8]), "k": pd.qcut(x, 2, labels=False),
                       "d": ["a", "a", "b", "b", "b", "a"]})
    t = DecisionTable.from_dataframe(df, decision="d", missing="delete")
    assert t.labels[0] == tuple(str(v) for v in df["q"].cat.categories)  # pandas' own text
    assert t.labels[0][1] == "(5.8, 7.9]"
    assert t.labels[1] == ("(4, 6]", "(6, 8]") and t.labels[2] == (0, 1)
    with pytest.raises(InputError, match="row 6, column 'q': missing value"):
        DecisionTable.from_dataframe(df, decision="d")
    rows = DecisionTable.from_rows([(pd.Interval(0, 1), "a"), (pd.Interval(1, 2), "b")], ["q", "d"])
    assert rows.labels[0] == ("(0, 1]", "(1, 2]")


def test_the_discretize_command(tmp_path, capsys):
    cuts = tmp_path / "cuts.json"
    code, out, _ = run(["discretize", str(IRIS), "-d", "species", "--out", str(cuts)], capsys)
    assert code == 0
    assert "Cuts (md_global)" in out and "7 cuts in 4 attributes, fitted on 150 objects" in out
    assert "petal_length  2     2.45, 4.95  50 / 54 / 46" in out
    saved = json.loads(cuts.read_text())
    assert saved == Discretizer.from_json(cuts).to_dict() and saved["format"] == "roughnav-cuts"
    code, out, _ = run(["discretize", str(IRIS), "-d", "species", "--method", "quantiles",
                        "--bins", "3", "--json"], capsys)
    assert code == 0 and json.loads(out)["method"] == "quantiles"
    code, out, _ = run(["reduce", str(IRIS), "-d", "species", "--cuts", str(cuts), "--json"], capsys)
    by_cuts = json.loads(out)
    code, out, _ = run(["reduce", str(IRIS), "-d", "species", "--discretize", "md", "--json"], capsys)
    fitted = json.loads(out)
    assert code == 0 and fitted["discretized"] == by_cuts["discretized"]
    assert fitted["reducts"] == by_cuts["reducts"] and fitted["rules"] == by_cuts["rules"]
    assert fitted["consistent"] and fitted["discretized"]["attributes"][0] == {
        "name": "sepal_length", "cuts": [6.05]}


@pytest.mark.parametrize(("args", "needle"), [
    (["reduce", str(IRIS), "-d", "species"], "continuous value '5.1'"),
    (["reduce", str(IRIS), "--discretize", "md", "--cuts", "c.json"], "give one"),
    (["reduce", str(IRIS), "--bins", "3"], "go with --discretize"),
    (["reduce", str(IRIS), "--cuts", "nope.json"], "nope.json: file not found"),
    (["reduce", str(IRIS), "--discretize", "mdl"], "Invalid value for '--discretize'"),
    (["discretize", str(IRIS), "--bins", "0"], "Invalid value for '--bins'"),
    (["discretize", str(IRIS), "-d", "sepal_width", "--nominal", "species,petal_width,"],
     "--nominal has an empty name"),
])
def test_discretisation_errors_are_one_line(capsys, args, needle):
    code, out, err = run(args, capsys)
    assert code == 2 and out == "" and err.count("\n") == 1 and needle in err, err


def test_bad_cut_files_through_the_command_line(tmp_path, capsys):
    cuts = tmp_path / "c.json"
    cuts.write_text('{"format": "roughnav-cuts", "version": 1, "method": "md_global", '
                    '"attributes": [{"name": "petal_length", "cuts": [2, 1]}]}')
    code, _, err = run(["reduce", str(IRIS), "--cuts", str(cuts)], capsys)
    assert code == 2 and "attributes[0].cuts[1]: must exceed the cut before" in err
    with pytest.raises(ConfigError):
        Discretizer("nope").fit([[1.0]], [0])


def test_the_docs_example(tmp_path, capsys):
    doc = (Path(__file__).parents[2] / "docs" / "roughsets.md").read_text(encoding="utf-8")
    section = doc.split("### Discretising a table")[1].split("\n## ")[0]
    block = section.split("```python")[1].split("```")[0]
    block = block.replace('"iris.csv"', repr(str(IRIS))).replace('"new.csv"', repr(str(IRIS)))
    block = block.replace('"cuts.json"', repr(str(tmp_path / "cuts.json")))
    ns = {"DecisionTable": DecisionTable, "Discretizer": Discretizer}
    exec(block, ns)  # the documented snippet, as written
    assert ns["t"].labels[2] == ("(-inf, 2.45)", "[2.45, 4.95)", "[4.95, inf)")
    assert ns["t2"].rows() == ns["t"].rows()
    session = section.split("On the command line")[1].split("```")[1].strip().split("\n")
    command = session[0].removeprefix("$ roughnav ").split()
    code, out, _ = run([command[0], str(IRIS), *command[2:-2]], capsys)
    assert code == 0
    for line in session[1:-1]:
        assert line.replace("iris.csv", str(IRIS)) in out

"""Missing values (issue 11, point 2): the strategies against plain references, the tables built
with them, and one line counting every missing cell."""

import re
from collections import Counter

import numpy as np
import pandas as pd
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from roughnav.cli import main
from roughnav.errors import ConfigError, InputError
from roughnav.roughsets import DecisionTable, MissingValues, complete
from roughnav.roughsets.preprocess.missing import R_NAMES, STRATEGIES, check_strategy


# ------------------------------------------------------------------ references, cell by cell
def ref_mode(values):
    """Most common known value, the smallest on a tie; -1 if none."""
    c = Counter(v for v in values if v >= 0)
    if not c:
        return -1
    top = max(c.values())
    return min(v for v, k in c.items() if k == top)


def ref_distance(u, v):
    return sum(1 for a, b in zip(u, v, strict=True) if a != b or a < 0 or b < 0)


def ref_closest(x, y, concept):
    out = x.copy()
    for i, j in zip(*np.nonzero(x < 0), strict=True):
        cands = [k for k in range(len(x)) if k != i and x[k, j] >= 0]
        if concept:
            same = [k for k in cands if y[k] == y[i]]
            cands = same or cands
        best = min(cands, key=lambda k: (ref_distance(x[i], x[k]), k))
        out[i, j] = x[best, j]
    return out


@st.composite
def coded_tables(draw):
    n = draw(st.integers(2, 14))
    m = draw(st.integers(1, 4))
    x = np.array(draw(st.lists(st.lists(st.integers(-1, 2), min_size=m, max_size=m),
                               min_size=n, max_size=n)))
    for j in range(m):  # every attribute keeps a known value, so each strategy can fill it
        if (x[:, j] < 0).all():
            x[0, j] = 0
    y = np.array(draw(st.lists(st.integers(0, 2), min_size=n, max_size=n)))
    return x, y


@settings(max_examples=60, deadline=None)
@given(coded_tables())
def test_each_strategy_is_its_plain_definition(data):
    x, y = data
    miss = x < 0
    done = complete(x, y, "most_common")
    want = x.copy()
    for j in range(x.shape[1]):
        want[miss[:, j], j] = ref_mode(x[:, j])
    assert (done.codes == want).all() and done.filled == miss.sum()

    done = complete(x, y, "concept_most_common")
    want = x.copy()
    for i, j in zip(*np.nonzero(miss), strict=True):
        mode = ref_mode(x[y == y[i], j])
        want[i, j] = mode if mode >= 0 else ref_mode(x[:, j])
    assert (done.codes == want).all()

    assert (complete(x, y, "global_closest_fit").codes == ref_closest(x, y, False)).all()
    assert (complete(x, y, "concept_closest_fit").codes == ref_closest(x, y, True)).all()

    done = complete(x, y, "delete")
    assert done.rows.tolist() == [i for i in range(len(x)) if not miss[i].any()]
    assert (done.codes == x[done.rows]).all() and done.filled == 0

    cards = x.max(axis=0) + 1
    done = complete(x, y, "keep", cards=cards)
    assert (done.codes == np.where(miss, cards, x)).all()


def test_new_objects_are_filled_from_the_training_ones():
    x = np.array([[0, 1], [0, 1], [1, 0], [-1, 0]])
    y = np.array([0, 0, 1, 1])
    mv = MissingValues("concept_most_common")
    assert mv.fit_complete(x, y).codes[3].tolist() == [1, 0]  # class 1's value
    assert mv.transform([[-1, 1]]).tolist() == [[0, 1]]  # no decision: the global mode
    mv = MissingValues("global_closest_fit")
    mv.fit_complete(x, y)
    assert mv.transform([[-1, 0], [1, -1]]).tolist() == [[1, 0], [1, 0]]
    mv = MissingValues("keep")
    mv.fit_complete(x, y, cards=[2, 2])
    assert mv.transform([[-1, 0]]).tolist() == [[2, 0]]
    mv = MissingValues("delete")
    mv.fit_complete(x, y)
    assert mv.transform([[-1, 0]]).tolist() == [[-1, 0]]
    with pytest.raises(ConfigError, match="not fitted"):
        MissingValues().transform(x)


def test_names_errors_and_what_cannot_be_filled():
    assert {check_strategy(r) for r in R_NAMES} <= set(STRATEGIES)
    assert check_strategy("mostCommonValResConcept") == "concept_most_common"
    with pytest.raises(ConfigError, match="unknown missing-value strategy 'mean'"):
        check_strategy("mean")
    x = np.array([[0, -1], [1, -1]])
    with pytest.raises(InputError, match="column 'a1': every value is missing"):
        complete(x, [0, 1], "most_common")
    with pytest.raises(InputError, match="only strategy 'delete' drops them"):
        complete(np.array([[0], [1]]), [0, -1], "most_common")
    assert complete(np.array([[0], [1]]), [0, -1], "delete").rows.tolist() == [0]
    with pytest.raises(InputError, match="needs the decisions"):
        complete(x, None, "concept_closest_fit")


# ------------------------------------------------------------------ tables
VOTES = "a,b,c,d\n1,x,?,yes\n1,?,p,no\n2,y,q,yes\n?,y,q,no\n2,x,p,yes\n3,?,q,no\n"


def test_one_line_counts_every_missing_cell(tmp_path):
    p = tmp_path / "t.csv"
    p.write_text(VOTES)
    with pytest.raises(InputError) as err:
        DecisionTable.from_file(p, decision="d", na=["", "?"])
    msg = str(err.value)
    # the first in row order is line 2's c, though column a and b come first
    assert msg.startswith(f"{p}: line 2, column 'c': missing value ('?'); 4 missing cells in "
                          "3 columns (a: 1, b: 2, c: 1); missing-value tokens: the empty cell, '?'")
    assert "--missing" in msg and "concept_closest_fit" in msg and "\n" not in msg
    p.write_text("a,d\n1,0\n,1\n")
    with pytest.raises(InputError) as err:
        DecisionTable.from_file(p)
    assert "line 3, column 'a': missing value (empty cell), the only one" in str(err.value)


def test_tables_with_each_strategy(tmp_path):
    p = tmp_path / "t.csv"
    p.write_text(VOTES)

    def read(strategy):
        return DecisionTable.from_file(p, decision="d", na=["", "?"], missing=strategy)

    t = read("keep")
    assert t.labels == ((1, 2, 3, "?"), ("?", "x", "y"), ("?", "p", "q"))  # sorted label order
    assert t.row(3)["a"] == "?" and t.row(1)["b"] == "?"
    t = read("delete")
    assert t.n_objects == 2 and [r["a"] for r in t.rows()] == [2, 2]
    assert t.labels[0] == (2,)  # labels no object shows any more are gone
    t = read("most_common")
    assert [r["b"] for r in t.rows()] == ["x", "x", "y", "y", "x", "x"]  # x and y tie: x
    t = read("concept_most_common")
    assert [r["b"] for r in t.rows()] == ["x", "y", "y", "y", "x", "y"]  # 'no' objects: y
    p.write_text("a,b,d\n1,?,0\n2,,1\n")  # '?' a label, the empty cell missing
    with pytest.raises(InputError, match="has the label '\\?' and also missing cells"):
        DecisionTable.from_file(p, decision="d", missing="keep")
    p.write_text("a,d\n1,x\n2,\n")
    with pytest.raises(InputError, match="line 3, column 'd' \\(the decision\\): missing value"):
        DecisionTable.from_file(p, missing="most_common")
    assert DecisionTable.from_file(p, missing="delete").n_objects == 1


def test_frames_and_rows_mark_missing_values_alike():
    df = pd.DataFrame({
        "a": pd.array([1, pd.NA, 2, 2], dtype="Int64"),
        "b": ["x", None, "y", np.nan],
        "c": [1.0, np.nan, 2.0, 1.0],
        "d": [0, 1, 1, 0],
    })
    with pytest.raises(InputError) as err:
        DecisionTable.from_dataframe(df, decision="d")
    assert "row 2, column 'a': missing value (null); 4 missing cells in 3 columns (a: 1, b: 2, c: 1)" \
        in str(err.value)
    t = DecisionTable.from_dataframe(df, decision="d", missing="delete")
    assert t.n_objects == 2
    rows = [(1, pd.NA, 0), (2, "x", 1), (None, "x", 0)]  # pd.NA among Python values
    with pytest.raises(InputError, match=r"row 1, column 'b': missing value .*2 missing cells"):
        DecisionTable.from_rows(rows, ["a", "b", "d"])
    t = DecisionTable.from_rows(rows, ["a", "b", "d"], missing="most_common")
    assert [r["b"] for r in t.rows()] == ["x", "x", "x"] and t.row(2)["a"] == 1


def test_cli_missing(tmp_path, capsys):
    p = tmp_path / "t.csv"
    p.write_text(VOTES)
    with pytest.raises(SystemExit) as exc:
        main(["reduce", str(p), "-d", "d", "--na", "?", "--missing", "conceptClosestFit"])
    out = capsys.readouterr().out
    assert exc.value.code == 0
    assert "missing values: 4 cells (a: 1, b: 2, c: 1); 4 cells filled by concept_closest_fit" in out
    for args, needle in (([], "4 missing cells in 3 columns"),
                         (["--missing", "mean"], "unknown missing-value strategy 'mean'")):
        with pytest.raises(SystemExit) as exc:
            main(["reduce", str(p), "-d", "d", "--na", "?", *args])
        err = capsys.readouterr().err
        assert exc.value.code == 2 and needle in err and err.count("\n") == 1


def test_the_docs_strategy_table_and_worked_example(tmp_path, capsys):
    from pathlib import Path

    import roughnav.roughsets.missing as mv

    doc = (Path(__file__).parents[2] / "docs" / "roughsets.md").read_text(encoding="utf-8")
    section = doc.split("### Missing values")[1].split("\n## ")[0]
    rows = dict(re.findall(r"^\| `(\w+)`(?: \(default\))? \|[^|]*\|\s*`?(\w*)`?\s*\|$", section, re.M))
    assert list(rows) == list(mv.STRATEGIES)
    assert {r: o for o, r in rows.items() if r} == mv.R_NAMES
    flu = tmp_path / "flu.csv"  # R's example table of ?MV.missingValueCompletion
    flu.write_text("Temp,Headache,Nausea,Flu\n100.2,,no,yes\n102.6,yes,yes,yes\n,no,no,no\n"
                   "99.6,yes,yes,yes\n99.8,,yes,no\n96.4,yes,no,no\n96.6,no,yes,no\n,yes,,yes\n")
    shown = section.split("```bash")[1].split("```")[0].split()
    with pytest.raises(SystemExit):
        main([*shown[1:2], str(flu), *shown[3:]])
    out = capsys.readouterr().out
    for line in section.split("```bash")[1].split("```\n")[1].split("```")[0].strip("\n").split("\n"):
        assert line in out
    refusal = section.split("The refusal names")[1].split("```")[1].strip()
    with pytest.raises(SystemExit):
        main(["reduce", str(flu), "-d", "Flu", "--discretize", "md"])
    assert capsys.readouterr().err.strip() == refusal.replace("flu.csv", str(flu))

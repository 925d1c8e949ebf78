"""Discretisation: properties of the cuts, the MD heuristic's defining property, strict JSON."""

import json
from itertools import combinations
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from roughnav.errors import ConfigError, InputError
from roughnav.roughsets import DecisionTable, is_consistent
from roughnav.roughsets.preprocess.discretize import (
    METHODS,
    Discretizer,
    boundary_cuts,
    interval_labels,
    md_scores,
)


@st.composite
def numeric_tables(draw, consistent=False):
    """Float columns with ties (values k/2, k in 0..6, or wider draws) and decision labels."""
    n = draw(st.integers(1, 30))
    m = draw(st.integers(1, 4))
    values = st.one_of(st.integers(0, 6).map(lambda k: k / 2), st.floats(-1e6, 1e6))
    x = np.asarray(draw(st.lists(st.lists(values, min_size=m, max_size=m), min_size=n, max_size=n)))
    y = draw(st.lists(st.integers(0, 2), min_size=n, max_size=n))
    if consistent:
        seen: dict = {}
        y = [seen.setdefault(tuple(r), v) for r, v in zip(x.tolist(), y, strict=True)]
    return x, np.asarray(y)


def _table(codes, y):
    return DecisionTable.from_arrays(codes, y)


@settings(deadline=None)
@given(numeric_tables(), st.sampled_from(list(METHODS)), st.integers(1, 6))
def test_cuts_sorted_strictly_inside_and_transform_monotone(data, method, bins):
    x, y = data
    d = Discretizer(method, bins=bins).fit(x, y)
    for j, c in enumerate(d.cuts_):
        assert np.all(np.diff(c) > 0)
        for cut in c:  # strictly inside the range: some training value on either side
            below, above = x[:, j][x[:, j] < cut], x[:, j][x[:, j] >= cut]
            assert below.size and above.size
            top = x[:, j].max()
            assert cut < top or np.nextafter(below.max(), np.inf) == top == cut  # adjacent floats
            if method != "equal_width":  # data-driven cuts lie between two training values
                assert cut < above.min() or np.nextafter(below.max(), np.inf) == above.min() == cut
    codes = d.transform(x)
    for j in range(x.shape[1]):
        order = np.argsort(x[:, j], kind="stable")
        assert np.all(np.diff(codes[order, j]) >= 0)  # monotone in the value
        assert codes[:, j].min() >= 0 and codes[:, j].max() <= d.cuts_[j].size
        assert len(d.interval_labels(j)) == d.cuts_[j].size + 1
    # new data beyond the training range lands in the outer intervals
    lo, hi = x.min(axis=0) - 1e7, x.max(axis=0) + 1e7
    outer = d.transform(np.vstack([lo, hi]))
    assert outer[0].tolist() == [0] * x.shape[1]
    assert outer[1].tolist() == [c.size for c in d.cuts_]


@settings(deadline=None)
@given(numeric_tables(consistent=True))
def test_global_md_keeps_a_consistent_table_consistent(data):
    x, y = data
    codes = Discretizer("md_global").fit_transform(x, y)
    assert is_consistent(_table(codes, y))


@given(numeric_tables())
def test_md_scores_count_the_discerned_conflicting_pairs(data):
    x, y = data
    col = x[:, 0]
    cls = (x[:, -1] > np.median(x[:, -1])).astype(np.int64)  # some partition
    cuts = boundary_cuts(col, y)
    want = [
        sum(
            1
            for i, j in combinations(range(len(y)), 2)
            if cls[i] == cls[j] and y[i] != y[j] and (col[i] < c) != (col[j] < c)
        )
        for c in cuts
    ]
    assert md_scores(col, cls, y, 3, cuts).tolist() == want


def test_cut_between_adjacent_floats():
    a = 1.0
    b = float(np.nextafter(a, 2.0))
    d = Discretizer("md_global").fit(np.array([[a], [b]]), [0, 1])
    assert d.cuts_[0].tolist() == [b] and d.transform([[a], [b]]).ravel().tolist() == [0, 1]


def test_small_examples_and_labels():
    x = np.array([[1.0], [2.0], [3.0], [4.0]])
    d = Discretizer("md_global").fit(x, ["a", "a", "b", "b"], names=["v"])
    assert d.cuts_[0].tolist() == [2.5] and d.attributes_ == ("v",)
    assert d.transform([[2.5], [2.4999], [-10.0], [99.0]]).ravel().tolist() == [1, 0, 0, 1]
    assert d.transform_labels([[0.0], [3.0]]).ravel().tolist() == ["(-inf, 2.5)", "[2.5, inf)"]
    assert interval_labels([4.3, 5.1]) == ["(-inf, 4.3)", "[4.3, 5.1)", "[5.1, inf)"]
    assert interval_labels([1.00001, 1.00002])[1] == "[1.00001, 1.00002)"
    assert interval_labels([]) == ["(-inf, inf)"]
    eq = Discretizer("equal_width", bins=4).fit(np.array([[0.0], [8.0]]))
    assert eq.cuts_[0].tolist() == [2.0, 4.0, 6.0]
    q = Discretizer("quantiles", bins=2).fit(np.array([[1.0], [1.0], [5.0], [5.0]]))
    assert q.cuts_[0].tolist() == [3.0]
    q = Discretizer("quantiles", bins=2).fit(np.array([[1.0], [1.0], [1.0], [5.0], [7.0]]))
    assert q.cuts_[0].tolist() == []  # the median is the minimum: nothing lies below it
    q = Discretizer("quantiles", bins=2).fit(np.array([[1.0], [2.0], [2.0], [5.0]]))
    assert q.cuts_[0].tolist() == [1.5]  # the median 2.0 is a value: the cut moves below it
    # md_local: at most max_cuts per attribute, the best first
    xs = np.arange(8.0).reshape(-1, 1)
    loc = Discretizer("md_local", max_cuts=1).fit(xs, [0, 0, 0, 0, 1, 1, 0, 0])
    assert loc.cuts_[0].tolist() == [3.5]


def test_missing_and_infinite_values():
    x = np.array([[1.0, 2.0], [np.nan, 3.0], [2.0, np.nan]])
    with pytest.raises(InputError, match=r"row 2, column 'a0': missing value \(NaN\); 2 missing "
                       r"cells in 2 columns \(a0: 1, a1: 1\); with missing=\"keep\""):
        Discretizer("equal_width").fit(x)
    with pytest.raises(InputError, match="row 1, column 'b': infinite value inf"):
        Discretizer("equal_width").fit([[np.inf, 0.0]], names=["b", "c"])
    d = Discretizer("equal_width", bins=2, missing="keep").fit(x)
    assert d.transform(x).tolist() == [[0, 0], [-1, 1], [1, -1]]
    assert d.transform_labels(x)[1, 0] == "NaN"
    with pytest.raises(InputError, match="expected 2 columns"):
        d.transform([[1.0]])
    g = Discretizer("md_global", missing="keep").fit(x, [0, 1, 1])
    assert len(g.cuts_) == 2


@pytest.mark.parametrize(
    ("kwargs", "needle"),
    [
        ({"method": "md"}, "unknown discretisation method 'md'"),
        ({"bins": 0}, "bins must be a positive integer"),
        ({"max_cuts": 1.5}, "max_cuts must be"),
        ({"missing": "drop"}, "missing must be"),
    ],
)
def test_bad_parameters(kwargs, needle):
    with pytest.raises(ConfigError, match=needle):
        Discretizer(**kwargs).fit([[1.0], [2.0]], [0, 1])


def test_needs_labels_and_fit():
    with pytest.raises(InputError, match="needs the decision labels"):
        Discretizer("md_global").fit([[1.0]])
    with pytest.raises(ConfigError, match="not fitted"):
        Discretizer().transform([[1.0]])


@settings(deadline=None)
@given(numeric_tables(), st.sampled_from(list(METHODS)))
def test_json_round_trip(tmp_path_factory, data, method):
    x, y = data
    d = Discretizer(method).fit(x, y, names=[f"c{j}" for j in range(x.shape[1])])
    path = tmp_path_factory.mktemp("cuts") / "cuts.json"
    d.to_json(path)
    back = Discretizer.from_json(path)
    assert back.method == method and back.attributes_ == d.attributes_
    assert all(np.array_equal(a, b) for a, b in zip(back.cuts_, d.cuts_, strict=True))
    assert np.array_equal(back.transform(x), d.transform(x))


GOOD = {
    "format": "roughnav-cuts",
    "version": 1,
    "method": "md_global",
    "attributes": [{"name": "a", "cuts": [1.0, 2.0]}],
}


@pytest.mark.parametrize(
    ("text", "needle"),
    [
        ("", "invalid JSON at line 1"),
        ("[]", "top level must be a JSON object"),
        (json.dumps({**GOOD, "extra": 1}), "'extra': unknown key"),
        (json.dumps({**GOOD, "format": "x"}), "format: must be 'roughnav-cuts'"),
        (json.dumps({**GOOD, "version": 2}), "version: must be 1"),
        (json.dumps({**GOOD, "method": "x"}), "method: must be one of"),
        (json.dumps({**GOOD, "attributes": []}), "attributes: must be a non-empty list"),
        (json.dumps({**GOOD, "attributes": [3]}), "attributes[0]: must be an object"),
        (json.dumps({**GOOD, "attributes": [{"name": "", "cuts": []}]}), "attributes[0].name"),
        (json.dumps({**GOOD, "attributes": [{"name": "a", "cuts": [1], "x": 0}]}), "attributes[0].x"),
        (json.dumps({**GOOD, "attributes": [{"name": "a", "cuts": [2.0, 1.0]}]}), "attributes[0].cuts[1]"),
        (json.dumps({**GOOD, "attributes": [{"name": "a", "cuts": ["1"]}]}), "attributes[0].cuts[0]"),
        ('{"format": "roughnav-cuts", "version": 1, "method": "md_global", '
         '"attributes": [{"name": "a", "cuts": [NaN]}]}', "NaN is not a number"),
        (json.dumps({**GOOD, "attributes": [{"name": "a", "cuts": []}, {"name": "a", "cuts": []}]}),
         "attributes[1].name: duplicate"),
    ],
)
def test_bad_cuts_files_are_one_line(tmp_path, text, needle):
    p = tmp_path / "cuts.json"
    p.write_text(text)
    with pytest.raises(InputError) as err:
        Discretizer.from_json(p)
    msg = str(err.value)
    assert msg.startswith(f"{p}: ") and needle in msg and "\n" not in msg


def test_unreadable_cuts_files(tmp_path):
    with pytest.raises(InputError, match="file not found"):
        Discretizer.from_json(tmp_path / "nope.json")
    with pytest.raises(InputError, match="is a folder, not a cuts file"):
        Discretizer.from_json(tmp_path)
    (tmp_path / "bin.json").write_bytes(b"\xff\xfe")
    with pytest.raises(InputError, match="cannot read as UTF-8 text"):
        Discretizer.from_json(tmp_path / "bin.json")


# ------------------------------------------------------------- iris, and the docs' example
def _iris():
    """Fisher's iris (UCI), as scikit-learn ships it: 150 × 4 floats and the species."""
    lines = (Path(__file__).parent / "data" / "iris.csv").read_text().splitlines()
    names = lines[0].split(",")[:4]
    rows = [ln.split(",") for ln in lines[1:]]
    return np.array([[float(v) for v in r[:4]] for r in rows]), np.array([r[4] for r in rows]), names


def test_docs_example_on_iris(tmp_path):
    x, y, names = _iris()
    doc = (Path(__file__).parents[2] / "docs" / "roughsets.md").read_text()
    block = doc.split("### Discretisation")[1].split("```python")[1].split("```")[0]
    block = block.replace('"cuts.json"', repr(str(tmp_path / "cuts.json")))
    ns = {"X": x, "y": y, "names": names, "X_new": x}
    exec(block, ns)  # the documented snippet, as written
    d = ns["d"]
    assert [c.size for c in d.cuts_] == [1, 2, 2, 2]
    assert np.concatenate(d.cuts_).tolist() == pytest.approx([6.05, 2.25, 3.05, 2.45, 4.95, 1.65, 1.75])
    assert d.interval_labels(2) == ["(-inf, 2.45)", "[2.45, 4.95)", "[4.95, inf)"]
    raw = np.column_stack([np.unique(x[:, j], return_inverse=True)[1] for j in range(4)])
    species = np.unique(y, return_inverse=True)[1]
    assert is_consistent(_table(raw, species)) and is_consistent(_table(d.transform(x), species))

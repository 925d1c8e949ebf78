"""The encoder's two ways with text (in Python for small dictionaries, with pyarrow.compute for
large ones) give the same columns, and numbers read the same way the labels are read."""

import numpy as np
import pyarrow as pa
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from roughnav.errors import InputError
from roughnav.roughsets.io import read as tio

CELLS = st.sampled_from(["1", "01", "-3", "+2", "1.0", "2.5", "1e3", " 7 ", "x", "é", "", "?",
                         "NaN", "10", "9", "-0", "9223372036854775808", " 4\t"])


def _encode(values, na, labels, *, python):
    arr = pa.array(values, pa.string())
    old = tio.PY_TEXTS_MAX
    tio.PY_TEXTS_MAX = 10**9 if python else -1
    try:
        col = tio.encode(arr, "a", na=na, labels=labels, where="", place=lambda i: f"row {i + 1}")
        return col.codes.tolist(), col.labels, col.missing
    except InputError as err:
        return str(err)
    finally:
        tio.PY_TEXTS_MAX = old


def _numbers(values, na, *, python):
    old = tio.PY_TEXTS_MAX
    tio.PY_TEXTS_MAX = 10**9 if python else -1
    try:
        col = tio.numbers(pa.array(values, pa.string()), "a", na=na, where="",
                          place=lambda i: f"row {i + 1}")
        return None if col is None else (np.nan_to_num(col.values, nan=-99).tolist(), col.missing)
    finally:
        tio.PY_TEXTS_MAX = old


@settings(max_examples=150, deadline=None)
@given(st.lists(st.one_of(CELLS, st.none()), min_size=1, max_size=12),
       st.sampled_from([{""}, {"", "?"}, {"NaN"}]), st.sampled_from(["strings", "numbers"]))
def test_python_and_compute_paths_agree(values, na, labels):
    assert _encode(values, na, labels, python=True) == _encode(values, na, labels, python=False)
    assert _numbers(values, na, python=True) == _numbers(values, na, python=False)


def test_numbers_of_each_column_type():
    place = lambda i: f"row {i + 1}"  # noqa: E731
    col = tio.numbers(pa.array(["1.5", " 2", "?", None]), "a", na={"", "?"}, where="", place=place)
    assert col.values[:2].tolist() == [1.5, 2.0] and np.isnan(col.values[2:]).all()
    assert col.missing == "?"
    assert tio.numbers(pa.array(["1.5", "x"]), "a", where="", place=place) is None
    col = tio.numbers(pa.array([1, None, 3]), "a", where="", place=place)
    assert col.values[0] == 1 and np.isnan(col.values[1]) and col.missing == "null"
    col = tio.numbers(pa.array(["2.5", "1.0", "2.5"]).dictionary_encode(), "a", where="", place=place)
    assert col.values.tolist() == [2.5, 1.0, 2.5]


def test_python_values_become_the_same_arrays():
    for values in ([1, None, 3], [1.0, float("nan"), 2], ["a", None, "b"], [True, False], [None]):
        arr = tio.python_column(values)
        assert arr.to_pylist() == [None if v is None or v != v else v for v in values]
    assert tio.python_column([1, "a"]) is None and tio.python_column([2**70]) is None
    assert tio.python_column([object()]) is None


def test_chunked_columns_are_one_column():
    parts = pa.chunked_array([pa.array(["b", "a"]).dictionary_encode(),
                              pa.array(["c", "a"]).dictionary_encode()])
    col = tio.encode(parts, "a", where="", place=lambda i: f"row {i + 1}")
    assert col.labels == ("a", "b", "c") and col.codes.tolist() == [1, 0, 2, 0]
    with pytest.raises(InputError, match=r"row 2, column 'a': continuous value 0\.5"):
        tio.encode(pa.array([1.0, 0.5]), "a", where="", place=lambda i: f"row {i + 1}")

"""Row keys and label encoding: the quick paths give what the plain definitions give."""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from roughnav.roughsets.basic.concepts import class_ids, row_keys
from roughnav.roughsets.rules.voting import encode_labels, normalize_label

# wide rows of codes from -1 (unknown) up to large radices, with repeated rows
ROWS = st.integers(1, 40).flatmap(lambda m: hnp.arrays(
    np.int64, st.tuples(st.integers(1, 60), st.just(m)),
    elements=st.one_of(st.integers(-1, 2), st.integers(-1, 10**6))))


@settings(max_examples=200, deadline=None)
@given(ROWS, st.data())
def test_row_keys_are_equal_exactly_for_equal_rows(codes, data):
    dup = data.draw(st.lists(st.tuples(st.integers(0, codes.shape[0] - 1),
                                       st.integers(0, codes.shape[0] - 1)), max_size=20))
    for i, j in dup:
        codes[i] = codes[j]
    key = row_keys(codes)
    same_rows = (codes[:, None, :] == codes[None, :, :]).all(axis=2)
    assert np.array_equal(key[:, None] == key[None, :], same_rows)
    ids, k = class_ids(codes, list(range(codes.shape[1])))
    assert np.array_equal(ids[:, None] == ids[None, :], same_rows)
    assert k == len({tuple(r) for r in codes.tolist()})
    assert ids[0] == 0 and np.all(np.diff(np.maximum.accumulate(ids)) <= 1)  # first appearance


CELL = st.one_of(st.sampled_from(["1", "01", "x", "", "?", " a", "é", "1.0"]), st.text(max_size=3))


@settings(max_examples=200, deadline=None)
@given(st.lists(CELL, min_size=1, max_size=50), st.booleans())
def test_text_columns_encode_as_their_normalised_labels(cells, mixed):
    col = np.array(cells + ([1] if mixed else []), dtype=object)  # mixed: not text only
    codes, labels = encode_labels(col)
    norm = [normalize_label(v) for v in col.tolist()]
    for c, n in zip(codes.tolist(), norm, strict=True):
        assert (c == -1) if n is None else labels[c] == n
    assert len(set(labels)) == len(labels)


@settings(max_examples=100, deadline=None)
@given(st.lists(st.text(alphabet="ab1 ?", max_size=2), min_size=1, max_size=30))
def test_text_as_objects_or_as_a_numpy_text_array_gets_the_same_codes(cells):
    codes, labels = encode_labels(np.array(cells, dtype=object))
    codes_u, labels_u = encode_labels(np.array(cells, dtype=str))
    assert codes.tolist() == codes_u.tolist() and labels == labels_u

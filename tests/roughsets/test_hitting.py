"""The minimal-hitting-set and absorption kernels (issue 20: their one home is
roughnav.roughsets._compiled.hitting, with the Python drivers in reducts.discernibility) against
brute force: every variant gives exactly the inclusion-minimal sets."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from roughnav.roughsets._compiled import hitting as H
from roughnav.roughsets.reducts import discernibility as disc

N = 9  # elements: brute force over all 2^9 sets


def brute_minimal_hitting(clauses: list[int]) -> list[int]:
    hit = [s for s in range(1 << N) if all(s & c for c in clauses)]
    return sorted(s for s in hit if not any(t != s and t & s == t for t in hit))


def brute_absorbed(masks: list[int]) -> list[int]:
    ms = set(masks)
    return sorted(m for m in ms if not any(k != m and k & m == k for k in ms))


def words(masks: list[int]) -> np.ndarray:
    return np.asarray(masks, dtype=np.uint64).reshape(-1, 1)


clause_lists = st.lists(st.integers(1, (1 << N) - 1), min_size=1, max_size=25, unique=True)


@settings(max_examples=150, deadline=None)
@given(clause_lists)
def test_every_hitting_set_variant_is_brute_force(clauses):
    want = brute_minimal_hitting(clauses)
    arr = np.asarray(clauses, dtype=np.int64)
    sub = np.zeros(1 << max(0, N - 6), dtype=np.uint64)
    hits = np.zeros_like(sub)
    assert H.bitmap_minimal_sets(arr, arr.size, N, sub, hits).tolist() == want
    assert H.mmcs_minimal_sets(H.absorb_masks(arr)).tolist() == want
    bitmap = np.zeros(1 << N, dtype=bool)
    bitmap[clauses] = True
    assert sorted(int(v) for v in disc.minimal_hitting_sets_bitmap(bitmap, N)) == want
    assert sorted(disc.minimal_hitting_sets_berge(disc.absorb_masks(arr), max_sets=10**6,
                                                  deadline=None)) == want
    hs = disc.minimal_hitting_sets_words(disc.absorb_words(words(clauses)), N)
    assert hs.complete and sorted(disc.word_int(r) for r in hs.sets) == want


@settings(max_examples=150, deadline=None)
@given(clause_lists)
def test_every_absorption_variant_is_brute_force(masks):
    want = brute_absorbed(masks)
    arr = np.asarray(masks, dtype=np.int64)
    assert sorted(H.absorb_masks(arr).tolist()) == want
    assert sorted(disc.absorb_masks(arr)) == want
    assert sorted(disc.word_int(r) for r in H.absorb_words(words(masks))) == want
    bitmap = np.zeros(1 << N, dtype=bool)
    bitmap[masks] = True
    assert sorted(int(v) for v in disc.absorb_bitmap(bitmap, N)) == want


@settings(max_examples=100, deadline=None)
@given(st.integers(0, 2**64 - 1))
def test_the_one_popcount(x):
    assert int(H.popcount64(np.uint64(x))) == bin(x).count("1")

"""Wide tables: exact search past 63 attributes, partial outcomes, the core from entries, greedy
quality measures and ε-approximate reducts — each against today's code path or a brute force."""

import math
import time
from itertools import combinations, product

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from roughnav.errors import ConfigError
from roughnav.roughsets import DecisionTable, all_reducts, core, greedy_reduct, is_reduct
from roughnav.roughsets._compiled import partition as _kernels
from roughnav.roughsets.reducts import discernibility as disc
from roughnav.roughsets.reducts.discernibility import method_labels
from roughnav.roughsets.reducts.search import (
    ReductSearchStopped,
    _core_by_entries,
    _core_by_removal,
    search_reducts,
)
from tests.roughsets.test_properties import METHODS, _brute_reducts, tables


# ------------------------------------------------------------- today's code paths, kept as oracles
def _berge_reducts(t, method):
    """The exact search of earlier releases beyond the bitmap path (one-word entries, Berge)."""
    _, masks = disc.entry_bitsets(t, method)
    found = disc.minimal_hitting_sets_berge(disc.absorb_masks(masks), max_sets=10**6, deadline=None)
    return sorted((sorted(disc.mask_names(v, t.conditions)) for v in found), key=lambda r: (len(r), r))


def _greedy_today(t, method):
    """Earlier releases' greedy_reduct (serial), step by step on the same kernels."""
    from roughnav.roughsets.reducts.search import _Scorer

    sc = _Scorer(t, method)
    state = _kernels.start_state(sc.lab, sc.nlab, sc.mode)
    retired, pairs = int(state[0]), int(state[1])
    chosen, states = [], [(retired, pairs, *state[2:])]
    while (retired, pairs) != sc.target:
        _, _, cls, obj, alab, k = states[-1]
        cand = np.asarray([a for a in range(sc.m) if a not in chosen], dtype=np.int64)
        scores = _kernels.score_candidates(cls, k, obj, alab, sc.codes_t, sc.cards, sc.nlab, sc.mode, cand)
        a = int(cand[int(np.argmin(scores) if sc.mode == 1 else np.argmax(scores))])
        col, v = sc.codes_t[a], int(sc.cards[a])
        r, p, *rest = _kernels.split(cls, k, obj, alab, col, v, sc.nlab, sc.mode, True)
        retired += int(r)
        pairs = int(p) if rest[1].shape[0] else 0
        chosen.append(a)
        states.append((retired, pairs, *rest))
    for i in range(len(chosen) - 1, -1, -1):
        if sc.preserves(chosen[:i] + chosen[i + 1 :]):
            del chosen[i]
    return sorted(t.conditions[c] for c in chosen)


def _widened(t, copies):
    """The table with attribute j repeated copies[j] times (names a{j}_{c})."""
    cols, names = [], []
    for j, k in enumerate(copies):
        for c in range(k):
            cols.append(t.codes[:, j])
            names.append(f"a{j}_{c}")
    return DecisionTable.from_arrays(np.column_stack(cols), np.asarray(t.dcodes), names)


def _expected_widened(base_reducts, copies):
    """Reducts of the widened table: each base reduct with every attribute replaced by one of its
    copies (copies are indiscernible, so they are interchangeable and never needed twice)."""
    out = []
    for red in base_reducts:
        js = [int(a[1:]) for a in red]
        for pick in product(*[range(copies[j]) for j in js]):
            out.append(sorted(f"a{j}_{c}" for j, c in zip(js, pick, strict=True)))
    return sorted(out, key=lambda r: (len(r), r))


# ------------------------------------------------------------- exact search
@settings(max_examples=40, deadline=None)
@given(tables(max_rows=12, max_attrs=4), st.sampled_from(METHODS), st.integers(0, 2**31))
def test_wide_exact_search_matches_brute_force(t, method, seed):
    # the base table has at most 4 attributes (brute force); copies widen it to 23..130
    # columns, through the one-word (<= 63) and the multi-word (> 63) paths. One attribute takes
    # most copies, so the number of reducts stays small.
    rng = np.random.default_rng(seed)
    m = len(t.conditions)
    copies = rng.integers(1, 4, size=m)
    copies[rng.integers(0, m)] += int(rng.integers(23, 131)) - int(copies.sum())
    wide = _widened(t, copies.tolist())
    got = all_reducts(wide, method, time_limit=None)
    assert got == _expected_widened(_brute_reducts(t, method), copies)
    assert core(wide, method) == _core_by_removal(wide, method)
    assert greedy_reduct(wide, method) in got


@settings(max_examples=15, deadline=None)
@given(st.integers(23, 30), st.integers(6, 24), st.sampled_from(METHODS), st.integers(0, 2**31))
def test_one_word_search_equals_berge(m, n, method, seed):
    # columns are copies or sums of three base columns: structure, but not too many reducts
    rng = np.random.default_rng(seed)
    base = rng.integers(0, 3, size=(n, 3))
    i, j, c = rng.integers(0, 3, size=m), rng.integers(0, 3, size=m), rng.integers(0, 2, size=m)
    x = (base[:, i] + c * base[:, j]) % 3
    t = DecisionTable.from_arrays(x, (base[:, 0] + rng.integers(0, 2, size=n)) % 3)
    assert all_reducts(t, method, time_limit=None) == _berge_reducts(t, method)
    _, masks = disc.entry_bitsets(t, method)  # the function: compiled absorption = Python's
    old = {disc.mask_names(v, t.conditions) for v in disc.absorb_masks(masks)}
    assert set(disc.discernibility_function(t, method).clauses) == old


@settings(max_examples=60, deadline=None)
@given(st.integers(1, 9), st.lists(st.integers(1, 511), max_size=14), st.integers(0, 2**31))
def test_mmcs_equals_bitmap_on_random_hypergraphs(m, raw, seed):
    masks = sorted({v & ((1 << m) - 1) for v in raw} - {0})
    bitmap = np.zeros(1 << m, dtype=bool)
    bitmap[masks] = True
    want = sorted(int(v) for v in disc.minimal_hitting_sets_bitmap(bitmap, m))
    # place the m vertices at random distinct positions among 200 (four words)
    pos = np.random.default_rng(seed).choice(200, size=m, replace=False)
    edges = np.zeros((len(masks), disc.n_words(200)), dtype=np.uint64)
    for i, v in enumerate(masks):
        for b in range(m):
            if v >> b & 1:
                edges[i, pos[b] >> 6] |= np.uint64(1) << np.uint64(pos[b] & 63)
    hs = disc.minimal_hitting_sets_words(disc.absorb_words(edges), 200)
    back = {int(p): b for b, p in enumerate(pos)}
    got = sorted(sum(1 << back[p] for p in disc.word_indices(r)) for r in hs.sets)
    assert hs.complete and got == want


def test_audiology_like_table_beyond_63_attributes():
    # audiology's shape: 200 objects, 69 mostly binary sparse attributes, 24 classes. Random
    # sparse columns discern pairs in very many ways: the search stops at max_reducts, and
    # still gives the exact core, a greedy reduct and true reducts.
    rng = np.random.default_rng(11)
    x = (rng.random((200, 69)) < 0.04).astype(int)
    x[:, :4] = rng.integers(0, 3, size=(200, 4))
    d = (x[:, 0] + 3 * x[:, 1] + 9 * x[:, 2] + x[:, 3]) % 24
    t = DecisionTable.from_arrays(x, d)
    out = search_reducts(t, "pos", max_reducts=2000, time_limit=None)
    assert not out.complete and out.cut == "max_reducts" and len(out.reducts) == 2000
    assert out.core == core(t) == _core_by_removal(t, "pos") == ["a2", "a3"]
    assert is_reduct(t, out.greedy)
    for red in out.reducts[::100]:
        assert is_reduct(t, red)
    assert len(disc.discernibility_function(t).clauses) > 0  # the function prints past 63 too


# ------------------------------------------------------------- partial outcome
def _explosive():
    # millions of reducts: MMCS needs minutes for all of them
    rng = np.random.default_rng(0)
    x = rng.integers(0, 2, size=(100, 40))
    return DecisionTable.from_arrays(x, rng.integers(0, 2, 100))


def test_time_limit_gives_core_greedy_and_reducts_found():
    t = _explosive()
    t0 = time.monotonic()
    out = search_reducts(t, time_limit=0.3, max_reducts=None)
    assert time.monotonic() - t0 < 30  # stopped, not run to the end
    assert not out.complete and out.cut == "time_limit" and "time limit" in out.message
    assert out.core == _core_by_removal(t, "pos")
    assert is_reduct(t, out.greedy)
    assert out.reducts and all(is_reduct(t, r) for r in out.reducts[:50])
    assert out.n_found == len(out.reducts)
    with pytest.raises(ReductSearchStopped) as err:
        all_reducts(t, time_limit=0.3, max_reducts=None)
    assert "greedy" in str(err.value) and err.value.outcome.cut == "time_limit"


@pytest.mark.parametrize("m", [12, 30])  # the bitmap path and the MMCS path
def test_max_reducts_cut(m):
    rng = np.random.default_rng(1)
    x = rng.integers(0, 3, size=(40, m))
    t = DecisionTable.from_arrays(x, rng.integers(0, 2, 40))
    full = all_reducts(t, time_limit=None, max_reducts=None)
    assert len(full) > 7
    out = search_reducts(t, max_reducts=7, time_limit=None)
    assert not out.complete and out.cut == "max_reducts" and "max_reducts=7" in out.message
    assert len(out.reducts) == 7 and all(r in full for r in out.reducts)
    if m <= disc.BITMAP_MAX_ATTRIBUTES:  # found all before the cut: the shortest are listed
        assert out.reducts == full[:7] and out.n_found == len(full)
    assert out.core == core(t) and out.greedy in full
    with pytest.raises(ReductSearchStopped, match="max_reducts"):
        all_reducts(t, max_reducts=7)


# ------------------------------------------------------------- core from entries
@given(tables(), st.sampled_from(METHODS))
def test_core_from_entries_equals_core_by_removal(t, method):
    assert _core_by_entries(t, method) == _core_by_removal(t, method) == core(t, method)


def test_core_of_a_short_wide_table():
    # 20 rows x 500 columns; objects 0 and 1 differ only on column 123: it is in the core
    rng = np.random.default_rng(2)
    x = rng.integers(0, 4, size=(20, 500))
    x[1] = x[0]
    x[1, 123] = (x[0, 123] + 1) % 4
    d = rng.integers(0, 3, size=20)
    d[1] = (d[0] + 1) % 3
    t = DecisionTable.from_arrays(x, d)
    for method in METHODS:
        assert core(t, method) == _core_by_removal(t, method) == ["a123"]
        red = greedy_reduct(t, method)
        assert "a123" in red and is_reduct(t, red, method)


# ------------------------------------------------------------- greedy: measures and ε
def _impurity_brute(t, method, cols, quality):
    """H(B) by its definition in greedy_reduct's docstring, on the method's labels."""
    lab = method_labels(t, method)
    keys = [tuple(int(t.codes[i, c]) for c in cols) for i in range(t.n_objects)]
    if quality == "dependency" and method == "skowron":
        return sum(
            1
            for i, j in combinations(range(t.n_objects), 2)
            if keys[i] == keys[j] and lab[i] != lab[j]
        )
    total = 0.0
    for key in set(keys):
        members = [lab[i] for i in range(t.n_objects) if keys[i] == key]
        s = len(members)
        counts = [members.count(v) for v in set(members)]
        if quality == "dependency":
            total += s if len(counts) > 1 else 0
        elif quality == "gini":
            total += s * (1 - sum((c / s) ** 2 for c in counts))
        else:
            total -= s * sum(c / s * math.log2(c / s) for c in counts)
    return total


@settings(deadline=None)
@given(tables(), st.sampled_from(METHODS))
def test_default_greedy_is_todays(t, method):
    assert greedy_reduct(t, method) == _greedy_today(t, method)
    assert greedy_reduct(t, method, quality="dependency", epsilon=0.0) == _greedy_today(t, method)


@settings(deadline=None)
@given(tables(), st.sampled_from(METHODS), st.sampled_from(["gini", "entropy"]))
def test_every_measure_gives_a_reduct_at_epsilon_zero(t, method, quality):
    assert greedy_reduct(t, method, quality=quality) in all_reducts(t, method)


@settings(deadline=None)
@given(
    tables(max_rows=16),
    st.sampled_from(METHODS),
    st.sampled_from(["dependency", "gini", "entropy"]),
    st.floats(0.01, 0.9),
)
def test_epsilon_approximate_reducts(t, method, quality, eps):
    red = t.index_of(greedy_reduct(t, method, quality=quality, epsilon=eps))
    allc = list(range(len(t.conditions)))
    h0 = _impurity_brute(t, method, [], quality)
    q_full = h0 - _impurity_brute(t, method, allc, quality)
    floor = (1 - eps) * q_full - 1e-7 * abs(q_full)
    assert h0 - _impurity_brute(t, method, red, quality) >= floor
    for a in red:  # minimal: no attribute can go
        assert h0 - _impurity_brute(t, method, [c for c in red if c != a], quality) < floor + 1e-6


def test_epsilon_drops_weak_attributes():
    # d = x0 xor (x1 and x2 and x3 and x4): x0 alone leaves a sixteenth of each class wrong.
    # Gini on this sample: Q({x0}) = 0.77 Q(C), Q({x0..x3}) = 0.91 Q(C).
    rng = np.random.default_rng(4)
    x = rng.integers(0, 2, size=(800, 5))
    d = x[:, 0] ^ (x[:, 1] & x[:, 2] & x[:, 3] & x[:, 4])
    t = DecisionTable.from_arrays(x, d)
    assert greedy_reduct(t, quality="gini", epsilon=0.3) == ["a0"]
    assert greedy_reduct(t, quality="gini", epsilon=0.12) == ["a0", "a1", "a2", "a3"]
    assert greedy_reduct(t, quality="gini", epsilon=0.05) == ["a0", "a1", "a2", "a3", "a4"]
    assert greedy_reduct(t, quality="entropy") == greedy_reduct(t) == ["a0", "a1", "a2", "a3", "a4"]


def test_bad_quality_and_epsilon_are_config_errors(tmp_path):
    t = DecisionTable.from_arrays(np.zeros((2, 1), dtype=int), np.array([0, 1]))
    with pytest.raises(ConfigError, match="unknown quality 'x'"):
        greedy_reduct(t, quality="x")
    for bad in (-0.1, 1.0, math.nan):
        with pytest.raises(ConfigError, match="epsilon"):
            greedy_reduct(t, epsilon=bad)


@pytest.mark.parametrize("m", [8, 30, 70])  # bitmap, one-word and multi-word entries
def test_entries_in_slices(monkeypatch, m):
    rng = np.random.default_rng(m)
    base = rng.integers(0, 3, size=(40, 3))
    x = base[:, rng.integers(0, 3, size=m)]
    x[:, 0] = rng.integers(0, 2, size=40)
    t = DecisionTable.from_arrays(x, (base[:, 0] + x[:, 0]) % 3)
    whole = {meth: all_reducts(t, meth, time_limit=None) for meth in METHODS}
    monkeypatch.setattr(disc, "PAIRS_PER_SLICE", 7)
    assert {meth: all_reducts(t, meth, time_limit=None) for meth in METHODS} == whole
    # a deadline passed while the entries are built: no reducts, but the core and a greedy one
    out = search_reducts(t, time_limit=0.0)
    assert not out.complete and out.cut == "time_limit" and "while building" in out.message
    assert out.reducts == [] and out.core == _core_by_removal(t, "pos")
    assert out.greedy in whole["pos"]

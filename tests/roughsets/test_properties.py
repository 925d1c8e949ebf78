"""Properties of the rough-set algebra on random tables, against brute-force definitions."""

from itertools import combinations

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from roughnav.roughsets import (
    DecisionTable,
    all_reducts,
    boundary,
    check_rules,
    core,
    generalized_decision,
    greedy_reduct,
    induce_rules,
    is_consistent,
    is_reduct,
    lower_approximation,
    positive_region,
    upper_approximation,
)

METHODS = ("pos", "gd", "skowron")


@st.composite
def tables(draw, max_rows=24, max_attrs=5, consistent=False):
    m = draw(st.integers(1, max_attrs))
    n = draw(st.integers(1, max_rows))
    nv = draw(st.integers(1, 3))
    nd = draw(st.integers(1, 3))
    rows = [
        (*(draw(st.integers(0, nv)) for _ in range(m)), draw(st.integers(0, nd)))
        for _ in range(n)
    ]
    if consistent:
        seen = {}
        rows = [(*r[:-1], seen.setdefault(r[:-1], r[-1])) for r in rows]
    cols = [f"a{j}" for j in range(m)] + ["d"]
    return DecisionTable.from_rows(rows, cols, decision="d")


# ------------------------------------------------------------- brute-force references
def _rows(t):
    return [tuple(int(v) for v in t.codes[i]) for i in range(t.n_objects)]


def _gd(t, cols):
    rows, d = _rows(t), t.dcodes
    return [
        frozenset(
            int(d[j]) for j in range(len(rows)) if all(rows[j][c] == rows[i][c] for c in cols)
        )
        for i in range(len(rows))
    ]


def _pos(t, cols):
    return {i for i, g in enumerate(_gd(t, cols)) if len(g) == 1}


def _keeps(t, cols, method):
    allc = list(range(len(t.conditions)))
    if method == "pos":
        return _pos(t, cols) == _pos(t, allc)
    if method == "gd":
        return _gd(t, cols) == _gd(t, allc)
    rows, d = _rows(t), t.dcodes
    for i in range(len(rows)):
        for j in range(len(rows)):
            if d[i] != d[j] and rows[i] != rows[j] and all(rows[i][c] == rows[j][c] for c in cols):
                return False
    return True


def _brute_reducts(t, method):
    m = len(t.conditions)
    keep = [set(c) for k in range(m + 1) for c in combinations(range(m), k) if _keeps(t, c, method)]
    minimal = [s for s in keep if not any(o < s for o in keep)]
    return sorted((sorted(t.conditions[c] for c in s) for s in minimal), key=lambda r: (len(r), r))


# ------------------------------------------------------------- properties
@given(tables(), st.sampled_from(METHODS))
def test_all_reducts_match_brute_force(t, method):
    assert all_reducts(t, method) == _brute_reducts(t, method)


@given(tables(), st.sampled_from(METHODS))
def test_every_reduct_keeps_invariant_and_is_minimal(t, method):
    for red in all_reducts(t, method):
        cols = t.index_of(red)
        assert _keeps(t, cols, method)
        for a in cols:
            assert not _keeps(t, [c for c in cols if c != a], method)
        assert is_reduct(t, red, method)


@given(tables(), st.sampled_from(METHODS))
def test_core_is_intersection_of_reducts(t, method):
    reds = all_reducts(t, method)
    inter = set(reds[0]).intersection(*map(set, reds[1:]))
    assert core(t, method) == sorted(inter)


@given(tables(), st.sampled_from(METHODS))
def test_greedy_reduct_is_a_reduct(t, method):
    red = greedy_reduct(t, method)
    assert red in all_reducts(t, method)


@given(tables(consistent=True))
def test_methods_agree_on_consistent_tables(t):
    assert is_consistent(t)
    r = all_reducts(t, "pos")
    assert all_reducts(t, "gd") == r == all_reducts(t, "skowron")


@given(tables())
def test_consistency_and_approximations(t):
    rows, d = _rows(t), list(t.dcodes)
    brute = all(
        d[i] == d[j] for i in range(len(rows)) for j in range(len(rows)) if rows[i] == rows[j]
    )
    assert is_consistent(t) == brute
    union = set()
    for k, lab in enumerate(t.dlabels):
        x = {i for i in range(len(d)) if d[i] == k}
        lo, up = (
            set(lower_approximation(t, lab).tolist()),
            set(upper_approximation(t, lab).tolist()),
        )
        assert lo <= x <= up
        assert set(boundary(t, lab).tolist()) == up - lo
        union |= lo
    assert set(positive_region(t).tolist()) == union == _pos(t, list(range(len(t.conditions))))
    gd = generalized_decision(t)
    assert [frozenset(t.dlabels.index(v) for v in g) for g in gd] == _gd(
        t, list(range(len(t.conditions)))
    )


@given(tables(), st.sampled_from(["possible", "certain", "generalized"]), st.sampled_from(METHODS))
def test_rules_are_sound_and_cover_the_table(t, kind, method):
    red = all_reducts(t, method)[0]
    rules = induce_rules(t, kind, red)
    check = check_rules(rules, t)
    assert check.sound and check.complete
    # independent soundness check of the set-valued reading
    if kind == "possible":
        gd = _gd(t, list(range(len(t.conditions))))
        for r in rules:
            for i in range(t.n_objects):
                state = {a: t.value(i, j) for j, a in enumerate(t.conditions)}
                if r in rules.matching(state):
                    assert {t.dlabels.index(v) for v in r.decisions} <= gd[i]


@given(tables(), st.sampled_from(["possible", "certain", "generalized"]))
def test_rules_are_minimal(t, kind):
    # dropping any condition of any rule makes it unsound (or leaves the table's domain)
    rules = induce_rules(t, kind, cover="all")
    for r in rules:
        for k in range(len(r.conditions)):
            weaker = type(r)(r.conditions[:k] + r.conditions[k + 1 :], r.decisions, 0)
            alone = type(rules)(
                [weaker],
                rules.attributes,
                rules.decision,
                rules.kind,
                rules.domain,
                rules.domain_attributes,
            )
            assert not check_rules(alone, t).sound


@given(t=tables())
def test_rule_file_round_trip(tmp_path_factory, t):
    rules = induce_rules(t, "possible")
    path = tmp_path_factory.mktemp("rules") / "r.json"
    rules.to_json(path)
    back = type(rules).from_json(path)
    assert back.to_dict() == rules.to_dict()
    for i in range(t.n_objects):
        state = {a: t.value(i, j) for j, a in enumerate(t.conditions)}
        assert back.forbidden(state) == rules.forbidden(state)


def test_large_attribute_count_uses_hash_set_path():
    # 25 attributes (past the bitmap path): 12 copies of x0, 13 copies of x1, d = x0 xor x1.
    rng = np.random.default_rng(3)
    x0, x1 = rng.integers(0, 2, size=(2, 40))
    cols = [x0] * 12 + [x1] * 13
    names = [f"a{j:02d}" for j in range(25)]
    t = DecisionTable.from_rows(np.column_stack([*cols, x0 ^ x1]).tolist(), [*names, "d"])
    reds = all_reducts(t, "pos")
    assert reds == sorted([[names[i], names[j]] for i in range(12) for j in range(12, 25)])
    assert greedy_reduct(t, "pos") in reds
    assert core(t, "pos") == []


def test_explosive_search_stops_cleanly():
    from roughnav.errors import SearchLimitError

    rng = np.random.default_rng(0)
    x = rng.integers(0, 3, size=(60, 30))
    t = DecisionTable.from_rows(
        np.column_stack([x, rng.integers(0, 2, 60)]).tolist(), [f"a{j}" for j in range(30)] + ["d"]
    )
    try:
        all_reducts(t, "pos", max_reducts=50, time_limit=2)
    except SearchLimitError as err:
        assert "greedy" in str(err)
    else:  # pragma: no cover - would mean the search finished within the guard
        pass


def test_parallel_paths_give_the_serial_result(monkeypatch):
    from roughnav.roughsets._compiled import partition as _kernels

    rng = np.random.default_rng(7)
    tables_ = []
    for _ in range(5):
        n, m = int(rng.integers(50, 400)), int(rng.integers(3, 9))
        x = rng.integers(0, 3, size=(n, m))
        d = (x[:, 0] + rng.integers(0, 2, size=n)) % 3
        tables_.append(DecisionTable.from_arrays(x, d))
    serial = [[greedy_reduct(t, meth) for meth in METHODS] for t in tables_]
    monkeypatch.setattr(_kernels, "PARALLEL_MIN_OBJECTS", 0)
    parallel = [[greedy_reduct(t, meth) for meth in METHODS] for t in tables_]
    assert serial == parallel
    for t, reds in zip(tables_, parallel, strict=True):
        for meth, red in zip(METHODS, reds, strict=True):
            assert is_reduct(t, red, meth)


@given(tables(max_rows=16), st.sampled_from(METHODS))
def test_literal_matrix_gives_the_same_function(t, method):
    """The n x n matrix by each method's literal definition, absorbed, is the discernibility
    function the engine computes on labels over unique pairs (docs/roughsets.md)."""
    from roughnav.roughsets import discernibility_function, discernibility_matrix

    entries = {e for row in discernibility_matrix(t, method) for e in row if e}
    minimal = {e for e in entries if not any(o < e for o in entries)}
    assert minimal == set(discernibility_function(t, method).clauses)

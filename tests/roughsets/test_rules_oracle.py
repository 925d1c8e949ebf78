"""The compiled rule induction gives exactly the rules of the previous implementation
(tests/roughsets/reference_rules.py): the same minimal rules, the same covers, in the same order,
with the same supports and domains — on the paper's table, the textbook tables and random ones."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from roughnav.errors import SearchLimitError
from roughnav.roughsets import DecisionTable, all_reducts, greedy_reduct, induce_rules
from roughnav.roughsets._compiled import hitting as H
from roughnav.roughsets.paper import paper_table
from tests.roughsets.reference_rules import reference_induce_rules
from tests.roughsets.test_properties import tables
from tests.roughsets.test_textbook import FLU, FLU_COLS, WALK

KINDS = ("possible", "certain", "generalized")


def assert_same(t, kind, attrs, cover="minimal"):
    ours = induce_rules(t, kind, attrs, cover=cover)
    ref = reference_induce_rules(t, kind, attrs, cover=cover)
    assert ours.to_dict() == ref.to_dict()
    assert [r.support for r in ours] == [r.support for r in ref]


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("cover", ["minimal", "all"])
def test_paper_table(kind, cover):
    t = paper_table()
    for attrs in (None, all_reducts(t)[0], ["Disleft"], ["Disahead", "Disgoal"]):
        assert_same(t, kind, attrs, cover)


@pytest.mark.parametrize("kind", KINDS)
def test_textbook_tables(kind):
    flu = DecisionTable.from_rows(FLU, FLU_COLS, decision="Flu")
    walk = DecisionTable.from_rows(WALK, ["Age", "LEMS", "Walk"], decision="Walk")
    for t in (flu, walk):
        for method in ("pos", "gd", "skowron"):
            for attrs in (None, *all_reducts(t, method)):
                assert_same(t, kind, attrs)
                assert_same(t, kind, attrs, "all")


@settings(max_examples=60)
@given(tables(max_rows=30, max_attrs=6), st.sampled_from(KINDS), st.sampled_from(["pos", "gd"]),
       st.sampled_from(["minimal", "all"]))
def test_random_tables(t, kind, method, cover):
    assert_same(t, kind, all_reducts(t, method)[0], cover)
    assert_same(t, kind, None, cover)


@pytest.mark.parametrize(("n", "m", "values"), [(70, 17, 2), (40, 24, 2)])
def test_wide_tables_take_the_other_paths(n, m, values):
    # 17 attributes: hitting sets by MMCS instead of the bitmap; 24: Berge's order, as before
    rng = np.random.default_rng(m)
    x = rng.integers(0, values, size=(n, m))
    x[:, 5:] = x[:, :1]  # correlated columns keep the number of minimal rules small
    x[::3, 7:] ^= 1
    d = (x[:, 0] + x[:, 1] + rng.integers(0, 2, size=n)) % 3
    t = DecisionTable.from_arrays(x, d)
    for kind in KINDS:
        assert_same(t, kind, None)
        assert_same(t, kind, greedy_reduct(t))


@settings(max_examples=200)
@given(st.lists(st.integers(1, (1 << 18) - 1), min_size=1, max_size=40, unique=True))
def test_mmcs_and_bitmap_find_the_same_hitting_sets(masks):
    clauses = np.asarray(masks, dtype=np.int64)
    r = 18
    sub = np.zeros(1 << (r - 6), dtype=np.uint64)
    hits = np.zeros_like(sub)
    bitmap = H.bitmap_minimal_sets(clauses, clauses.size, r, sub, hits)
    mmcs = H.mmcs_minimal_sets(H.absorb_masks(clauses))
    assert bitmap.tolist() == mmcs.tolist()
    # brute force on the smallest cases
    if max(masks) < 1 << 10:
        hs = [b for b in range(1 << 10) if all(b & c for c in masks)]
        minimal = [b for b in hs if not any(o != b and o & b == o for o in hs)]
        assert mmcs.tolist() == minimal


def test_limits_stop_cleanly_with_one_line():
    rng = np.random.default_rng(0)
    t = DecisionTable.from_arrays(rng.integers(0, 4, size=(300, 10)), rng.integers(0, 3, size=300))
    with pytest.raises(SearchLimitError, match="300 distinct rows, more than max_patterns=100") as e:
        induce_rules(t, "possible", max_patterns=100)
    assert "\n" not in str(e.value) and "--rules none" in str(e.value)
    with pytest.raises(SearchLimitError, match="more than 50 candidate rules") as e:
        induce_rules(t, "possible", max_candidates=50)
    assert "\n" not in str(e.value)


def _random_table(n, m, seed):
    rng = np.random.default_rng(seed)
    return DecisionTable.from_arrays(rng.integers(0, 4, size=(n, m)), rng.integers(0, 3, size=n))


def test_a_clearly_exceeded_limit_stops_before_the_search():
    t = _random_table(1_200, 10, 1)
    seen = []
    with pytest.raises(SearchLimitError, match=r"before the search: about [0-9,]+ minimal") as e:
        induce_rules(t, "possible", max_candidates=1_000, progress=lambda d, n: seen.append(d))
    assert "\n" not in str(e.value) and "--rules none" in str(e.value)
    assert seen == []  # no fact was searched


@pytest.mark.parametrize("kind", KINDS)
def test_the_estimate_stops_no_search_within_the_limit(monkeypatch, kind):
    from roughnav.roughsets.rules import minimal as R

    t = _random_table(1_100, 9, 2)
    found = []
    search = R._search

    def counting(*args):
        out = search(*args)
        found.append(out[0].size)
        return out

    monkeypatch.setattr(R, "_search", counting)
    induce_rules(t, kind, max_candidates=10**9)
    assert len(found) >= 2  # the sample's search, then the search of all facts (and fallback)
    total = sum(found[1:])
    monkeypatch.setattr(R, "_search", search)
    assert induce_rules(t, kind, max_candidates=total).to_dict() == induce_rules(t, kind).to_dict()


def test_progress_reports_every_fact():
    t = paper_table()
    seen = []
    induce_rules(t, "possible", progress=lambda done, total: seen.append((done, total)))
    assert seen and seen[-1][0] == seen[-1][1] and all(a <= b for a, b in seen)


@settings(max_examples=60)
@given(tables(max_rows=25, max_attrs=4), st.sampled_from(KINDS), st.data())
def test_check_rules_agrees_with_the_old_checker(t, kind, data):
    from roughnav.roughsets import check_rules
    from roughnav.roughsets.rules.model import RuleSet
    from roughnav.roughsets.rules.rule import Rule
    from tests.roughsets.reference_rules import reference_check_rules

    good = induce_rules(t, kind, all_reducts(t)[0])
    # and a rule set with random (often unsound, incomplete) rules
    conds = st.lists(st.tuples(st.sampled_from(t.conditions), st.integers(0, 3)), max_size=2,
                     unique_by=lambda c: c[0])
    decs = st.frozensets(st.integers(0, 3), min_size=1, max_size=1 if kind == "certain" else 3)
    raw = data.draw(st.lists(st.tuples(conds, decs), max_size=4))
    order = {a: i for i, a in enumerate(t.conditions)}
    rules = [Rule(tuple(sorted(c, key=lambda x: order[x[0]])), d) for c, d in raw]
    odd = RuleSet(rules, good.attributes, good.decision, kind, good.domain, good.domain_attributes)
    for rs in (good, odd):
        assert check_rules(rs, t) == reference_check_rules(rs, t)

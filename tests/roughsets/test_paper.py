"""The paper's Table 1 → 2 → 3 pipeline on the packaged tables."""

import pytest

from roughnav.roughsets import (
    all_reducts,
    check_rules,
    core,
    induce_rules,
    is_consistent,
)
from roughnav.roughsets.paper import (
    paper_rules,
    paper_table,
    paper_table2,
    paper_table3,
    table3_comparison,
)

# Table 1 as printed: rows 1-13 and 40 (Disgoal, Disleft, Disright, Disahead, D)
PRINTED = {
    1: (0, 1, 1, 1, 0),
    2: (0, 1, 2, 1, 0),
    3: (0, 2, 1, 1, 0),
    4: (0, 2, 2, 1, 0),
    5: (0, 1, 1, 1, 1),
    6: (0, 1, 1, 2, 1),
    7: (0, 1, 2, 1, 1),
    8: (0, 1, 2, 2, 1),
    9: (0, 1, 1, 1, 2),
    10: (0, 1, 1, 2, 2),
    11: (0, 1, 2, 1, 2),
    12: (0, 1, 2, 2, 2),
    13: (0, 1, 1, 1, 3),
    40: (3, 2, 1, 2, 4),
}


def test_printed_rows_stand_verbatim():
    t = paper_table()
    assert t.n_objects == 40
    cols = ["Disgoal", "Disleft", "Disright", "Disahead", "D"]
    for u, values in PRINTED.items():
        row = t.row(u - 1)
        assert tuple(row[c] for c in cols) == values


def test_codes_stay_in_range():
    t = paper_table()
    for labels in t.labels:
        assert set(labels) <= {0, 1, 2, 3}
    assert set(t.dlabels) == {0, 1, 2, 3, 4}


def test_table1_is_inconsistent():
    assert not is_consistent(paper_table())


@pytest.mark.parametrize("method", ["pos", "gd"])
def test_reduction_removes_exactly_disgoal_and_disahead(method):
    t = paper_table()
    assert all_reducts(t, method) == [["Disleft", "Disright"]]
    assert core(t, method) == ["Disleft", "Disright"]


def test_skowron_cannot_reduce_the_inconsistent_table():
    # The plain matrix keeps conflicts C cannot resolve and ends up keeping every attribute.
    assert all_reducts(paper_table(), "skowron") == [["Disahead", "Disgoal", "Disleft", "Disright"]]


def test_merging_gives_table2():
    t = paper_table()
    merged = {
        (r["Disleft"], r["Disright"], r["D"]) for r, _ in t.merged_rows(["Disleft", "Disright"])
    }
    t2 = paper_table2()
    printed = {(r["Disleft"], r["Disright"], r["D"]) for r in t2.rows()}
    assert len(merged) == 12
    assert merged == printed


def test_our_rules_are_minimal_sound_complete():
    rules = paper_rules()
    t = paper_table()
    check = check_rules(rules, t)
    assert check.sound and check.complete
    got = {(tuple(r.conditions), tuple(sorted(r.decisions))) for r in rules}
    assert got == {
        ((), (0,)),
        ((("Disleft", 1),), (1, 2)),
        ((("Disright", 1),), (3, 4)),
    }
    # every described state, then the back move where everything is forbidden
    assert rules.forbidden({"Disleft": 1, "Disright": 1}) == {0, 1, 2, 3, 4}
    assert rules.forbidden({"Disleft": 2, "Disright": 2}) == {0}
    assert rules.forbidden({"Disleft": 1, "Disright": 2}) == {0, 1, 2}
    assert rules.forbidden({"Disleft": 2, "Disright": 1}) == {0, 3, 4}


def test_rules_do_not_fire_outside_the_table():
    rules = paper_rules()
    # "TRUE ⇒ forward forbidden" must not fire where the table says nothing (open space)
    assert not rules.applies({"Disleft": 0, "Disright": 0})
    assert rules.forbidden({"Disleft": 0, "Disright": 0}) == frozenset()
    assert rules.forbidden({"Disleft": 1, "Disright": 3}) == frozenset()
    open_world = induce_rules(paper_table(), "possible", ["Disleft", "Disright"], domain=None)
    assert open_world.forbidden({"Disleft": 0, "Disright": 0}) == {0}


def test_table3_is_sound_and_complete_but_not_minimal():
    t3 = paper_table3()
    assert len(t3) == 9
    check = check_rules(t3, paper_table())
    assert check.sound and check.complete
    rows = table3_comparison()
    assert all(r["sound"] and r["ours"] for r in rows)
    same = [r["row"] for r in rows if r["why"] == "the same condition"]
    assert same == [4, 7]
    # both rule sources forbid the same actions in every described state
    ours = paper_rules()
    for left in (1, 2):
        for right in (1, 2):
            s = {"Disleft": left, "Disright": right}
            assert t3.forbidden(s) == ours.forbidden(s)


def test_certain_and_generalized_rules():
    certain = paper_rules(kind="certain")
    assert [(r.conditions, set(r.decisions)) for r in certain] == [
        ((("Disleft", 2), ("Disright", 2)), {0})
    ]
    gen = paper_rules(kind="generalized")
    assert {tuple(sorted(r.decisions)) for r in gen} == {
        (0,),
        (0, 1, 2),
        (0, 3, 4),
        (0, 1, 2, 3, 4),
    }

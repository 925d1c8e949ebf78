"""Hand-checked textbook cases."""

import pytest

from roughnav.roughsets import (
    DecisionTable,
    all_reducts,
    boundary,
    core,
    dependency,
    discernibility_function,
    generalized_decision,
    greedy_reduct,
    is_consistent,
    lower_approximation,
    partition,
    positive_region,
    upper_approximation,
)

# Pawlak's flu table (Pawlak 1991; the rough-set tutorials): reducts {H,T}, {M,T}; core {T}.
FLU = [
    ("yes", "yes", "normal", "no"),
    ("yes", "yes", "high", "yes"),
    ("yes", "yes", "very high", "yes"),
    ("no", "yes", "normal", "no"),
    ("no", "no", "high", "no"),
    ("no", "yes", "very high", "yes"),
]
FLU_COLS = ["Headache", "Muscle-pain", "Temperature", "Flu"]

# Komorowski, Pawlak, Polkowski & Skowron (1999), "Rough sets: a tutorial": the walk table.
WALK = [
    ("16-30", "50", "yes"),
    ("16-30", "0", "no"),
    ("31-45", "1-25", "no"),
    ("31-45", "1-25", "yes"),
    ("46-60", "26-49", "no"),
    ("16-30", "26-49", "yes"),
    ("46-60", "26-49", "no"),
]


@pytest.fixture
def flu():
    return DecisionTable.from_rows(FLU, FLU_COLS, decision="Flu")


@pytest.fixture
def walk():
    return DecisionTable.from_rows(WALK, ["Age", "LEMS", "Walk"], decision="Walk")


@pytest.mark.parametrize("method", ["pos", "gd", "skowron"])
def test_flu_reducts_and_core(flu, method):
    assert is_consistent(flu)
    assert all_reducts(flu, method) == [["Headache", "Temperature"], ["Muscle-pain", "Temperature"]]
    assert core(flu, method) == ["Temperature"]
    assert greedy_reduct(flu, method) in all_reducts(flu, method)


def test_flu_discernibility_function(flu):
    f = discernibility_function(flu)
    assert {frozenset(c) for c in f.clauses} == {
        frozenset({"Temperature"}),
        frozenset({"Headache", "Muscle-pain"}),
    }


def test_walk_approximations(walk):
    assert not is_consistent(walk)
    assert lower_approximation(walk, "yes").tolist() == [0, 5]
    assert upper_approximation(walk, "yes").tolist() == [0, 2, 3, 5]
    assert boundary(walk, "yes").tolist() == [2, 3]
    assert lower_approximation(walk, "no").tolist() == [1, 4, 6]
    assert upper_approximation(walk, "no").tolist() == [1, 2, 3, 4, 6]
    assert positive_region(walk).tolist() == [0, 1, 4, 5, 6]
    assert dependency(walk) == pytest.approx(5 / 7)
    assert [c.tolist() for c in partition(walk)] == [[0], [1], [2, 3], [4, 6], [5]]
    gd = generalized_decision(walk)
    assert gd[2] == gd[3] == frozenset({"yes", "no"})
    assert gd[0] == frozenset({"yes"})


def test_walk_reducts(walk):
    # LEMS alone mixes x5, x7 (no) with x6 (yes); Age alone mixes x1 (yes) with x2 (no).
    for method in ("pos", "gd", "skowron"):
        assert all_reducts(walk, method) == [["Age", "LEMS"]]
    assert core(walk, "pos") == ["Age", "LEMS"]


def test_skowron_demands_what_nothing_needs():
    # Two boundary classes, no object in POS: the plain matrix asks for b, although with or
    # without b nothing is certain (POS stays empty) and ∂ is {0, 1} everywhere.
    rows = [(0, 0, 0), (0, 0, 1), (0, 1, 0), (0, 1, 1)]
    t = DecisionTable.from_rows(rows, ["a", "b", "d"])
    assert all_reducts(t, "skowron") == [["b"]]
    assert all_reducts(t, "pos") == [[]]
    assert all_reducts(t, "gd") == [[]]
    assert core(t, "skowron") == ["b"] and core(t, "pos") == []


def test_gd_keeps_what_pos_drops():
    # No object in POS, but the two boundary classes differ in ∂ ({0,1} vs {0,2}).
    rows = [(0, 0, 0), (0, 0, 1), (0, 1, 0), (0, 1, 2)]
    t = DecisionTable.from_rows(rows, ["a", "b", "d"])
    assert all_reducts(t, "pos") == [[]]
    assert all_reducts(t, "gd") == [["b"]]
    assert greedy_reduct(t, "gd") == ["b"] and greedy_reduct(t, "pos") == []

"""LEM2 (certain and possible rules) and the choice of the attributes rules are induced on."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from roughnav.errors import ConfigError
from roughnav.roughsets import DecisionTable, check_rules, induce_rules
from roughnav.roughsets.basic.concepts import lower_approximation, upper_approximation
from roughnav.roughsets.classify.select import (
    choose_attributes,
    fit_rules,
    holdout_split,
    induce,
    subtable_rules,
)
from roughnav.roughsets.rules.lem2 import lem2_rules
from roughnav.roughsets.rules.quality import measure_rules
from tests.roughsets.test_properties import tables
from tests.roughsets.test_textbook import FLU, FLU_COLS, WALK


def test_flu_by_hand():
    # worked through LEM2 by hand: for Flu=yes, Muscle-pain=yes covers most of the concept but
    # also two "no"s; Temperature=very high then wins over Headache=yes (both cover two of the
    # concept) by its smaller block, and makes Muscle-pain=yes redundant; and so on
    t = DecisionTable.from_rows(FLU, FLU_COLS, decision="Flu")
    got = [r.describe("Flu", "certain") for r in lem2_rules(t)]
    assert got == [
        "Muscle-pain=no ⇒ Flu=no",
        "Temperature=normal ⇒ Flu=no",
        "Temperature=very high ⇒ Flu=yes",
        "Headache=yes ∧ Temperature=high ⇒ Flu=yes",
    ]


def test_walk_certain_and_possible():
    t = DecisionTable.from_rows(WALK, ["Age", "LEMS", "Walk"], decision="Walk")
    certain = lem2_rules(t, "certain")
    possible = lem2_rules(t, "possible")
    # objects 3 and 4 (Age 31-45, LEMS 1-25) disagree: only possible rules describe them
    assert not any(r.matches({"Age": "31-45", "LEMS": "1-25"}) for r in certain)
    both = [r for r in possible if r.matches({"Age": "31-45", "LEMS": "1-25"})]
    assert sorted(v for r in both for v in r.decisions) == ["no", "yes"]
    assert all(r.counts == (1,) and r.support == 2 for r in both)


def _block(t, r):
    return {i for i, row in enumerate(t.rows()) if r.matches(row)}


@settings(max_examples=60)
@given(tables(max_rows=24, max_attrs=4), st.sampled_from(["certain", "possible"]), st.data())
def test_lem2_covers_each_concept_with_minimal_rules(t, kind, data):
    attrs = data.draw(st.sampled_from([None, list(t.conditions[:1]), list(t.conditions)]))
    rules = lem2_rules(t, kind, attrs)
    check = check_rules(rules, t) if attrs is None else None
    if check is not None:  # on all attributes: sound and complete in the kind's reading
        assert check.sound and check.complete
    approx = lower_approximation if kind == "certain" else upper_approximation
    for d in t.dlabels:
        concept = set(approx(t, d, attrs).tolist())
        mine = [r for r in rules if r.decisions == {d}]
        covered = set().union(*(_block(t, r) for r in mine)) if mine else set()
        assert covered == concept  # every rule inside the concept; together all of it
        for r in mine:
            for c in r.conditions:  # no condition can be dropped
                rest = type(r)(tuple(x for x in r.conditions if x != c), r.decisions)
                assert not _block(t, rest) <= concept
            others = set().union(*(_block(t, o) for o in mine if o is not r))
            assert not concept <= others  # and no rule is redundant
    assert rules.measured


def test_lem2_refuses_other_kinds():
    t = DecisionTable.from_rows(FLU, FLU_COLS, decision="Flu")
    with pytest.raises(ConfigError, match="unknown LEM2 rule kind"):
        lem2_rules(t, "generalized")


def test_inducers_and_attribute_choices():
    t = DecisionTable.from_rows(FLU, FLU_COLS, decision="Flu")
    assert induce(t, "exhaustive").to_dict()["rules"] == measure_rules(
        induce_rules(t, "certain", cover="all", domain=None), t).to_dict()["rules"]
    assert induce(t, "minimal").domain is None
    assert choose_attributes(t, "all").attributes == list(t.conditions)
    assert choose_attributes(t, "reduct").attributes in (["Headache", "Temperature"],
                                                         ["Muscle-pain", "Temperature"])
    assert choose_attributes(t, ["Temperature"]).attributes == ["Temperature"]
    with pytest.raises(ConfigError, match="unknown attribute choice"):
        choose_attributes(t, "most")
    with pytest.raises(ConfigError, match="unknown inducer"):
        fit_rules(t, inducer="c4.5")


def test_best_attributes_by_held_out_accuracy_is_deterministic():
    rng = np.random.default_rng(3)
    x = rng.integers(0, 3, size=(120, 5))
    y = (x[:, 0] + x[:, 1]) % 3  # a0, a1 decide; the rest is noise
    t = DecisionTable.from_arrays(x, y)
    a = choose_attributes(t, "best", seed=1)
    b = choose_attributes(t, "best", seed=1)
    assert a == b
    assert a.candidates[0][0] == "all" and a.attributes in [c[1] for c in a.candidates]
    best = max(c[2] for c in a.candidates)
    assert next(c[2] for c in a.candidates if c[1] == a.attributes) == best
    fit, held = holdout_split(np.asarray(t.dcodes), 0.3, 1)
    assert len(set(fit) | set(held)) == 120 and not set(fit) & set(held)
    for c in range(3):  # stratified
        share = np.mean(np.asarray(t.dcodes)[held] == c) / np.mean(np.asarray(t.dcodes) == c)
        assert 0.8 < share * len(held) / 120 / 0.3 < 1.25


@given(t=tables(max_rows=12), seed=st.integers(0, 3))
@settings(max_examples=20, deadline=None)
def test_subtable_rules_are_measured_on_the_whole_table(t, seed):
    sets = subtable_rules(t, 3, 0.5, np.random.default_rng(seed))
    again = subtable_rules(t, 3, 0.5, np.random.default_rng(seed))
    assert sets == again  # the draw is the generator's alone
    whole = measure_rules(lem2_rules(t), t)
    for rs in sets:
        assert rs.classes == whole.classes and rs.default == whole.default
        assert rs.rules == measure_rules(rs, t).rules  # counts are the whole table's


def test_subtable_fraction_is_checked():
    t = DecisionTable.from_rows(FLU, FLU_COLS, decision="Flu")
    with pytest.raises(ConfigError, match="subtable fraction"):
        subtable_rules(t, 2, 0.0, np.random.default_rng(0))
    full = subtable_rules(t, 1, 1.0, np.random.default_rng(0))[0]
    assert full.rules == lem2_rules(t).rules  # the whole table as its only subtable

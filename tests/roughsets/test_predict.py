"""Prediction with rule sets: label normalisation, voting, the default class, open-world matching,
rule quality measures and rule files of versions 1 and 2."""

import json
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from roughnav.errors import ConfigError, InputError
from roughnav.roughsets import DecisionTable, induce_rules
from roughnav.roughsets.paper import paper_table
from roughnav.roughsets.rules.measures import rule_quality
from roughnav.roughsets.rules.model import RuleSet
from roughnav.roughsets.rules.quality import measure_rules
from roughnav.roughsets.rules.rule import Rule
from roughnav.roughsets.rules.voting import normalize_label, predict, predict_proba, votes
from tests.roughsets.test_properties import tables
from tests.roughsets.test_textbook import FLU, FLU_COLS


def flu():
    return DecisionTable.from_rows(FLU, FLU_COLS, decision="Flu")


def hand_rules(**kw):
    """a=1 ⇒ yes (support 3); b=x ⇒ no (support 1); measured as on a 4 + 2 object table."""
    rules = [Rule((("a", 1),), frozenset({"yes"}), 3, (3,)),
             Rule((("b", "x"),), frozenset({"no"}), 1, (1,))]
    return RuleSet(rules, ("a", "b"), "d", "certain", classes=(("no", 2), ("yes", 4)),
                   default="yes", **kw)


@pytest.mark.parametrize(("cell", "label"), [
    (1, 1), (np.int16(-3), -3), (True, 1), (2.0, 2), (2.5, 2.5), ("7", 7), (" 7 ", 7), ("-3", -3),
    ("07", "07"), ("+7", "+7"), ("7.0", "7.0"), ("x", "x"), ("", None), (None, None),
    (float("nan"), None), ("NaN", "NaN"),
])
def test_normalisation(cell, label):
    assert normalize_label(cell) == label and type(normalize_label(cell)) is type(label)


def test_normalisation_makes_the_readers_labels_comparable_across_columns():
    # the reader reads a column of canonical integers as ints, any other column as its text; the
    # normalisation gives a cell one label whichever column it came from
    for c in ["7", "07", "-3", "+1", "1.0", "x"]:
        mixed = DecisionTable.from_rows([(c, 0), ("y", 1)], ["a", "d"], decision="d").labels[0]
        alone = DecisionTable.from_rows([(c, 0)], ["a", "d"], decision="d").labels[0]
        assert normalize_label(mixed[mixed.index(c)]) == normalize_label(alone[0]) == \
            normalize_label(c)


def test_text_and_integer_labels_match_each_other():
    rs = hand_rules()
    assert predict(rs, [{"a": "1", "b": "y"}, {"a": 2, "b": "x"}]).tolist() == ["yes", "no"]
    text = RuleSet([Rule((("a", "1"),), frozenset({"yes"}), 3, (3,))], ("a",), "d", "certain",
                   classes=(("no", 2), ("yes", 4)), default="no")
    assert predict(text, [{"a": 1}, {"a": np.int64(1)}, {"a": "01"}]).tolist() == ["yes", "yes", "no"]


def test_voting_default_and_partial_matching():
    rs = hand_rules()
    rows = [{"a": 1, "b": "x"}, {"a": 3, "b": "z"}, {"a": None, "b": ""}]
    # both rules fire on row 0: support 3 vs 1; Laplace (3+1)/(3+2) vs (1+1)/(1+2)
    assert predict(rs, rows[:1], voting="support").tolist() == ["yes"]
    assert predict(rs, rows[:1], voting="count").tolist() == ["no"]  # a tie: first in label order
    v = votes(rs, rows, voting="laplace")
    assert v.fired.tolist() == [2, 0, 0] and v.partly.tolist() == [0, 0, 0]
    assert np.allclose(v.scores[0], [2 / 3, 4 / 5])
    # no rule matches rows 1, 2 (a missing value satisfies no condition): the majority class, and
    # the training frequencies as probabilities
    p = predict_proba(rs, rows)
    assert np.allclose(p[1], [2 / 6, 4 / 6]) and np.allclose(p.sum(axis=1), 1)
    assert predict(rs, rows, default="no").tolist() == ["yes", "no", "no"]
    with pytest.raises(ConfigError, match="not a class"):
        predict(rs, rows, default="maybe")
    with pytest.raises(ConfigError, match="unknown voting"):
        predict(rs, rows, voting="loudest")


def test_partial_matching_weighs_the_satisfied_share():
    rules = [Rule((("a", 1), ("b", 1)), frozenset({"p"}), 4, (4,)),
             Rule((("a", 2), ("b", 2), ("c", 2)), frozenset({"q"}), 4, (4,))]
    rs = RuleSet(rules, ("a", "b", "c"), "d", "certain", classes=(("p", 4), ("q", 4)), default="q")
    row = [{"a": 1, "b": 2, "c": 2}]  # half of rule 1, two thirds of rule 2
    v = votes(rs, row, voting="support")
    assert v.fired.tolist() == [0] and v.partly.tolist() == [2]
    assert np.allclose(v.scores[0], [2.0, 8 / 3])
    assert predict(rs, row, partial=False, voting="support").tolist() == ["q"]  # the default


def test_open_world_by_default_domain_on_request():
    t = paper_table()
    rules = measure_rules(induce_rules(t, "certain", ["Disleft", "Disright"]), t)
    assert rules.domain is not None
    unseen = [{"Disleft": 3, "Disright": 3, "Disahead": 0, "Disgoal": 0}]
    assert (rules.domain_attributes and
            tuple(unseen[0][a] for a in rules.domain_attributes) not in rules.domain)
    assert votes(rules, unseen).fired.tolist() == [sum(r.matches(unseen[0]) for r in rules)]
    inside = votes(rules, unseen, within_domain=True)
    assert inside.fired.tolist() == [0] and inside.scores.sum() == 0


def test_certain_rules_classify_a_consistent_training_table():
    t = flu()
    for rules in (measure_rules(induce_rules(t, "certain"), t),):
        truth = np.asarray(t.dlabels)[t.dcodes]
        assert (predict(rules, t) == truth).all()
        assert (predict(rules, t.rows()) == truth).all()


def test_every_kind_of_rows_gives_the_same_predictions():
    pd = pytest.importorskip("pandas")
    t = flu()
    rules = measure_rules(induce_rules(t, "certain"), t)
    rows = t.rows()
    frame = pd.DataFrame(rows)
    arr = np.array([[r[a] for a in t.conditions] for r in rows], dtype=object)
    want = predict(rules, t).tolist()
    assert predict(rules, rows).tolist() == want
    assert predict(rules, frame).tolist() == want
    assert predict(rules, arr, columns=t.conditions).tolist() == want
    codes = DecisionTable.from_arrays(np.asarray(t.codes), np.asarray(t.dcodes))
    crules = measure_rules(induce_rules(codes, "certain"), codes)
    assert predict(crules, np.asarray(t.codes), columns=codes.conditions).tolist() == \
        predict(crules, codes).tolist()
    with pytest.raises(InputError, match="lacks attribute 'Temperature'"):
        predict(rules, [{"Headache": "yes", "Muscle-pain": "no"}])
    with pytest.raises(InputError, match="lack column 'Temperature'"):
        predict(rules, frame.drop(columns=["Temperature"]))


@settings(max_examples=40)
@given(tables(max_rows=20, max_attrs=4), st.sampled_from(["certain", "possible", "generalized"]))
def test_measures_are_the_counts_on_the_table(t, kind):
    rules = measure_rules(induce_rules(t, kind), t)
    rows = t.rows()
    sizes = dict(rules.classes)
    assert sum(sizes.values()) == t.n_objects
    assert rules.default == max(sorted(sizes, key=str), key=lambda v: sizes[v]) or \
        sizes[rules.default] == max(sizes.values())
    for r in rules:
        matching = [x for x in rows if r.matches(x)]
        assert r.support == len(matching)
        for q in rule_quality(rules, r):
            hits = sum(x[t.decision] == q.decision for x in matching)
            assert q.support == hits
            assert math.isclose(q.confidence, hits / len(matching) if matching else 0.0)
            assert math.isclose(q.coverage, hits / sizes[q.decision])
            assert math.isclose(q.laplace, (hits + 1) / (len(matching) + len(sizes)))


def test_rule_files_version_2_round_trip_and_version_1_still_reads(tmp_path):
    t = flu()
    plain = induce_rules(t, "certain")
    measured = measure_rules(plain, t)
    assert plain.to_dict()["version"] == 1 and "classes" not in plain.to_dict()
    d = measured.to_dict()
    assert d["version"] == 2 and d["default"] == "no" and d["classes"]["counts"] == [3, 3]
    assert set(d["rules"][0]) == {"if", "then", "support", "counts", "confidence", "coverage",
                                  "laplace"}
    path = tmp_path / "r.json"
    measured.to_json(path)
    back = RuleSet.from_json(path)
    assert back.to_dict() == d and back.default == "no"
    # a version 1 file: certain rules vote with their support as their count
    plain.to_json(path)
    old = RuleSet.from_json(path)
    assert not old.measured
    assert (predict(old, t) == predict(measured, t)).all()
    poss = induce_rules(t, "possible")
    with pytest.raises(InputError, match="per-decision counts"):
        predict(poss, t, voting="laplace")
    assert len(predict(poss, t, voting="support")) == t.n_objects


@pytest.mark.parametrize(("edit", "needle"), [
    (lambda d: d.update(version=1), "need 'version': 2"),
    (lambda d: d.update(default="maybe"), "'default' must be one of the classes"),
    (lambda d: d["classes"].update(values=["yes", "no"]), "label order"),
    (lambda d: d["rules"][0].update(confidence=0.5), "confidence must be 1.0"),
    (lambda d: d["rules"][0].update(counts=99), "counts must be integers from 0"),
    (lambda d: d["rules"][0].pop("laplace"), "missing 'laplace'"),
    (lambda d: d["rules"][0].update(then="maybe"), "not one of the classes"),
])
def test_version_2_files_are_checked(edit, needle):
    t = flu()
    d = json.loads(json.dumps(measure_rules(induce_rules(t, "certain"), t).to_dict()))
    edit(d)
    with pytest.raises(InputError, match=needle):
        RuleSet.from_dict(d, source="r.json")

"""RoughSetClassifier's ``inducer="auto"`` (choice by internal cross-validation) and the two
inducers it adds: the lookup table (R's indiscernibility classifier) and CN2's decision list."""

import itertools

import numpy as np
import pytest
from hypothesis import given, settings

from roughnav.errors import ConfigError
from roughnav.roughsets import DecisionTable, is_consistent
from roughnav.roughsets.classify import classifier
from roughnav.roughsets.classify.select import induce, lookup_classes, lookup_rules, stratified_folds
from roughnav.roughsets.rules.cn2 import cn2_rules
from roughnav.roughsets.rules.model import RuleSet
from roughnav.roughsets.rules.voting import predict, votes
from tests.roughsets.test_properties import tables
from tests.roughsets.test_textbook import FLU, FLU_COLS


def labels(table: DecisionTable) -> list:
    return [table.dlabels[d] for d in table.dcodes]


def rows_of(table: DecisionTable) -> np.ndarray:
    return np.asarray(table.codes)


def as_labels(table: DecisionTable, codes: np.ndarray) -> np.ndarray:
    """Rows of codes as the table's labels, what predict reads."""
    return np.array([[table.labels[j][v] for j, v in enumerate(r)] for r in codes.tolist()],
                    dtype=object)


# ---------------------------------------------------------------------- the lookup table
@settings(max_examples=60, deadline=None)
@given(tables(consistent=True))
def test_lookup_on_a_consistent_table_gives_back_its_labels(t):
    assert is_consistent(t)
    for kind in ("certain", "possible"):
        rules = lookup_rules(t, kind)
        got = predict(rules, as_labels(t, rows_of(t)), columns=t.conditions, partial=False)
        assert got.tolist() == labels(t)
    assert lookup_classes(t, rows_of(t)).tolist() == list(t.dcodes)


@settings(max_examples=60, deadline=None)
@given(tables(), tables())
def test_lookup_classes_is_what_the_possible_rules_predict(t, other):
    # rows of another table of as many columns: some seen in training, some not
    m = len(t.conditions)
    new = np.asarray(other.codes)[:, :m] if len(other.conditions) >= m else None
    rows = rows_of(t) if new is None else np.concatenate([rows_of(t), new])
    rows = np.minimum(rows, np.asarray(t.cards) - 1)  # codes the table has labels for
    rules = lookup_rules(t, "possible")
    assert len(rules) == len({tuple(r) for r in rows_of(t).tolist()})  # one rule per granule
    want = predict(rules, as_labels(t, rows), columns=t.conditions, partial=False,
                   voting="laplace")
    got = [t.dlabels[d] for d in lookup_classes(t, rows)]
    assert got == want.tolist()


def test_lookup_certain_keeps_only_consistent_granules():
    t = DecisionTable.from_rows([(0, 0, "a"), (0, 0, "b"), (1, 0, "a"), (1, 1, "b")],
                                ["x", "y", "d"], decision="d")
    certain, possible = lookup_rules(t, "certain"), lookup_rules(t, "possible")
    assert len(certain) == 2 and len(possible) == 3
    assert sum(r.support for r in possible.rules) == t.n_objects
    assert induce(t, "lookup", "possible").rules == possible.rules


# ---------------------------------------------------------------------- CN2
def test_cn2_on_flu_is_a_decision_list_covering_every_object():
    t = DecisionTable.from_rows(FLU, FLU_COLS, decision="Flu")
    rules = cn2_rules(t)
    assert rules.ordered and rules.measured
    # a decision list's supports are the objects each rule decides: they add up to the table
    assert sum(r.support for r in rules.rules) == t.n_objects
    v = votes(rules, t)
    assert (v.fired > 0).all()
    assert induce(t, "cn2").rules == rules.rules
    with pytest.raises(ConfigError, match="beam"):
        cn2_rules(t, beam=0)


@settings(max_examples=60, deadline=None)
@given(tables())
def test_cn2_first_matching_rule_decides(t):
    rules = cn2_rules(t)
    assert sum(r.support for r in rules.rules) == t.n_objects
    got = predict(rules, t).tolist()
    for i, row in enumerate(rows_of(t).tolist()):
        state = {a: t.labels[j][v] for j, (a, v) in enumerate(zip(t.conditions, row, strict=True))}
        first = rules.matching(state)
        assert len(first) == 1  # every training object is covered, by its first rule only
        r = first[0]
        counts = dict(zip(r.sorted_decisions, r.counts, strict=True))
        top = max(counts.values())
        assert counts[got[i]] == top  # the first rule's majority class


def test_cn2_rule_file_keeps_the_order(tmp_path):
    t = DecisionTable.from_rows(FLU, FLU_COLS, decision="Flu")
    rules = cn2_rules(t)
    rules.to_json(tmp_path / "r.json")
    back = RuleSet.from_json(tmp_path / "r.json")
    assert back.ordered and back.rules == rules.rules
    lem2 = induce(t, "lem2")
    lem2.to_json(tmp_path / "l.json")
    assert '"ordered"' not in (tmp_path / "l.json").read_text()


# ---------------------------------------------------------------------- folds
def test_stratified_folds_are_balanced_and_seeded():
    y = np.repeat([0, 1, 2], [23, 9, 2])
    f = stratified_folds(y, 5, 7)
    sizes = np.bincount(f, minlength=5)
    assert sizes.max() - sizes.min() <= 1
    for c, n in ((0, 23), (1, 9)):
        per = np.bincount(f[y == c], minlength=5)
        assert per.max() - per.min() <= 1 and per.sum() == n
    assert np.array_equal(f, stratified_folds(y, 5, 7))
    assert not np.array_equal(f, stratified_folds(y, 5, 8))


# ---------------------------------------------------------------------- inducer="auto"
sklearn = pytest.importorskip("sklearn")
from roughnav.roughsets.classify.sklearn import AUTO, CANDIDATES, RoughSetClassifier  # noqa: E402


def iris():
    from sklearn.datasets import load_iris

    d = load_iris()
    return d.data, d.target


def test_auto_is_seeded_and_shows_its_choice():
    x, y = iris()
    a = RoughSetClassifier(random_state=3).fit(x, y)
    b = RoughSetClassifier(random_state=3).fit(x, y)
    assert a.chosen_ in CANDIDATES and a.cv_folds_ == 5
    assert a.chosen_ == b.chosen_ and a.cv_scores_ == b.cv_scores_
    assert np.array_equal(a.predict_proba(x), b.predict_proba(x))
    assert set(a.cv_scores_) <= set(AUTO) and "lookup" in a.cv_scores_
    assert all(0 <= s <= 1 for s in a.cv_scores_.values())
    assert set(a.chosen_params_) == {"inducer", "kind", "voting", "partial", "n_subtables"}
    assert a.chosen_params_ == {**{k: getattr(a, k) for k in a.chosen_params_},
                                **CANDIDATES[a.chosen_]}
    fixed = RoughSetClassifier(inducer="lem2").fit(x, y)
    assert fixed.chosen_ == "lem2" and fixed.cv_scores_ == {} and fixed.cv_folds_ == 0


def test_auto_prefers_rules_that_generalise_and_stops_at_no_error():
    # y = x0 on five random binary columns: most held-out rows are combinations the lookup
    # table never saw, while LEM2's one-condition rules are always right
    rng = np.random.default_rng(0)
    x = rng.integers(0, 2, size=(60, 5))
    y = x[:, 0]
    clf = RoughSetClassifier(candidates=("lookup", "lem2", "cn2")).fit(x, y)
    assert clf.chosen_ == "lem2" and clf.cv_scores_["lem2"] == 1.0
    assert "cn2" not in clf.cv_scores_  # none can beat no error
    assert clf.cv_scores_["lookup"] < 1.0


def test_auto_keeps_the_lookup_table_when_rules_do_not_beat_it():
    # every combination of three binary columns seen five times, y their parity: the lookup
    # table is perfect, so rules are no better than the null model
    x = np.array(list(itertools.product([0, 1], repeat=3)) * 5)
    y = x.sum(axis=1) % 2
    clf = RoughSetClassifier().fit(x, y)
    assert clf.cv_scores_["lookup"] == 1.0 and clf.chosen_ == "lookup"
    assert clf.rules_.kind == "possible" and clf.subtable_rules_ == []
    assert (clf.predict(x) == y).all()


def test_auto_without_cross_validation_uses_the_first_rule_learner():
    x = np.array([[0], [1], [0], [1]])
    y = np.array([0, 1, 0, 1])  # two per class: fewer than 5 folds
    clf = RoughSetClassifier(candidates=("lookup", "cn2", "lem2")).fit(x, y)
    assert clf.chosen_ == "cn2" and clf.cv_folds_ == 0 and clf.cv_scores_ == {}
    only = RoughSetClassifier(candidates=("lookup",)).fit(x, y)
    assert only.chosen_ == "lookup" and (only.predict(x) == y).all()


@pytest.mark.parametrize("bad", ["lem2", [], ("c4.5",), ("lem2", "lem2"), (1,), None])
def test_bad_candidates_are_one_line_config_errors(bad):
    x, y = iris()
    with pytest.raises(ConfigError, match="candidates must be") as e:
        RoughSetClassifier(candidates=bad).fit(x, y)
    assert "\n" not in str(e.value)


@pytest.mark.parametrize("bad", [1, 0, 2.5, True, "5", None])
def test_bad_cv_is_a_one_line_config_error(bad):
    x, y = iris()
    with pytest.raises(ConfigError, match="cv must be") as e:
        RoughSetClassifier(cv=bad).fit(x, y)
    assert "\n" not in str(e.value)


@pytest.mark.parametrize("inducer", ["cn2", "lookup"])
def test_the_new_inducers_in_the_estimator(inducer):
    from sklearn.model_selection import cross_val_score

    x, y = iris()
    scores = cross_val_score(RoughSetClassifier(inducer=inducer), x, y, cv=3)
    assert scores.shape == (3,) and scores.mean() > 0.6


def test_auto_scores_folds_that_lack_a_class():
    # one object of class 1 between two clear classes: the fold holding it out trains on
    # classes 0 and 2 only, whose codes must not be read as 0 and 1
    rng = np.random.default_rng(0)
    x = np.concatenate([rng.normal(0, 1, 30), [5.0], rng.normal(10, 1, 30)]).reshape(-1, 1)
    y = np.array([0] * 30 + [1] + [2] * 30)
    clf = RoughSetClassifier(candidates=("lookup", "lem2", "cn2")).fit(x, y)
    assert all(s == 60 / 61 for s in clf.cv_scores_.values())


def test_repeated_cross_validation_pools_every_repeat():
    x, y = iris()
    one = RoughSetClassifier(cv_repeats=1).fit(x, y)
    three = RoughSetClassifier(cv_repeats=3).fit(x, y)
    assert three.cv_folds_ == one.cv_folds_ == 5
    # a score is a share of right predictions: of 150 objects once, or 3 x 150
    for s in one.cv_scores_.values():
        assert abs(s * 150 - round(s * 150)) < 1e-9
    for s in three.cv_scores_.values():
        assert abs(s * 450 - round(s * 450)) < 1e-9
    assert one.cv_scores_ != three.cv_scores_  # the repeats draw new folds
    assert RoughSetClassifier().cv_repeats == 3


def test_a_learner_without_error_is_not_repeated(monkeypatch):
    # y = x0: LEM2 makes no error in the first cross-validation, which ends the search
    rng = np.random.default_rng(0)
    x = rng.integers(0, 2, size=(60, 5))
    y = x[:, 0]
    clf = RoughSetClassifier(candidates=("lookup", "lem2"), cv_repeats=50)
    calls = []
    real = classifier._rules
    monkeypatch.setattr(classifier, "_rules", lambda *a: calls.append(1) or real(*a))
    clf.fit(x, y)
    assert clf.chosen_ == "lem2" and clf.cv_scores_["lem2"] == 1.0
    assert len(calls) == 5 + 1  # five folds of one repeat, then the final fit


@pytest.mark.parametrize("bad", [0, -1, 1.5, True, "3", None])
def test_bad_cv_repeats_is_a_one_line_config_error(bad):
    x, y = iris()
    with pytest.raises(ConfigError, match="cv_repeats must be") as e:
        RoughSetClassifier(cv_repeats=bad).fit(x, y)
    assert "\n" not in str(e.value)


def test_a_learner_that_erred_once_runs_every_repeat(monkeypatch):
    # y = [x0 + x1 > 2] on 26 objects: LEM2 errs in the first cross-validation and not in the
    # second, which must not end its repeats (only a learner with no error at all is not repeated)
    rng = np.random.default_rng(1)
    n = int(rng.integers(15, 40))
    x = rng.integers(0, 3, size=(n, 3))
    y = ((x[:, 0] + x[:, 1]) > 2).astype(int)
    clf = RoughSetClassifier(candidates=("lookup", "lem2"), cv_repeats=3)
    calls = []
    real = classifier._rules
    monkeypatch.setattr(classifier, "_rules", lambda *a: calls.append(1) or real(*a))
    clf.fit(x, y)
    assert clf.cv_scores_["lem2"] < 1.0
    assert len(calls) == 3 * 5 + 1  # every fold of every repeat, then the final fit

"""The scikit-learn estimators: the library's own checks, pipelines, cross-validation, and the
column handling (labels, continuous values, unseen labels)."""

import numpy as np
import pytest

sklearn = pytest.importorskip("sklearn")

from sklearn.model_selection import cross_val_score  # noqa: E402
from sklearn.pipeline import make_pipeline  # noqa: E402
from sklearn.utils.estimator_checks import check_estimator  # noqa: E402

from roughnav.errors import ConfigError  # noqa: E402
from roughnav.roughsets.classify.sklearn import (  # noqa: E402
    ReductSelector,
    RoughSetClassifier,
    RoughSetDiscretizer,
    expected_failed_checks,
)
from roughnav.roughsets.preprocess.discretize import Discretizer  # noqa: E402


@pytest.mark.parametrize("est", [RoughSetClassifier(), ReductSelector(), RoughSetDiscretizer()],
                         ids=lambda e: type(e).__name__)
def test_check_estimator(est):
    check_estimator(est, expected_failed_checks=expected_failed_checks(est))


def iris():
    from sklearn.datasets import load_iris

    d = load_iris()
    return d.data, d.target


def test_pipeline_and_cross_validation():
    x, y = iris()
    pipe = make_pipeline(ReductSelector(), RoughSetClassifier())
    scores = cross_val_score(pipe, x, y, cv=3)
    assert scores.shape == (3,) and scores.mean() > 0.8
    sel = ReductSelector().fit(x, y)
    assert sel.get_support().dtype == bool and sel.transform(x).shape[1] == sel.get_support().sum()
    assert sel.get_support(indices=True).tolist() == [
        j for j, n in enumerate([f"x{j}" for j in range(4)]) if n in sel.reduct_]


def test_grid_search_over_the_parameters():
    from sklearn.model_selection import GridSearchCV

    x, y = iris()
    grid = GridSearchCV(RoughSetClassifier(), {"voting": ["laplace", "support"],
                                               "discretizer": ["md_local", "quantiles"]}, cv=3)
    grid.fit(x, y)
    assert set(grid.best_params_) == {"voting", "discretizer"} and grid.best_score_ > 0.8
    assert grid.predict(x).shape == y.shape


def test_labels_numbers_and_unseen_values():
    pd = pytest.importorskip("pandas")
    rng = np.random.default_rng(0)
    n = 200
    colour = rng.choice(["red", "green", "blue"], size=n)
    size = rng.normal(size=n)
    code = rng.integers(1, 4, size=n)
    y = np.where((colour == "red") | (code == 3), "yes", "no")
    X = pd.DataFrame({"colour": colour, "size": size, "code": code})
    clf = RoughSetClassifier().fit(X, y)
    assert clf.label_columns_.tolist() == [True, False, True]  # text, continuous, few integers
    assert clf.feature_names_in_.tolist() == ["colour", "size", "code"]
    assert clf.discretizer_ is not None and len(clf.discretizer_.cuts_) == 1
    assert (clf.predict(X) == y).all()
    new = pd.DataFrame({"colour": ["purple", "red", "green"], "size": [5.0, -9.0, 0.0],
                        "code": [3, 7, 1]})
    assert clf.predict(new).tolist() == ["yes", "yes", "no"]  # unseen labels, out of range
    proba = clf.predict_proba(new)
    assert np.allclose(proba.sum(axis=1), 1) and clf.classes_.tolist() == ["no", "yes"]
    forced = RoughSetClassifier(categorical=[0]).fit(X, y)
    assert forced.label_columns_.tolist() == [True, False, False]


def test_parameters_are_checked_in_fit_not_in_init():
    x, y = iris()
    bad = RoughSetClassifier(inducer="c4.5")
    assert bad.get_params()["inducer"] == "c4.5"
    with pytest.raises(ConfigError, match="inducer must be one of"):
        bad.fit(x, y)
    with pytest.raises(ConfigError, match="continuous columns but discretizer=None"):
        RoughSetClassifier(discretizer=None).fit(x, y)
    with pytest.raises(ConfigError, match="voting must be one of"):
        RoughSetClassifier(voting="loud").fit(x, y)


def test_discretizer_wraps_the_library_and_best_attributes_run():
    x, y = iris()
    ours = RoughSetDiscretizer("md_global").fit(x, y)
    lib = Discretizer("md_global").fit(x, y)
    assert [c.tolist() for c in ours.discretizer_.cuts_] == [c.tolist() for c in lib.cuts_]
    assert (ours.transform(x) == lib.transform(x)).all()
    clf = RoughSetClassifier(attributes="best", discretizer=RoughSetDiscretizer("md_local")).fit(x, y)
    assert set(clf.attributes_) <= {f"x{j}" for j in range(4)}
    assert RoughSetClassifier(attributes=[2, 3]).fit(x, y).attributes_ == ["x2", "x3"]


def test_dynamic_rules_vote_half_and_are_seeded():
    from roughnav.roughsets.rules.voting import predict_proba

    x, y = iris()
    # a fixed inducer: under "auto" the chosen candidate sets n_subtables
    clf = RoughSetClassifier(inducer="lem2", n_subtables=3, subtable_fraction=0.5).fit(x, y)
    assert len(clf.subtable_rules_) == 3
    codes, names = clf.coder_.transform(x), [f"x{j}" for j in range(4)]
    each = [predict_proba(r, codes, columns=names, voting="laplace")
            for r in [clf.rules_, *clf.subtable_rules_]]
    assert np.allclose(clf.predict_proba(x), 0.5 * each[0] + 0.5 * np.mean(each[1:], axis=0))
    again = RoughSetClassifier(inducer="lem2", n_subtables=3, subtable_fraction=0.5).fit(x, y)
    assert np.array_equal(again.predict_proba(x), clf.predict_proba(x))
    alone = RoughSetClassifier(inducer="lem2", n_subtables=0).fit(x, y)
    assert alone.subtable_rules_ == []
    assert np.allclose(alone.predict_proba(x), each[0])  # the whole table's rules alone
    for bad, match in (({"n_subtables": -1}, "n_subtables"), ({"subtable_fraction": 0}, "fraction"),
                       ({"subtable_fraction": 1.5}, "fraction")):
        with pytest.raises(ConfigError, match=match):
            RoughSetClassifier(**bad).fit(x, y)


def test_constructor_defaults_are_the_classifiers_parameters():
    import inspect

    from roughnav.roughsets.classify.classifier import ClassifierParams

    sig = inspect.signature(RoughSetClassifier.__init__).parameters
    fields = ClassifierParams.__dataclass_fields__
    assert [n for n in sig if n != "self"] == list(fields)
    assert all(sig[n].default == fields[n].default for n in fields)


def test_a_missing_cell_is_a_value_of_its_own():
    # the class is 1 exactly where x0 is missing (NaN in a continuous column, None in labels)
    rng = np.random.default_rng(0)
    n = 200
    x0 = rng.normal(size=n)
    gone = rng.random(n) < 0.3
    x0[gone] = np.nan
    lab = rng.choice(["a", "b"], n).astype(object)
    y = gone.astype(int)
    x = np.column_stack([x0, lab]).astype(object)
    clf = RoughSetClassifier(inducer="lem2").fit(x, y)
    assert (clf.predict(x) == y).all()
    new = np.array([[np.nan, "a"], [0.5, "b"]], dtype=object)
    assert clf.predict(new).tolist() == [1, 0]
    # a label column: None is "missing", and a label never seen satisfies no condition, not
    # even a rule's "missing"
    col = np.where(gone, None, rng.choice(["p", "q"], n)).astype(object)
    clf = RoughSetClassifier(inducer="lem2", partial=False).fit(col.reshape(-1, 1), y)
    assert (clf.predict(col.reshape(-1, 1)) == y).all()
    missing_code = len(clf.coder_.categories_[0])
    assert any(c == ("x0", missing_code) for r in clf.rules_.rules for c in r.conditions)
    p = clf.predict_proba(np.array([["never seen"]], dtype=object))
    assert np.allclose(p, clf.predict_proba(np.array([["also new"]], dtype=object)))
    assert not np.allclose(p, clf.predict_proba(np.array([[None]], dtype=object)))


def test_infinity_is_refused():
    x, y = iris()
    x = x.copy()
    x[3, 1] = np.inf
    with pytest.raises(ValueError, match="infinity"):
        RoughSetClassifier().fit(x, y)

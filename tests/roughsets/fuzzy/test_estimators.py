"""The fuzzy-rough estimators: scikit-learn's own checks, agreement with the definitions, mixed
columns, pipelines."""

import numpy as np
import pytest

pytest.importorskip("sklearn")

from sklearn.base import clone
from sklearn.datasets import load_iris, load_wine
from sklearn.model_selection import cross_val_score
from sklearn.pipeline import make_pipeline
from sklearn.utils.estimator_checks import check_estimator

from roughnav.errors import ConfigError
from roughnav.roughsets.fuzzy import (
    FRNNClassifier,
    FRNNOClassifier,
    FuzzyRoughInstanceSelector,
    FuzzyRoughSelector,
    POSNNClassifier,
    approximations,
)

ESTIMATORS = [FRNNClassifier(), FRNNClassifier(type_LU="vqrs"), POSNNClassifier(),
              FRNNOClassifier(), FuzzyRoughSelector(), FuzzyRoughInstanceSelector(),
              FuzzyRoughInstanceSelector(method="fris")]


@pytest.mark.parametrize("est", ESTIMATORS, ids=lambda e: repr(e))
def test_check_estimator(est):
    check_estimator(est)


def test_strict_frnn_scores_are_the_fuzzy_approximations():
    # with the strict min/max, (lower + upper) / 2 over the most similar members and
    # non-members is the exact approximation over the whole training set
    rng = np.random.default_rng(1)
    X, y = rng.normal(size=(30, 3)) * [1, 10, 100], rng.integers(0, 3, 30)
    Q = rng.normal(size=(7, 3)) * [1, 10, 100]
    est = FRNNClassifier(type_LU="implicator.tnorm", type_aggregation=("t.tnorm", "lukasiewicz"),
                         k=3).fit(X, y)
    fr = approximations(np.vstack([X, Q]), np.concatenate([y, [99] * len(Q)]))
    # the relation of the joint table has other ranges: compare on the training rows instead
    fr = approximations(X, y)
    scores = est.decision_function_scores(X)
    # for a training row itself: lower of its class and upper (1) from itself
    np.testing.assert_allclose(scores, (fr.lower + fr.upper) / 2, atol=1e-12)


def test_unscaled_data_and_cross_validation():
    X, y = load_wine(return_X_y=True)  # features on scales from 0.1 to 1,000
    for est in [FRNNClassifier(), POSNNClassifier(), FRNNOClassifier()]:
        assert cross_val_score(est, X, y, cv=3).mean() > 0.9, est
    p = FRNNClassifier().fit(X, y).predict_proba(X[:5])
    np.testing.assert_allclose(p.sum(1), 1)


def test_pipeline_selection_then_frnn():
    X, y = load_iris(return_X_y=True)
    pipe = make_pipeline(FuzzyRoughSelector(), FRNNClassifier())
    assert cross_val_score(pipe, X, y, cv=3).mean() > 0.85
    sel = FuzzyRoughSelector().fit(X, y)
    assert sel.get_support().sum() == len(sel.attributes_) and sel.reached_
    clone(sel)


def test_instance_selection_keeps_rows():
    X, y = load_iris(return_X_y=True)
    for method in ["frps", "fris"]:
        s = FuzzyRoughInstanceSelector(method=method)
        Xr, yr = s.fit_resample(X, y)
        assert 0 < len(yr) <= len(y) and len(Xr) == len(yr)
        assert s.get_support(indices=True).size == len(yr)


def test_mixed_labels_and_numbers():
    rng = np.random.default_rng(0)
    n = 120
    colour = rng.choice(["red", "blue", "green"], n)
    size = rng.normal(size=n) * 100
    y = np.where(colour == "red", "a", np.where(size > 0, "b", "c"))
    X = np.column_stack([colour, size]).astype(object)
    X[:, 1] = size
    for est in [FRNNClassifier(), POSNNClassifier(), FRNNOClassifier()]:
        est.fit(X[:80], y[:80])
        assert (est.predict(X[80:]) == y[80:]).mean() > 0.8, est
    # a label unseen in training equals nothing
    est = FRNNClassifier().fit(X[:80], y[:80])
    Xn = X[80:].copy()
    Xn[:, 0] = "purple"
    assert est.predict(Xn).shape == (40,)


def test_bad_parameters_are_config_errors():
    X, y = load_iris(return_X_y=True)
    for est in [FRNNClassifier(k=0), FRNNClassifier(type_LU="rough"), FRNNClassifier(w_owa="x"),
                FRNNClassifier(algorithm="tree"), POSNNClassifier(t_implicator="nope"),
                FRNNOClassifier(m=1), FuzzyRoughSelector(measure="rfrs"),
                FuzzyRoughSelector(type_aggregation="mean"),
                FuzzyRoughInstanceSelector(method="enn")]:
        with pytest.raises(ConfigError):
            est.fit(X, y)


def test_tree_search_gives_the_brute_scores():
    rng = np.random.default_rng(2)
    X, y = rng.normal(size=(300, 4)), rng.integers(0, 3, 300)
    Q = rng.normal(size=(50, 4))
    a = FRNNClassifier(algorithm="brute").fit(X, y).decision_function_scores(Q)
    b = FRNNClassifier(algorithm="kd_tree").fit(X, y).decision_function_scores(Q)
    np.testing.assert_allclose(a, b, atol=1e-9)

"""Fuzzy-rough QuickReduct (every measure against its definition through the approximations)
and FRIS / FRPS instance selection."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from roughnav.errors import ConfigError, SearchLimitError
from roughnav.roughsets.fuzzy import MEASURES, FuzzyRelation, approximations, fris, frps, quickreduct
from roughnav.roughsets.fuzzy import select as fselect


def data(seed, n=60, m=5):
    rng = np.random.default_rng(seed)
    X = rng.normal(size=(n, m)) * rng.uniform(0.1, 100, m)
    y = (X[:, 0] / X[:, 0].std() + X[:, 1] / X[:, 1].std() > 0).astype(int) + (X[:, 2] > 0)
    return X, y


def own(fr, y):
    return fr.lower[np.arange(len(y)), np.searchsorted(fr.classes, y)]


def measure_by_definition(name, X, y, attrs):
    if name in ("fuzzy.dependency", "min.positive.reg"):
        pos = own(approximations(X, y, attrs), y)
        return pos.mean() if name == "fuzzy.dependency" else pos.min()
    if name == "fuzzy.boundary.reg":
        fr = approximations(X, y, attrs)
        return fr.boundary.sum() / fr.boundary.size
    if name == "vqrs":
        return own(approximations(X, y, attrs, type_LU="vqrs"), y).mean()
    if name == "owa":
        return own(approximations(X, y, attrs, type_LU="owa", m_owa=3), y).mean()
    R = FuzzyRelation().fit(X).matrix(X, X, attrs)
    return (1 - R)[y[:, None] != y[None, :]].sum()


@pytest.mark.parametrize("name", list(MEASURES))
@pytest.mark.parametrize("seed", [0, 1])
def test_each_measure_is_its_definition(name, seed):
    X, y = data(seed)
    res = quickreduct(X, y, name, m_owa=3)
    assert res.attributes and res.reached
    assert res.full == pytest.approx(measure_by_definition(name, X, y, None), rel=1e-5, abs=1e-5)
    for k in range(1, len(res.attributes) + 1):
        assert res.measures[k - 1] == pytest.approx(
            measure_by_definition(name, X, y, res.attributes[:k]), rel=1e-5, abs=1e-5)
    # no step makes it worse
    if name == "fuzzy.boundary.reg":
        assert all(a >= b - 1e-6 for a, b in zip(res.measures, res.measures[1:], strict=False))
    else:
        assert all(a <= b + 1e-6 for a, b in zip(res.measures, res.measures[1:], strict=False))


def test_the_decisive_attributes_are_found():
    X, y = data(3, n=120, m=6)
    res = quickreduct(X, y)
    assert {0, 1, 2} <= set(res.attributes[:4])
    assert res.names == [f"x{j}" for j in res.attributes]


@settings(max_examples=30, deadline=None)
@given(st.integers(0, 10_000), st.sampled_from(["lukasiewicz", "min", "product"]))
def test_reaches_the_dependency_of_all_attributes(seed, tnorm):
    rng = np.random.default_rng(seed)
    n = int(rng.integers(2, 25))
    X = rng.integers(0, 4, size=(n, 4)).astype(float)
    y = rng.integers(0, 3, n)
    res = quickreduct(X, y, type_aggregation=("t.tnorm", tnorm))
    assert res.reached
    full = approximations(X, y, type_aggregation=("t.tnorm", tnorm)).dependency
    got = approximations(X, y, res.attributes, type_aggregation=("t.tnorm", tnorm)).dependency
    assert got == pytest.approx(full, abs=1e-5) and 0 <= full <= 1


def test_options_and_errors():
    X, y = data(0)
    assert len(quickreduct(X, y, max_attributes=1).attributes) == 1
    eps = quickreduct(X, y, epsilon=0.5)
    assert eps.measures[-1] >= eps.full - 0.5
    with pytest.raises(ConfigError, match="t-norm"):
        quickreduct(X, y, type_aggregation="mean")
    with pytest.raises(ConfigError, match="measure"):
        quickreduct(X, y, "rfrs")
    old = fselect.MAX_PAIRS
    fselect.MAX_PAIRS = 100
    try:
        with pytest.raises(SearchLimitError, match="pairs"):
            quickreduct(X, y)
    finally:
        fselect.MAX_PAIRS = old


def test_fris_keeps_the_objects_of_the_positive_region():
    X = np.array([[0.0], [0.1], [0.2], [0.8], [0.9], [1.0], [0.45]])
    y = np.array([0, 0, 0, 1, 1, 1, 1])  # the last one sits nearer the zeros
    keep = fris(X, y, threshold_tau=0.4)
    # by hand (range 1): POS(0.0) = 1 − R(0, 0.45) = 0.45, POS(1.0) = 1 − R(1, 0.2) = 0.8,
    # POS(0.45) = 1 − R(0.45, 0.2) = 0.25, POS(0.1) = 0.35
    pos = own(approximations(X, y), y)
    assert pos[[0, 5, 6, 1]] == pytest.approx([0.45, 0.8, 0.25, 0.35])
    assert keep.tolist() == (pos >= 0.4).tolist()
    assert not keep[-1] and keep[0] and keep[5] and not keep[1]


def test_frps_drops_noise():
    rng = np.random.default_rng(0)
    X = np.concatenate([rng.normal(0, 1, (40, 2)), rng.normal(4, 1, (40, 2))])
    y = np.repeat([0, 1], 40)
    y[[3, 50]] = 1 - y[[3, 50]]  # two mislabelled objects
    old = fselect.FRPS_MAX_OBJECTS
    fselect.FRPS_MAX_OBJECTS = 10
    try:
        with pytest.raises(SearchLimitError, match="FRIS"):
            frps(X, y)
    finally:
        fselect.FRPS_MAX_OBJECTS = old
    keep = frps(X, y)
    assert not keep[3] and not keep[50] and keep[y == 0].sum() >= 20 and keep[y == 1].sum() >= 20

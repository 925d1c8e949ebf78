"""Fuzzy relations, approximations, positive region and dependency: values computed by hand on
R RoughSets' own documented example, a brute-force reference, and properties."""

import itertools

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from roughnav.errors import ConfigError, InputError
from roughnav.roughsets import DecisionTable
from roughnav.roughsets import dependency as crisp_dependency
from roughnav.roughsets import lower_approximation as crisp_lower
from roughnav.roughsets.fuzzy import (
    IMPLICATORS,
    TNORMS,
    FuzzyRelation,
    approximations,
    dependency,
    owa_weights,
    positive_region,
    quantifier,
)

# R RoughSets, man/BC.LU.approximation.FRST.Rd, "Example 1: Decision table contains nominal
# decision attribute": attributes a, b (condAttr <- c(1, 2)), decision d,
# type.relation = c("tolerance", "eq.1"), type.aggregation = c("t.tnorm", "lukasiewicz"),
# t.implicator = "lukasiewicz", t.tnorm = "lukasiewicz".
EX_A = [-0.4, -0.4, -0.3, 0.3, 0.2, 0.2]
EX_B = [-0.3, 0.2, -0.4, -0.3, -0.3, 0.0]
EX_D = ["no", "yes", "no", "yes", "yes", "no"]
X_EX = np.column_stack([EX_A, EX_B])


def test_the_r_example_by_hand():
    # ranges: a 0.3 − (−0.4) = 0.7, b 0.2 − (−0.4) = 0.6;
    # R(x, y) = max(0, 1 − |Δa|/0.7 − |Δb|/0.6) (eq.1 per attribute, Łukasiewicz t-norm).
    # Object 1 (a −0.4, b −0.3, "no") against the "yes" objects 2, 4, 5:
    #   R(1,2) = 1 − 0 − 0.5/0.6 = 1/6;  R(1,4) = max(0, 1 − 0.7/0.7) = 0;
    #   R(1,5) = 1 − 0.6/0.7 = 1/7.
    # lower_no(1) = min over "yes" of 1 − R = min(5/6, 1, 6/7) = 5/6 ("no" objects give 1);
    # upper_no(1) = R(1,1) = 1; lower_yes(1) = 1 − R(1,1) = 0; upper_yes(1) = max(1/6, 0, 1/7).
    fr = approximations(X_EX, EX_D)
    assert list(fr.classes) == ["no", "yes"]
    assert fr.lower[0, 0] == pytest.approx(5 / 6)
    assert fr.upper[0, 0] == pytest.approx(1.0)
    assert fr.lower[0, 1] == pytest.approx(0.0)
    assert fr.upper[0, 1] == pytest.approx(1 / 6)
    # object 6 (a 0.2, b 0, "no") against "yes": R(6,2) = 1 − 0.6/0.7 − 0.2/0.6 < 0 → 0,
    # R(6,4) = 1 − 0.1/0.7 − 0.3/0.6 = 5/14, R(6,5) = 1 − 0 − 0.3/0.6 = 1/2:
    # lower_no(6) = min(1, 9/14, 1/2) = 1/2, the positive region of 6.
    assert fr.lower[5, 0] == pytest.approx(0.5)
    assert fr.positive_region[5] == pytest.approx(0.5)


def brute(X, d, tnorm="lukasiewicz", imp="lukasiewicz"):
    """The definitions, one pair at a time (reference for the vectorised code)."""
    X = np.asarray(X, float)
    rng = X.max(0) - X.min(0)
    n = len(X)
    T, imply = TNORMS[tnorm], IMPLICATORS[imp]
    R = np.ones((n, n))
    for i, j in itertools.product(range(n), range(n)):
        r = 1.0
        for a in range(X.shape[1]):
            r = float(T(np.float64(r), np.float64(1 - abs(X[i, a] - X[j, a]) / rng[a])))
        R[i, j] = r
    classes = sorted(set(d))
    low = np.array([[min(float(imply(R[x, y], float(d[y] == c))) for y in range(n)) for c in classes]
                    for x in range(n)])
    up = np.array([[max(float(T(np.float64(R[x, y]), np.float64(d[y] == c))) for y in range(n))
                    for c in classes] for x in range(n)])
    return low, up


@pytest.mark.parametrize("tnorm", ["lukasiewicz", "min", "product"])
@pytest.mark.parametrize("imp", ["lukasiewicz", "kleene_dienes", "godel"])
def test_the_vectorised_code_is_the_definition(tnorm, imp):
    low, up = brute(X_EX, EX_D, tnorm, imp)
    fr = approximations(X_EX, EX_D, type_aggregation=("t.tnorm", tnorm), t_implicator=imp,
                        t_tnorm=tnorm)
    np.testing.assert_allclose(fr.lower, low, atol=1e-12)
    np.testing.assert_allclose(fr.upper, up, atol=1e-12)
    assert dependency(X_EX, EX_D, type_aggregation=("t.tnorm", tnorm), t_implicator=imp) == \
        pytest.approx(low.max(1).mean())


def test_blocks_give_the_same_values():
    rng = np.random.default_rng(0)
    X = rng.normal(size=(40, 3))
    y = rng.integers(0, 3, 40)
    a = approximations(X, y)
    b = approximations(X, y, block=50)  # one row per block
    np.testing.assert_allclose(a.lower, b.lower)
    np.testing.assert_allclose(a.upper, b.upper)


def test_owa_vqrs_fvprs_and_weights():
    assert owa_weights("linear", 4).tolist() == pytest.approx([0.4, 0.3, 0.2, 0.1])
    # R's m.owa = 3 weights: 4/7, 2/7, 1/7 (its example writes w.owa = (0, 0, 0, .14, .29, .57)
    # in OWA's ascending convention)
    assert owa_weights("exponential", 3).tolist() == pytest.approx([4 / 7, 2 / 7, 1 / 7])
    assert owa_weights([1, 1], 3).tolist() == pytest.approx([0.5, 0.5, 0])
    # the quantifier Q_(0.2, 1): 0 at 0.2, 2(0.4)²/0.64 = 0.5 at the middle 0.6, 1 at 1
    assert quantifier(np.array([0.1, 0.2, 0.6, 1.0]), 0.2, 1.0).tolist() == pytest.approx(
        [0, 0, 0.5, 1])
    fr = approximations(X_EX, EX_D, type_LU="owa", m_owa=3)
    strict = approximations(X_EX, EX_D)
    assert (fr.lower >= strict.lower - 1e-12).all() and (fr.upper <= strict.upper + 1e-12).all()
    # owa with strict weights is the implicator/t-norm model
    np.testing.assert_allclose(approximations(X_EX, EX_D, type_LU="owa", w_owa="strict").lower,
                               strict.lower)
    v = approximations(X_EX, EX_D, type_LU="vqrs")
    assert ((v.lower >= 0) & (v.lower <= v.upper) & (v.upper <= 1)).all()
    f = approximations(X_EX, EX_D, type_LU="fvprs", alpha=0.05)
    assert (f.lower >= strict.lower - 1e-12).all()


def test_mixed_nominal_and_numeric():
    X = np.array([["red", 1.0], ["red", 1.2], ["blue", 1.0], ["blue", 3.0]], dtype=object)
    y = ["p", "p", "q", "q"]
    fr = approximations(X, y)
    # colour differs between the classes: every cross-class R is 0, so POS = 1 everywhere
    assert fr.positive_region.tolist() == [1, 1, 1, 1]
    rel = FuzzyRelation().fit(np.array([[0, 1.0], [1, 3.0]]), np.array([True, False]))
    assert rel.matrix(np.array([[0, 2.0]]), np.array([[0, 1.0], [1, 2.0]])).tolist() == [[0.5, 0.0]]


def test_relations_by_name():
    X = np.array([[0.0], [1.0], [2.0]])
    for rel in [("tolerance", "eq.2"), ("tolerance", "eq.3"), ("transitive.kernel", "gaussian", 1),
                ("transitive.kernel", "spherical", 3), ("kernel.frst", "gaussian.kernel", 0.5),
                "crisp"]:
        R = FuzzyRelation(rel).fit(X).matrix(X, X)
        assert np.allclose(np.diag(R), 1) and ((R >= 0) & (R <= 1)).all(), rel
    g = FuzzyRelation(("transitive.kernel", "gaussian", 1.0)).fit(X).matrix(X, X)
    assert g[0, 1] == pytest.approx(np.exp(-1)) and g[0, 2] == pytest.approx(np.exp(-4))
    with pytest.raises(ConfigError, match="type_relation"):
        FuzzyRelation("nearest")
    with pytest.raises(ConfigError, match="t-norm"):
        FuzzyRelation(type_aggregation=("t.tnorm", "drastic"))
    with pytest.raises(InputError, match="missing or infinite"):
        approximations([[np.nan], [1.0]], [0, 1])


# ---- properties

tables = st.integers(2, 12).flatmap(lambda n: st.tuples(
    st.lists(st.lists(st.integers(0, 4), min_size=3, max_size=3), min_size=n, max_size=n),
    st.lists(st.integers(0, 2), min_size=n, max_size=n)))


@settings(max_examples=40, deadline=None)
@given(tables, st.sampled_from(list(TNORMS)), st.sampled_from(list(IMPLICATORS)))
def test_lower_within_upper_and_dependency_in_0_1(table, tnorm, imp):
    X, y = np.asarray(table[0], float), table[1]
    fr = approximations(X, y, type_aggregation=("t.tnorm", tnorm), t_implicator=imp,
                        t_tnorm=tnorm)
    assert (fr.lower <= fr.upper + 1e-9).all()
    assert 0 <= fr.dependency <= 1


@settings(max_examples=40, deadline=None)
@given(tables)
def test_the_crisp_relation_gives_the_crisp_approximations(table):
    X, y = np.asarray(table[0], np.int64), np.asarray(table[1], np.int64)
    fr = approximations(X, y, type_relation="crisp", nominal="all")
    dt = DecisionTable.from_arrays(X, y, ["a", "b", "c"], "d")
    for k, c in enumerate(fr.classes):
        crisp = np.zeros(len(y), bool)
        crisp[crisp_lower(dt, dt.dlabels[list(dt.dlabels).index(c)])] = True
        assert (fr.lower[:, k] == crisp).all()
    assert dependency(X, y, type_relation="crisp", nominal="all") == pytest.approx(
        crisp_dependency(dt))


@settings(max_examples=40, deadline=None)
@given(tables, st.sampled_from(["lukasiewicz", "min", "product"]), st.integers(0, 2))
def test_dependency_is_monotone_in_the_attributes(table, tnorm, extra):
    X, y = np.asarray(table[0], float), table[1]
    kw = {"type_aggregation": ("t.tnorm", tnorm)}
    base = [a for a in range(3) if a != extra]
    assert dependency(X, y, base[:1], **kw) <= dependency(X, y, base, **kw) + 1e-12
    assert dependency(X, y, base, **kw) <= dependency(X, y, **kw) + 1e-12
    assert positive_region(X, y, [], **kw).max() <= 1

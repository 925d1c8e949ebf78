"""Mann–Whitney U and bootstrap intervals as the report uses them (scipy.stats underneath; the
reference p-values are textbook values, independent of scipy)."""

from __future__ import annotations

import numpy as np
import pytest

from roughnav.experiments.stats import bootstrap_ci, mann_whitney_u, mean_band

X = [1.83, 0.50, 1.62, 2.48, 1.68, 1.88, 1.55, 3.06, 1.30]
Y = [0.878, 0.647, 0.598, 2.05, 1.06, 1.29, 1.06, 3.14, 1.29]


def test_exact_small_samples() -> None:
    assert mann_whitney_u(X, Y).method == "normal"  # Y has ties: normal approximation
    x = [1, 4, 9, 10, 12]
    y = [2, 3, 5, 6, 7, 8]
    res = mann_whitney_u(x, y, "two-sided")
    assert res.method == "exact"
    assert res.u == 20.0
    assert res.p_value == pytest.approx(0.428571428571, rel=1e-9)
    assert mann_whitney_u(x, y, "greater").p_value == pytest.approx(0.214285714286, rel=1e-9)
    assert mann_whitney_u(x, y, "less").p_value == pytest.approx(0.835497835498, rel=1e-9)


def test_normal_approximation_with_ties() -> None:
    res = mann_whitney_u(X, Y, "two-sided")
    assert res.u == 58.0
    # scipy.stats.mannwhitneyu(X, Y, method="asymptotic", use_continuity=True)
    assert res.p_value == pytest.approx(0.132919458185, rel=1e-9)
    assert res.effect == pytest.approx(2 * 58 / 81 - 1)


def test_extremes() -> None:
    a = np.arange(20.0)
    b = np.arange(20.0) + 100
    res = mann_whitney_u(a, b, "less")
    assert res.p_value < 1e-9 and res.effect == -1.0
    same = mann_whitney_u([1, 1, 1], [1, 1, 1])
    assert same.p_value == 1.0 and same.effect == 0.0
    with pytest.raises(ValueError):
        mann_whitney_u([], [1.0])


def test_bootstrap_ci() -> None:
    rng = np.random.default_rng(0)
    v = rng.normal(10.0, 2.0, size=40)
    lo, hi = bootstrap_ci(v, seed=1)
    assert lo < v.mean() < hi
    assert hi - lo == pytest.approx(2 * 1.96 * v.std() / np.sqrt(40), rel=0.2)
    assert bootstrap_ci(v, seed=1) == (lo, hi)  # deterministic
    assert bootstrap_ci([3.0, 3.0]) == (3.0, 3.0)


def test_mean_band_resamples_whole_runs() -> None:
    curves = np.vstack([np.arange(5.0) + k for k in range(8)])
    mean, lo, hi = mean_band(curves)
    np.testing.assert_allclose(mean, np.arange(5.0) + 3.5)
    assert (lo <= mean).all() and (mean <= hi).all()
    # every run is a shifted copy, so the band's width is the same at every cycle
    np.testing.assert_allclose(hi - lo, (hi - lo)[0])
    # a cycle where every run has the same value has a one-point band
    flat = np.vstack([[1.0, 2.0 + k] for k in range(5)])
    mean, lo, hi = mean_band(flat)
    assert lo[0] == hi[0] == mean[0] == 1.0

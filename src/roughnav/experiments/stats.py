"""Statistics for the report, from ``scipy.stats``: Mann–Whitney U and percentile-bootstrap
intervals, in the form the report uses.

Both are deterministic: the bootstrap draws from a generator seeded by the caller, so a report
computed twice from the same runs is byte-identical (a resumed folder's summary equals an
uninterrupted one's).

Choices, stated once here:
* Mann–Whitney U: the exact null distribution when neither sample has ties and both have at
  most ``EXACT_MAX`` values, otherwise the normal approximation with the tie correction and a
  continuity correction (scipy's ``method="auto"`` switches to the approximation already above
  8 values; the exact test is cheap at the sizes of our seeds and stays exact up to 20 a side).
* Bootstrap: the percentile interval (scipy's default is BCa). Many of our per-seed measures are
  degenerate (every seed 0 collisions, or 100% success), where BCa is undefined and the
  percentile interval is the honest one-point answer; one method for every interval keeps them
  comparable.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np
from scipy import stats

Alternative = Literal["two-sided", "less", "greater"]

#: largest sample size (each side) for which the exact null distribution of U is used
EXACT_MAX = 20


@dataclass(frozen=True)
class MannWhitneyResult:
    u: float  # U statistic of the first sample: #pairs x > y, ties count 1/2
    p_value: float
    effect: float  # rank-biserial correlation 2U/(n1 n2) - 1: +1 when every x > every y
    method: str  # "exact" or "normal"


def mann_whitney_u(
    x: np.ndarray, y: np.ndarray, alternative: Alternative = "two-sided"
) -> MannWhitneyResult:
    """Mann–Whitney U test of x against y (``alternative="less"``: x tends to be smaller)."""
    x = np.asarray(x, dtype=float).ravel()
    y = np.asarray(y, dtype=float).ravel()
    if x.size == 0 or y.size == 0:
        raise ValueError("mann_whitney_u needs two non-empty samples")
    both = np.concatenate((x, y))
    ties = np.unique(both).size < both.size
    exact = not ties and max(x.size, y.size) <= EXACT_MAX
    res = stats.mannwhitneyu(x, y, alternative=alternative, use_continuity=True,
                             method="exact" if exact else "asymptotic")
    u = float(res.statistic)
    p = float(res.pvalue)
    if not np.isfinite(p):  # every value equal: no evidence either way
        p = 1.0
    return MannWhitneyResult(u, min(1.0, max(0.0, p)), 2.0 * u / (x.size * y.size) - 1.0,
                             "exact" if exact else "normal")


def bootstrap_ci(
    values: np.ndarray,
    *,
    level: float = 0.95,
    n_boot: int = 10_000,
    seed: int = 0,
) -> tuple[float, float]:
    """Percentile bootstrap interval of the mean. Deterministic for a given ``seed``."""
    v = np.asarray(values, dtype=float).ravel()
    if v.size == 0:
        return (float("nan"), float("nan"))
    if v.size == 1 or np.all(v == v[0]):
        return (float(v[0]), float(v[0]))
    ci = stats.bootstrap((v,), np.mean, n_resamples=n_boot, confidence_level=level,
                         method="percentile", rng=np.random.default_rng(seed)).confidence_interval
    return (float(ci.low), float(ci.high))


def mean_band(
    curves: np.ndarray, *, level: float = 0.95, n_boot: int = 2000, seed: int = 0
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Mean over seeds (axis 0) per cycle, with a percentile-bootstrap band of the mean.

    Whole seeds (rows) are resampled, so the band respects the correlation along a run; the
    resamples are drawn in batches to bound memory on long runs with many seeds."""
    c = np.asarray(curves, dtype=float)
    mean = c.mean(axis=0)
    if c.shape[0] < 2:
        return mean, mean.copy(), mean.copy()
    batch = max(1, min(n_boot, (1 << 24) // max(c.size, 1)))  # ~128 MB of resampled means
    ci = stats.bootstrap((c,), np.mean, axis=0, n_resamples=n_boot, confidence_level=level,
                         method="percentile", rng=np.random.default_rng(seed),
                         batch=batch).confidence_interval
    flat = np.all(c == c[0], axis=0)  # every run equal at this cycle: the band is the point
    lo = np.where(flat, mean, ci.low)
    hi = np.where(flat, mean, ci.high)
    return mean, lo, hi

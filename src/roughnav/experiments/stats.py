"""Statistics for the report, in plain numpy (no scipy): Mann–Whitney U and bootstrap intervals.

Both are deterministic: the bootstrap draws from a generator seeded by the caller, so a report
computed twice from the same runs is byte-identical (issue 5 compares resumed and fresh outputs).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np

Alternative = Literal["two-sided", "less", "greater"]


def rankdata(values: np.ndarray) -> np.ndarray:
    """Ranks 1..n with ties given their average rank (what the U statistic needs)."""
    x = np.asarray(values, dtype=float).ravel()
    order = np.argsort(x, kind="mergesort")
    xs = x[order]
    # boundaries of runs of equal values
    new_run = np.concatenate(([True], xs[1:] != xs[:-1]))
    run_id = np.cumsum(new_run) - 1
    starts = np.flatnonzero(new_run)
    ends = np.concatenate((starts[1:], [len(xs)]))
    avg = (starts + ends + 1) / 2.0  # mean of ranks starts+1 .. ends
    ranks = np.empty_like(x)
    ranks[order] = avg[run_id]
    return ranks


def _exact_u_cdf(n1: int, n2: int) -> np.ndarray:
    """P(U <= u) for u = 0..n1*n2 under H0 without ties (counting recursion of Mann & Whitney)."""
    # counts[i][j] is the frequency vector of U for sample sizes i, j; built up in j for fixed n1.
    # f(i, j, u) = f(i-1, j, u-j) + f(i, j-1, u)   (the largest value belongs to x or to y)
    table = [[None] * (n2 + 1) for _ in range(n1 + 1)]
    for i in range(n1 + 1):
        for j in range(n2 + 1):
            if i == 0 or j == 0:
                table[i][j] = np.ones(1)
                continue
            f = np.zeros(i * j + 1)
            a = table[i - 1][j]
            f[j : j + len(a)] += a
            b = table[i][j - 1]
            f[: len(b)] += b
            table[i][j] = f
    freq = table[n1][n2]
    return np.cumsum(freq) / freq.sum()


@dataclass(frozen=True)
class MannWhitneyResult:
    u: float  # U statistic of the first sample: #pairs x > y, ties count 1/2
    p_value: float
    effect: float  # rank-biserial correlation 2U/(n1 n2) - 1: +1 when every x > every y
    method: str  # "exact" or "normal"


def mann_whitney_u(
    x: np.ndarray, y: np.ndarray, alternative: Alternative = "two-sided"
) -> MannWhitneyResult:
    """Mann–Whitney U test of x against y.

    ``alternative="less"`` tests whether x tends to be smaller than y. Exact null distribution for
    small samples without ties (n1, n2 <= 20); otherwise the normal approximation with the tie
    correction of the variance and a continuity correction of 0.5.
    """
    x = np.asarray(x, dtype=float).ravel()
    y = np.asarray(y, dtype=float).ravel()
    n1, n2 = len(x), len(y)
    if n1 == 0 or n2 == 0:
        raise ValueError("mann_whitney_u needs two non-empty samples")
    ranks = rankdata(np.concatenate((x, y)))
    u = float(ranks[:n1].sum() - n1 * (n1 + 1) / 2.0)
    mn = n1 * n2
    effect = 2.0 * u / mn - 1.0
    _, counts = np.unique(np.concatenate((x, y)), return_counts=True)
    ties = bool((counts > 1).any())
    if not ties and n1 <= 20 and n2 <= 20:
        cdf = _exact_u_cdf(n1, n2)
        k = round(u)  # integral without ties
        p_less = cdf[k]  # P(U <= u)
        p_greater = 1.0 - (cdf[k - 1] if k > 0 else 0.0)  # P(U >= u)
        method = "exact"
    else:
        n = n1 + n2
        tie_term = float((counts**3 - counts).sum()) / (n * (n - 1))
        sigma = math.sqrt(mn / 12.0 * ((n + 1) - tie_term))
        mu = mn / 2.0
        if sigma == 0.0:  # every value equal: no evidence either way
            return MannWhitneyResult(u, 1.0, effect, "normal")
        p_less = _norm_cdf((u - mu + 0.5) / sigma)
        p_greater = 1.0 - _norm_cdf((u - mu - 0.5) / sigma)
        method = "normal"
    if alternative == "less":
        p = p_less
    elif alternative == "greater":
        p = p_greater
    else:
        p = min(1.0, 2.0 * min(p_less, p_greater))
    return MannWhitneyResult(u, float(min(1.0, max(0.0, p))), effect, method)


def _norm_cdf(z: float) -> float:
    return 0.5 * math.erfc(-z / math.sqrt(2.0))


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
        return (math.nan, math.nan)
    if v.size == 1 or np.all(v == v[0]):
        return (float(v[0]), float(v[0]))
    rng = np.random.default_rng(seed)
    idx = rng.integers(0, v.size, size=(n_boot, v.size))
    means = v[idx].mean(axis=1)
    lo, hi = np.quantile(means, [(1.0 - level) / 2.0, 1.0 - (1.0 - level) / 2.0])
    return (float(lo), float(hi))


def mean_band(
    curves: np.ndarray, *, level: float = 0.95, n_boot: int = 2000, seed: int = 0
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Mean over seeds (axis 0) per cycle, with a percentile-bootstrap band of the mean."""
    c = np.asarray(curves, dtype=float)
    mean = c.mean(axis=0)
    n = c.shape[0]
    if n < 2:
        return mean, mean.copy(), mean.copy()
    rng = np.random.default_rng(seed)
    idx = rng.integers(0, n, size=(n_boot, n))
    # resample whole seeds (rows) so the band respects the correlation along a run
    boot = c[idx].mean(axis=1)
    lo, hi = np.quantile(boot, [(1.0 - level) / 2.0, 1.0 - (1.0 - level) / 2.0], axis=0)
    return mean, lo, hi

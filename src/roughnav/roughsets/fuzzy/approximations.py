"""Fuzzy lower and upper approximations of the decision classes, the fuzzy positive region and
the degree of dependency (R's ``BC.LU.approximation.FRST``, ``BC.positive.reg.FRST``).

For a class A (crisp: A(y) = 1 for its members) and a relation R:

* ``type_LU="implicator.tnorm"`` (Radzikowska & Kerre 2002):
  lower(x) = min_y I(R(x, y), A(y)), upper(x) = max_y T(R(x, y), A(y));
* ``"owa"`` (Cornelis, Verbiest & Jensen 2010): the min and max replaced by ordered weighted
  averages: ``w_owa`` a weight vector (its first weight for the smallest value of the lower
  approximation, the largest of the upper) or a name of :data:`OWA_WEIGHTS`; by default R's
  ``m.owa`` weights 2^(m−i)/(2^m − 1), i = 1..m, with m = ``m_owa``;
* ``"vqrs"`` (Cornelis, De Cock & Radzikowska 2007): lower(x) = Q_most(p), upper(x) = Q_some(p)
  with p = Σ_y T(R(x, y), A(y)) / Σ_y R(x, y) and the quantifiers of :func:`quantifier`
  (R's ``q.most = (0.2, 1)``, ``q.some = (0.1, 0.6)``);
* ``"fvprs"`` (Zhao, Tsang & Chen 2009): lower(x) = min_y I(R(x, y), max(A(y), α)),
  upper(x) = max_y T(R(x, y), min(A(y), 1 − α)), ``alpha = 0.05``.

The positive region is POS(x) = max over the classes of lower(x), the dependency
γ = Σ_x POS(x) / n (R's ``degree.dependency``). Computation is exact, in blocks of rows so that
memory stays bounded; n² work.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from roughnav.errors import ConfigError, InputError
from roughnav.roughsets.fuzzy.relations import (
    BLOCK,
    IMPLICATORS,
    TNORMS,
    FuzzyRelation,
    check_name,
    fit_relation,
)

Array = np.ndarray
TYPES_LU = ("implicator.tnorm", "owa", "vqrs", "fvprs")
#: OWA weight vectors of length k by name (first weight: the most important value).
OWA_WEIGHTS = ("linear", "additive", "exponential", "invadd", "mean", "strict")


def owa_weights(kind: Any, k: int) -> Array:
    """k OWA weights summing to 1, the first for the most important value (the largest for an
    upper approximation, the smallest for a lower one).

    ``linear`` = ``additive``: 2(k + 1 − i)/(k(k + 1)) (Lenz et al.'s additive weights, the
    fuzzy-rough-learn default); ``exponential``: 2^(k−i)/(2^k − 1) (R's ``m.owa``); ``invadd``:
    (1/i)/H_k; ``mean``: 1/k; ``strict``: (1, 0, …): the min or max. A sequence is used as given
    (padded with zeros, or cut, to k; R's ``w.owa``)."""
    if k < 1:
        raise ConfigError(f"an OWA weight vector needs k ≥ 1, not {k}")
    if not isinstance(kind, str):
        w = np.asarray(kind, dtype=np.float64).reshape(-1)
        if w.size == 0 or (w < 0).any() or not np.isfinite(w).all() or w.sum() <= 0:
            raise ConfigError("w_owa must be non-negative weights with a positive sum")
        w = np.concatenate([w, np.zeros(max(0, k - w.size))])[:k]
        return w / w.sum() if w.sum() > 0 else np.eye(1, k).reshape(-1)
    check_name("the OWA weights", kind, OWA_WEIGHTS)
    i = np.arange(1, k + 1, dtype=np.float64)
    if kind in ("linear", "additive"):
        return 2 * (k + 1 - i) / (k * (k + 1))
    if kind == "exponential":
        return 2.0 ** (k - i) / (2.0**k - 1)
    if kind == "invadd":
        return (1 / i) / (1 / i).sum()
    if kind == "mean":
        return np.full(k, 1 / k)
    return np.eye(1, k).reshape(-1)


def quantifier(p: Array, alpha: float, beta: float) -> Array:
    """R's smooth quantifier Q_(α,β): 0 up to α, 1 from β, two parabolas in between."""
    p = np.asarray(p, dtype=np.float64)
    mid = (alpha + beta) / 2
    span = (beta - alpha) ** 2
    out = np.where(p <= alpha, 0.0, 1.0)
    rise = (p > alpha) & (p <= mid)
    out = np.where(rise, 2 * (p - alpha) ** 2 / span, out)
    fall = (p > mid) & (p < beta)
    return np.where(fall, 1 - 2 * (p - beta) ** 2 / span, out)


def check_pair(name: str, value: Any) -> tuple[float, float]:
    try:
        a, b = (float(v) for v in value)
    except (TypeError, ValueError):
        raise ConfigError(f"{name} must be two numbers (alpha, beta), not {value!r}") from None
    if not 0 <= a < b <= 1:
        raise ConfigError(f"{name} must satisfy 0 ≤ alpha < beta ≤ 1, not {value!r}")
    return a, b


@dataclass(frozen=True)
class LUParams:
    """The approximation settings (R's ``type.LU`` and ``control``)."""

    type_LU: str = "implicator.tnorm"
    t_implicator: str = "lukasiewicz"
    t_tnorm: str = "lukasiewicz"
    q_some: tuple[float, float] = (0.1, 0.6)
    q_most: tuple[float, float] = (0.2, 1.0)
    m_owa: int | None = None
    w_owa: Any = None
    alpha: float = 0.05

    def check(self) -> LUParams:
        check_name("type_LU", self.type_LU, TYPES_LU)
        check_name("t_implicator", self.t_implicator, list(IMPLICATORS))
        check_name("t_tnorm", self.t_tnorm, list(TNORMS))
        check_pair("q_some", self.q_some)
        check_pair("q_most", self.q_most)
        if self.m_owa is not None and (not isinstance(self.m_owa, int | np.integer) or self.m_owa < 1):
            raise ConfigError(f"m_owa must be an integer ≥ 1, not {self.m_owa!r}")
        if not isinstance(self.alpha, int | float) or not 0 <= self.alpha <= 1:
            raise ConfigError(f"alpha must lie in [0, 1], not {self.alpha!r}")
        return self


def _owa_rows(values: Array, w: Array, largest_first: bool) -> Array:
    """OWA of each row of ``values`` with weights w (only the first len(w) ordered values)."""
    k = min(w.size, values.shape[1])
    w = w[:k] / w[:k].sum()
    if largest_first:
        part = -np.partition(-values, k - 1, axis=1)[:, :k] if k < values.shape[1] else values
        part = -np.sort(-part, axis=1)
    else:
        part = np.partition(values, k - 1, axis=1)[:, :k] if k < values.shape[1] else values
        part = np.sort(part, axis=1)
    return part @ w


def lower_upper_block(R: Array, y: Array, n_classes: int, p: LUParams) -> tuple[Array, Array]:
    """Lower and upper memberships (rows of R × classes) from a block of the relation between
    query rows and the training rows (their classes ``y``, codes 0..n_classes−1)."""
    imp, tn = IMPLICATORS[p.t_implicator], TNORMS[p.t_tnorm]
    nq = R.shape[0]
    lower = np.empty((nq, n_classes))
    upper = np.empty((nq, n_classes))
    if p.type_LU == "vqrs":
        total = R.sum(axis=1)
        qs, qm = check_pair("q_some", p.q_some), check_pair("q_most", p.q_most)
    for c in range(n_classes):
        A = (y == c).astype(np.float64)[None, :]
        if p.type_LU == "vqrs":
            inter = tn(R, np.broadcast_to(A, R.shape)).sum(axis=1)
            with np.errstate(invalid="ignore", divide="ignore"):
                share = np.where(total > 0, inter / np.where(total > 0, total, 1), 0.0)
            lower[:, c] = quantifier(share, *qm)
            upper[:, c] = quantifier(share, *qs)
            continue
        if p.type_LU == "fvprs":
            lo_vals = imp(R, np.maximum(A, p.alpha))
            up_vals = tn(R, np.broadcast_to(np.minimum(A, 1 - p.alpha), R.shape))
        else:
            lo_vals = imp(R, A)
            up_vals = tn(R, np.broadcast_to(A, R.shape))
        if p.type_LU == "owa":
            m = p.m_owa if p.m_owa is not None else R.shape[1]
            wl = owa_weights("exponential" if p.w_owa is None else p.w_owa, m)
            lower[:, c] = _owa_rows(lo_vals, wl, largest_first=False)
            upper[:, c] = _owa_rows(up_vals, wl, largest_first=True)
        else:
            lower[:, c] = lo_vals.min(axis=1)
            upper[:, c] = up_vals.max(axis=1)
    return lower, upper


@dataclass
class FuzzyRoughSet:
    """Memberships of every object in the lower and upper approximations of every class."""

    classes: Array
    lower: Array  # (n, classes)
    upper: Array

    @property
    def positive_region(self) -> Array:
        return self.lower.max(axis=1)

    @property
    def dependency(self) -> float:
        return float(self.positive_region.mean()) if self.lower.shape[0] else 0.0

    @property
    def boundary(self) -> Array:
        """upper − lower per object and class (R's ``boundary.freg``)."""
        return self.upper - self.lower


def class_codes(y: Any) -> tuple[Array, Array]:
    y = np.asarray(y)
    if y.ndim != 1:
        y = y.reshape(-1)
    classes, codes = np.unique(y, return_inverse=True)
    return classes, codes.reshape(-1)


def approximations(X: Any, y: Any, attributes: Sequence[int] | None = None, *,
                   type_relation: Any = ("tolerance", "eq.1"),
                   type_aggregation: Any = ("t.tnorm", "lukasiewicz"),
                   type_LU: str = "implicator.tnorm", t_implicator: str = "lukasiewicz",
                   t_tnorm: str = "lukasiewicz", q_some: Any = (0.1, 0.6),
                   q_most: Any = (0.2, 1.0), m_owa: int | None = None, w_owa: Any = None,
                   alpha: float = 0.05, nominal: Any = "auto",
                   block: int = BLOCK) -> FuzzyRoughSet:
    """The fuzzy lower and upper approximations of the classes of ``y`` on the objects X
    (R's ``BC.IND.relation.FRST`` then ``BC.LU.approximation.FRST``; parameters as R names them,
    see the module docstring). X may mix numbers and labels (``nominal``: "auto", "all", "none",
    a mask or indices). ``m_owa`` defaults to half the number of columns of the decision table
    (conditions and decision), rounded, as in R.
    """
    p = LUParams(type_LU, t_implicator, t_tnorm, tuple(q_some), tuple(q_most), m_owa, w_owa,
                 alpha).check()
    rel, _, Z = fit_relation(X, type_relation, type_aggregation, nominal)
    classes, codes = class_codes(y)
    if codes.size != Z.shape[0]:
        raise InputError(f"X has {Z.shape[0]} rows and y {codes.size}")
    return approximate(rel, Z, codes, classes, p, attributes, block)


def approximate(rel: FuzzyRelation, Z: Array, codes: Array, classes: Array, p: LUParams,
                attributes: Sequence[int] | None = None, block: int = BLOCK) -> FuzzyRoughSet:
    """:func:`approximations` on encoded data and a fitted relation."""
    n = Z.shape[0]
    if p.type_LU == "owa" and p.m_owa is None:  # R's default: half the table's columns
        p = dataclasses.replace(p, m_owa=max(1, round(0.5 * (Z.shape[1] + 1))))
    lower = np.empty((n, classes.size))
    upper = np.empty((n, classes.size))
    for sl, R in rel.blocks(Z, Z, attributes, block):
        lower[sl], upper[sl] = lower_upper_block(R, codes, classes.size, p)
    return FuzzyRoughSet(classes, lower, upper)


def positive_region(X: Any, y: Any, attributes: Sequence[int] | None = None,
                    **kwargs: Any) -> Array:
    """The fuzzy positive region: each object's membership, max over the classes of the lower
    approximation (R's ``positive.freg``); keyword arguments as :func:`approximations`."""
    return approximations(X, y, attributes, **kwargs).positive_region


def dependency(X: Any, y: Any, attributes: Sequence[int] | None = None, **kwargs: Any) -> float:
    """The fuzzy degree of dependency γ = Σ POS(x) / n (R's ``degree.dependency``)."""
    return approximations(X, y, attributes, **kwargs).dependency

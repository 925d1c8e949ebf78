"""Fuzzy-rough feature and instance selection (R's ``FS.quickreduct.FRST``, ``IS.FRIS.FRST``,
``IS.FRPS.FRST``), numpy only.

**QuickReduct** (Jensen & Shen 2002): start from no attribute; add, one at a time, the attribute
whose addition gives the best measure; stop when the measure reaches that of all attributes
(within ``epsilon``) or at ``max_attributes``; when no attribute improves the measure the best
is added all the same (two attributes may discern what neither does alone). The relation must
be aggregated by a t-norm (then R_{B∪{a}} = T(R_B, R_a) and the measures are monotone in B).
The measures (R's ``type.method``), for crisp decisions, with POS(x) the membership of x in the
lower approximation of its own class:

* ``"fuzzy.dependency"``: γ_B = Σ_x POS(x) / n (implicator/t-norm model);
* ``"fuzzy.boundary.reg"``: the total uncertainty λ_B = Σ_x Σ_c (upper_c(x) − lower_c(x)) /
  (n · classes), minimised (Jensen & Shen 2009);
* ``"vqrs"``: the dependency of the VQRS lower approximation, Q_most(Σ_{y ∈ [x]} R(x, y) /
  Σ_y R(x, y)) (Cornelis & Jensen 2008);
* ``"owa"``: the dependency of the OWA lower approximation with R's ``m.owa`` weights
  (Cornelis, Verbiest & Jensen 2010);
* ``"min.positive.reg"``: min_x POS(x) (Cornelis et al. 2010);
* ``"fuzzy.discernibility"``: the degree of satisfaction of the fuzzy discernibility function,
  Σ over pairs of different classes of (1 − R_B(x, y)) (Jensen & Shen 2009; the t-conorm dual to
  the t-norm), relative to all attributes.

R takes the positive region of VQRS and OWA as the maximum over all classes; here it is the own
class's membership (the definition of the cited papers; the same for the implicator/t-norm
model). R's ``rfrs``, ``fvprs`` and ``beta.pfrs`` measures are not implemented.

**How it is fast.** The state is the list of object pairs (x, y), x ≠ y, whose R_B(x, y) is not
0 yet: a pair at 0 stays at 0 under every t-norm and contributes the neutral value to every
measure (I(0, b) = 1 for every implicator here), so it is dropped. Pairs of the same class are
kept only by the measures that need them (vqrs; the others when I(a, 1) ≠ 1). Memory: about
20 bytes per pair at the start (n(n−1) pairs at most).
"""

from __future__ import annotations

import itertools
import os
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from roughnav.errors import ConfigError, InputError, SearchLimitError
from roughnav.roughsets.fuzzy.approximations import (
    LUParams,
    approximate,
    check_pair,
    class_codes,
    owa_weights,
    quantifier,
)
from roughnav.roughsets.fuzzy.relations import (
    BLOCK,
    IMPLICATORS,
    TNORMS,
    FuzzyRelation,
    check_name,
    fit_relation,
)

Array = np.ndarray
Progress = Callable[[int, int, str], None]

#: QuickReduct measures by R's names (``type.method``).
MEASURES = {
    "fuzzy.dependency": "degree of dependency (implicator/t-norm lower approximation)",
    "fuzzy.boundary.reg": "total uncertainty of the fuzzy boundary regions (minimised)",
    "vqrs": "dependency of the vaguely quantified lower approximation (q_most)",
    "owa": "dependency of the OWA lower approximation (m_owa exponential weights)",
    "min.positive.reg": "the least membership in the positive region",
    "fuzzy.discernibility": "degree of satisfaction of the fuzzy discernibility function",
}
#: pairs the QuickReduct state may hold (about 20 bytes each)
MAX_PAIRS = 60_000_000
#: FRPS holds every object's neighbours in order: n² integers
FRPS_MAX_OBJECTS = 15_000


@dataclass
class QuickReduct:
    """The outcome of :func:`quickreduct`: the chosen attributes in the order they were added,
    the measure after each addition, that of all attributes, and whether it was reached."""

    attributes: list[int]
    names: list[str]
    measures: list[float]
    full: float
    measure: str
    reached: bool
    trace: list[dict[str, Any]] = field(default_factory=list)


class _Pairs:
    """The object pairs with R_B > 0, sorted by (x, class of y). ``symmetric``: each unordered
    pair once (x < y), for the measures that only need each row's maximum (R is symmetric):
    half the work."""

    def __init__(self, n: int, codes: Array, keep_same: bool, symmetric: bool = False) -> None:
        self.symmetric = symmetric
        k = int(codes.max()) + 1 if codes.size else 1
        rows = []
        cols = []
        order = np.argsort(codes, kind="stable")
        for start in range(0, n, max(1, BLOCK // max(n, 1))):
            x = np.arange(start, min(n, start + max(1, BLOCK // max(n, 1))))
            xx = np.repeat(x, n)
            yy = np.tile(order, x.size)
            keep = xx < yy if symmetric else xx != yy
            if not keep_same:
                keep &= codes[xx] != codes[yy]
            rows.append(xx[keep].astype(np.int32))
            cols.append(yy[keep].astype(np.int32))
        self.px = np.concatenate(rows) if rows else np.zeros(0, np.int32)
        self.py = np.concatenate(cols) if cols else np.zeros(0, np.int32)
        self.r = np.ones(self.px.size, dtype=np.float32)
        self.n, self.k = n, k
        self.codes = codes
        self._index()

    def _index(self) -> None:
        self.same = self.codes[self.px] == self.codes[self.py]
        counts = np.bincount(self.px, minlength=self.n)
        self.nonempty = np.flatnonzero(counts)
        starts = np.concatenate([[0], np.cumsum(counts)[:-1]])
        self.starts = starts[self.nonempty]
        self.counts = counts
        if self.symmetric:  # the same pairs seen from y
            self.perm = np.argsort(self.py, kind="stable")
            cy = np.bincount(self.py, minlength=self.n)
            self.nonempty_y = np.flatnonzero(cy)
            self.starts_y = np.concatenate([[0], np.cumsum(cy)[:-1]])[self.nonempty_y]
            return
        # segments of (x, class of y): pairs are sorted by x, then by y's class
        key = self.px.astype(np.int64) * self.k + self.codes[self.py]
        if key.size:
            brk = np.flatnonzero(np.diff(key)) + 1
            self.seg_starts = np.concatenate([[0], brk])
            self.seg_other = ~self.same[self.seg_starts]
        else:
            self.seg_starts = np.zeros(0, np.int64)
            self.seg_other = np.zeros(0, bool)

    def keep(self, r: Array) -> None:
        live = r > 0
        self.px, self.py, self.r = self.px[live], self.py[live], r[live]
        self._index()

    def row_min(self, v: Array, neutral: float) -> Array:
        out = np.full(self.n, neutral)
        if v.size:
            out[self.nonempty] = np.minimum(np.minimum.reduceat(v, self.starts), neutral)
        return out

    def row_max(self, v: Array) -> Array:
        out = np.zeros(self.n, dtype=np.float64)
        if v.size:
            out[self.nonempty] = np.maximum(np.maximum.reduceat(v, self.starts), 0)
            if self.symmetric:
                side = np.maximum.reduceat(v[self.perm], self.starts_y)
                out[self.nonempty_y] = np.maximum(out[self.nonempty_y], side)
        return out

    def row_sum(self, v: Array) -> Array:
        return np.bincount(self.px, weights=v, minlength=self.n)


class _Measure:
    def __init__(self, name: str, codes: Array, lu: LUParams, n_cols: int) -> None:
        self.name = name
        self.codes = codes
        self.imp = IMPLICATORS[lu.t_implicator]
        self.q_most = check_pair("q_most", lu.q_most)
        n = codes.size
        self.n = n
        self.k = int(codes.max()) + 1 if n else 1
        probe = np.linspace(0, 1, 11)
        self.ones_at_1 = bool(np.allclose(self.imp(probe, np.ones_like(probe)), 1))
        # I(a, 0) = 1 − a (Łukasiewicz, Kleene–Dienes, …): POS(x) = 1 − max over the other
        # classes of R, one pass
        self.negation = bool(np.allclose(self.imp(probe, np.zeros_like(probe)), 1 - probe))
        self.keep_same = name == "vqrs" or not self.ones_at_1
        self.symmetric = (self.negation and not self.keep_same
                          and name in ("fuzzy.dependency", "min.positive.reg"))
        m = lu.m_owa if lu.m_owa is not None else max(1, round(0.5 * (n_cols + 1)))
        self.w_owa = owa_weights("exponential" if lu.w_owa is None else lu.w_owa, m)
        self.other_pairs = float(n * n - np.sum(np.bincount(codes) ** 2)) if n else 0.0

    @property
    def minimise(self) -> bool:
        return self.name == "fuzzy.boundary.reg"

    def first(self, rel: FuzzyRelation, col: Array, j: int) -> float:
        """The measure of attribute j alone (dependency measures with I(a, 0) = 1 − a): POS(x)
        = 1 − R_j(x, the nearest value among the other classes), R_j falling with |x − y|."""
        pos = np.ones(self.n)
        for c in range(self.k):
            own = self.codes == c
            others = np.sort(col[~own])
            if others.size == 0 or not own.any():
                continue
            xs = col[own]
            i = np.searchsorted(others, xs)
            left = others[np.clip(i - 1, 0, others.size - 1)]
            right = others[np.clip(i, 0, others.size - 1)]
            near = np.where(np.abs(xs - left) <= np.abs(xs - right), left, right)
            pos[own] = 1 - rel.attribute(j, xs, near).astype(np.float32)
        return float(pos.mean(dtype=np.float64) if self.name == "fuzzy.dependency"
                     else pos.min())

    def pos(self, P: _Pairs, r: Array) -> Array:
        if self.negation and not self.keep_same:
            return 1 - P.row_max(r)
        vals = np.where(P.same, self.imp(r, np.ones_like(r)), self.imp(r, np.zeros_like(r)))
        return P.row_min(vals, 1.0)

    def value(self, P: _Pairs, r: Array) -> float:
        """The measure on the pairs' relation r; r may hold values below 0 that stand for 0
        (the Łukasiewicz fast path leaves the clipping to here, where it is needed)."""
        n = self.n
        if n == 0:
            return 0.0
        if not (self.negation and not self.keep_same and self.name in (
                "fuzzy.dependency", "min.positive.reg", "fuzzy.boundary.reg",
                "fuzzy.discernibility")):
            r = np.maximum(r, 0)
        if self.name in ("fuzzy.dependency", "min.positive.reg"):
            pos = self.pos(P, r)
            return float(pos.mean(dtype=np.float64) if self.name == "fuzzy.dependency"
                         else pos.min())
        if self.name == "fuzzy.boundary.reg":
            pos = self.pos(P, r)
            up = 0.0
            if r.size:
                seg_max = np.maximum(np.maximum.reduceat(r, P.seg_starts), 0)
                up = float(seg_max[P.seg_other].sum())
            return (float((1 - pos).sum()) + up) / (n * self.k)
        if self.name == "vqrs":
            same = P.row_sum(np.where(P.same, r, 0.0))
            total = P.row_sum(r)
            return float(quantifier((1 + same) / (1 + total), *self.q_most).mean())
        if self.name == "fuzzy.discernibility":
            if self.other_pairs == 0:
                return 1.0
            return float(self.other_pairs - np.maximum(r[~P.same], 0).sum(dtype=np.float64))
        return float(self._owa(P, r).mean())

    def _owa(self, P: _Pairs, r: Array) -> Array:
        """Own-class OWA lower approximation: the m smallest of I(R(x, y), [y ∈ class of x])
        over all y (the absent pairs and x itself give 1)."""
        vals = np.where(P.same, self.imp(r, np.ones_like(r)), self.imp(r, np.zeros_like(r)))
        m = self.w_owa.size
        out = np.empty(self.n)
        width = int(P.counts.max(initial=0))
        rows_per = max(1, BLOCK // max(width, 1))
        local = np.arange(P.px.size) - np.repeat(
            np.concatenate([[0], np.cumsum(P.counts)[:-1]]), P.counts)
        starts = np.concatenate([[0], np.cumsum(P.counts)])
        for a in range(0, self.n, rows_per):
            b = min(self.n, a + rows_per)
            dense = np.ones((b - a, max(width, m)))
            lo, hi = starts[a], starts[b]
            dense[P.px[lo:hi] - a, local[lo:hi]] = vals[lo:hi]
            part = np.sort(np.partition(dense, m - 1, axis=1)[:, :m], axis=1)
            out[a:b] = part @ self.w_owa
        return out

    def better(self, a: float, b: float) -> bool:
        return a < b - 1e-12 if self.minimise else a > b + 1e-12

    def reached(self, value: float, full: float, epsilon: float) -> bool:
        # the state is float32 and sums in another order than the pass over all attributes:
        # a relative tolerance of 1e-6
        tol = 1e-6 * max(1.0, abs(full))
        if self.name == "fuzzy.discernibility":
            return value >= full * (1 - epsilon) - tol
        if self.minimise:
            return value <= full + epsilon + tol
        return value >= full - epsilon - tol


def quickreduct(X: Any, y: Any, measure: str = "fuzzy.dependency", *,
                type_relation: Any = ("tolerance", "eq.1"),
                type_aggregation: Any = ("t.tnorm", "lukasiewicz"),
                t_implicator: str = "lukasiewicz", q_most: Any = (0.2, 1.0),
                m_owa: int | None = None, w_owa: Any = None, epsilon: float = 0.0,
                max_attributes: int | None = None, nominal: Any = "auto",
                names: Sequence[str] | None = None, n_jobs: int | None = None,
                progress: Progress | None = None) -> QuickReduct:
    """Fuzzy-rough QuickReduct (R's ``FS.quickreduct.FRST`` with ``type.QR = "fuzzy.QR"``):
    see the module docstring. ``epsilon``: stop once the measure is within ``epsilon`` of that of
    all attributes (for ``fuzzy.discernibility`` a share of it). ``n_jobs``: threads measuring
    the candidates (default None: 1; -1: one per core)."""
    check_name("measure (type.method)", measure, list(MEASURES))
    if not isinstance(epsilon, int | float) or not 0 <= epsilon < 1:
        raise ConfigError(f"epsilon must lie in [0, 1), not {epsilon!r}")
    if max_attributes is not None and (not isinstance(max_attributes, int) or max_attributes < 1):
        raise ConfigError(f"max_attributes must be an integer ≥ 1, not {max_attributes!r}")
    if n_jobs is None:
        n_jobs = 1
    elif n_jobs == -1:
        n_jobs = os.cpu_count() or 1
    elif isinstance(n_jobs, bool) or not isinstance(n_jobs, int) or n_jobs < 1:
        raise ConfigError(f"n_jobs must be an integer ≥ 1, -1 or None, not {n_jobs!r}")
    lu = LUParams(t_implicator=t_implicator, q_most=tuple(q_most), m_owa=m_owa,
                  w_owa=w_owa).check()
    rel, _, Z = fit_relation(X, type_relation, type_aggregation, nominal)
    if not rel.spec.tnorm_aggregation:
        raise ConfigError("QuickReduct needs a relation aggregated by a t-norm "
                          "(type_aggregation=('t.tnorm', ...) or 'crisp'), not "
                          f"{rel.spec.aggregation!r} with {rel.spec.relation!r}")
    _, codes = class_codes(y)
    n, m = Z.shape
    if codes.size != n:
        raise InputError(f"X has {n} rows and y {codes.size}")
    names = [f"x{j}" for j in range(m)] if names is None else [str(s) for s in names]
    meas = _Measure(measure, codes, lu, m)
    pairs = n * (n - 1) if meas.keep_same else int(meas.other_pairs)
    pairs //= 2 if meas.symmetric else 1
    if pairs > MAX_PAIRS:
        raise SearchLimitError(f"QuickReduct on {n:,} objects would hold {pairs:,} object pairs "
                               f"(over {MAX_PAIRS:,}): select instances first (FRIS, FRPS) or "
                               "use a sample")
    tn = TNORMS[rel.spec.tnorm]
    cols = [np.ascontiguousarray(Z[:, j]) for j in range(m)]
    # eq.1 under the Łukasiewicz t-norm: T(R_B, R_a) = max(0, R_B − |x − y| / range), on the
    # range-scaled column (values clipped to the range, so |x − y| / range ≤ 1): three passes
    lukasiewicz_eq1 = (rel.spec.relation == "tolerance" and rel.spec.similarity == "eq.1"
                       and rel.spec.tnorm == "lukasiewicz" and rel.spec.aggregation == "t.tnorm")
    scaled = [((np.clip(c, rel.low[j], rel.high[j]) - rel.low[j]) / rel.range[j]).astype(np.float32)
              for j, c in enumerate(cols)]

    def step_r(P: _Pairs, j: int) -> Array:
        if lukasiewicz_eq1 and not rel.nominal[j]:
            c = scaled[j]
            d = c[P.px]
            d -= c[P.py]
            np.abs(d, out=d)
            return np.subtract(P.r, d, out=d)  # below 0 stands for 0: see _Measure.value
        c = cols[j]
        return tn(P.r, rel.attribute(j, c[P.px], c[P.py]).astype(np.float32)).astype(np.float32)

    # the measure of all attributes: every attribute applied in turn, dead pairs dropped
    full_state = _Pairs(n, codes, meas.keep_same, meas.symmetric)
    for j in range(m):
        full_state.keep(step_r(full_state, j))
        if progress is not None:
            progress(j + 1, m, "attributes (all)")
    full = meas.value(full_state, full_state.r)
    del full_state

    P = _Pairs(n, codes, meas.keep_same, meas.symmetric)
    chosen: list[int] = []
    values: list[float] = []
    current = meas.value(P, P.r)
    trace: list[dict[str, Any]] = []
    limit = m if max_attributes is None else min(m, max_attributes)
    reached = meas.reached(current, full, epsilon)
    constant = [bool(np.all(Z[:, j] == Z[0, j])) if n else True for j in range(m)]
    pool = ThreadPoolExecutor(n_jobs) if n_jobs > 1 else None
    try:
        while not reached and len(chosen) < limit:
            # the best attribute, even one that does not improve the measure (a pair of attributes
            # may discern what neither does alone); ties to the first. The candidates are measured
            # in n_jobs threads (numpy releases the GIL); only the winner's relation is kept.
            # a constant attribute (R_a = 1 everywhere) changes nothing: never a candidate
            rest = [j for j in range(m) if j not in chosen and not constant[j]]
            if not rest:  # every attribute that matters is in: the relation is that of all
                reached = True
                break
            counter = itertools.count(1)

            def measure_of(j: int, P: _Pairs = P, total: int = len(rest), step: int = len(chosen) + 1,
                           counter: Iterator[int] = counter) -> float:
                v = meas.value(P, step_r(P, j))
                if progress is not None:
                    progress(next(counter), total, f"attributes (step {step})")
                return v

            if not chosen and meas.symmetric:
                # the first step on one attribute alone: each object's most similar object of
                # another class holds the nearest value of another class (sorting, no pairs)
                vals = [meas.first(rel, cols[j], j) for j in rest]
            elif pool is not None:
                vals = list(pool.map(measure_of, rest))
            else:
                vals = [measure_of(j) for j in rest]
            best_j, best_v = -1, np.nan
            for j, v in zip(rest, vals, strict=True):
                if best_j < 0 or meas.better(v, best_v):
                    best_j, best_v = j, v
            if best_j < 0:
                break
            best_r = step_r(P, best_j)
            chosen.append(best_j)
            values.append(best_v)
            trace.append({"attribute": names[best_j], "measure": best_v, "pairs": int(P.r.size)})
            current = best_v
            P.keep(best_r)
            reached = meas.reached(current, full, epsilon) or len(chosen) == m
    finally:
        if pool is not None:
            pool.shutdown()
    return QuickReduct(chosen, [names[j] for j in chosen], values, full, measure, reached, trace)


# ---------------------------------------------------------------- instance selection


def _pos_own(rel: FuzzyRelation, Z: Array, codes: Array, imp: str) -> Array:
    """POS(x): the lower approximation of x's own class at x (implicator/t-norm model)."""
    classes = np.unique(codes)
    fr = approximate(rel, Z, np.searchsorted(classes, codes), classes,
                     LUParams(t_implicator=imp).check())
    return fr.lower[np.arange(codes.size), np.searchsorted(classes, codes)]


def fris(X: Any, y: Any, *, threshold_tau: float = 0.95, alpha: float = 1.0,
         type_aggregation: Any = ("t.tnorm", "lukasiewicz"), t_implicator: str = "lukasiewicz",
         nominal: Any = "auto") -> Array:
    """Fuzzy-rough instance selection (Jensen & Cornelis 2010; R's ``IS.FRIS.FRST``): keep the
    objects whose membership in the fuzzy positive region is at least ``threshold_tau``, under
    the relation max(0, 1 − α |x − y| / range) per attribute (R's "eq.instance.selection").
    Returns the boolean mask of the kept objects."""
    if not isinstance(threshold_tau, int | float) or not 0 <= threshold_tau <= 1:
        raise ConfigError(f"threshold_tau must lie in [0, 1], not {threshold_tau!r}")
    if not isinstance(alpha, int | float) or not alpha > 0:
        raise ConfigError(f"alpha must be a number > 0, not {alpha!r}")
    check_name("t_implicator", t_implicator, list(IMPLICATORS))
    rel, _, Z = fit_relation(X, ("tolerance", "eq.1"), type_aggregation, nominal)
    rel.range = rel.range / alpha
    rel.high = rel.low + rel.range  # the clip of distance_based must not cut the scaled values
    _, codes = class_codes(y)
    if codes.size != Z.shape[0]:
        raise InputError(f"X has {Z.shape[0]} rows and y {codes.size}")
    return _pos_own(rel, Z, codes, t_implicator) >= threshold_tau - 1e-12


def frps(X: Any, y: Any, *, type_relation: Any = ("tolerance", "eq.1"),
         type_aggregation: Any = "mean", w_owa: Any = "invadd", max_thresholds: int = 100,
         nominal: Any = "auto") -> Array:
    """Fuzzy-rough prototype selection (Verbiest, Cornelis & Herrera 2013; R's
    ``IS.FRPS.FRST``): each object's quality is the OWA lower approximation of its own class
    (``w_owa`` weights over the objects of the other classes, of 1 − R(x, y)); for each candidate
    threshold τ (the distinct qualities, at most ``max_thresholds`` of their quantiles) the
    objects of quality ≥ τ are kept and scored by the leave-one-out accuracy of 1-NN (by R) on
    the training data; the τ of the best score wins (ties: the median of the best). Returns the
    boolean mask of the kept objects."""
    if not isinstance(max_thresholds, int) or max_thresholds < 1:
        raise ConfigError(f"max_thresholds must be an integer ≥ 1, not {max_thresholds!r}")
    rel, _, Z = fit_relation(X, type_relation, type_aggregation, nominal)
    _, codes = class_codes(y)
    n = Z.shape[0]
    if codes.size != n:
        raise InputError(f"X has {n} rows and y {codes.size}")
    if n < 2:
        return np.ones(n, bool)
    if n > FRPS_MAX_OBJECTS:
        raise SearchLimitError(f"FRPS on {n:,} objects would hold {n:,}² neighbour indices (over "
                               f"{FRPS_MAX_OBJECTS:,} objects): use FRIS or a sample")
    quality = np.empty(n)
    order = np.empty((n, n - 1), dtype=np.int32)
    for sl, R in rel.blocks(Z, Z):
        idx = np.arange(sl.start, sl.stop)
        R[np.arange(idx.size), idx] = -np.inf  # not its own neighbour
        srt = np.argsort(-R, axis=1, kind="stable")
        order[sl] = srt[:, : n - 1]
        for i_local, i in enumerate(idx):
            other = R[i_local, codes != codes[i]]
            if other.size == 0:
                quality[i] = 1.0
                continue
            w = owa_weights(w_owa, other.size)
            quality[i] = np.sort(1 - other) @ w
    thresholds = np.unique(quality)
    if thresholds.size > max_thresholds:
        thresholds = np.unique(np.quantile(quality, np.linspace(0, 1, max_thresholds)))
    qn = quality[order]  # neighbours' qualities, nearest first
    prefix = np.maximum.accumulate(qn, axis=1)
    best, scores = -1.0, []
    for tau in thresholds:
        # the nearest kept neighbour: the first whose quality is ≥ τ (prefix max is sorted)
        first = np.array([np.searchsorted(prefix[i], tau) for i in range(n)])
        found = first < n - 1
        nn = order[np.arange(n), np.minimum(first, n - 2)]
        acc = float(np.mean(found & (codes[nn] == codes)))
        scores.append(acc)
        best = max(best, acc)
    good = thresholds[np.asarray(scores) >= best - 1e-12]
    tau = good[(good.size - 1) // 2]
    return quality >= tau

"""Fuzzy-rough nearest-neighbour classification: the class scores of FRNN (with OWA weights),
POSNN and FRNN-O (R's ``C.FRNN.FRST``, ``C.POSNN.FRST``, ``C.FRNN.O.FRST``), numpy only except
the optional tree search.

**FRNN** (Jensen & Cornelis 2008/2011; with OWA weights Lenz, Bollaert & Cornelis 2025): a new
object y gets, for each class C, the score (lower_C(y) + upper_C(y)) / 2 with

* upper_C(y) = OWA_w of R(y, x) over the ``k`` training objects x of C most similar to y,
* lower_C(y) = OWA_w of I(R(y, x), 0) over the ``k`` training objects x *not* in C most similar
  to y (the others give I(R, 0) ≥ those: an OWA of the smallest values);

``w`` = ``w_owa`` (default linear, i.e. additive, weights). ``type_LU="implicator.tnorm"`` takes
the strict min and max: then the scores are exactly the fuzzy lower and upper approximations of
the classes over the whole training set (the nearest members decide). ``type_LU="vqrs"``: the
quantified approximations Q_most(p), Q_some(p) with p = Σ_{x ∈ C} R(y, x) / Σ_x R(y, x) over
the ``k`` most similar training objects (R's FRNN with VQRS).

**POSNN** (Verbiest, Cornelis & Jensen 2012): score_C(y) = Σ over the ``k`` most similar
training objects x of class C of R(y, x) · POS(x), POS the fuzzy positive region of the training
objects (implicator/t-norm model; POS(x) = I(max over other classes of R(x, z), 0)).

**FRNN-O** (Sarkar 2007): fuzzy-rough ownership τ_C(y) = (1/|N|) Σ_{x ∈ N} μ_C(x) /
(1 + K ‖y − x‖^{2/(m−1)}), K = |N| / Σ_{x ∈ N} ‖y − x‖^{2/(m−1)}, over the ``k`` nearest
training objects N (R takes all of them: ``k=None``), ‖·‖ Euclidean on range-scaled values (a nominal
mismatch counts 1); μ_C(x) Keller's memberships: ``"gradual"`` 0.51 + 0.49 n_C/K' for x's own
class and 0.49 n_C/K' for the others (n_C of x's ``k_membership`` nearest training neighbours),
``"crisp"`` 1 and 0.

**Search.** ``algorithm="brute"`` computes the relation between a block of new rows and all
training rows (bounded memory) and keeps each class's ``k`` most similar — exact, and the fast
choice for up to some 10^5 training rows; ``"kd_tree"`` / ``"ball_tree"`` use scikit-learn's
NearestNeighbors (L1 on range-scaled values; only for the default distance-based relation on
numeric data), one index per class; ``"auto"`` picks a tree for more than 50,000 training rows
of at most 20 numeric attributes.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from roughnav.errors import ConfigError
from roughnav.roughsets.fuzzy.approximations import check_pair, owa_weights, quantifier
from roughnav.roughsets.fuzzy.relations import (
    BLOCK,
    IMPLICATORS,
    Encoded,
    FuzzyRelation,
    check_name,
)

Array = np.ndarray
ALGORITHMS = ("auto", "brute", "kd_tree", "ball_tree")
FRNN_TYPES = ("owa", "implicator.tnorm", "vqrs")
TREE_MIN_ROWS = 50_000


def check_k(k: Any, allow_none: bool = False) -> None:
    if k is None and allow_none:
        return
    if isinstance(k, bool) or not isinstance(k, int | np.integer) or k < 1:
        raise ConfigError(f"k must be an integer ≥ 1{' or None' if allow_none else ''}, not {k!r}")


class Neighbours:
    """The training objects, sorted by class, and the search for each class's most similar."""

    def __init__(self, rel: FuzzyRelation, Z: Array, codes: Array, n_classes: int,
                 algorithm: str = "auto") -> None:
        check_name("algorithm", algorithm, ALGORITHMS)
        order = np.argsort(codes, kind="stable")
        self.rel, self.Z, self.codes = rel, Z[order], codes[order]
        self.order = order
        self.n_classes = n_classes
        counts = np.bincount(self.codes, minlength=n_classes)
        self.bounds = np.concatenate([[0], np.cumsum(counts)])
        numeric = not rel.nominal.any()
        if algorithm == "auto":
            algorithm = ("kd_tree" if Z.shape[0] > TREE_MIN_ROWS and Z.shape[1] <= 20
                         and numeric and rel.spec.distance_based else "brute")
        if algorithm != "brute" and not (numeric and rel.spec.distance_based):
            raise ConfigError(f"algorithm={algorithm!r} needs numeric attributes and the "
                              "distance-based relation (tolerance eq.1, mean or Łukasiewicz "
                              "aggregation): use algorithm='brute'")
        self.algorithm = algorithm
        self.fast = rel.spec.distance_based
        if self.fast:  # the training side of the distance-based relation, once
            self.S = rel.scaled(self.Z)
            self.N = self.Z[:, rel.nominal]
        self.trees: list[Any] = []
        if algorithm != "brute":
            from sklearn.neighbors import NearestNeighbors  # the optional tree search

            S = self._scaled(self.Z)
            for c in range(n_classes):
                a, b = self.bounds[c], self.bounds[c + 1]
                tree = None
                if b > a:
                    tree = NearestNeighbors(algorithm=algorithm, metric="manhattan").fit(S[a:b])
                self.trees.append(tree)

    def _scaled(self, A: Array) -> Array:
        r = self.rel
        return (np.clip(A, r.low, r.high) - r.low) / r.range

    def top_k(self, Q: Array, k: int, positions: bool = False) -> tuple[Array, Array | None]:
        """For each row of Q and class: the similarities of its ``k`` most similar training
        objects of the class, largest first, padded with −inf (rows × classes × k; a class of
        n_c < k objects has exactly n_c values in every row), and with ``positions`` their
        indices in the class-sorted training data (−1 where padded)."""
        nq = Q.shape[0]
        sims = np.full((nq, self.n_classes, k), -np.inf)
        where = np.full((nq, self.n_classes, k), -1, dtype=np.int64) if positions else None
        if self.algorithm != "brute":
            S = self._scaled(Q)
            scale = Q.shape[1] if self.rel.spec.aggregation == "mean" else 1.0
            for c, tree in enumerate(self.trees):
                if tree is None:
                    continue
                kk = min(k, self.bounds[c + 1] - self.bounds[c])
                dist, idx = tree.kneighbors(S, n_neighbors=kk)
                sims[:, c, :kk] = np.maximum(1 - dist / max(scale, 1), 0)
                if where is not None:
                    where[:, c, :kk] = idx + self.bounds[c]
            return sims, where
        for sl, R in self._blocks(Q):
            for c in range(self.n_classes):
                a, b = self.bounds[c], self.bounds[c + 1]
                kk = min(k, b - a)
                if kk == 0:
                    continue
                block = R[:, a:b]
                if where is None:  # values only: one partition and a small sort
                    vals = -np.partition(-block, kk - 1, axis=1)[:, :kk] if kk < b - a else block
                    sims[sl, c, :kk] = -np.sort(-vals, axis=1)
                    continue
                if kk < b - a:
                    idx = np.argpartition(-block, kk - 1, axis=1)[:, :kk]
                else:
                    idx = np.broadcast_to(np.arange(b - a), (block.shape[0], b - a))
                vals = np.take_along_axis(block, idx, axis=1)
                srt = np.argsort(-vals, axis=1, kind="stable")
                sims[sl, c, :kk] = np.take_along_axis(vals, srt, axis=1)
                where[sl, c, :kk] = np.take_along_axis(idx, srt, axis=1) + a
        return sims, where


    def _blocks(self, Q: Array) -> Any:
        if not self.fast:
            yield from self.rel.blocks(Q, self.Z)
            return
        rows = max(1, BLOCK // max(1, self.Z.shape[0]))
        m = self.Z.shape[1]
        for a in range(0, Q.shape[0], rows):
            Qb = Q[a:a + rows]
            yield slice(a, a + Qb.shape[0]), self.rel.from_scaled(
                self.rel.scaled(Qb), self.S, Qb[:, self.rel.nominal], self.N, m)


class _Sorted:
    """All classes' top-k lists of each row merged and sorted, largest first, with the class of
    each entry: the k most similar non-members of a class are then the first k entries of
    another class (n − n_c of them at most)."""

    def __init__(self, sims: Array) -> None:
        nq, nc, k = sims.shape
        flat = sims.reshape(nq, nc * k)
        order = np.argsort(-flat, axis=1, kind="stable")
        self.vals = np.take_along_axis(flat, order, axis=1)
        self.cls = order // k
        self.k = k

    def others(self, c: int, k: int) -> Array:
        """The k largest similarities to objects not of class c, per row (rows × ≤ k)."""
        mask = (self.cls != c) & np.isfinite(self.vals)
        rank = np.cumsum(mask, axis=1)
        sel = mask & (rank <= k)
        counts = sel.sum(axis=1)
        width = int(counts.max(initial=0))
        if width == 0:
            return np.zeros((self.vals.shape[0], 0))
        if (counts == width).all():
            return self.vals[sel].reshape(-1, width)
        out = np.full((self.vals.shape[0], width), -np.inf)  # unreachable for the brute search
        rows, cols = np.nonzero(sel)
        out[rows, rank[rows, cols] - 1] = self.vals[rows, cols]
        return out


def frnn_scores(nb: Neighbours, Q: Array, *, type_LU: str = "owa", k: int = 20,
                w_owa: Any = "linear", t_implicator: str = "lukasiewicz",
                q_some: Any = (0.1, 0.6), q_most: Any = (0.2, 1.0),
                block_rows: int | None = None) -> Array:
    """FRNN class scores (lower + upper) / 2 of the rows of Q (see the module docstring)."""
    check_name("type_LU", type_LU, FRNN_TYPES)
    check_k(k)
    imp = IMPLICATORS[check_name("t_implicator", t_implicator, list(IMPLICATORS))]
    qs, qm = check_pair("q_some", q_some), check_pair("q_most", q_most)
    nq, nc = Q.shape[0], nb.n_classes
    out = np.empty((nq, nc))
    rows = block_rows or max(1, BLOCK // max(1, nb.Z.shape[0]))
    for a in range(0, nq, rows):
        Qb = Q[a:a + rows]
        sims, _ = nb.top_k(Qb, k)
        if type_LU == "vqrs":
            merged = _Sorted(sims)
            top, cls = merged.vals[:, :k], merged.cls[:, :k]
            s = np.where(np.isfinite(top), top, 0.0)
            total = s.sum(axis=1)
            for c in range(nc):
                share = np.where(total > 0, (s * (cls == c)).sum(axis=1) / np.where(
                    total > 0, total, 1), 0.0)
                out[a:a + rows, c] = (quantifier(share, *qm) + quantifier(share, *qs)) / 2
            continue
        w = "strict" if type_LU == "implicator.tnorm" else w_owa
        merged = _Sorted(sims)
        for c in range(nc):
            kc = int(np.isfinite(sims[0, c]).sum()) if sims.shape[0] else 0
            upper = sims[:, c, :kc] @ owa_weights(w, kc) if kc else np.zeros(sims.shape[0])
            co = merged.others(c, k)
            if co.shape[1] == 0:
                lower = np.ones(sims.shape[0])  # no object of another class
            else:
                # I(s, 0) is non-increasing in s: the most similar non-members give the
                # smallest values, which a lower approximation's OWA weighs first
                low_vals = imp(np.where(np.isfinite(co), co, 0.0), np.zeros(1))
                lower = low_vals @ owa_weights(w, co.shape[1])
            out[a:a + rows, c] = (lower + upper) / 2
    return out


def training_positive_region(nb: Neighbours, t_implicator: str = "lukasiewicz") -> Array:
    """POS(x) of every training object (in the class-sorted order of ``nb``): I(max over the
    other classes of R(x, z), 0) — the implicator/t-norm model, the object's own class."""
    imp = IMPLICATORS[check_name("t_implicator", t_implicator, list(IMPLICATORS))]
    n = nb.Z.shape[0]
    pos = np.empty(n)
    rows = max(1, BLOCK // max(1, n))
    for a in range(0, n, rows):
        sims, _ = nb.top_k(nb.Z[a:a + rows], 1)
        own = nb.codes[a:a + rows]
        sims[np.arange(own.size), own, :] = -np.inf
        best = sims.max(axis=(1, 2))
        pos[a:a + rows] = np.where(np.isfinite(best), imp(np.where(np.isfinite(best), best, 0),
                                                          np.asarray(0.0)), 1.0)
    return pos


def posnn_scores(nb: Neighbours, pos: Array, Q: Array, k: int = 20) -> Array:
    """POSNN class scores: Σ over the k most similar training objects of each class of
    R(y, x) · POS(x)."""
    check_k(k)
    nq, nc = Q.shape[0], nb.n_classes
    out = np.zeros((nq, nc))
    rows = max(1, BLOCK // max(1, nb.Z.shape[0]))
    for a in range(0, nq, rows):
        sims, where = nb.top_k(Q[a:a + rows], k, positions=True)
        assert where is not None
        kth = _Sorted(sims).vals[:, min(k, sims.shape[1] * sims.shape[2]) - 1][:, None]
        # only the k most similar overall count (ties at the k-th all count)
        keep = np.isfinite(sims) & (sims >= kth[:, :, None])
        w = np.where(keep, sims * pos[np.maximum(where, 0)], 0.0)
        out[a:a + rows] = w.sum(axis=2)
    return out


def scaled_sq_distances(rel: FuzzyRelation, A: Array, B: Array) -> Array:
    """Squared Euclidean distances of range-scaled values (a nominal mismatch counts 1)."""
    from scipy.spatial.distance import cdist

    num = ~rel.nominal
    d = np.zeros((A.shape[0], B.shape[0]))
    if num.any():
        sa = (np.clip(A[:, num], rel.low[num], rel.high[num]) - rel.low[num]) / rel.range[num]
        sb = (B[:, num] - rel.low[num]) / rel.range[num]
        d += cdist(sa, sb, "sqeuclidean")
    for j in np.flatnonzero(rel.nominal):
        d += A[:, j, None] != B[None, :, j]
    return d


def keller_memberships(rel: FuzzyRelation, Z: Array, codes: Array, n_classes: int,
                       k_membership: int, type_membership: str) -> Array:
    """Keller's class memberships of the training objects (objects × classes)."""
    n = Z.shape[0]
    mu = np.zeros((n, n_classes))
    if type_membership == "crisp" or n < 2:
        mu[np.arange(n), codes] = 1.0
        return mu
    kk = min(k_membership, n - 1)
    rows = max(1, BLOCK // n)
    for a in range(0, n, rows):
        d = scaled_sq_distances(rel, Z[a:a + rows], Z)
        d[np.arange(d.shape[0]), np.arange(a, a + d.shape[0])] = np.inf  # not its own neighbour
        idx = np.argpartition(d, kk - 1, axis=1)[:, :kk]
        counts = np.zeros((d.shape[0], n_classes))
        np.add.at(counts, (np.repeat(np.arange(d.shape[0]), kk), codes[idx].reshape(-1)), 1)
        part = 0.49 * counts / kk
        part[np.arange(d.shape[0]), codes[a:a + rows]] += 0.51
        mu[a:a + rows] = part
    return mu


def frnno_scores(rel: FuzzyRelation, Z: Array, mu: Array, Q: Array, k: int | None = 20,
                 m: float = 2.0) -> Array:
    """FRNN-O ownership of the rows of Q in each class (see the module docstring)."""
    check_k(k, allow_none=True)
    if not isinstance(m, int | float) or isinstance(m, bool) or not m > 1:
        raise ConfigError(f"m must be a number > 1, not {m!r}")
    n = Z.shape[0]
    kk = n if k is None else min(k, n)
    out = np.empty((Q.shape[0], mu.shape[1]))
    rows = max(1, BLOCK // max(1, n))
    for a in range(0, Q.shape[0], rows):
        d2 = scaled_sq_distances(rel, Q[a:a + rows], Z)
        if kk < n:
            idx = np.argpartition(d2, kk - 1, axis=1)[:, :kk]
            d2 = np.take_along_axis(d2, idx, axis=1)
            mus = mu[idx]  # rows × kk × classes
        else:
            mus = np.broadcast_to(mu[None], (d2.shape[0], *mu.shape))
        p = d2 ** (1 / (m - 1))  # ‖y − x‖^{2/(m−1)}
        total = p.sum(axis=1, keepdims=True)
        K = np.where(total > 0, kk / np.where(total > 0, total, 1), 0.0)
        wgt = 1 / (1 + K * p)
        out[a:a + rows] = np.einsum("rk,rkc->rc", wgt, mus) / kk
    return out


#: the classifiers of :class:`FittedNN` (and of ``roughnav classify --method``)
METHODS = {
    "frnn": "fuzzy-rough nearest neighbours, OWA (linear weights) over the k most similar "
            "members and non-members of each class",
    "posnn": "positive-region nearest neighbours",
    "frnn-o": "fuzzy-rough ownership nearest neighbours",
}


class FittedNN:
    """One of :data:`METHODS` fitted on mixed cells with the estimators' defaults, without
    scikit-learn (what ``roughnav classify --method`` runs; ``FRNNClassifier()``,
    ``POSNNClassifier()``, ``FRNNOClassifier()`` give the same scores)."""

    def __init__(self, method: str, X: Any, codes: Array, n_classes: int, k: int = 20,
                 nominal: Any = "auto") -> None:
        check_name("method", method, list(METHODS))
        check_k(k)
        self.method, self.k = method, k
        self.encoder, Z = Encoded.fit(X, nominal)
        self.relation = FuzzyRelation(("tolerance", "eq.1"), "mean").fit(Z, self.encoder.nominal)
        if method == "frnn-o":
            self.Z = Z
            self.mu = keller_memberships(self.relation, Z, codes, n_classes, 10, "gradual")
            return
        self.nb = Neighbours(self.relation, Z, codes, n_classes)
        if method == "posnn":
            self.pos = training_positive_region(self.nb)

    def scores(self, X: Any) -> Array:
        Z = self.encoder.transform(X)
        if self.method == "frnn":
            return frnn_scores(self.nb, Z, k=self.k)
        if self.method == "posnn":
            return posnn_scores(self.nb, self.pos, Z, self.k)
        return frnno_scores(self.relation, self.Z, self.mu, Z, self.k)

    def predict_proba(self, X: Any) -> Array:
        s = np.maximum(self.scores(X), 0)
        total = s.sum(axis=1, keepdims=True)
        return np.where(total > 0, s / np.where(total > 0, total, 1), 1 / max(1, s.shape[1]))

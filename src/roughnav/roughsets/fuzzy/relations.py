"""Fuzzy similarity relations, t-norms and implicators, named as R RoughSets names them.

A relation is built per attribute and combined over the attributes
(``BC.IND.relation.FRST``'s ``type.relation`` and ``type.aggregation``):

* ``type_relation=("tolerance", t_similarity)`` with ``t_similarity`` one of (Jensen & Shen 2009;
  for a numeric attribute with range ``r`` and standard deviation ``σ`` on the training data)

  - ``"eq.1"``: ``1 − |x − y| / r`` (the default),
  - ``"eq.2"``: ``exp(−(x − y)² / (2σ²))``,
  - ``"eq.3"``: ``max(0, 1 − |x − y| / σ)``;
* ``("transitive.kernel", kernel, delta)`` with ``kernel`` one of ``"gaussian"``
  ``exp(−d²/δ)``, ``"exponential"`` ``exp(−d/δ)``, ``"rational"`` ``1 − d²/(d² + δ)``,
  ``"circular"`` and ``"spherical"`` (0 from ``d ≥ δ``), on ``d = |x − y|`` (raw values, as in R);
  ``delta`` defaults to 0.2 (R's default);
* ``("kernel.frst", kernel + ".kernel", delta)``: the kernel of the Euclidean distance over all
  attributes at once (Hu 2004; no aggregation), numeric attributes range-scaled and a nominal
  one contributing 0 or 1;
* ``("crisp",)``: equality on every attribute.

A nominal attribute is always compared by equality (1 or 0), as in R. The per-attribute
similarities are clipped to [0, 1] (a test value outside the training range would give eq.1 a
negative value). ``type_aggregation`` is ``("t.tnorm", name)`` with a t-norm of :data:`TNORMS`
(default Łukasiewicz), ``"crisp"`` (the minimum of 0/1 equalities), or ``"mean"``: the average
of the attribute similarities (R's ``"custom"`` aggregation with the mean of its documentation;
Lenz et al.'s FRNN: ``1 − `` the mean range-scaled L1 distance).

Everything here needs numpy only (scipy's cdist for the distance-based relation).
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from roughnav.errors import ConfigError, InputError

Array = np.ndarray


def _hamacher(a: Array, b: Array) -> Array:
    den = a + b - a * b
    with np.errstate(invalid="ignore", divide="ignore"):
        out = np.where(den > 0, a * b / np.where(den > 0, den, 1), 0.0)
    return out


#: t-norms T(a, b) by R's names (``t.tnorm``).
TNORMS: dict[str, Callable[[Array, Array], Array]] = {
    "lukasiewicz": lambda a, b: np.maximum(a + b - 1, 0),
    "min": np.minimum,
    "product": np.multiply,
    "hamacher": _hamacher,
    "yager": lambda a, b: 1 - np.minimum(1, (1 - a) + (1 - b)),
    "t.cos": lambda a, b: np.maximum(a * b - np.sqrt(np.clip(1 - a * a, 0, 1))
                                     * np.sqrt(np.clip(1 - b * b, 0, 1)), 0),
}


def _gaines(a: Array, b: Array) -> Array:
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(a <= b, 1.0, b / np.where(a > 0, a, 1))


#: Implicators I(a, b) = a → b by R's names (``t.implicator``).
IMPLICATORS: dict[str, Callable[[Array, Array], Array]] = {
    "lukasiewicz": lambda a, b: np.minimum(1 - a + b, 1),
    "kleene_dienes": lambda a, b: np.maximum(1 - a, b),
    "zadeh": lambda a, b: np.maximum(1 - a, np.minimum(a, b)),
    "gaines": _gaines,
    "godel": lambda a, b: np.where(a <= b, 1.0, b),
    "kleene_dienes_lukasiewicz": lambda a, b: 1 - a + a * b,
    "mizumoto": lambda a, b: 1 - a + a * b,  # R documents it with the same formula as the above
    "dubois_prade": lambda a, b: np.where(b == 0, 1 - a, np.where(a == 1, b, 1.0)),
}

#: ``t_similarity`` kinds of the "tolerance" relation.
TOLERANCE = ("eq.1", "eq.2", "eq.3")
#: kernels of "transitive.kernel" (per attribute) and "kernel.frst" (with ".kernel" appended).
KERNELS = ("gaussian", "exponential", "rational", "circular", "spherical")
RELATIONS = ("tolerance", "transitive.kernel", "kernel.frst", "crisp")
AGGREGATIONS = ("t.tnorm", "mean", "crisp")
#: elements of one block of a relation matrix (bounded memory: 8 bytes each)
BLOCK = 1 << 21


def check_name(what: str, value: Any, known: Sequence[str]) -> str:
    if not isinstance(value, str) or value not in known:
        raise ConfigError(f"{what} must be one of {', '.join(map(repr, known))}, not {value!r}")
    return value


def _kernel(name: str, d: Array, delta: float) -> Array:
    if name == "gaussian":
        return np.exp(-(d * d) / delta)
    if name == "exponential":
        return np.exp(-d / delta)
    if name == "rational":  # the documented formula (R's code adds an exp that exceeds 1)
        return 1 - d * d / (d * d + delta)
    u = np.minimum(d / delta, 1.0)
    if name == "circular":
        return 2 / np.pi * np.arccos(u) - 2 / np.pi * u * np.sqrt(1 - u * u)
    return 1 - 1.5 * u + 0.5 * u**3  # spherical


@dataclass(frozen=True)
class RelationSpec:
    """A checked (type_relation, type_aggregation) pair."""

    relation: str
    similarity: str
    delta: float | None
    aggregation: str
    tnorm: str

    @property
    def tnorm_aggregation(self) -> bool:
        """Aggregated by a t-norm (then R_{B ∪ {a}} = T(R_B, R_a): what QuickReduct needs)."""
        return self.aggregation in ("t.tnorm", "crisp") and self.relation != "kernel.frst"

    @property
    def distance_based(self) -> bool:
        """``1 − (L1 distance of range-scaled values) / scale``, clipped at 0."""
        return (self.relation == "tolerance" and self.similarity == "eq.1"
                and (self.aggregation == "mean" or self.tnorm == "lukasiewicz"))


def parse_relation(type_relation: Any, type_aggregation: Any) -> RelationSpec:
    """Check R-style relation and aggregation settings (tuples, or a single name)."""
    rel = (type_relation,) if isinstance(type_relation, str) else tuple(type_relation or ())
    if not rel:
        raise ConfigError("type_relation is empty")
    kind = check_name("type_relation", rel[0], RELATIONS)
    delta: float | None = None
    if kind == "tolerance":
        sim = check_name("the tolerance similarity (t.similarity)", rel[1] if len(rel) > 1 else "eq.1",
                         TOLERANCE)
    elif kind == "transitive.kernel":
        sim = check_name("the kernel", rel[1] if len(rel) > 1 else "gaussian", KERNELS)
    elif kind == "kernel.frst":
        sim = check_name("the kernel", rel[1] if len(rel) > 1 else "gaussian.kernel",
                         [k + ".kernel" for k in KERNELS])
    else:
        sim = "crisp"
    if kind in ("transitive.kernel", "kernel.frst"):
        delta = 0.2 if len(rel) < 3 else rel[2]
        if not isinstance(delta, int | float) or isinstance(delta, bool) or not delta > 0:
            raise ConfigError(f"the kernel's delta must be a number > 0, not {delta!r}")
        delta = float(delta)
    agg = (type_aggregation,) if isinstance(type_aggregation, str) else tuple(type_aggregation or ())
    if agg and agg[0] in TNORMS:  # a bare t-norm name
        agg = ("t.tnorm", agg[0])
    if not agg:
        raise ConfigError("type_aggregation is empty")
    akind = check_name("type_aggregation", agg[0], AGGREGATIONS)
    tnorm = "min"
    if akind == "t.tnorm":
        tnorm = check_name("the t-norm", agg[1] if len(agg) > 1 else "lukasiewicz", list(TNORMS))
    if kind == "crisp":
        akind, tnorm = "crisp", "min"
    return RelationSpec(kind, sim, delta, akind, tnorm)


class Encoded:
    """Mixed columns as one float matrix: numbers as they are, a nominal column as the codes of
    its labels in training (a label unseen in training is NaN: equal to nothing)."""

    def __init__(self, nominal: Array, categories: list[Array | None]) -> None:
        self.nominal = nominal
        self.categories = categories

    @classmethod
    def fit(cls, X: Any, nominal: Any = "auto") -> tuple[Encoded, Array]:
        X = np.asarray(X)
        if X.ndim != 2:
            raise InputError(f"X must be a 2-d table, not of shape {X.shape}")
        m = X.shape[1]
        mask = np.zeros(m, dtype=bool)
        if isinstance(nominal, str) and nominal == "auto":
            if X.dtype.kind in "OUS":
                for j in range(m):
                    mask[j] = not _numeric(X[:, j])
        elif isinstance(nominal, str) and nominal == "all":
            mask[:] = True
        elif nominal is not None and not (isinstance(nominal, str) and nominal == "none"):
            sel = np.asarray(nominal)
            if sel.dtype == bool:
                if sel.shape != (m,):
                    raise ConfigError(f"nominal has {sel.size} flags for {m} columns")
                mask = sel.copy()
            else:
                idx = sel.astype(np.int64).reshape(-1)
                if idx.size and (idx.min() < -m or idx.max() >= m):
                    raise ConfigError(f"nominal names a column out of range (of {m})")
                mask[idx] = True
        cats: list[Array | None] = []
        for j in range(m):
            if mask[j]:
                col = X[:, j]
                if any(v is None or (isinstance(v, float) and v != v) for v in col.tolist()):
                    raise InputError(f"column {j} holds a missing value (None or NaN): complete "
                                     "the table first")
                cats.append(np.unique(col.astype(str)))
            else:
                cats.append(None)
        enc = cls(mask, cats)
        return enc, enc.transform(X)

    def transform(self, X: Any) -> Array:
        X = np.asarray(X)
        if X.ndim != 2 or X.shape[1] != len(self.categories):
            raise InputError(f"X has {X.shape[-1] if X.ndim else 0} columns, the relation "
                             f"{len(self.categories)}")
        if not self.nominal.any() and X.dtype.kind in "fiub":  # numbers only: one conversion
            out = X.astype(np.float64)
            if not np.isfinite(out).all():
                raise InputError("a numeric column holds a missing or infinite value: complete "
                                 "the table first")
            return out
        out = np.empty(X.shape, dtype=np.float64)
        for j, cat in enumerate(self.categories):
            col = X[:, j]
            if cat is None:
                try:
                    out[:, j] = col.astype(np.float64)
                except (TypeError, ValueError):
                    raise InputError(f"column {j} holds a value that is not a number (name the "
                                     "column in nominal=)") from None
            else:
                s = col.astype(str)
                pos = np.searchsorted(cat, s)
                pos = np.minimum(pos, max(cat.size - 1, 0))
                hit = cat[pos] == s if cat.size else np.zeros(s.shape, bool)
                out[:, j] = np.where(hit, pos, np.nan)
        num = out[:, ~self.nominal]
        if num.size and not np.isfinite(num).all():
            raise InputError("a numeric column holds a missing or infinite value: complete the "
                             "table first")
        return out


def _numeric(col: Array) -> bool:
    try:
        vals = col.astype(np.float64)
    except (TypeError, ValueError):
        return False
    return bool(np.isfinite(vals).all())


class FuzzyRelation:
    """A fuzzy indiscernibility relation fitted on training data (ranges and deviations of the
    numeric attributes), as R's ``BC.IND.relation.FRST`` computes it.

    ``matrix(A, B)`` gives R(a, b) for every row a of A and b of B; ``attribute(j, a, b)`` one
    attribute's similarity, broadcasting.
    """

    def __init__(self, type_relation: Any = ("tolerance", "eq.1"),
                 type_aggregation: Any = ("t.tnorm", "lukasiewicz")) -> None:
        self.spec = parse_relation(type_relation, type_aggregation)

    def fit(self, X: Array, nominal: Array | None = None) -> FuzzyRelation:
        X = np.asarray(X, dtype=np.float64)
        self.n_features = X.shape[1]
        self.nominal = np.zeros(self.n_features, bool) if nominal is None else np.asarray(nominal, bool)
        lo = X.min(axis=0) if X.shape[0] else np.zeros(self.n_features)
        hi = X.max(axis=0) if X.shape[0] else np.ones(self.n_features)
        self.low = np.where(self.nominal, 0.0, lo)
        self.high = np.where(self.nominal, 0.0, hi)
        # R guards both against 0 the same way (cal.var.range)
        self.range = np.maximum(np.where(self.nominal, 1.0, hi - lo), 1e-9)
        sd = X.std(axis=0, ddof=1) if X.shape[0] > 1 else np.zeros(self.n_features)
        self.sd = np.maximum(np.where(self.nominal, 1.0, sd), 1e-9)
        return self

    # ---- one attribute
    def attribute(self, j: int, a: Array, b: Array) -> Array:
        """R_j(a, b) for values a and b of attribute j (broadcast), in [0, 1]."""
        if self.nominal[j] or self.spec.relation == "crisp":
            return (a == b).astype(np.float64)
        s = self.spec
        if s.relation == "tolerance":
            if s.similarity == "eq.1":
                return np.clip(1 - np.abs(a - b) / self.range[j], 0, 1)
            if s.similarity == "eq.2":
                return np.exp(-((a - b) ** 2) / (2 * self.sd[j] ** 2))
            return np.clip(1 - np.abs(a - b) / self.sd[j], 0, 1)
        if s.relation == "transitive.kernel":
            return np.clip(_kernel(s.similarity, np.abs(a - b), s.delta or 0.2), 0, 1)
        raise ConfigError("kernel.frst has no per-attribute relation")

    def combine(self, acc: Array | None, r: Array) -> Array:
        """Aggregate one more attribute's similarity into ``acc`` (a t-norm; the sum for mean)."""
        if acc is None:
            return r.copy()
        if self.spec.aggregation == "mean":
            acc += r
            return acc
        return TNORMS[self.spec.tnorm](acc, r)

    # ---- the matrix
    def matrix(self, A: Array, B: Array, attributes: Sequence[int] | None = None) -> Array:
        """R(a, b) for the rows of A and of B, over ``attributes`` (default: all)."""
        A = np.asarray(A, dtype=np.float64)
        B = np.asarray(B, dtype=np.float64)
        cols = list(range(self.n_features)) if attributes is None else list(attributes)
        if not cols:
            return np.ones((A.shape[0], B.shape[0]))
        s = self.spec
        if s.relation == "kernel.frst":
            return self._kernel_frst(A, B, cols)
        if s.distance_based:
            return self._distance_based(A, B, cols)
        acc: Array | None = None
        for j in cols:
            acc = self.combine(acc, self.attribute(j, A[:, j, None], B[None, :, j]))
        assert acc is not None
        if s.aggregation == "mean":
            acc /= len(cols)
        return acc

    def scaled(self, A: Array, cols: Array | None = None) -> Array:
        """The numeric columns of A (of ``cols``) clipped to the training range and divided by
        it: values in [0, 1]."""
        num = np.flatnonzero(~self.nominal) if cols is None else cols[~self.nominal[cols]]
        return (np.clip(A[:, num], self.low[num], self.high[num]) - self.low[num]) / self.range[num]

    def _distance_based(self, A: Array, B: Array, cols: list[int]) -> Array:
        cols_a = np.asarray(cols)
        return self.from_scaled(self.scaled(A, cols_a), self.scaled(B, cols_a),
                                A[:, cols_a[self.nominal[cols_a]]], B[:, cols_a[self.nominal[cols_a]]],
                                len(cols))

    def from_scaled(self, sa: Array, sb: Array, na: Array, nb: Array, n_cols: int) -> Array:
        """The distance-based relation from scaled numeric columns and nominal codes: clipped
        to the training range, no attribute's similarity goes below 0."""
        # scipy.spatial loads scipy.linalg (0.2 s): only when a distance is computed, so that
        # `roughnav reduce` keeps its start-up (tests/test_startup.py)
        from scipy.spatial.distance import cdist

        d = cdist(sa, sb, "cityblock") if sa.shape[1] else np.zeros((sa.shape[0], sb.shape[0]))
        for j in range(na.shape[1]):
            d += na[:, j, None] != nb[None, :, j]
        scale = n_cols if self.spec.aggregation == "mean" else 1.0
        d *= -1 / scale
        d += 1
        return np.maximum(d, 0, out=d)

    def _kernel_frst(self, A: Array, B: Array, cols: list[int]) -> Array:
        d2 = np.zeros((A.shape[0], B.shape[0]))
        for j in cols:
            if self.nominal[j]:
                d2 += A[:, j, None] != B[None, :, j]
            else:
                d2 += ((A[:, j, None] - B[None, :, j]) / self.range[j]) ** 2
        name = self.spec.similarity.removesuffix(".kernel")
        return np.clip(_kernel(name, np.sqrt(d2), self.spec.delta or 0.2), 0, 1)

    def blocks(self, A: Array, B: Array, attributes: Sequence[int] | None = None,
               block: int = BLOCK) -> Iterator[tuple[slice, Array]]:
        """The rows of ``matrix(A, B)`` in blocks of at most ``block`` elements."""
        n_b = max(1, B.shape[0])
        rows = max(1, block // n_b)
        for start in range(0, A.shape[0], rows):
            sl = slice(start, min(A.shape[0], start + rows))
            yield sl, self.matrix(A[sl], B, attributes)


def fit_relation(X: Any, type_relation: Any = ("tolerance", "eq.1"),
                 type_aggregation: Any = ("t.tnorm", "lukasiewicz"),
                 nominal: Any = "auto") -> tuple[FuzzyRelation, Encoded, Array]:
    """Encode X (numbers and labels) and fit a relation on it: (relation, encoder, codes)."""
    enc, Z = Encoded.fit(X, nominal)
    rel = FuzzyRelation(type_relation, type_aggregation).fit(Z, enc.nominal)
    return rel, enc, Z

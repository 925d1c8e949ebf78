"""Discretisation: cuts fitted on training data (float columns + decision labels), reapplied to
new data, saved to and loaded from JSON.

A cut c splits an attribute's values into ``x < c`` and ``x >= c``; k sorted cuts c_1 < … < c_k
give the k + 1 intervals ``(-inf, c_1)``, ``[c_1, c_2)``, …, ``[c_k, inf)``, coded 0..k (R
RoughSets' ``SF.applyDecTable`` convention: ``cut(x, c(-Inf, cuts, Inf), right = FALSE)``).

Methods (``Discretizer(method=...)``):

``equal_width``
    ``bins`` intervals of equal width over the training range (R: D.discretize.equal.intervals.RST).
``quantiles``
    ``bins`` intervals holding about equal numbers of training values (R:
    D.discretize.quantiles.RST); each cut is moved down to the midpoint below the data value it
    falls on, so it lies strictly between two training values and the training values keep their
    interval; cuts that coincide are merged.

Every cut lies strictly inside the training range, between two training values (between two
adjacent floating-point numbers, where no number lies strictly between, the cut is the upper
one).
``md_global``
    Supervised, all attributes together: the maximal-discernibility (MD) heuristic of Nguyen &
    Skowron (Nguyen 2001, "On efficient handling of continuous attributes in large data bases";
    Bazan et al. 2000), the algorithm of R's D.global.discernibility.heuristic.RST. Candidate cuts
    are the boundary midpoints between consecutive distinct values of an attribute (not between
    two values whose objects all carry one same decision). Repeatedly take, over all attributes,
    the candidate that discerns the most pairs of objects with different decisions that no cut
    chosen so far discerns (pairs in the same class of the partition by the chosen cuts), until
    no such pair is left or none can be discerned, or ``max_cuts`` cuts are chosen (default: no
    limit; R's default is 2 × the number of columns). Without a limit the result keeps a
    consistent table consistent: every pair of different decisions that the raw values discern
    is discerned by some boundary cut (tested).
``md_local``
    Supervised, one attribute at a time: the same MD choice, where the pairs are those in the
    same class of the partition by the attribute's own chosen cuts, up to ``max_cuts`` cuts per
    attribute (default 2, as R's D.local.discernibility.heuristic.RST). This is the univariate
    version R calls "local"; it does not keep consistency.

Ties go to the earlier attribute, then the lower cut.

Values outside the training range fall into the outer, open-ended intervals. Infinite values are
refused (one InputError naming the row and column). NaN is refused too, unless
``missing="keep"``: then NaN is left out of fitting and coded -1 by :meth:`Discretizer.transform`
(labelled ``"NaN"``), for a missing-value strategy to handle.

Codes or labels: :meth:`Discretizer.transform` gives integer codes, ready for
:meth:`DecisionTable.from_arrays`; :meth:`Discretizer.interval_labels` names them, e.g.
``"[4.3, 5.1)"``, with as many significant digits as needed (at least 4) to tell the cuts of an
attribute apart; :meth:`Discretizer.transform_labels` gives the labels directly.

JSON (``Discretizer.to_json`` / ``Discretizer.from_json``)::

    {"format": "roughnav-cuts", "version": 1, "method": "md_global",
     "attributes": [{"name": "petal_length", "cuts": [2.45, 4.75]}, ...]}

Loading is strict: anything wrong gives one InputError naming the file and the field.

For the command line and scikit-learn wiring: ``Discretizer(method, bins=4, max_cuts=None,
missing="raise").fit(X, y, names)`` with X an (n, m) float array, y any n labels; then
``transform(X)`` / ``transform_labels(X)`` on new data with the same m columns.
"""

from __future__ import annotations

import itertools
import json
import math
import os
import sys
from collections.abc import Sequence
from typing import Any

import numpy as np

from roughnav.errors import ConfigError, InputError
from roughnav.fileio import atomic_write_json, read_text

METHODS: dict[str, str] = {
    "equal_width": "equal-width intervals (R: D.discretize.equal.intervals.RST)",
    "quantiles": "equal-frequency intervals (R: D.discretize.quantiles.RST)",
    "md_global": "maximal discernibility over all attributes, Nguyen & Skowron "
    "(R: D.global.discernibility.heuristic.RST)",
    "md_local": "maximal discernibility per attribute (R: D.local.discernibility.heuristic.RST)",
}
FORMAT = "roughnav-cuts"
MAX_JSON_BYTES = 64 * 2**20
MISSING_LABEL = "NaN"
#: the most intervals per attribute (1e9 once tried to allocate 7.5 GiB of cuts per attribute)
MAX_BINS = 1_000_000


def _finite(v: int | float) -> bool:
    """A finite float64 (an integer of 401 digits is none: math.isfinite would overflow)."""
    try:
        return math.isfinite(float(v))
    except OverflowError:
        return False


# ---------------------------------------------------------------------- unsupervised cuts
def equal_width_cuts(x: np.ndarray, bins: int) -> np.ndarray:
    lo, hi = float(x.min()), float(x.max())
    if not hi > lo or bins < 2:
        return np.zeros(0)
    cuts = lo + (hi - lo) * np.arange(1, bins) / bins
    return np.unique(cuts[(cuts > lo) & (cuts < hi)])


def quantile_cuts(x: np.ndarray, bins: int) -> np.ndarray:
    u = np.unique(x)
    if u.size < 2 or bins < 2:
        return np.zeros(0)
    q = np.quantile(x, np.arange(1, bins) / bins)
    i = np.searchsorted(u, q, side="left")  # u[i-1] < q <= u[i]
    i = i[(i > 0) & (i < u.size)]
    return np.unique(_between(u[i - 1], u[i]))


# ---------------------------------------------------------------------- MD heuristic
def boundary_cuts(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Midpoints between consecutive distinct values, except where both neighbouring values
    carry one same decision only (such a cut discerns nothing a boundary cut does not)."""
    u, inv = np.unique(x, return_inverse=True)
    if u.size < 2:
        return np.zeros(0)
    first = np.full(u.size, -1, dtype=np.int64)
    first[inv[::-1]] = y[::-1]
    pure = np.ones(u.size, dtype=bool)
    pure[inv[y != first[inv]]] = False
    keep = ~(pure[:-1] & pure[1:] & (first[:-1] == first[1:]))
    return _between(u[:-1], u[1:])[keep]


def _between(lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """Midpoints of lo < hi; between two adjacent floats the midpoint rounds onto one of them,
    and then the cut is hi (x >= cut still puts lo below and hi above)."""
    mid = lo / 2 + hi / 2  # no overflow near the largest floats
    return np.where((mid > lo) & (mid < hi), mid, hi)


def _group_rank(keys: np.ndarray) -> np.ndarray:
    """For each position, how many earlier positions hold the same key."""
    order = np.argsort(keys, kind="stable")
    sk = keys[order]
    starts = np.flatnonzero(np.r_[True, sk[1:] != sk[:-1]])
    lengths = np.diff(np.r_[starts, sk.size])
    rank = np.empty(keys.size, dtype=np.int64)
    rank[order] = np.arange(keys.size) - np.repeat(starts, lengths)
    return rank


def md_scores(
    x: np.ndarray, cls: np.ndarray, y: np.ndarray, n_labels: int, cuts: np.ndarray
) -> np.ndarray:
    """For each cut c, the pairs (u, v) in one class of ``cls`` with d(u) ≠ d(v) and
    x(u) < c <= x(v).

    Sweeping c upwards past an object of class X and decision d changes the count by
    (R − R_d) − (L − L_d), with L, R the objects of X below and from it on (L_d, R_d: those of
    decision d), so all cuts cost one sort.
    """
    if cuts.size == 0 or x.size == 0:
        return np.zeros(cuts.size, dtype=np.int64)
    order = np.argsort(x, kind="stable")
    xs, cs, ys = x[order], cls[order], y[order]
    key_d = cs * n_labels + ys
    left = _group_rank(cs)
    left_d = _group_rank(key_d)
    size = np.bincount(cs)[cs]
    size_d = np.bincount(key_d)[key_d]
    delta = (size - left - (size_d - left_d)) - (left - left_d)
    swept = np.r_[0, np.cumsum(delta)]
    return swept[np.searchsorted(xs, cuts, side="left")]


def _refine(cls: np.ndarray, side: np.ndarray) -> np.ndarray:
    return np.unique(cls * 2 + side, return_inverse=True)[1].reshape(-1)


def _conflicting(cls: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Mask of objects whose class holds more than one decision."""
    k = int(cls.max()) + 1 if cls.size else 0
    lo = np.full(k, np.iinfo(np.int64).max)
    hi = np.full(k, -1)
    np.minimum.at(lo, cls, y)
    np.maximum.at(hi, cls, y)
    return (lo != hi)[cls]


def md_global_cuts(
    columns: list[np.ndarray], y: np.ndarray, max_cuts: int | None
) -> list[np.ndarray]:
    n_labels = int(y.max()) + 1
    cands = [boundary_cuts(c, y) for c in columns]
    chosen: list[list[float]] = [[] for _ in columns]
    cls = np.zeros(y.size, dtype=np.int64)
    active = _conflicting(cls, y)
    while active.any() and (max_cuts is None or sum(map(len, chosen)) < max_cuts):
        best, where = 0, None
        for j, col in enumerate(columns):
            if cands[j].size == 0:
                continue
            scores = md_scores(col[active], cls[active], y[active], n_labels, cands[j])
            i = int(np.argmax(scores))
            if scores[i] > best:
                best, where = int(scores[i]), (j, i)
        if where is None:
            break  # nothing left that a cut could discern
        j, i = where
        c = float(cands[j][i])
        chosen[j].append(c)
        cands[j] = np.delete(cands[j], i)
        cls = _refine(cls, (columns[j] >= c).astype(np.int64))
        active = _conflicting(cls, y)
    return [np.sort(np.asarray(c, dtype=float)) for c in chosen]


def md_local_cuts(x: np.ndarray, y: np.ndarray, max_cuts: int) -> np.ndarray:
    n_labels = int(y.max()) + 1
    cand = boundary_cuts(x, y)
    if cand.size <= max_cuts:
        return cand
    chosen: list[float] = []
    cls = np.zeros(y.size, dtype=np.int64)
    active = _conflicting(cls, y)
    while active.any() and len(chosen) < max_cuts and cand.size:
        scores = md_scores(x[active], cls[active], y[active], n_labels, cand)
        i = int(np.argmax(scores))
        if scores[i] == 0:
            break
        c = float(cand[i])
        chosen.append(c)
        cand = np.delete(cand, i)
        cls = _refine(cls, (x >= c).astype(np.int64))
        active = _conflicting(cls, y)
    return np.sort(np.asarray(chosen, dtype=float))


# ---------------------------------------------------------------------- labels
def _fmt(v: float, digits: int) -> str:
    return f"{v:.{digits}g}"


def interval_labels(cuts: Sequence[float]) -> list[str]:
    """"(-inf, c1)", "[c1, c2)", …, "[ck, inf)" with enough significant digits (at least 4) to
    tell the cuts apart; no cuts: the single label "(-inf, inf)"."""
    cuts = [float(c) for c in cuts]
    digits = 4
    while digits < 17 and len({_fmt(c, digits) for c in cuts}) < len(cuts):
        digits += 1
    s = [_fmt(c, digits) for c in cuts]
    if not s:
        return ["(-inf, inf)"]
    inner = [f"[{a}, {b})" for a, b in itertools.pairwise(s)]
    return [f"(-inf, {s[0]})", *inner, f"[{s[-1]}, inf)"]


# ---------------------------------------------------------------------- the fitted object
def _positive_int(v: Any) -> bool:
    return isinstance(v, int | np.integer) and not isinstance(v, bool) and bool(v >= 1)


class Discretizer:
    """Cuts per attribute, fitted on training data and reapplied to new data.

    Parameters (scikit-learn style: stored as given, checked in :meth:`fit`)
    ----------
    method : one of METHODS ("equal_width", "quantiles", "md_global", "md_local").
    bins : number of intervals for equal_width and quantiles (default 4, as R).
    max_cuts : md_global: at most this many cuts in all (default None: until consistent);
        md_local: at most this many per attribute (default None meaning 2, as R).
    missing : "raise" (NaN is an InputError naming row and column) or "keep" (NaN is left out of
        fitting and coded -1).

    Learned attributes: ``attributes_`` (names), ``cuts_`` (one sorted float array each).
    """

    def __init__(
        self,
        method: str = "md_global",
        *,
        bins: int = 4,
        max_cuts: int | None = None,
        missing: str = "raise",
    ) -> None:
        self.method = method
        self.bins = bins
        self.max_cuts = max_cuts
        self.missing = missing

    # ---------------------------------------------------------------- fitting
    def _check_params(self) -> None:
        if self.method not in METHODS:
            raise ConfigError(
                f"unknown discretisation method {self.method!r} (choose from: {', '.join(METHODS)})"
            )
        if not _positive_int(self.bins) or self.bins > MAX_BINS:
            raise ConfigError(f"bins must be a positive integer (at most {MAX_BINS:,}), got {self.bins!r}")
        if self.max_cuts is not None and not _positive_int(self.max_cuts):
            raise ConfigError(f"max_cuts must be a positive integer or None, got {self.max_cuts!r}")
        if self.missing not in ("raise", "keep"):
            raise ConfigError(f"missing must be 'raise' or 'keep', got {self.missing!r}")

    def _matrix(self, X: Any, names: Sequence[str] | None = None) -> tuple[np.ndarray, list[str]]:
        """X as a float matrix, checked, with its attribute names (given, or a0, a1, …)."""
        try:
            x = np.asarray(X, dtype=np.float64)
        except (TypeError, ValueError) as err:
            raise InputError(f"values must be numbers ({err})") from None
        if x.ndim != 2:
            raise InputError(f"values must form an (objects × attributes) matrix, not {x.ndim}-D")
        names = [f"a{j}" for j in range(x.shape[1])] if names is None else [str(a) for a in names]
        if x.shape[1] != len(names):
            raise InputError(f"expected {len(names)} columns ({', '.join(names)}), got {x.shape[1]}")
        inf = np.isinf(x)
        if inf.any():
            r, c = (int(v[0]) for v in np.nonzero(inf))
            total = int(inf.sum())
            more = f" ({total} such cells)" if total > 1 else ""
            raise InputError(f"row {r + 1}, column {names[c]!r}: infinite value {float(x[r, c])!r}{more}")
        if self.missing == "raise":
            from roughnav.roughsets.preprocess.missing import count_missing, missing_message

            count = count_missing(np.isnan(x), names)
            if count is not None:
                raise InputError(missing_message(count, what="NaN", hint=(
                    '; with missing="keep" they are left out of fitting and coded -1')))
        return x, names

    def fit(self, X: Any, y: Any = None, names: Sequence[str] | None = None) -> Discretizer:
        """Fit the cuts on an (n, m) float matrix X; y (n labels) is needed by the md methods."""
        self._check_params()
        x, names = self._matrix(X, names)
        if len(set(names)) != len(names):
            raise InputError("attribute names must be distinct")
        if x.shape[0] == 0:
            raise InputError("no objects to fit the cuts on")
        codes = None
        if self.method.startswith("md"):
            if y is None:
                raise InputError(f"method {self.method!r} needs the decision labels y")
            labels = np.asarray(y, dtype=object).reshape(-1)
            if labels.shape[0] != x.shape[0]:
                raise InputError(f"{x.shape[0]} objects but {labels.shape[0]} decision labels")
            codes = np.unique(labels.astype(str), return_inverse=True)[1].reshape(-1)
        cols = [x[:, j] for j in range(x.shape[1])]
        seen = [~np.isnan(c) for c in cols]
        if self.method == "md_global":
            assert codes is not None  # md_global needs y (checked above)
            cuts = self._md_by_observed(cols, seen, codes)
        else:
            cuts = [
                self._one(c[s], None if codes is None else codes[s])
                for c, s in zip(cols, seen, strict=True)
            ]
        self.attributes_ = tuple(names)
        self.cuts_ = tuple(np.asarray(c, dtype=np.float64) for c in cuts)
        return self

    def _one(self, x: np.ndarray, y: np.ndarray | None) -> np.ndarray:
        """The cuts of one attribute (its observed values) by a per-attribute method."""
        if x.size == 0:
            return np.zeros(0)
        if self.method == "equal_width":
            return equal_width_cuts(x, self.bins)
        if self.method == "quantiles":
            return quantile_cuts(x, self.bins)
        assert y is not None  # md_local needs y (checked in fit)
        return md_local_cuts(x, y, 2 if self.max_cuts is None else int(self.max_cuts))

    def _md_by_observed(
        self, cols: list[np.ndarray], seen: list[np.ndarray], y: np.ndarray
    ) -> list[np.ndarray]:
        # global MD needs whole objects: with missing="keep", fit on the objects without NaN
        rows = np.logical_and.reduce(seen) if cols else np.zeros(0, dtype=bool)
        if not rows.any():
            return [np.zeros(0) for _ in cols]
        return md_global_cuts([c[rows] for c in cols], y[rows], self.max_cuts)

    # ---------------------------------------------------------------- applying
    def _fitted(self) -> None:
        if not hasattr(self, "cuts_"):
            raise ConfigError("this Discretizer is not fitted yet: call fit() or from_json() first")

    def transform(self, X: Any) -> np.ndarray:
        """Interval codes (n, m) int64: code k = number of cuts <= the value; NaN -> -1 when
        missing="keep"."""
        self._fitted()
        x, _ = self._matrix(X, self.attributes_)
        out = np.empty(x.shape, dtype=np.int64)
        for j, c in enumerate(self.cuts_):
            out[:, j] = np.searchsorted(c, x[:, j], side="right")
        out[np.isnan(x)] = -1
        return out

    def fit_transform(self, X: Any, y: Any, names: Sequence[str] | None = None) -> np.ndarray:
        return self.fit(X, y, names).transform(X)

    def interval_labels(self, j: int) -> list[str]:
        """The labels of attribute j's codes 0..k."""
        self._fitted()
        return interval_labels(self.cuts_[j].tolist())

    def transform_labels(self, X: Any) -> np.ndarray:
        """Interval labels (n, m) as an object array of str ("NaN" for a kept missing value)."""
        codes = self.transform(X)
        out = np.empty(codes.shape, dtype=object)
        for j in range(codes.shape[1]):
            labs = np.asarray([*self.interval_labels(j), MISSING_LABEL], dtype=object)
            out[:, j] = labs[codes[:, j]]  # -1 picks the last entry, MISSING_LABEL
        return out

    # ---------------------------------------------------------------- JSON
    def to_dict(self) -> dict[str, Any]:
        self._fitted()
        return {
            "format": FORMAT,
            "version": 1,
            "method": self.method,
            "attributes": [
                {"name": a, "cuts": c.tolist()}
                for a, c in zip(self.attributes_, self.cuts_, strict=True)
            ],
        }

    def to_json(self, path: str | os.PathLike[str]) -> None:
        """Write the cuts (temporary file, then rename)."""
        atomic_write_json(path, self.to_dict())

    @classmethod
    def from_dict(cls, data: Any, where: str = "cuts") -> Discretizer:
        def bad(field: str, problem: str) -> InputError:
            return InputError(f"{where}: {field}: {problem}")

        if not isinstance(data, dict):
            raise InputError(f"{where}: the top level must be a JSON object")
        for key in data:
            if key not in ("format", "version", "method", "attributes"):
                raise bad(repr(key), "unknown key (known: format, version, method, attributes)")
        if data.get("format") != FORMAT:
            raise bad("format", f"must be {FORMAT!r}")
        if data.get("version") != 1 or isinstance(data.get("version"), bool):
            raise bad("version", "must be 1")
        method = data.get("method")
        if method not in METHODS:
            raise bad("method", f"must be one of {', '.join(METHODS)}")
        attrs = data.get("attributes")
        if not isinstance(attrs, list) or not attrs:
            raise bad("attributes", "must be a non-empty list")
        names: list[str] = []
        cuts: list[np.ndarray] = []
        for i, entry in enumerate(attrs):
            f = f"attributes[{i}]"
            if not isinstance(entry, dict):
                raise bad(f, "must be an object with 'name' and 'cuts'")
            for key in entry:
                if key not in ("name", "cuts"):
                    raise bad(f"{f}.{key}", "unknown key (known: name, cuts)")
            name = entry.get("name")
            if not isinstance(name, str) or not name.strip():
                raise bad(f"{f}.name", "must be a non-empty string")
            if name in names:
                raise bad(f"{f}.name", f"duplicate attribute {name!r}")
            values = entry.get("cuts")
            if not isinstance(values, list):
                raise bad(f"{f}.cuts", "must be a list of numbers")
            for k, v in enumerate(values):
                if isinstance(v, bool) or not isinstance(v, int | float) or not _finite(v):
                    text = repr(v) if len(repr(v)) <= 40 else f"{repr(v)[:20]}… ({len(repr(v))} digits)"
                    raise bad(f"{f}.cuts[{k}]", f"must be a finite number, got {text}")
                if k and not v > values[k - 1]:
                    raise bad(f"{f}.cuts[{k}]", f"must exceed the cut before ({values[k - 1]!r})")
            names.append(name)
            cuts.append(np.asarray(values, dtype=np.float64))
        out = cls(method)
        out.attributes_ = tuple(names)
        out.cuts_ = tuple(cuts)
        return out

    @classmethod
    def from_json(cls, path: str | os.PathLike[str]) -> Discretizer:
        """Read cuts saved by :meth:`to_json`; anything wrong is one InputError naming the file
        and the field."""
        name = str(path)
        text = read_text(path, MAX_JSON_BYTES, "cuts file")  # bounded: /dev/zero ends

        def no_constant(token: str) -> Any:
            raise ValueError(f"{token} is not a number in JSON")

        try:
            data = json.loads(text, parse_constant=no_constant)
        except json.JSONDecodeError as err:
            where = f"line {err.lineno}, column {err.colno}"
            raise InputError(f"{name}: invalid JSON at {where}: {err.msg}") from None
        except ValueError as err:
            if "digits" in str(err):  # Python's limit on the digits of an integer (4300)
                raise InputError(f"{name}: a number with more digits than any cut needs (over "
                                 f"{sys.get_int_max_str_digits()})") from None
            raise InputError(f"{name}: {err}") from None
        except RecursionError:
            raise InputError(f"{name}: JSON nested too deeply") from None
        return cls.from_dict(data, name)

    def __repr__(self) -> str:
        if not hasattr(self, "cuts_"):
            return f"Discretizer({self.method!r})"
        n_cuts = sum(c.size for c in self.cuts_)
        return f"Discretizer({self.method!r}, {len(self.cuts_)} attributes, {n_cuts} cuts)"


__all__ = [
    "METHODS",
    "Discretizer",
    "boundary_cuts",
    "equal_width_cuts",
    "interval_labels",
    "md_global_cuts",
    "md_local_cuts",
    "md_scores",
    "quantile_cuts",
]

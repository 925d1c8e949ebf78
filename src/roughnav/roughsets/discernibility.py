"""Discernibility matrices and functions for consistent and inconsistent tables.

Three matrices, selected by name. For objects x, y an entry is ``{a ∈ C : a(x) ≠ a(y)}``, present

``skowron``
    whenever d(x) ≠ d(y). Skowron & Rauszer (1992), "The discernibility matrices and functions in
    information systems". Correct for consistent tables. On inconsistent ones, pairs that C cannot
    discern give empty entries, which are dropped (as R's RoughSets does); the prime implicants then
    preserve only "every pair C discerns", a property with no clear meaning on conflicting data.
``pos`` (default)
    whenever d(x) ≠ d(y) and at least one of x, y lies in POS_C(D). The positive-region, or
    "improved", matrix: Ye Dongyi & Chen Zhaojiong (2002), "A new discernibility matrix and the
    computation of a core", Acta Electronica Sinica 30(7); also Hu Xiaohua & Cercone (1995) for
    the consistent case. Its prime implicants are exactly the attribute sets that preserve POS_C(D)
    minimally. The paper cites an "improved discernibility matrix" by Zhi Tao [12] that we could
    not find; it belongs to this family, so ``pos`` is the default.
``gd``
    whenever ∂_C(x) ≠ ∂_C(y), with ∂ the generalized decision. Skowron (1993); Kryszkiewicz (2001),
    "Comparative study of alternative types of knowledge reduction in inconsistent systems"; the
    matrix of ROSETTA and Rseslib. Its prime implicants preserve ∂ for every object, which is what
    the set-valued "forbidden action" rules need.

All three are computed on labels: ``pos`` is equivalent to the plain matrix for the modified
decision d'(x) = d(x) if x ∈ POS_C(D) else ⊥ (it yields the same distinct entries), and ``gd`` to the
plain matrix for the label ∂_C(x). On a consistent table the three coincide.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from roughnav.errors import ConfigError, SearchLimitError
from roughnav.roughsets import _kernels
from roughnav.roughsets.concepts import generalized_decision_ids, positive_region_mask
from roughnav.roughsets.table import DecisionTable

METHODS: dict[str, str] = {
    "pos": "positive-region (improved) matrix, Ye & Chen 2002: preserves POS_C(D)",
    "gd": "generalized-decision matrix, Skowron 1993 / Kryszkiewicz 2001: preserves ∂_C",
    "skowron": "classical matrix, Skowron & Rauszer 1992: correct for consistent tables",
}
DEFAULT_METHOD = "pos"
# Above this many attributes the entries go into a hash set instead of a 2^m bitmap.
BITMAP_MAX_ATTRIBUTES = 22
MAX_ATTRIBUTES = 63


def check_method(method: str) -> str:
    if method not in METHODS:
        raise ConfigError(
            f"unknown discernibility method {method!r} (choose from: {', '.join(METHODS)})"
        )
    return method


def method_labels(table: DecisionTable, method: str) -> np.ndarray:
    """Per object the label whose plain discernibility matrix is the method's matrix.

    The greedy search uses the same labels: a set B preserves the method's invariant iff the
    partition U/IND(B) is consistent with these labels (for ``pos`` and ``gd``), or keeps every
    conflicting pair C can discern (for ``skowron``).
    """
    check_method(method)
    all_cols = list(range(len(table.conditions)))
    if method == "skowron":
        return np.asarray(table.dcodes, dtype=np.int64)
    if method == "pos":
        pos = positive_region_mask(table, all_cols)
        return np.where(pos, table.dcodes, len(table.dlabels)).astype(np.int64)
    if len(table.dlabels) <= 62:
        masks = _kernels.decision_masks(
            table.columns_t,
            table.cards,
            np.asarray(table.dcodes, dtype=np.int32),
            len(table.dlabels),
        )
        return np.unique(masks, return_inverse=True)[1].reshape(-1).astype(np.int64)
    gid, _ = generalized_decision_ids(table.codes, table.dcodes, len(table.dlabels), all_cols)
    return gid


def _unique_rows(codes: np.ndarray, lab: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    both = np.concatenate([codes, lab[:, None]], axis=1)
    uniq = np.unique(both, axis=0)
    return np.ascontiguousarray(uniq[:, :-1]), np.ascontiguousarray(uniq[:, -1])


def entry_bitsets(table: DecisionTable, method: str) -> tuple[np.ndarray | None, np.ndarray | None]:
    """The distinct non-empty entries of the matrix over unique object pairs.

    Returns ``(bitmap, None)`` for up to BITMAP_MAX_ATTRIBUTES attributes (bitmap[mask] is True
    when the entry ``mask`` occurs) or ``(None, masks)`` with the distinct masks as int64.
    """
    m = len(table.conditions)
    if m > MAX_ATTRIBUTES:
        raise SearchLimitError(
            f"exact discernibility needs at most {MAX_ATTRIBUTES} condition attributes, the table "
            f"has {m}; use the greedy search"
        )
    lab = method_labels(table, method)
    xu, lu = _unique_rows(np.asarray(table.codes, dtype=np.int64), lab)
    if m <= BITMAP_MAX_ATTRIBUTES:
        bitmap = _kernels.pair_bitmap(xu, lu, m)
        bitmap[0] = False  # pairs C cannot discern (skowron on inconsistent tables) are dropped
        return bitmap, None
    masks = _kernels.pair_set(xu, lu, m)
    return None, masks[masks != 0]


def _subset_closure(bitmap: np.ndarray, m: int) -> np.ndarray:
    """closure[S] = some present entry is a subset of S (zeta transform over subsets)."""
    sub = bitmap.copy()
    for i in range(m):
        view = sub.reshape(-1, 2, 1 << i)
        view[:, 1, :] |= view[:, 0, :]
    return sub


def absorb_bitmap(bitmap: np.ndarray, m: int) -> np.ndarray:
    """The inclusion-minimal entries (absorption law) as sorted int masks."""
    closure = _subset_closure(bitmap, m)
    has_proper = np.zeros_like(bitmap)
    for i in range(m):
        hp = has_proper.reshape(-1, 2, 1 << i)
        cl = closure.reshape(-1, 2, 1 << i)
        hp[:, 1, :] |= cl[:, 0, :]
    return np.flatnonzero(bitmap & ~has_proper)


def absorb_masks(masks: np.ndarray) -> list[int]:
    """Inclusion-minimal masks of a list of int bitsets."""
    ms = sorted({int(x) for x in masks}, key=lambda v: (v.bit_count(), v))
    kept: list[int] = []
    for v in ms:
        if not any(k & v == k for k in kept):
            kept.append(v)
    return kept


def minimal_hitting_sets_bitmap(bitmap: np.ndarray, m: int) -> np.ndarray:
    """All minimal attribute sets meeting every present entry (prime implicants of the CNF)."""
    closure = _subset_closure(bitmap, m)
    full = (1 << m) - 1
    idx = np.arange(1 << m, dtype=np.int64)
    hits = ~closure[full ^ idx]  # B meets every entry iff no entry fits in the complement of B
    minimal = hits.copy()
    for i in range(m):
        mv = minimal.reshape(-1, 2, 1 << i)
        hv = hits.reshape(-1, 2, 1 << i)
        mv[:, 1, :] &= ~hv[:, 0, :]
    return np.flatnonzero(minimal)


def minimal_hitting_sets_berge(
    clauses: Sequence[int], *, max_sets: int, deadline: float | None
) -> list[int]:
    """Berge's transversal multiplication with absorption after each clause."""
    import time

    trans = [0]
    for c in sorted(clauses, key=lambda v: (v.bit_count(), v)):
        keep = [t for t in trans if t & c]
        grown: set[int] = set()
        bits = [1 << b for b in range(c.bit_length()) if c >> b & 1]
        for t in trans:
            if not t & c:
                for b in bits:
                    grown.add(t | b)
        fresh = [g for g in grown if not any(k & g == k for k in keep)]
        fresh.sort(key=lambda v: v.bit_count())
        minimal_fresh: list[int] = []
        for g in fresh:
            if not any(f & g == f for f in minimal_fresh):
                minimal_fresh.append(g)
        trans = keep + minimal_fresh
        if len(trans) > max_sets:
            raise SearchLimitError(
                f"more than {max_sets} partial reducts: the exact search is explosive here; "
                "use the greedy search (--search greedy) or raise max_reducts"
            )
        if deadline is not None and time.monotonic() > deadline:
            raise SearchLimitError(
                "the exact reduct search ran past its time limit; use the greedy search "
                "(--search greedy) or raise time_limit"
            )
    return trans


@dataclass(frozen=True)
class DiscernibilityFunction:
    """A CNF over attribute names, absorbed: each clause is a disjunction of attributes."""

    clauses: tuple[frozenset[str], ...]
    attributes: tuple[str, ...]

    def __str__(self) -> str:
        if not self.clauses:
            return "TRUE (nothing to discern)"
        order = {a: i for i, a in enumerate(self.attributes)}
        parts = []
        for c in self.clauses:
            names = sorted(c, key=order.__getitem__)
            parts.append(names[0] if len(names) == 1 else "(" + " ∨ ".join(names) + ")")
        return " ∧ ".join(parts)


def mask_names(mask: int, names: Sequence[str]) -> frozenset[str]:
    return frozenset(names[b] for b in range(len(names)) if mask >> b & 1)


def absorbed_clauses(table: DecisionTable, method: str = DEFAULT_METHOD) -> list[int]:
    """The absorbed discernibility function as int bitsets (bit j = condition attribute j)."""
    bitmap, masks = entry_bitsets(table, check_method(method))
    m = len(table.conditions)
    if bitmap is not None:
        return [int(v) for v in absorb_bitmap(bitmap, m)]
    return absorb_masks(masks)  # type: ignore[arg-type]


def discernibility_function(
    table: DecisionTable, method: str = DEFAULT_METHOD
) -> DiscernibilityFunction:
    names = table.conditions
    clauses = sorted(absorbed_clauses(table, method), key=lambda v: (v.bit_count(), v))
    return DiscernibilityFunction(tuple(mask_names(c, names) for c in clauses), tuple(names))


def discernibility_matrix(
    table: DecisionTable, method: str = DEFAULT_METHOD, *, max_objects: int = 2000
) -> list[list[frozenset[str] | None]]:
    """The full n × n matrix, by the literal definition of each method (for display and teaching).

    ``None`` marks a pair the method does not require to discern; an empty set marks a required
    pair that no attribute discerns (only ``skowron`` on inconsistent tables has those).
    """
    check_method(method)
    n = table.n_objects
    if n > max_objects:
        raise SearchLimitError(
            f"a full matrix of {n} objects is too large to show (limit {max_objects}); "
            "use discernibility_function()"
        )
    names = table.conditions
    cols = list(range(len(names)))
    d = table.dcodes
    pos = positive_region_mask(table, cols)
    gid, _ = generalized_decision_ids(table.codes, d, len(table.dlabels), cols)
    out: list[list[frozenset[str] | None]] = [[None] * n for _ in range(n)]
    for i in range(n):
        for j in range(n):
            if method == "skowron":
                need = d[i] != d[j]
            elif method == "pos":
                need = d[i] != d[j] and (pos[i] or pos[j])
            else:
                need = gid[i] != gid[j]
            if need:
                out[i][j] = frozenset(
                    names[a] for a in cols if table.codes[i, a] != table.codes[j, a]
                )
    return out

"""Basic concepts: indiscernibility classes, approximations, positive region, dependency,
consistency (the paper's Definition 2) and the generalized decision ∂_B(x) = {d(y) : y ∈ [x]_B}.

Attribute subsets are given by name (``None`` = all condition attributes). Object sets are
sorted ``numpy`` index arrays (0-based object numbers).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from roughnav.roughsets.basic.table import DecisionTable
from roughnav.roughsets.labels import Label


def _cols(table: DecisionTable, attributes: Sequence[str] | None) -> list[int]:
    return list(range(len(table.conditions))) if attributes is None else table.index_of(attributes)


def row_keys(sub: np.ndarray) -> np.ndarray:
    """One int64 per row of integer codes, equal exactly for equal rows: columns are combined
    in mixed radix (each shifted to start at 0: a code may be −1, unknown), and the key is
    ranked densely whenever the next column would overflow it (far quicker than numpy's
    row-wise unique on wide tables)."""
    n = sub.shape[0]
    key = np.zeros(n, dtype=np.int64)
    top = 1  # key < top
    for j in range(sub.shape[1]):
        col = np.asarray(sub[:, j], dtype=np.int64)
        col = col - col.min(initial=0)
        radix = int(col.max(initial=0)) + 1
        if top * radix >= 1 << 62:
            _, key = np.unique(key, return_inverse=True)
            key = key.reshape(-1).astype(np.int64)
            top = int(key.max(initial=0)) + 1
        key = key * radix + col
        top *= radix
    return key


def class_ids(codes: np.ndarray, cols: Sequence[int]) -> tuple[np.ndarray, int]:
    """Dense class numbers 0..k-1 of the partition U/IND(cols), numbered by first appearance."""
    n = codes.shape[0]
    if len(cols) == 0:
        return np.zeros(n, dtype=np.int64), 1 if n else 0
    _, first, inv = np.unique(row_keys(codes[:, list(cols)]), return_index=True,
                              return_inverse=True)
    # renumber by first appearance so printed classes follow the table's order
    order = np.argsort(np.argsort(first, kind="stable"), kind="stable")
    return order[inv.reshape(-1)].astype(np.int64), int(first.size)


def partition(table: DecisionTable, attributes: Sequence[str] | None = None) -> list[np.ndarray]:
    """U/IND(B): the equivalence classes of objects with equal values on B."""
    ids, k = class_ids(table.codes, _cols(table, attributes))
    order = np.argsort(ids, kind="stable")
    bounds = np.searchsorted(ids[order], np.arange(k + 1))
    return [order[bounds[i] : bounds[i + 1]] for i in range(k)]


def decision_classes(table: DecisionTable) -> dict[Label, np.ndarray]:
    """U/IND(D): decision label -> its objects."""
    return {lab: np.flatnonzero(table.dcodes == k) for k, lab in enumerate(table.dlabels)}


def _class_decision_stats(
    table: DecisionTable, attributes: Sequence[str] | None
) -> tuple[np.ndarray, np.ndarray, int]:
    """Class ids, the (k, n_decisions) matrix "class c holds decision d", and k."""
    ids, k = class_ids(table.codes, _cols(table, attributes))
    present = np.zeros((k, len(table.dlabels)), dtype=bool)
    present[ids, table.dcodes] = True
    return ids, present, k


def lower_approximation(
    table: DecisionTable, decision_value: Label, attributes: Sequence[str] | None = None
) -> np.ndarray:
    """B_*(X): objects whose whole B-class lies in decision class X."""
    d = table.dlabels.index(decision_value)
    ids, present, _ = _class_decision_stats(table, attributes)
    only = present[:, d] & (present.sum(axis=1) == 1)
    return np.flatnonzero(only[ids])


def upper_approximation(
    table: DecisionTable, decision_value: Label, attributes: Sequence[str] | None = None
) -> np.ndarray:
    """B^*(X): objects whose B-class meets decision class X."""
    d = table.dlabels.index(decision_value)
    ids, present, _ = _class_decision_stats(table, attributes)
    return np.flatnonzero(present[ids, d])


def boundary(
    table: DecisionTable, decision_value: Label, attributes: Sequence[str] | None = None
) -> np.ndarray:
    """BN_B(X) = B^*(X) − B_*(X)."""
    return np.setdiff1d(
        upper_approximation(table, decision_value, attributes),
        lower_approximation(table, decision_value, attributes),
    )


def positive_region_mask(table: DecisionTable, cols: Sequence[int]) -> np.ndarray:
    """Boolean mask of POS_B(D): objects whose B-class carries a single decision."""
    # (imported here: numba loads on the first compiled call, not with the package)
    from roughnav.roughsets._compiled import partition as kernels

    d = np.ascontiguousarray(table.dcodes, dtype=np.int32)
    st = kernels.final_state(
        table.columns_t,
        table.cards,
        np.asarray(list(cols), dtype=np.int64),
        d,
        len(table.dlabels),
        0,
    )
    mask = np.ones(d.shape[0], dtype=bool)
    mask[st[3]] = False
    return mask


def positive_region(table: DecisionTable, attributes: Sequence[str] | None = None) -> np.ndarray:
    """POS_B(D) = ∪ of the B-lower approximations of all decision classes."""
    return np.flatnonzero(positive_region_mask(table, _cols(table, attributes)))


def dependency(table: DecisionTable, attributes: Sequence[str] | None = None) -> float:
    """γ_B(D) = |POS_B(D)| / |U|."""
    return float(positive_region(table, attributes).size) / table.n_objects


def is_consistent(table: DecisionTable) -> bool:
    """Definition 2: objects with equal condition values have equal decisions (γ_C(D) = 1)."""
    return bool(positive_region_mask(table, _cols(table, None)).all())


def generalized_decision_ids(
    codes: np.ndarray, dcodes: np.ndarray, n_decisions: int, cols: Sequence[int]
) -> tuple[np.ndarray, list[frozenset[int]]]:
    """Per object the number of its ∂_B set, and the distinct sets (of decision codes)."""
    ids, k = class_ids(codes, cols)
    present = np.zeros((k, n_decisions), dtype=bool)
    present[ids, dcodes] = True
    sets_of_class = [frozenset(np.flatnonzero(present[c]).tolist()) for c in range(k)]
    numbering: dict[frozenset[int], int] = {}
    class_gd = np.array(
        [numbering.setdefault(s, len(numbering)) for s in sets_of_class], dtype=np.int64
    )
    sets = sorted(numbering, key=numbering.__getitem__)  # in the order of their numbers
    return class_gd[ids], sets


def generalized_decision(
    table: DecisionTable, attributes: Sequence[str] | None = None
) -> list[frozenset[Label]]:
    """∂_B(x) for every object x, as sets of decision labels."""
    gid, sets = generalized_decision_ids(
        table.codes, table.dcodes, len(table.dlabels), _cols(table, attributes)
    )
    labelled = [frozenset(table.dlabels[d] for d in s) for s in sets]
    return [labelled[g] for g in gid]


def row_patterns(codes: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Distinct rows in lexicographic order, the first object of each, their counts, and each
    object's row number."""
    radix = codes.max(axis=0, initial=0).astype(np.int64) + 1
    if codes.shape[1] and np.sum(np.log2(radix)) < 62:
        key = np.zeros(codes.shape[0], dtype=np.int64)
        for j in range(codes.shape[1]):
            key = key * radix[j] + codes[:, j]
        _, first, inv, counts = np.unique(
            key, return_index=True, return_inverse=True, return_counts=True
        )
        return np.ascontiguousarray(codes[first]), first, counts, inv.reshape(-1)
    uniq, first, inv, counts = np.unique(
        codes, axis=0, return_index=True, return_inverse=True, return_counts=True
    )
    return uniq, first, counts, inv.reshape(-1)


def pattern_gd(
    inv: np.ndarray, dcodes: np.ndarray, n_pat: int, nd: int
) -> tuple[np.ndarray, list[frozenset[int]]]:
    """Per pattern the number of its generalized decision ∂_C, and the distinct ∂ sets."""
    if nd <= 62:
        bits = np.zeros(n_pat, dtype=np.int64)
        np.bitwise_or.at(bits, inv, np.left_shift(np.int64(1), dcodes.astype(np.int64)))
        keys, pat_g = np.unique(bits, return_inverse=True)
        gsets = [frozenset(d for d in range(nd) if int(v) >> d & 1) for v in keys]
        return pat_g.reshape(-1).astype(np.int64), gsets
    present = np.zeros((n_pat, nd), dtype=bool)
    present[inv, dcodes] = True
    rows, pat_g = np.unique(present, axis=0, return_inverse=True)
    return pat_g.reshape(-1).astype(np.int64), [frozenset(np.flatnonzero(r).tolist()) for r in rows]


__all__ = [
    "boundary",
    "class_ids",
    "decision_classes",
    "dependency",
    "generalized_decision",
    "generalized_decision_ids",
    "is_consistent",
    "lower_approximation",
    "partition",
    "pattern_gd",
    "positive_region",
    "positive_region_mask",
    "row_keys",
    "row_patterns",
    "upper_approximation",
]

"""Compiled inner loops of the rough-set engine (numba, cached on disk)."""

from __future__ import annotations

import numba
import numpy as np


@numba.njit(cache=True)
def pair_bitmap(x: np.ndarray, lab: np.ndarray, m: int) -> np.ndarray:
    """present[mask] = True for every discernibility entry of a pair with different labels.

    ``x`` holds unique rows; an entry is the bitset of attributes on which the two rows differ.
    """
    present = np.zeros(1 << m, dtype=np.bool_)
    u = x.shape[0]
    for i in range(u):
        li = lab[i]
        for j in range(i + 1, u):
            if lab[j] != li:
                mask = 0
                for a in range(m):
                    if x[i, a] != x[j, a]:
                        mask |= 1 << a
                present[mask] = True
    return present


@numba.njit(cache=True)
def pair_set(x: np.ndarray, lab: np.ndarray, m: int) -> np.ndarray:
    """The distinct discernibility entries (as int64 bitsets) for up to 63 attributes."""
    seen = {np.int64(-1): True}  # typed-dict seed; -1 is never an entry
    u = x.shape[0]
    for i in range(u):
        li = lab[i]
        for j in range(i + 1, u):
            if lab[j] != li:
                mask = np.int64(0)
                for a in range(m):
                    if x[i, a] != x[j, a]:
                        mask |= np.int64(1) << a
                seen[mask] = True
    out = np.empty(len(seen) - 1, dtype=np.int64)
    k = 0
    for key in seen:
        if key >= 0:
            out[k] = key
            k += 1
    return out


@numba.njit(cache=True)
def refine(cls: np.ndarray, k: int, col: np.ndarray, v: int) -> tuple[np.ndarray, int]:
    """Refine a partition (dense class ids 0..k-1) by one attribute column with values 0..v-1."""
    n = cls.shape[0]
    remap = np.full(k * v, -1, dtype=np.int64)
    out = np.empty(n, dtype=np.int64)
    nk = 0
    for i in range(n):
        key = cls[i] * v + col[i]
        r = remap[key]
        if r < 0:
            r = nk
            remap[key] = nk
            nk += 1
        out[i] = r
    return out, nk


@numba.njit(cache=True)
def _consistent_objects(cls, k, col, v, lab):
    # objects lying in label-consistent classes of the partition refined by ``col``
    size = k * v
    first = np.zeros(size, dtype=np.int64)  # label + 1, 0 = class not seen yet
    mixed = np.zeros(size, dtype=np.bool_)
    count = np.zeros(size, dtype=np.int64)
    for i in range(cls.shape[0]):
        key = cls[i] * v + col[i]
        f = first[key]
        if f == 0:
            first[key] = lab[i] + 1
        elif f != lab[i] + 1:
            mixed[key] = True
        count[key] += 1
    total = 0
    for key in range(size):
        if not mixed[key]:
            total += count[key]
    return total


@numba.njit(cache=True)
def _conflicting_pairs(cls, k, col, v, lab, nlab):
    # pairs of objects in one class of the refined partition that carry different labels
    size = k * v
    count = np.zeros(size, dtype=np.int64)
    count_lab = np.zeros(size * nlab, dtype=np.int64)
    for i in range(cls.shape[0]):
        key = cls[i] * v + col[i]
        count[key] += 1
        count_lab[key * nlab + lab[i]] += 1
    s = 0
    for key in range(size):
        s += count[key] * count[key]
    for key in range(size * nlab):
        s -= count_lab[key] * count_lab[key]
    return s // 2


@numba.njit(cache=True)
def score(cls, k, col, v, lab, nlab, mode):
    """The criterion of the partition ``cls`` refined by ``col`` (pass v=1 and a zero column to
    score ``cls`` itself). mode 0: objects in consistent classes (higher is better);
    mode 1: conflicting pairs (lower is better)."""
    if mode == 0:
        return _consistent_objects(cls, k, col, v, lab)
    return _conflicting_pairs(cls, k, col, v, lab, nlab)


@numba.njit(cache=True)
def score_candidates(cls, k, codes, cards, lab, nlab, mode, candidates):
    """``score`` of every candidate attribute added to the current partition."""
    out = np.empty(candidates.shape[0], dtype=np.int64)
    for t in range(candidates.shape[0]):
        a = candidates[t]
        out[t] = score(cls, k, codes[:, a], cards[a], lab, nlab, mode)
    return out


@numba.njit(cache=True)
def partition_of(codes, cards, cols):
    """Dense class ids of U/IND(cols)."""
    n = codes.shape[0]
    cls = np.zeros(n, dtype=np.int64)
    k = 1
    for t in range(cols.shape[0]):
        a = cols[t]
        cls, k = refine(cls, k, codes[:, a], cards[a])
    return cls, k

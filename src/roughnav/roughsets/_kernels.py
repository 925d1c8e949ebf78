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


@numba.njit(cache=True, nogil=True)
def split(cls, k, obj, alab, col, v, nlab, mode, update):
    """Refine the active classes by one attribute, then retire the label-pure classes.

    The state is the *active* objects — those in classes that still mix labels; a pure class stays
    pure under refinement, so it is never looked at again: ``cls`` (class id 0..k-1), ``obj``
    (object number, ascending) and ``alab`` (label) of each. ``col`` is the attribute's whole
    column with values 0..v-1. Returns (objects retired, conflicting pairs left, and the new
    cls, obj, alab, k — built only when ``update``). Mode 1 also counts conflicting pairs.
    """
    na = obj.shape[0]
    remap = np.full(k * v, -1, dtype=np.int32)
    cap = min(na, k * v)
    first = np.empty(cap, dtype=alab.dtype)
    mixed = np.zeros(cap, dtype=np.bool_)
    size = np.zeros(cap, dtype=np.int64)
    need_t = update or mode == 1
    t = np.empty(na if need_t else 0, dtype=np.int32)
    nt = 0
    for i in range(na):
        key = cls[i] * v + col[obj[i]]
        r = remap[key]
        if r < 0:
            r = nt
            remap[key] = nt
            first[nt] = alab[i]
            nt += 1
        elif first[r] != alab[i]:
            mixed[r] = True
        size[r] += 1
        if need_t:
            t[i] = r
    retired = 0
    kept = 0
    for c in range(nt):
        if mixed[c]:
            kept += size[c]
        else:
            retired += size[c]
    pairs = 0
    if mode == 1:
        per = np.zeros(nt * nlab, dtype=np.int64)
        for i in range(na):
            per[t[i] * nlab + alab[i]] += 1
        for c in range(nt):
            if mixed[c]:
                pairs += size[c] * size[c]
                for lb in range(nlab):
                    x = per[c * nlab + lb]
                    pairs -= x * x
        pairs //= 2
    if not update:
        return retired, pairs, cls, obj, alab, k
    newid = np.full(nt, -1, dtype=np.int32)
    nk = 0
    for c in range(nt):
        if mixed[c]:
            newid[c] = nk
            nk += 1
    ncls = np.empty(kept, dtype=np.int32)
    nobj = np.empty(kept, dtype=obj.dtype)
    nlab_ = np.empty(kept, dtype=alab.dtype)
    j = 0
    for i in range(na):
        c = t[i]
        if mixed[c]:
            ncls[j] = newid[c]
            nobj[j] = obj[i]
            nlab_[j] = alab[i]
            j += 1
    return retired, pairs, ncls, nobj, nlab_, nk


@numba.njit(cache=True)
def start_state(lab, nlab, mode):
    """The state for B = ∅: one class of all objects (retired at once if label-pure)."""
    n = lab.shape[0]
    cls = np.zeros(n, dtype=np.int32)
    obj = np.arange(n).astype(np.int32)
    zero = np.zeros(n, dtype=np.int8)
    return split(cls, 1, obj, lab, zero, 1, nlab, mode, True)


@numba.njit(cache=True, nogil=True)
def refine_all(cls, k, obj, alab, pairs, codes_t, cards, cols, nlab, mode):
    """Refine a state (with its ``pairs`` count) by every attribute of ``cols``: (objects retired
    on the way, conflicting pairs left, cls, obj, alab, k)."""
    retired = 0
    for t in range(cols.shape[0]):
        if obj.shape[0] == 0:
            break
        a = cols[t]
        r, pairs, cls, obj, alab, k = split(cls, k, obj, alab, codes_t[a], cards[a], nlab, mode, True)
        retired += r
    if obj.shape[0] == 0:
        pairs = 0
    return retired, pairs, cls, obj, alab, k


@numba.njit(cache=True)
def final_state(codes_t, cards, cols, lab, nlab, mode):
    """The state after refining by all of ``cols`` from scratch: (retired, pairs, cls, obj,
    alab, k). ``obj`` then lists the objects outside the positive region of ``lab``."""
    retired, pairs, cls, obj, alab, k = start_state(lab, nlab, mode)
    r, pairs, cls, obj, alab, k = refine_all(cls, k, obj, alab, pairs, codes_t, cards, cols, nlab, mode)
    return retired + r, pairs, cls, obj, alab, k


@numba.njit(cache=True)
def evaluate(codes_t, cards, cols, lab, nlab, mode):
    """(objects in label-pure classes, conflicting pairs) of U/IND(cols), from scratch."""
    st = final_state(codes_t, cards, cols, lab, nlab, mode)
    return st[0], st[1]


@numba.njit(cache=True)
def decision_masks(codes_t, cards, dcodes, nd):
    """Per object the bitset of ∂_C (decisions met in its C-class); needs nd <= 62."""
    cols = np.arange(codes_t.shape[0])
    _, _, cls, obj, alab, k = final_state(codes_t, cards, cols, dcodes, nd, 0)
    out = np.empty(dcodes.shape[0], dtype=np.int64)
    for i in range(dcodes.shape[0]):
        out[i] = np.int64(1) << dcodes[i]
    per = np.zeros(k, dtype=np.int64)
    for i in range(obj.shape[0]):
        per[cls[i]] |= np.int64(1) << alab[i]
    for i in range(obj.shape[0]):
        out[obj[i]] = per[cls[i]]
    return out


def _score_candidates(cls, k, obj, alab, codes_t, cards, nlab, mode, candidates):
    """Score of the state refined by each candidate attribute (retired count, or pairs left)."""
    out = np.empty(candidates.shape[0], dtype=np.int64)
    for t in numba.prange(candidates.shape[0]):
        a = candidates[t]
        r, p, _, _, _, _ = split(cls, k, obj, alab, codes_t[a], cards[a], nlab, mode, False)
        out[t] = r if mode == 0 else p
    return out


score_candidates = numba.njit(cache=True)(_score_candidates)
# Candidates are independent: on large active sets score them in parallel threads (same result).
score_candidates_parallel = numba.njit(cache=True, parallel=True)(_score_candidates)
PARALLEL_MIN_OBJECTS = 200_000

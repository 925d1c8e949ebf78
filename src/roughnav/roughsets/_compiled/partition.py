"""Compiled inner loops of the rough-set engine (numba, cached on disk)."""

from __future__ import annotations

import numpy as np

from roughnav._numba import numba


@numba.njit(cache=True)
def pair_bitmap(x: np.ndarray, lab: np.ndarray, m: int, lo: int = 0, hi: int = -1) -> np.ndarray:
    """present[mask] = True for every discernibility entry of a pair with different labels.

    ``x`` holds unique rows; an entry is the bitset of attributes on which the two rows differ.
    Only the pairs (i, j), i < j, with lo <= i < hi (hi < 0: all rows) are read, so a caller can
    build the entries in slices and watch its clock in between (as in the two kernels below).
    """
    present = np.zeros(1 << m, dtype=np.bool_)
    u = x.shape[0]
    for i in range(lo, u if hi < 0 else hi):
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
def pair_set(x: np.ndarray, lab: np.ndarray, m: int, lo: int = 0, hi: int = -1) -> np.ndarray:
    """The distinct discernibility entries (as int64 bitsets) for up to 63 attributes."""
    seen = {np.int64(-1): True}  # typed-dict seed; -1 is never an entry
    u = x.shape[0]
    for i in range(lo, u if hi < 0 else hi):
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


# ---------------------------------------------------------------- multi-word bitsets
_ONE = np.uint64(1)
# Attribute sets beyond 63 attributes are rows of uint64 words (bit j of word w = attribute
# 64 w + j). Every constant below is uint64: numba turns int64/uint64 mixes into floats.
@numba.njit(cache=True)
def _hash_row(row):
    h = np.uint64(1469598103934665603)
    for w in range(row.shape[0]):
        h ^= row[w]
        h *= np.uint64(1099511628211)
        h ^= h >> np.uint64(29)
    return np.int64(h >> _ONE)  # non-negative


@numba.njit(cache=True)
def pair_words(x, lab, nw, lo=0, hi=-1):
    """The distinct non-empty discernibility entries as (E, nw) uint64 rows, any width.

    ``x`` holds unique rows; an entry is the set of attributes on which two rows of different
    labels differ. Distinct entries are kept through a hash index with linear probing.
    """
    u, m = x.shape
    out = np.zeros((64, nw), dtype=np.uint64)
    n = 0
    index = numba.typed.Dict.empty(key_type=numba.types.int64, value_type=numba.types.int64)
    cur = np.zeros(nw, dtype=np.uint64)
    for i in range(lo, u if hi < 0 else hi):
        li = lab[i]
        for j in range(i + 1, u):
            if lab[j] == li:
                continue
            cur[:] = 0
            empty = True
            for a in range(m):
                if x[i, a] != x[j, a]:
                    cur[a >> 6] |= _ONE << np.uint64(a & 63)
                    empty = False
            if empty:
                continue  # pairs C cannot discern (skowron on inconsistent tables) are dropped
            key = _hash_row(cur)
            found = False
            while key in index:
                k = index[key]
                found = True
                for w in range(nw):
                    if out[k, w] != cur[w]:
                        found = False
                        break
                if found:
                    break
                key = (key + 1) & 0x7FFFFFFFFFFFFFFF
            if not found:
                if n == out.shape[0]:
                    grown = np.zeros((2 * n, nw), dtype=np.uint64)
                    grown[:n] = out
                    out = grown
                out[n] = cur
                index[key] = n
                n += 1
    return out[:n].copy()


@numba.njit(cache=True)
def single_differences(x, lab):
    """in_core[a]: two unique rows of different labels differ on attribute a alone.

    Stops reading a pair at its second difference, so a short wide table costs about one
    comparison per attribute and pair.
    """
    u, m = x.shape
    out = np.zeros(m, dtype=np.bool_)
    for i in range(u):
        li = lab[i]
        for j in range(i + 1, u):
            if lab[j] == li:
                continue
            first = -1
            count = 0
            for a in range(m):
                if x[i, a] != x[j, a]:
                    count += 1
                    if count == 2:
                        break
                    first = a
            if count == 1:
                out[first] = True
    return out


# ---------------------------------------------------------------- impurity of a partition
MEASURE_GINI, MEASURE_ENTROPY = 2, 3


@numba.njit(cache=True, nogil=True)
def _impurity(t, nt, alab, nlab, measure):
    """Σ over classes X (t[i] = class of active object i) of |X|·f(label shares in X), with f
    the Gini impurity (MEASURE_GINI) or the entropy in bits (MEASURE_ENTROPY)."""
    na = t.shape[0]
    size = np.zeros(nt, dtype=np.int64)
    acc = np.zeros(nt, dtype=np.float64)  # Σ c² (gini) or Σ c log2 c (entropy)
    if nt * nlab <= 8 * na + 4096:
        per = np.zeros(nt * nlab, dtype=np.int64)
        for i in range(na):
            per[t[i] * nlab + alab[i]] += 1
            size[t[i]] += 1
        for r in range(nt):
            for lb in range(nlab):
                c = per[r * nlab + lb]
                if c > 0:
                    acc[r] += c * c if measure == MEASURE_GINI else c * np.log2(c)
    else:  # many labels: count (class, label) runs after a sort
        keys = np.empty(na, dtype=np.int64)
        for i in range(na):
            keys[i] = np.int64(t[i]) * nlab + alab[i]
            size[t[i]] += 1
        keys.sort()
        i = 0
        while i < na:
            j = i
            while j < na and keys[j] == keys[i]:
                j += 1
            c = j - i
            r = keys[i] // nlab
            acc[r] += c * c if measure == MEASURE_GINI else c * np.log2(c)
            i = j
    total = 0.0
    for r in range(nt):
        s = size[r]
        if s > 0:
            total += s - acc[r] / s if measure == MEASURE_GINI else s * np.log2(s) - acc[r]
    return total


@numba.njit(cache=True, nogil=True)
def split_impurity(cls, k, obj, alab, col, v, nlab, measure):
    """The impurity (see :func:`_impurity`) of the active classes refined by one attribute;
    the classes that refinement makes label-pure add 0, so only the mixed ones are summed."""
    _, _, ncls, _, nalab, nk = split(cls, k, obj, alab, col, v, nlab, 0, True)
    return _impurity(ncls, nk, nalab, nlab, measure)


@numba.njit(cache=True, nogil=True)
def state_impurity(cls, k, alab, nlab, measure):
    return _impurity(cls, k, alab, nlab, measure)


def _impurity_candidates(cls, k, obj, alab, codes_t, cards, nlab, measure, candidates):
    out = np.empty(candidates.shape[0], dtype=np.float64)
    for t in numba.prange(candidates.shape[0]):
        a = candidates[t]
        out[t] = split_impurity(cls, k, obj, alab, codes_t[a], cards[a], nlab, measure)
    return out


impurity_candidates = numba.njit(cache=True)(_impurity_candidates)
impurity_candidates_parallel = numba.njit(cache=True, parallel=True)(_impurity_candidates)

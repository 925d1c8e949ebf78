"""Compiled inner loops of rule induction (numba, cached on disk).

Three passes, each a plain loop over integer arrays (see :mod:`roughnav.roughsets.rules` for the
algorithm they implement):

* :func:`local_rules` — per fact, the bitsets of attributes that discern its pattern from every
  pattern that would violate the rule, and the minimal hitting sets of those bitsets (the
  object's local reducts), in ascending bitset order;
* :func:`group_rows` — equal rule conditions found by hashing, so that each distinct condition
  becomes one candidate, numbered by first appearance;
* :func:`greedy_cover` — the lazy greedy set cover of the facts and the removal of redundant picks,
  on covers stored as sorted lists of fact numbers.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from roughnav._numba import numba
from roughnav.roughsets._compiled.hitting import (
    absorb_masks,
    bitmap_minimal_sets,
    mmcs_minimal_sets,
    popcount64,
)

_U1 = np.uint64(1)

# Up to this many attributes the hitting sets of a fact are found on a 2^m bitmap (cheap, bounded
# work); beyond it from the absorbed bitsets by MMCS (fast when, as in real data, a few short
# bitsets absorb the others). Both give the same sets; the choice is only speed.
BITMAP_MAX_POSITIONS = 16
# Up to this many attributes distinct bitsets are found through a 2^m-bit map, beyond by sorting.
DEDUP_MAX_POSITIONS = 26


class FactBlock(NamedTuple):
    """Facts of one class and the patterns that would violate their rules, on the searched
    attributes: ``violators[i]`` is the i-th attribute's column over the violators, ``rows[f]``
    the f-th fact's own codes."""

    violators: np.ndarray  # (r, n_violators) integer codes
    rows: np.ndarray  # (n_facts, r) integer codes


@numba.njit(cache=True, nogil=True)
def local_rules(block: FactBlock, masks_only: bool):
    """Local reducts of the facts of ``block``.

    Returns ``(count, sets, separable)``: for fact f, ``count[f]`` minimal hitting sets of its
    discernibility bitsets (attribute-position bitsets, ascending) follow in ``sets``;
    ``separable[f]`` is 0 when some violator agrees with the fact on every attribute (then
    ``count[f]`` is 0). A fact without violators has the one empty set. With ``masks_only`` the
    distinct discernibility bitsets are returned instead (for the caller's own search; a fact
    without violators then has none).
    """
    r, nv = block.violators.shape
    nf = block.rows.shape[0]
    count = np.zeros(nf, dtype=np.int64)
    separable = np.ones(nf, dtype=np.uint8)
    cap = 1024
    sets = np.empty(cap, dtype=np.int64)
    used = 0
    viol = np.empty(nv, dtype=np.int64)
    acc = np.empty(nv if r <= 31 else 0, dtype=np.int32)
    small = r <= BITMAP_MAX_POSITIONS and not masks_only
    nw = (1 if r <= 6 else 1 << (r - 6)) if small else 1
    sub = np.zeros(nw, dtype=np.uint64)
    hits = np.zeros(nw, dtype=np.uint64)
    dedup = np.zeros((1 << (r - 6)) if (not small and 6 < r <= DEDUP_MAX_POSITIONS) else 1, dtype=np.uint64)
    for i in range(nf):
        x = block.rows[i]
        if r <= 31:  # narrow words: twice the comparisons per vector instruction
            acc[:] = 0
            for a in range(r):
                col = block.violators[a]
                xa = x[a]
                for q in range(nv):
                    acc[q] |= np.int32(col[q] != xa) << a
            for q in range(nv):
                viol[q] = acc[q]
        else:
            viol[:] = 0
            for a in range(r):
                col = block.violators[a]
                xa = x[a]
                bit = np.int64(1) << a
                for q in range(nv):
                    viol[q] |= bit * (col[q] != xa)
        if nv == 0:
            if masks_only:
                continue
            found = np.zeros(1, dtype=np.int64)
        elif small:
            res = bitmap_minimal_sets(viol, nv, r, sub, hits)
            if res is None:
                separable[i] = 0
                continue
            found = res
        else:
            inseparable = False
            if dedup.shape[0] > 1:  # distinct bitsets through a bitmap, cleared after use
                nd_ = 0
                for t in range(nv):
                    m = viol[t]
                    if m == 0:
                        inseparable = True
                        break
                    w = m >> 6
                    wbit = _U1 << np.uint64(m & 63)
                    if not dedup[w] & wbit:
                        dedup[w] |= wbit
                        viol[nd_] = m
                        nd_ += 1
                for t in range(nd_):
                    dedup[viol[t] >> 6] = 0
                distinct = viol[:nd_]
            else:
                distinct = np.unique(viol)
                inseparable = distinct[0] == 0
            if inseparable:
                separable[i] = 0
                continue
            found = distinct if masks_only else mmcs_minimal_sets(absorb_masks(distinct))
        nn = found.shape[0]
        if used + nn > cap:
            while used + nn > cap:
                cap *= 2
            grown = np.empty(cap, dtype=np.int64)
            grown[:used] = sets[:used]
            sets = grown
        sets[used : used + nn] = found
        used += nn
        count[i] = nn
    return count, sets[:used], separable


@numba.njit(cache=True)
def group_rows(keys: np.ndarray) -> tuple[np.ndarray, int]:
    """Group equal rows of ``keys`` (n × w ints): ``(group of each row, number of groups)``, the
    groups numbered by the first row holding them."""
    n, w = keys.shape
    h = np.empty(n, dtype=np.uint64)
    for i in range(n):
        x = np.uint64(1469598103934665603)
        for j in range(w):
            x ^= np.uint64(keys[i, j] + 2)
            x *= np.uint64(1099511628211)
        h[i] = x
    order = np.argsort(h, kind="mergesort")
    group = np.full(n, -1, dtype=np.int64)
    # within a run of equal hashes, compare rows against the run's representatives
    i = 0
    while i < n:
        j = i
        while j + 1 < n and h[order[j + 1]] == h[order[i]]:
            j += 1
        for s in range(i, j + 1):
            rs = order[s]
            if group[rs] >= 0:
                continue
            group[rs] = rs  # provisional: the row itself represents its group
            for t in range(s + 1, j + 1):
                rt = order[t]
                if group[rt] >= 0:
                    continue
                same = True
                for c in range(w):
                    if keys[rs, c] != keys[rt, c]:
                        same = False
                        break
                if same:
                    group[rt] = rs
        i = j + 1
    # representatives are the first (smallest) row of their group (mergesort keeps row order);
    # renumber by first appearance
    number = np.full(n, -1, dtype=np.int64)
    ng = 0
    for i in range(n):
        rep = group[i]
        if number[rep] < 0:
            number[rep] = ng
            ng += 1
        group[i] = number[rep]
    return group, ng


@numba.njit(cache=True)
def _sift_down(heap: np.ndarray, n: int, pos: int) -> None:
    item = heap[pos]
    while True:
        child = 2 * pos + 1
        if child >= n:
            break
        if child + 1 < n and heap[child + 1] < heap[child]:
            child += 1
        if heap[child] < item:
            heap[pos] = heap[child]
            pos = child
        else:
            break
    heap[pos] = item


@numba.njit(cache=True)
def _sift_up(heap: np.ndarray, pos: int) -> None:
    item = heap[pos]
    while pos > 0:
        parent = (pos - 1) // 2
        if item < heap[parent]:
            heap[pos] = heap[parent]
            pos = parent
        else:
            break
    heap[pos] = item


GAIN_SHIFT = 38  # heap key: (max_gain − gain) << 38 | length << 32 | option


@numba.njit(cache=True)
def greedy_cover(start: np.ndarray, members: np.ndarray, length: np.ndarray, n_facts: int):
    """Lazy greedy set cover of facts 0..n_facts-1 by the options, then removal of picks that the
    other picks make redundant, latest pick first.

    Option k covers ``members[start[k]:start[k+1]]``. Keys are (−gain, length, k), so ties prefer
    fewer conditions, then the earlier option; a popped option whose true gain fell behind the
    best remaining key is queued again with its true gain. Returns the kept options in pick order.
    """
    n_opt = start.shape[0] - 1
    top = np.int64(1) << (63 - GAIN_SHIFT)
    heap = np.empty(n_opt, dtype=np.int64)
    for k in range(n_opt):
        gain = start[k + 1] - start[k]
        heap[k] = ((top - gain) << GAIN_SHIFT) | (length[k] << 32) | k
    n = n_opt
    for pos in range(n // 2 - 1, -1, -1):
        _sift_down(heap, n, pos)
    covered = np.zeros(n_facts, dtype=np.uint8)
    left = n_facts
    chosen = np.empty(n_opt, dtype=np.int64)
    nc = 0
    while left > 0 and n > 0:
        key = heap[0]
        n -= 1
        if n > 0:
            heap[0] = heap[n]
            _sift_down(heap, n, 0)
        k = key & 0xFFFFFFFF
        gain = 0
        for t in range(start[k], start[k + 1]):
            gain += 1 - covered[members[t]]
        if gain == 0:
            continue
        if n > 0 and gain < top - (heap[0] >> GAIN_SHIFT):
            heap[n] = ((top - gain) << GAIN_SHIFT) | (length[k] << 32) | k
            _sift_up(heap, n)
            n += 1
            continue
        chosen[nc] = k
        nc += 1
        for t in range(start[k], start[k + 1]):
            if covered[members[t]] == 0:
                covered[members[t]] = 1
                left -= 1
    times = np.zeros(n_facts, dtype=np.int64)
    for i in range(nc):
        k = chosen[i]
        for t in range(start[k], start[k + 1]):
            times[members[t]] += 1
    keep = np.ones(nc, dtype=np.uint8)
    for i in range(nc - 1, -1, -1):
        k = chosen[i]
        redundant = True
        for t in range(start[k], start[k + 1]):
            if times[members[t]] < 2:
                redundant = False
                break
        if redundant:
            keep[i] = 0
            for t in range(start[k], start[k + 1]):
                times[members[t]] -= 1
    out = np.empty(nc, dtype=np.int64)
    m = 0
    for i in range(nc):
        if keep[i]:
            out[m] = chosen[i]
            m += 1
    return out[:m]


@numba.njit(cache=True)
def matching_patterns(codes: np.ndarray, cond_cols: np.ndarray, cond_vals: np.ndarray) -> np.ndarray:
    """Numbers of the rows of ``codes`` (n × m) that satisfy every condition col = val."""
    n = codes.shape[0]
    out = np.empty(n, dtype=np.int64)
    k = 0
    for q in range(n):
        ok = True
        for t in range(cond_cols.shape[0]):
            if codes[q, cond_cols[t]] != cond_vals[t]:
                ok = False
                break
        if ok:
            out[k] = q
            k += 1
    return out[:k]


@numba.njit(cache=True)
def condition_keys(uniq, pattern, sets, regime, cols0, cols1, word, shift):
    """Each rule's conditions packed into two words: column c's code + 1 at bit ``shift[c]`` of
    word ``word[c]`` (0 where the rule has no condition on c). Rule j is the set ``sets[j]`` of
    positions in ``cols0`` (regime 0) or ``cols1`` (regime 1) on pattern ``pattern[j]``."""
    n = sets.shape[0]
    keys = np.zeros((n, 2), dtype=np.uint64)
    for j in range(n):
        cols = cols0 if regime[j] == 0 else cols1
        s = sets[j]
        p = pattern[j]
        while s:  # the set bits only
            low = s & -s
            c = cols[popcount64(np.uint64(low - 1))]
            s ^= low
            keys[j, word[c]] |= np.uint64(uniq[p, c] + 1) << np.uint64(shift[c])
    return keys


@numba.njit(cache=True)
def condition_rows(uniq, pattern, sets, regime, cols0, cols1):
    """Each rule as a row over all columns: the pattern's code where it has a condition, else −1
    (for tables whose codes do not pack into two words)."""
    n = sets.shape[0]
    rows = np.full((n, uniq.shape[1]), -1, dtype=np.int32)
    for j in range(n):
        cols = cols0 if regime[j] == 0 else cols1
        s = sets[j]
        p = pattern[j]
        for k in range(cols.shape[0]):
            if s >> k & 1:
                rows[j, cols[k]] = uniq[p, cols[k]]
    return rows


@numba.njit(cache=True)
def popcounts(sets: np.ndarray) -> np.ndarray:
    """The number of attributes in each bitset."""
    out = np.empty(sets.shape[0], dtype=np.int64)
    for i in range(sets.shape[0]):
        out[i] = popcount64(np.uint64(sets[i]))
    return out


@numba.njit(cache=True)
def counting_order(bins: np.ndarray, n_bins: int) -> tuple[np.ndarray, np.ndarray]:
    """Stable counting sort of ``bins`` (values 0..n_bins-1): (start of each bin, order)."""
    start = np.zeros(n_bins + 1, dtype=np.int64)
    for b in bins:
        start[b + 1] += 1
    for b in range(n_bins):
        start[b + 1] += start[b]
    pos = start[:-1].copy()
    order = np.empty(bins.shape[0], dtype=np.int64)
    for i in range(bins.shape[0]):
        b = bins[i]
        order[pos[b]] = i
        pos[b] += 1
    return start, order


@numba.njit(cache=True)
def _mix(x: np.uint64) -> np.uint64:
    # splitmix64's finaliser
    x ^= x >> np.uint64(30)
    x *= np.uint64(0xBF58476D1CE4E5B9)
    x ^= x >> np.uint64(27)
    x *= np.uint64(0x94D049BB133111EB)
    x ^= x >> np.uint64(31)
    return x


@numba.njit(cache=True)
def group_keys(keys: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Group equal two-word keys in one pass through an open-addressing table: (group of each
    row, first row of each group), groups numbered by first appearance."""
    n = keys.shape[0]
    size = 1
    while size < 2 * n + 2:
        size *= 2
    mask = np.uint64(size - 1)
    slot_row = np.full(size, -1, dtype=np.int64)
    group = np.empty(n, dtype=np.int64)
    rep = np.empty(n, dtype=np.int64)
    ng = 0
    for j in range(n):
        a = keys[j, 0]
        b = keys[j, 1]
        s = _mix(a ^ _mix(b + np.uint64(0x9E3779B97F4A7C15))) & mask
        while True:
            r = slot_row[s]
            if r < 0:
                slot_row[s] = j
                group[j] = ng
                rep[ng] = j
                ng += 1
                break
            if keys[r, 0] == a and keys[r, 1] == b:
                group[j] = group[r]
                break
            s = (s + np.uint64(1)) & mask
    return group, rep[:ng].copy()


@numba.njit(cache=True, nogil=True)
def rule_votes(codes, start, cond_attr, cond_val, vstart, vclass, vweight, n_classes, first):
    """Vote sums of the rows of ``codes`` (n × attributes, value numbers, −1 matching nothing):
    rule r has the conditions ``cond_attr/cond_val[start[r]:start[r+1]]`` and votes
    ``vweight[u]`` for class ``vclass[u]``, u in ``vstart[r]:vstart[r+1]``; with ``first`` (a
    decision list) only the first rule a row matches votes. Returns (scores n × n_classes,
    number of rules fired per row)."""
    n = codes.shape[0]
    n_rules = start.shape[0] - 1
    scores = np.zeros((n, n_classes), dtype=np.float64)
    fired = np.zeros(n, dtype=np.int32)
    for i in range(n):
        row = codes[i]
        for r in range(n_rules):
            ok = True
            for t in range(start[r], start[r + 1]):
                if row[cond_attr[t]] != cond_val[t]:
                    ok = False
                    break
            if ok:
                fired[i] += 1
                for u in range(vstart[r], vstart[r + 1]):
                    scores[i, vclass[u]] += vweight[u]
                if first:
                    break
    return scores, fired


@numba.njit(cache=True, nogil=True)
def partial_votes(codes, rows, start, cond_attr, cond_val, vstart, vclass, vweight, n_classes):
    """LERS' partial matching for the rows ``rows`` of ``codes`` (those no rule matches
    completely): each rule with at least one satisfied condition votes its weights times the
    share of its conditions the row satisfies. Returns (scores len(rows) × n_classes, number of
    rules that matched partly)."""
    n_rules = start.shape[0] - 1
    scores = np.zeros((rows.shape[0], n_classes), dtype=np.float64)
    fired = np.zeros(rows.shape[0], dtype=np.int32)
    for k in range(rows.shape[0]):
        row = codes[rows[k]]
        for r in range(n_rules):
            length = start[r + 1] - start[r]
            hit = 0
            for t in range(start[r], start[r + 1]):
                if row[cond_attr[t]] == cond_val[t]:
                    hit += 1
            if hit > 0:
                fired[k] += 1
                share = hit / length
                for u in range(vstart[r], vstart[r + 1]):
                    scores[k, vclass[u]] += share * vweight[u]
    return scores, fired

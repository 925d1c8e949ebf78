"""Minimal hitting sets and absorption, compiled (numba, cached on disk): the one home of both.

Bitsets of at most 63 elements are int64 (rule induction's attribute positions): a 2^r-bit map
(:func:`bitmap_minimal_sets`, small r), MMCS (:func:`mmcs_minimal_sets`) and absorption
(:func:`absorb_masks`). Wider sets are rows of uint64 words (reducts over any number of
attributes): absorption (:func:`absorb_words`) and MMCS run in slices with an explicit stack
(:class:`HittingState`, :func:`mmcs_run`), so the caller can stop on a clock or a count. All of
them give the inclusion-minimal sets exactly; ``tests/roughsets/test_hitting.py`` checks each
against brute force.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from roughnav._numba import numba

# Bitsets of int64: element positions 0..62.
MAX_POSITIONS = 63

_ONE = np.uint64(1)
_M1 = np.uint64(0x5555555555555555)
_M2 = np.uint64(0x3333333333333333)
_M4 = np.uint64(0x0F0F0F0F0F0F0F0F)
_H01 = np.uint64(0x0101010101010101)


@numba.njit(cache=True, inline="always")
def popcount64(x):
    x = x - ((x >> _ONE) & _M1)
    x = (x & _M2) + ((x >> np.uint64(2)) & _M2)
    x = (x + (x >> np.uint64(4))) & _M4
    return np.int64((x * _H01) >> np.uint64(56))


@numba.njit(cache=True)
def popcount_rows(words):
    out = np.zeros(words.shape[0], dtype=np.int64)
    for i in range(words.shape[0]):
        for w in range(words.shape[1]):
            out[i] += popcount64(words[i, w])
    return out



_U1 = np.uint64(1)
# word masks of the bit positions whose bit i is 0, i = 0..5
_LOW = np.array(
    [
        0x5555555555555555,
        0x3333333333333333,
        0x0F0F0F0F0F0F0F0F,
        0x00FF00FF00FF00FF,
        0x0000FFFF0000FFFF,
        0x00000000FFFFFFFF,
    ],
    dtype=np.uint64,
)


@numba.njit(cache=True, nogil=True)
def _bitrev(x: np.uint64) -> np.uint64:
    for i in range(6):
        sh = np.uint64(1 << i)
        x = ((x >> sh) & _LOW[i]) | ((x & _LOW[i]) << sh)
    return x


@numba.njit(cache=True, nogil=True)
def bitmap_minimal_sets(viol: np.ndarray, nv: int, r: int, sub: np.ndarray, hits: np.ndarray):
    """All minimal B meeting every bitset ``viol[:nv]``, ascending, on a packed 2^r-bit map
    (``sub``, ``hits``: scratch words). None when a bitset is empty (nothing separates).

    closure[S] = some bitset fits in S (zeta transform over subsets); B meets every bitset iff
    none fits in its complement; B is minimal iff no B − {i} does.
    """
    nw = 1 if r <= 6 else 1 << (r - 6)
    sub[:nw] = 0
    for t in range(nv):
        m = viol[t]
        sub[m >> 6] |= _U1 << np.uint64(m & 63)
    if sub[0] & _U1:
        return None
    for i in range(min(r, 6)):
        sh = np.uint64(1 << i)
        for w in range(nw):
            x = sub[w]
            sub[w] = x | ((x & _LOW[i]) << sh)
    for i in range(6, r):
        step = 1 << (i - 6)
        for base in range(0, nw, 2 * step):
            for j in range(base, base + step):
                sub[j + step] |= sub[j]
    # hits[s] = not closure[full ^ s]: complementing the index reverses the map
    if r >= 6:
        for w in range(nw):
            hits[w] = ~_bitrev(sub[nw - 1 - w])
    else:
        size = 1 << r
        hits[0] = (~(_bitrev(sub[0]) >> np.uint64(64 - size))) & ((_U1 << np.uint64(size)) - _U1)
    # minimal: hits, and no hits one attribute below (sub is reused)
    for w in range(nw):
        sub[w] = hits[w]
    for i in range(min(r, 6)):
        sh = np.uint64(1 << i)
        for w in range(nw):
            sub[w] &= ~((hits[w] & _LOW[i]) << sh)
    for i in range(6, r):
        step = 1 << (i - 6)
        for base in range(0, nw, 2 * step):
            for j in range(base, base + step):
                sub[j + step] &= ~hits[j]
    n = 0
    for w in range(nw):
        n += popcount64(sub[w])
    out = np.empty(n, dtype=np.int64)
    k = 0
    for w in range(nw):
        x = sub[w]
        while x:
            low = x & (~x + _U1)
            out[k] = w * 64 + popcount64(low - _U1)
            k += 1
            x ^= low
    return out


@numba.njit(cache=True, nogil=True)
def absorb_masks(masks: np.ndarray) -> np.ndarray:
    """The inclusion-minimal bitsets of distinct ``masks`` (in order of size)."""
    n = masks.shape[0]
    start = np.zeros(MAX_POSITIONS + 2, dtype=np.int64)  # counting sort by size
    for i in range(n):
        start[popcount64(np.uint64(masks[i])) + 1] += 1
    for b in range(MAX_POSITIONS + 1):
        start[b + 1] += start[b]
    v = np.empty(n, dtype=np.int64)
    for i in range(n):
        p = popcount64(np.uint64(masks[i]))
        v[start[p]] = masks[i]
        start[p] += 1
    kept = np.empty(n, dtype=np.int64)
    nk = 0
    for t in range(n):
        x = v[t]
        absorbed = False
        for j in range(nk):
            if kept[j] & x == kept[j]:
                absorbed = True
                break
        if not absorbed:
            kept[nk] = x
            nk += 1
    return kept[:nk]


@numba.njit(cache=True, nogil=True)
def mmcs_minimal_sets(clauses: np.ndarray) -> np.ndarray:
    """Minimal hitting sets of ``clauses`` (bitsets, at most 63 elements), ascending.

    MMCS (Murakami & Uno 2014, "Efficient algorithms for dualizing large-scale hypergraphs"):
    depth-first, each step branching on the elements of the uncovered clause with the fewest
    candidates; a set is extended only while each of its elements still has a clause that it
    alone hits (so every set reached is minimal, and each is reached once). Iterative, with
    the per-depth state in arrays.
    """
    n_c = clauses.shape[0]
    W = (n_c + 63) // 64
    R = MAX_POSITIONS + 1
    occ = np.zeros((R, W), dtype=np.uint64)
    allel = np.int64(0)
    for j in range(n_c):
        c = clauses[j]
        allel |= c
        for e in range(R - 1):
            if c >> e & 1:
                occ[e, j >> 6] |= np.uint64(1) << np.uint64(j & 63)
    maxd = popcount64(np.uint64(allel)) + 1
    U = np.zeros((maxd + 1, W), dtype=np.uint64)
    CR = np.zeros((maxd + 1, maxd + 1, W), dtype=np.uint64)
    S = np.zeros(maxd + 1, dtype=np.int64)
    CAND = np.zeros(maxd + 1, dtype=np.int64)
    Crem = np.zeros(maxd + 1, dtype=np.int64)
    cloc = np.zeros(maxd + 1, dtype=np.int64)
    out = np.empty(64, dtype=np.int64)
    no = 0
    for j in range(n_c):
        U[0, j >> 6] |= np.uint64(1) << np.uint64(j & 63)
    CAND[0] = allel
    d = 0
    cur = np.int64(0)  # S as a bitset
    entering = True
    while True:
        if entering:
            empty = True
            for w in range(W):
                if U[d, w]:
                    empty = False
                    break
            if empty:
                if no == out.shape[0]:
                    grown = np.empty(2 * no, dtype=np.int64)
                    grown[:no] = out
                    out = grown
                out[no] = cur
                no += 1
                Crem[d] = 0
            else:
                best = 1 << 30
                bc = np.int64(0)
                cand = CAND[d]
                for w in range(W):
                    x = U[d, w]
                    while x:
                        low = x & (~x + np.uint64(1))
                        j = w * 64 + popcount64(low - np.uint64(1))
                        x ^= low
                        p = popcount64(np.uint64(clauses[j] & cand))
                        if p < best:
                            best = p
                            bc = clauses[j] & cand
                Crem[d] = bc
                cloc[d] = cand & ~bc
            entering = False
        if Crem[d] == 0:
            if d == 0:
                break
            d -= 1
            e = S[d]
            cur ^= np.int64(1) << e
            cloc[d] |= np.int64(1) << e
            continue
        low = Crem[d] & -Crem[d]
        e = popcount64(np.uint64(low - 1))
        Crem[d] ^= low
        # state for d + 1
        ok = True
        for w in range(W):
            U[d + 1, w] = U[d, w] & ~occ[e, w]
        for i in range(d):
            nz = False
            for w in range(W):
                v = CR[d, i, w] & ~occ[e, w]
                CR[d + 1, i, w] = v
                if v:
                    nz = True
            if not nz:
                ok = False
                break
        if not ok:
            cloc[d] |= low
            continue
        for w in range(W):
            CR[d + 1, d, w] = U[d, w] & occ[e, w]
        S[d] = e
        cur |= low
        CAND[d + 1] = cloc[d]
        d += 1
        entering = True
    return np.sort(out[:no])


@numba.njit(cache=True)
def absorb_words(words):
    """The inclusion-minimal rows of a set of distinct bitsets (absorption law), smallest first."""
    pc = popcount_rows(words)
    order = np.argsort(pc, kind="mergesort")
    kept = np.empty(words.shape[0], dtype=np.int64)
    nk = 0
    nw = words.shape[1]
    for t in range(order.shape[0]):
        i = order[t]
        absorbed = False
        for s in range(nk):
            k = kept[s]
            sub = True
            for w in range(nw):
                if words[k, w] & ~words[i, w]:
                    sub = False
                    break
            if sub:
                absorbed = True
                break
        if not absorbed:
            kept[nk] = i
            nk += 1
    return words[kept[:nk]].copy()


# ---------------------------------------------------------------- minimal hitting sets (MMCS)
class HittingState(NamedTuple):
    """The explicit search stack of :func:`mmcs_run`, so a search can run in slices (the caller
    checks its clock between slices) and resume where it stopped.

    Level l holds the set S = chosen[:l]; per level: the candidate vertices ``cand``, the edges
    S leaves uncovered ``uncov``, the critical edges ``crit[l, j]`` of chosen[j] (edges S meets
    only in chosen[j]), the branching vertices ``cbits`` still to try, from bit ``cpos`` on.
    """

    edges_of: np.ndarray  # (m, we) uint64: per vertex (attribute), the edges that contain it
    edge_verts: np.ndarray  # (E, wv) uint64: the edges as vertex sets
    cand: np.ndarray  # (D, wv)
    uncov: np.ndarray  # (D, we)
    crit: np.ndarray  # (D, D, we)
    cbits: np.ndarray  # (D, wv)
    cpos: np.ndarray  # (D,) int64
    chosen: np.ndarray  # (D,) int64
    depth: np.ndarray  # (1,) int64: the current level; -1 once the search is complete
    out: np.ndarray  # (cap, wv) uint64: minimal hitting sets found, not yet collected
    nout: np.ndarray  # (1,) int64
    nodes: np.ndarray  # (1,) int64: search nodes visited so far


MMCS_DONE, MMCS_BUDGET, MMCS_FULL, MMCS_DEEPER = 0, 1, 2, 3


@numba.njit(cache=True)
def mmcs_open_level(st, lv):
    """Branch on the uncovered edge with fewest candidate vertices (MMCS's choice)."""
    best = -1
    best_n = 1 << 62
    we = st.uncov.shape[1]
    wv = st.cand.shape[1]
    for w in range(we):
        bits = st.uncov[lv, w]
        while bits:
            low = bits & (~bits + _ONE)
            f = w * 64 + popcount64(low - _ONE)
            bits ^= low
            c = 0
            for q in range(wv):
                c += popcount64(st.edge_verts[f, q] & st.cand[lv, q])
            if c < best_n:
                best_n = c
                best = f
                if c == 0:
                    break
        if best_n == 0:
            break
    for q in range(wv):
        b = st.edge_verts[best, q] & st.cand[lv, q]
        st.cbits[lv, q] = b
        st.cand[lv, q] &= ~b
    st.cpos[lv] = 0


@numba.njit(cache=True)
def mmcs_run(st, budget):
    """Run the MMCS search of Murakami & Uno (2014) for up to ``budget`` nodes.

    Enumerates every minimal hitting set (minimal transversal) of the edges exactly once,
    depth first: at each level branch on one uncovered edge F, trying its candidate vertices v
    in turn; S ∪ {v} is kept only if every member still has a critical edge (minimality); after
    v's branch, v becomes a candidate again for the later branches of the level. Found sets go to
    ``st.out``. Returns MMCS_DONE, MMCS_BUDGET (slice used up), MMCS_FULL (collect ``out``) or
    MMCS_DEEPER (grow the per-level arrays: the next level does not fit).
    """
    we = st.uncov.shape[1]
    wv = st.cand.shape[1]
    dcap = st.cand.shape[0]
    spent = 0
    while st.depth[0] >= 0:
        lv = st.depth[0]
        if st.nout[0] == st.out.shape[0]:
            return MMCS_FULL
        if spent >= budget:
            return MMCS_BUDGET
        # the next branching vertex of this level
        v = -1
        p = st.cpos[lv]
        w = p >> 6
        while w < wv:
            bits = st.cbits[lv, w]
            if w == (p >> 6):
                bits &= ~((_ONE << np.uint64(p & 63)) - _ONE)
            if bits:
                low = bits & (~bits + _ONE)
                v = w * 64 + popcount64(low - _ONE)
                break
            w += 1
        if v < 0:
            st.depth[0] = lv - 1
            continue
        if lv + 1 >= dcap:
            return MMCS_DEEPER
        st.cpos[lv] = v + 1
        spent += 1
        st.nodes[0] += 1
        ok = True
        for j in range(lv):
            nonempty = False
            for q in range(we):
                c = st.crit[lv, j, q] & ~st.edges_of[v, q]
                st.crit[lv + 1, j, q] = c
                if c:
                    nonempty = True
            if not nonempty:
                ok = False
                break
        if ok:
            covered = True
            for q in range(we):
                st.crit[lv + 1, lv, q] = st.uncov[lv, q] & st.edges_of[v, q]
                u = st.uncov[lv, q] & ~st.edges_of[v, q]
                st.uncov[lv + 1, q] = u
                if u:
                    covered = False
            st.chosen[lv] = v
            if covered:
                k = st.nout[0]
                st.out[k, :] = 0
                for j in range(lv + 1):
                    c = st.chosen[j]
                    st.out[k, c >> 6] |= _ONE << np.uint64(c & 63)
                st.nout[0] = k + 1
            else:
                for q in range(wv):
                    st.cand[lv + 1, q] = st.cand[lv, q]
                mmcs_open_level(st, lv + 1)
                st.depth[0] = lv + 1
        st.cand[lv, v >> 6] |= _ONE << np.uint64(v & 63)
    return MMCS_DONE

"""Why rule induction stops on the random 100,000 × 20 table of bench_roughsets.py (issue 10).

Measures, on that table and the greedy reduct the rules are searched on:

* the table: distinct rows, classes, the reduct;
* on an evenly spaced sample of objects, their minimal rules (local reducts, the same kernel as
  induce_rules): how many, how long, and how many objects of the same class each one covers (its
  gain in the greedy cover). Each rule covering g objects is found g times, so Σ 1/g over the
  sample, scaled, estimates the distinct minimal rules; those covering ≥ 2 objects are the ones
  the greedy cover must rank by gain, so any exact cover has to hold them all;
* the pairwise comparisons every exact method makes (whether φ is a rule of an object depends on
  every row of the other classes, and its gain on every row of its own): their rate in the
  fastest compiled form found (rows packed 2 bits per attribute, one XOR per pair), then with
  what a search needs of them per object (the violators' agreement sets as a 2^r map, the
  same-class ones counted), and today's kernel's time per object, scaled to all objects.

Against the goal (≤ 10 s on 2 cores): the per-object maps alone are ~13 s CPU at a load of 4,
before the minimal sets, the gains and a greedy cover that must rank some 3·10^7 shared rules.

    python benchmarks/rule_cliff.py [--sample N]
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

import numba
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_roughsets import random_table
from roughnav.roughsets import greedy_reduct
from roughnav.roughsets._compiled import rules as K
from roughnav.roughsets.basic.concepts import row_patterns as _patterns


@numba.njit(cache=True)
def superset_counts(rows: np.ndarray, same: np.ndarray, x: np.ndarray) -> np.ndarray:
    """For every attribute set S: how many of the rows ``same`` agree with ``x`` on all of S."""
    r = rows.shape[1]
    cnt = np.zeros(1 << r, dtype=np.int32)
    for q in same:
        m = 0
        for a in range(r):
            m |= (rows[q, a] == x[a]) << a
        cnt[m] += 1
    for i in range(r):
        b = 1 << i
        for s in range(1 << r):
            if not s & b:
                cnt[s] += cnt[s | b]
    return cnt


@numba.njit(cache=True, inline="always")
def _agreement(y: np.uint32) -> np.uint32:
    """The attributes on which two rows packed 2 bits per attribute agree, from their XOR y."""
    y = (y | (y >> np.uint32(1))) & np.uint32(0x55555555)
    y = (y | (y >> np.uint32(1))) & np.uint32(0x33333333)
    y = (y | (y >> np.uint32(2))) & np.uint32(0x0F0F0F0F)
    y = (y | (y >> np.uint32(4))) & np.uint32(0x00FF00FF)
    y = (y | (y >> np.uint32(8))) & np.uint32(0x0000FFFF)
    return ~y & np.uint32(0xFFFF)


@numba.njit(cache=True)
def packed_agreements(packed: np.ndarray, facts: np.ndarray) -> int:
    """The agreement bitsets of each fact with every row."""
    n = packed.shape[0]
    out = np.zeros(n, dtype=np.uint32)
    s = 0
    for f in facts:
        x = packed[f]
        for q in range(n):
            out[q] = _agreement(packed[q] ^ x)
        s += int(out[f])
    return s


@numba.njit(cache=True)
def packed_maps(violators: np.ndarray, same: np.ndarray, facts: np.ndarray, r: int) -> int:
    """What a search needs of those bitsets per fact: the map of the violators' agreement sets
    (for the minimal sets) and the counts of the same-class ones (for the gains); ``violators``
    and ``same``: those rows packed, ``facts``: the packed rows of the facts. The bitsets are
    computed in one vectorised pass, then scattered."""
    seen = np.zeros(1 << r, dtype=np.uint8)
    cnt = np.zeros(1 << r, dtype=np.int32)
    mv = np.empty(violators.shape[0], dtype=np.uint32)
    ms = np.empty(same.shape[0], dtype=np.uint32)
    full = np.uint32((1 << r) - 1)
    s = 0
    for x in facts:
        for q in range(violators.shape[0]):
            mv[q] = _agreement(violators[q] ^ x) & full
        for q in range(same.shape[0]):
            ms[q] = _agreement(same[q] ^ x) & full
        for m in mv:
            seen[m] = 1
        for m in ms:
            cnt[m] += 1
        s += int(cnt[0]) + int(seen[1])
    return s


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--sample", type=int, default=200, help="objects sampled (evenly spaced)")
    args = ap.parse_args()
    t = random_table(100_000, 20)
    red = greedy_reduct(t)
    cols = t.index_of(red)
    codes = np.asarray(t.codes)
    d = np.asarray(t.dcodes)
    x = np.ascontiguousarray(codes[:, cols], dtype=np.int8)
    n, r = x.shape
    print(f"random 100,000 x 20 (load average {os.getloadavg()[0]:.1f}, {os.cpu_count()} cores)")
    print(f"  greedy reduct: {len(red)} attributes ({', '.join(red)}); the rules are searched on it")
    print(f"  distinct rows: {_patterns(codes)[0].shape[0]:,} on all 20 attributes, "
          f"{_patterns(codes[:, cols])[0].shape[0]:,} on the reduct; classes "
          f"{np.bincount(d).tolist()} (consistent: one fact per object)")

    sample = np.linspace(0, n - 1, args.sample).astype(np.int64)
    gains, lengths, search_s = [], [], 0.0
    for c in np.unique(d[sample]).tolist():
        mine = sample[d[sample] == c]
        block = K.FactBlock(np.ascontiguousarray(x[d != c].T), np.ascontiguousarray(x[mine]))
        K.local_rules(K.FactBlock(block.violators, block.rows[:1]), False)  # compiled
        t0 = time.perf_counter()
        count, sets, _ = K.local_rules(block, False)
        search_s += time.perf_counter() - t0
        starts = np.concatenate(([0], np.cumsum(count)))
        same = np.flatnonzero(d == c)
        for i, f in enumerate(mine):
            s = sets[starts[i] : starts[i + 1]]
            gains.append(superset_counts(x, same, x[f])[s])  # the object itself included
            lengths.append(K.popcounts(s))
    g, ln = np.concatenate(gains), np.concatenate(lengths)
    k = sample.size
    per = g.size / k
    print(f"  minimal rules per object ({k} sampled): mean {per:,.0f}; lengths "
          + ", ".join(f"{j}: {c / g.size:.1%}" for j, c in enumerate(np.bincount(ln)) if c))
    print("  objects each rule covers (gain): "
          + ", ".join(f"{j}: {c / g.size:.1%}" for j, c in enumerate(np.bincount(g)) if c and j < 6))
    distinct = (1.0 / g).sum() / k * n
    shared = (1.0 / g[g >= 2]).sum() / k * n
    print(f"  estimated: {per * n:,.0f} rule instances, {distinct:,.0f} distinct minimal rules, "
          f"{shared:,.0f} of them covering >= 2 objects")
    print(f"  the cover's candidates at 16 bytes each (set + two objects): "
          f"{shared * 16 / 2**30:.1f} GB at least; today's list of every candidate "
          f"(~40 bytes each): {per * n * 40 / 2**30:.0f} GB")

    packed = np.zeros(n, dtype=np.uint32)
    for a in range(r):
        packed |= x[:, a].astype(np.uint32) << np.uint32(2 * a)
    probe = np.linspace(0, n - 1, 400).astype(np.int64)
    packed_agreements(packed, probe[:2])
    t0 = time.perf_counter()
    packed_agreements(packed, probe)
    pair_ns = (time.perf_counter() - t0) / (probe.size * n) * 1e9
    print(f"  pairwise comparisons: {n * n:.1e}; packed XOR {pair_ns:.2f} ns per pair -> "
          f"{pair_ns * n * n / 1e9:.1f} s CPU for the agreement bitsets alone")
    c0 = int(d[probe[0]])
    viol, same = np.flatnonzero(d != c0), np.flatnonzero(d == c0)
    mine = probe[d[probe] == c0]
    pv, ps, pf = packed[viol], packed[same], packed[mine]
    packed_maps(pv, ps, pf[:2], r)
    t0 = time.perf_counter()
    packed_maps(pv, ps, pf, r)
    maps_s = (time.perf_counter() - t0) / mine.size
    print(f"  ... with the violators' map and the same-class counts: {maps_s * 1e6:.0f} us per "
          f"object -> {maps_s * n:.1f} s CPU")
    print(f"  today's kernel (discernibility + minimal sets): {search_s / k * 1e3:.2f} ms per "
          f"object -> {search_s / k * n:.0f} s CPU for all {n:,} objects")


if __name__ == "__main__":
    main()

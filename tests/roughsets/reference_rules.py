"""Today's rule induction (before the compiled rewrite), kept verbatim as the test oracle.

Self-contained: the helpers it used from ``concepts`` and ``discernibility`` are copied too, so
that later changes there cannot move the reference. Used only by the tests, which check that
``roughnav.roughsets.induce_rules`` gives exactly these rules, in this order, with these supports.
"""

from __future__ import annotations

import heapq
from collections.abc import Iterable, Sequence
from typing import Any

import numpy as np

from roughnav.errors import InputError
from roughnav.roughsets.basic.concepts import positive_region_mask
from roughnav.roughsets.basic.table import DecisionTable
from roughnav.roughsets.labels import Label
from roughnav.roughsets.labels import label_key as _label_key
from roughnav.roughsets.rules.check import RuleCheck
from roughnav.roughsets.rules.model import RuleSet
from roughnav.roughsets.rules.rule import Rule

BITMAP_MAX_ATTRIBUTES = 22


def class_ids(codes: np.ndarray, cols: Sequence[int]) -> tuple[np.ndarray, int]:
    n = codes.shape[0]
    if len(cols) == 0:
        return np.zeros(n, dtype=np.int64), 1 if n else 0
    sub = codes[:, list(cols)]
    radix = sub.max(axis=0).astype(np.int64) + 1
    if np.sum(np.log2(radix)) < 62:
        key = np.zeros(n, dtype=np.int64)
        for j in range(sub.shape[1]):
            key = key * radix[j] + sub[:, j]
        _, first, inv = np.unique(key, return_index=True, return_inverse=True)
    else:
        _, first, inv = np.unique(sub, axis=0, return_index=True, return_inverse=True)
    order = np.argsort(np.argsort(first, kind="stable"), kind="stable")
    return order[inv.reshape(-1)].astype(np.int64), int(first.size)


def generalized_decision_ids(codes, dcodes, n_decisions, cols):
    ids, k = class_ids(codes, cols)
    present = np.zeros((k, n_decisions), dtype=bool)
    present[ids, dcodes] = True
    sets_of_class = [frozenset(np.flatnonzero(present[c]).tolist()) for c in range(k)]
    numbering: dict[frozenset[int], int] = {}
    class_gd = np.array(
        [numbering.setdefault(s, len(numbering)) for s in sets_of_class], dtype=np.int64
    )
    sets = [None] * len(numbering)
    for s, i in numbering.items():
        sets[i] = s
    return class_gd[ids], sets


def _subset_closure(bitmap, m):
    sub = bitmap.copy()
    for i in range(m):
        view = sub.reshape(-1, 2, 1 << i)
        view[:, 1, :] |= view[:, 0, :]
    return sub


def absorb_masks(masks):
    ms = sorted({int(x) for x in masks}, key=lambda v: (v.bit_count(), v))
    kept: list[int] = []
    for v in ms:
        if not any(k & v == k for k in kept):
            kept.append(v)
    return kept


def minimal_hitting_sets_bitmap(bitmap, m):
    closure = _subset_closure(bitmap, m)
    full = (1 << m) - 1
    idx = np.arange(1 << m, dtype=np.int64)
    hits = ~closure[full ^ idx]
    minimal = hits.copy()
    for i in range(m):
        mv = minimal.reshape(-1, 2, 1 << i)
        hv = hits.reshape(-1, 2, 1 << i)
        mv[:, 1, :] &= ~hv[:, 0, :]
    return np.flatnonzero(minimal)


def minimal_hitting_sets_berge(clauses, *, max_sets, deadline):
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
            raise RuntimeError("too many partial reducts")
    return trans


def _local_reducts(x, violators, cols):
    m = len(cols)
    if violators.shape[0] == 0:
        return [0]
    diff = violators[:, cols] != x[cols]
    weights = (1 << np.arange(m, dtype=np.int64)).astype(np.int64)
    masks = np.unique(diff.astype(np.int64) @ weights)
    if masks[0] == 0:
        return None
    if m <= BITMAP_MAX_ATTRIBUTES:
        bitmap = np.zeros(1 << m, dtype=bool)
        bitmap[masks] = True
        return [int(v) for v in minimal_hitting_sets_bitmap(bitmap, m)]
    return minimal_hitting_sets_berge(absorb_masks(masks), max_sets=100_000, deadline=None)


def reference_induce_rules(table: DecisionTable, kind="possible", attributes=None, *,
                           cover="minimal", domain="table") -> RuleSet:
    all_cols = list(range(len(table.conditions)))
    rule_cols = all_cols if attributes is None else table.index_of(attributes)
    codes = np.asarray(table.codes, dtype=np.int64)
    gid, gsets = generalized_decision_ids(codes, table.dcodes, len(table.dlabels), all_cols)
    uniq, first = np.unique(codes, axis=0, return_index=True)
    pat_g = gid[first]
    n_pat = uniq.shape[0]
    has = np.zeros((len(gsets), len(table.dlabels)), dtype=bool)
    for g, members in enumerate(gsets):
        has[g, list(members)] = True
    singleton = has.sum(axis=1) == 1
    if kind == "possible":
        fact_p, fact_a = np.nonzero(has[pat_g])
    elif kind == "certain":
        fact_p = np.flatnonzero(singleton[pat_g])
        fact_a = np.argmax(has[pat_g[fact_p]], axis=1)
    else:
        fact_p = np.arange(n_pat)
        fact_a = np.full(n_pat, -1)

    def violators(p, a):
        if kind == "possible":
            bad = ~has[pat_g, a]
        elif kind == "certain":
            bad = ~(singleton[pat_g] & has[pat_g, a])
        else:
            bad = pat_g != pat_g[p]
        return uniq[bad]

    candidates: dict = {}
    for p, a in zip(fact_p.tolist(), fact_a.tolist(), strict=True):
        viol = violators(p, a)
        cols = rule_cols
        found = _local_reducts(uniq[p], viol, cols)
        if found is None:
            cols = all_cols
            found = _local_reducts(uniq[p], viol, cols)
        assert found is not None
        for mask in found:
            phi = tuple((c, int(uniq[p, c])) for k, c in enumerate(cols) if mask >> k & 1)
            candidates.setdefault(phi, set()).add(a)

    def matches(phi, rows):
        m = np.ones(rows.shape[0], dtype=bool)
        for c, v in phi:
            m &= rows[:, c] == v
        return m

    def bitset(mask):
        return int.from_bytes(np.packbits(mask, bitorder="little").tobytes(), "little")

    value_bits = {
        (c, v): bitset(uniq[:, c] == v) for c in all_cols for v in np.unique(uniq[:, c]).tolist()
    }
    everything = (1 << n_pat) - 1
    if kind == "generalized":
        universe = {-1: everything}
    else:
        universe = {
            a: bitset(np.isin(np.arange(n_pat), fact_p[fact_a == a]))
            for a in np.unique(fact_a).tolist()
        }
    options = [(phi, a) for phi, acts in candidates.items() for a in sorted(acts)]
    covers = []
    for phi, a in options:
        b = everything
        for cv in phi:
            b &= value_bits[cv]
        covers.append(b & universe[a])
    chosen = list(range(len(options))) if cover == "all" else _greedy_cover(options, covers, universe)
    merged: dict = {}
    for k in chosen:
        phi, a = options[k]
        merged.setdefault(phi, set()).add(a)
    used_cols = sorted(set(rule_cols) | {c for phi in merged for c, _ in phi})
    names = table.conditions
    rules = []
    for phi, acts in merged.items():
        if kind == "generalized":
            p = int(np.flatnonzero(matches(phi, uniq))[0])
            decisions = frozenset(table.dlabels[x] for x in gsets[pat_g[p]])
        else:
            decisions = frozenset(table.dlabels[x] for x in acts)
        conditions = tuple((names[c], table.labels[c][v]) for c, v in sorted(phi))
        rules.append(Rule(conditions, decisions, int(matches(phi, codes).sum())))
    order = {a: i for i, a in enumerate(names)}
    rules.sort(
        key=lambda r: (
            sorted(_label_key(x) for x in r.decisions),
            len(r.conditions),
            [(order[a], _label_key(v)) for a, v in r.conditions],
        )
    )
    attrs = tuple(names[c] for c in used_cols)
    dom = None
    if domain == "table":
        proj = np.unique(codes[:, used_cols], axis=0)
        dom = frozenset(
            tuple(table.labels[c][int(v)] for c, v in zip(used_cols, row, strict=True)) for row in proj
        )
    return RuleSet(rules, attrs, table.decision, kind, dom, attrs if dom is not None else ())


def _greedy_cover(options, covers, universe):
    left = dict(universe)
    heap = [(-c.bit_count(), len(options[k][0]), k) for k, c in enumerate(covers)]
    heapq.heapify(heap)
    chosen: list[int] = []
    while any(left.values()) and heap:
        _, ln, k = heapq.heappop(heap)
        a = options[k][1]
        gain = (covers[k] & left[a]).bit_count()
        if gain == 0:
            continue
        if heap and gain < -heap[0][0]:
            heapq.heappush(heap, (-gain, ln, k))
            continue
        chosen.append(k)
        left[a] &= ~covers[k]
    for k in reversed(list(chosen)):
        a = options[k][1]
        others = 0
        for j in chosen:
            if j != k and options[j][1] == a:
                others |= covers[j]
        if covers[k] & ~others == 0:
            chosen.remove(k)
    return chosen


def reference_check_rules(rules: RuleSet, table: DecisionTable) -> RuleCheck:
    """Does every rule hold on the table (sound), and is every fact stated by some rule?

    Facts: ``possible``: (x, a) for a ∈ ∂_C(x); ``certain``: (x, d(x)) for x ∈ POS_C(D);
    ``generalized``: x with its ∂_C(x).
    """
    all_cols = list(range(len(table.conditions)))
    n, nd = table.n_objects, len(table.dlabels)
    gid, gsets = generalized_decision_ids(table.codes, table.dcodes, nd, all_cols)
    gd = np.zeros((n, nd), dtype=bool)
    for g, members in enumerate(gsets):
        gd[np.ix_(gid == g, list(members))] = True
    pos = positive_region_mask(table, all_cols)
    col = {a: j for j, a in enumerate(table.conditions)}

    def where(conditions: Iterable[tuple[str, Any]]) -> np.ndarray:
        m = np.ones(n, dtype=bool)
        for a, v in conditions:
            if a not in col:
                raise InputError(f"rules use attribute {a!r}, which the table does not have")
            code = table.code_of(col[a], v)
            m &= False if code is None else table.codes[:, col[a]] == code
        return m

    inside = np.ones(n, dtype=bool)
    if rules.domain is not None:
        keys = [tuple(table.value(i, col[a]) for a in rules.domain_attributes) for i in range(n)]
        inside = np.fromiter((k in rules.domain for k in keys), dtype=bool, count=n)
    stated = np.zeros((n, nd), dtype=bool)
    exact = np.zeros(n, dtype=bool)  # generalized: some rule states exactly ∂_C(x)
    violations = []
    for k, r in enumerate(rules.rules):
        hit = where(r.conditions) & inside
        dec = np.zeros(nd, dtype=bool)
        unknown = False
        for v in r.decisions:
            if v in table.dlabels:
                dec[table.dlabels.index(v)] = True
            else:
                unknown = True
        if unknown:  # a decision the table never shows: asserted nowhere truthfully
            ok = np.zeros(n, dtype=bool)
        elif rules.kind == "possible":
            ok = ~np.any(dec & ~gd, axis=1)
        elif rules.kind == "certain":
            ok = dec[table.dcodes] & (dec.sum() == 1)
        else:
            ok = np.all(gd == dec, axis=1)
        violations.extend((k, int(i)) for i in np.flatnonzero(hit & ~ok))
        stated[hit] |= dec
        if rules.kind == "generalized":
            exact |= hit & ok
    uncovered: list[tuple[int, Label]] = []
    if rules.kind == "possible":
        for i, a in zip(*np.nonzero(gd & ~stated), strict=True):
            uncovered.append((int(i), table.dlabels[a]))
    elif rules.kind == "certain":
        for i in np.flatnonzero(pos & ~stated[np.arange(n), table.dcodes]):
            uncovered.append((int(i), table.dlabels[table.dcodes[i]]))
    else:
        for i in np.flatnonzero(~exact):
            uncovered.append((int(i), tuple(table.dlabels[a] for a in np.flatnonzero(gd[i]))))
    return RuleCheck(not violations, not uncovered, tuple(violations), tuple(uncovered))



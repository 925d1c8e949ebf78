"""Minimal decision rules (local reducts of each distinct row) and their covering subset."""

from __future__ import annotations

import os
from collections.abc import Callable, Collection, Sequence
from concurrent.futures import ThreadPoolExecutor

import numpy as np

from roughnav.errors import ConfigError, SearchLimitError
from roughnav.roughsets._compiled import rules as rule_kernels
from roughnav.roughsets._compiled.hitting import MAX_POSITIONS
from roughnav.roughsets.basic.concepts import pattern_gd, row_patterns
from roughnav.roughsets.basic.table import DecisionTable
from roughnav.roughsets.labels import Label, label_key
from roughnav.roughsets.reducts.discernibility import (
    BITMAP_MAX_ATTRIBUTES,
    absorb_masks,
    minimal_hitting_sets_berge,
)
from roughnav.roughsets.rules.model import RuleSet
from roughnav.roughsets.rules.rule import KINDS, Rule

# ---------------------------------------------------------------------- induction
#: Rules are searched per distinct condition row against all the others (quadratic work): above
#: this many distinct rows induce_rules stops at once with a SearchLimitError.
MAX_PATTERNS = 100_000
#: Candidate rules (minimal local reducts) kept for the cover step before it stops cleanly.
MAX_CANDIDATES = 5_000_000
#: From this many facts the candidate count is first estimated on a sample of ESTIMATE_SAMPLE
#: (see _foresee_candidates); below, the search is quick and the limit is checked as it goes.
ESTIMATE_MIN_FACTS = 1_024
ESTIMATE_SAMPLE = 64


def _search(
    uniq: np.ndarray,
    cols: Sequence[int],
    violates: Callable[[int], np.ndarray],
    facts: np.ndarray,
    fact_p: np.ndarray,
    fact_c: np.ndarray,
    budget: list[int],
    progress: Callable[[int], None] | None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Local reducts of ``facts`` on ``cols``: (fact of each set, the sets, the facts that
    ``cols`` cannot separate from a violator). Sets are bitsets over positions in ``cols``, in
    fact order and, per fact, ascending (the order of the hitting-set bitmap); beyond
    BITMAP_MAX_ATTRIBUTES positions they come, as always, from Berge's algorithm on the absorbed
    bitsets, in its order. ``violates(c)`` is the mask of patterns violating a class-c fact."""
    r = len(cols)
    if r > MAX_POSITIONS:
        raise SearchLimitError(
            f"rule induction handles at most {MAX_POSITIONS} attributes at once, the rules "
            f"need {r}; induce them on a reduct"
        )
    python_berge = r > BITMAP_MAX_ATTRIBUTES
    small = np.int8 if uniq.max(initial=0) <= 127 else np.int32
    n = facts.shape[0]
    # Facts of one class share their violators: one block per class, cut into chunks of about
    # 2·10^7 cell comparisons; progress and the budget are checked between chunks.
    tasks: list[tuple[rule_kernels.FactBlock, np.ndarray]] = []
    for c in np.unique(fact_c[facts]).tolist():
        mine = facts[fact_c[facts] == c]
        viol = np.flatnonzero(violates(c))
        at = np.asarray(cols, dtype=np.intp)
        vt = np.ascontiguousarray(uniq[np.ix_(viol, at)].T, dtype=small)
        rows = np.ascontiguousarray(uniq[np.ix_(fact_p[mine], at)], dtype=small)
        step = int(min(8192, max(16, 20_000_000 // max(1, viol.size * r))))
        for lo in range(0, mine.size, step):
            tasks.append((rule_kernels.FactBlock(vt, rows[lo : lo + step]), mine[lo : lo + step]))

    def run(task: tuple[rule_kernels.FactBlock, np.ndarray]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        return rule_kernels.local_rules(task[0], python_berge)

    owners, sets, lost = [], [], []
    done = 0
    workers = max(1, min(os.cpu_count() or 1, len(tasks)))
    with ThreadPoolExecutor(max_workers=workers) as pool:
        for (_, who), (cnt, found, sep) in zip(tasks, pool.map(run, tasks), strict=True):
            if python_berge:  # today's order of Berge's sets, fact by fact
                starts = np.concatenate(([0], np.cumsum(cnt)))
                per: list[list[int]] = []
                for i in range(who.size):
                    masks = found[starts[i] : starts[i + 1]]
                    if not sep[i]:
                        per.append([])
                    elif masks.size == 0:
                        per.append([0])
                    else:
                        per.append(
                            minimal_hitting_sets_berge(
                                absorb_masks(masks), max_sets=100_000, deadline=None
                            )
                        )
                cnt = np.asarray([len(x) for x in per], dtype=np.int64)
                found = np.asarray([v for x in per for v in x], dtype=np.int64)
            owners.append(np.repeat(who, cnt))
            sets.append(found)
            lost.append(who[sep == 0])
            done += who.size
            budget[0] -= int(found.shape[0])
            if budget[0] < 0:
                raise SearchLimitError(
                    f"rule induction stopped: more than {budget[1]:,} candidate rules after "
                    f"{done:,} of {n:,} facts (objects with very many minimal rules, as in long "
                    "random-like rows); induce on fewer attributes, or skip rules (--rules none)"
                )
            if progress is not None:
                progress(who.size)
    if not tasks:
        empty = np.zeros(0, dtype=np.int64)
        return empty, empty, empty
    return np.concatenate(owners), np.concatenate(sets), np.concatenate(lost)


def _foresee_candidates(
    uniq: np.ndarray,
    cols: Sequence[int],
    violates: Callable[[int], np.ndarray],
    fact_p: np.ndarray,
    fact_c: np.ndarray,
    max_candidates: int,
) -> None:
    """Stop at once, with the count, when the candidate rules would clearly exceed the limit.

    On random-like rows every fact has thousands of minimal rules (random 100,000 × 20: about
    1,700 each, 1.3·10^8 distinct), and the search would only find that out after seconds at the
    limit. The minimal rules of an evenly spaced sample of ESTIMATE_SAMPLE facts (the same on
    every run) are counted; the search stops when their lower quartile, times the number of
    facts, is over twice the limit — so most facts would each bring more than their share.
    Facts the searched attributes cannot separate count as none (an underestimate)."""
    n = fact_p.shape[0]
    if n < ESTIMATE_MIN_FACTS or len(cols) > BITMAP_MAX_ATTRIBUTES:
        return
    sample = np.unique(np.linspace(0, n - 1, ESTIMATE_SAMPLE).astype(np.int64))
    unlimited = np.iinfo(np.int64).max
    owners, _, _ = _search(uniq, cols, violates, sample, fact_p, fact_c, [unlimited] * 2, None)
    counts = np.bincount(np.searchsorted(sample, owners), minlength=sample.size)
    if np.quantile(counts, 0.25) * n <= 2 * max_candidates:
        return
    total = float(f"{counts.mean() * n:.3g}")
    raise SearchLimitError(
        f"rule induction stopped before the search: about {int(np.median(counts)):,} minimal "
        f"rules per object (a sample of {sample.size} of {n:,} facts), some {total:,.0f} "
        f"candidates in all, over max_candidates={max_candidates:,}: rows this random-like have "
        "no small rule set; induce rules on fewer attributes (--conditions) or on a sample of "
        "the rows, or skip them (--rules none)"
    )


def induce_rules(
    table: DecisionTable,
    kind: str = "possible",
    attributes: Sequence[str] | None = None,
    *,
    cover: str = "minimal",
    domain: str | None = "table",
    max_patterns: int = MAX_PATTERNS,
    max_candidates: int = MAX_CANDIDATES,
    progress: Callable[[int, int], None] | None = None,
    decisions: Collection[Label] | None = None,
) -> RuleSet:
    """Minimal rules of ``kind`` from ``table``, searched on ``attributes`` (a reduct; default:
    all condition attributes). ``cover``: "minimal" (greedy set cover) or "all" (every minimal
    rule). ``domain``: "table" (rules apply only to value combinations the table shows on the
    rule attributes) or None (open world). ``decisions``: only the rules of these decision
    values (certain and possible rules; as R's per-class induction): a minimal cover of their
    facts alone (ties between equally good rules may fall otherwise than in the cover of all
    facts), found in a fraction of the time when the other classes hold most facts.
    """
    if kind not in KINDS:
        raise ConfigError(f"unknown rule kind {kind!r} (choose from: {', '.join(KINDS)})")
    if cover not in ("minimal", "all"):
        raise ConfigError(f"unknown cover {cover!r} (choose from: minimal, all)")
    if domain not in ("table", None):
        raise ConfigError(f"unknown domain {domain!r} (choose from: table, none)")
    m = len(table.conditions)
    nd = len(table.dlabels)
    all_cols = list(range(m))
    rule_cols = all_cols if attributes is None else table.index_of(attributes)
    codes = np.asarray(table.codes, dtype=np.int64)

    # Patterns: distinct condition rows (over all C) in lexicographic order, each with its ∂_C
    # (an id into gsets) and its object count. Facts are what the rules must state: (pattern,
    # decision code), ordered by pattern then decision.
    uniq, _, pat_count, inv = row_patterns(codes)
    n_pat = uniq.shape[0]
    if n_pat > max_patterns:
        raise SearchLimitError(
            f"rule induction compares every distinct row with all others: the table has "
            f"{n_pat:,} distinct rows, more than max_patterns={max_patterns:,}; induce rules on "
            "a sample or on fewer attributes, or skip them (--rules none)"
        )
    pat_g, gsets = pattern_gd(inv, np.asarray(table.dcodes), n_pat, nd)
    has = np.zeros((len(gsets), nd), dtype=bool)  # has[g, a]: a ∈ gsets[g]
    for g, in_g in enumerate(gsets):
        has[g, list(in_g)] = True
    singleton = has.sum(axis=1) == 1
    if kind == "possible":
        fact_p, fact_a = np.nonzero(has[pat_g])
    elif kind == "certain":
        fact_p = np.flatnonzero(singleton[pat_g])
        fact_a = np.argmax(has[pat_g[fact_p]], axis=1)
    else:
        fact_p = np.arange(n_pat)
        fact_a = np.full(n_pat, -1)
    fact_p = fact_p.astype(np.int64)
    fact_a = fact_a.astype(np.int64)
    if decisions is not None:
        if kind == "generalized":
            raise ConfigError("decisions= selects certain or possible rules, not generalized")
        wanted = [table.dlabels.index(v) for v in decisions if v in table.dlabels]
        keep = np.isin(fact_a, wanted)
        fact_p, fact_a = fact_p[keep], fact_a[keep]
    fact_c = pat_g[fact_p] if kind == "generalized" else fact_a
    n_facts = fact_p.shape[0]

    def violates(c: int) -> np.ndarray:
        if kind == "possible":  # the rule's decision c is not in the pattern's ∂
            return ~has[pat_g, c]
        if kind == "certain":  # the pattern's ∂ is not exactly {c}
            return ~(singleton[pat_g] & has[pat_g, c])
        return pat_g != c  # generalized: the pattern's ∂ differs from the fact's (number c)

    _foresee_candidates(uniq, rule_cols, violates, fact_p, fact_c, max_candidates)
    tick = None if progress is None else _Ticker(progress, n_facts)
    budget = [max_candidates, max_candidates]
    rule_fact, sets, lost = _search(
        uniq, rule_cols, violates, np.arange(n_facts), fact_p, fact_c, budget, tick
    )
    regime = np.zeros(rule_fact.shape[0], dtype=np.int8)
    # a fact the reduct cannot separate from a violator: search all attributes for it
    if lost.size:
        if tick is not None:
            tick.total += lost.size
        lost = np.sort(lost)
        fact2, sets2, lost2 = _search(uniq, all_cols, violates, lost, fact_p, fact_c, budget, tick)
        assert lost2.size == 0  # all of C always separates: violators differ in ∂_C
        rule_fact = np.concatenate((rule_fact, fact2))
        sets = np.concatenate((sets, sets2))
        regime = np.concatenate((regime, np.ones(sets2.shape[0], dtype=np.int8)))
    order = np.argsort(rule_fact, kind="stable")  # fact order; per fact, the sets as found
    rule_fact, sets, regime = rule_fact[order], sets[order], regime[order]

    # Equal conditions are one candidate φ, numbered by first appearance.
    cols0, cols1 = np.asarray(rule_cols, dtype=np.int64), np.asarray(all_cols, dtype=np.int64)
    rule_p = fact_p[rule_fact]
    group, rep = _group_conditions(uniq, rule_p, sets, regime, cols0, cols1)
    group_fallback = regime[rep] == 1
    length = rule_kernels.popcounts(np.ascontiguousarray(sets[rep]))

    def phi(g: int) -> tuple[np.ndarray, np.ndarray]:
        """Condition columns (ascending) and codes of candidate g."""
        j = rep[g]
        cols = cols1 if regime[j] else cols0
        on = (int(sets[j]) >> np.arange(cols.size)) & 1 == 1
        cc = np.sort(cols[on])
        return cc, uniq[rule_p[j], cc]

    # Options (φ, a) in candidate order, then decision: what the set cover picks from. Option k
    # covers the facts (pattern, a) whose patterns match φ; a fact generates every minimal rule
    # that covers it, so the generating facts are the cover — except for φ found on all of C for
    # an inseparable fact, whose cover is found by matching.
    rule_a = fact_a[rule_fact]
    opt_key = group * (nd + 1) + (rule_a + 1)
    if rep.size * (nd + 1) <= 8 * opt_key.size + 1024:  # dense keys: count, don't sort
        seen = np.zeros(rep.size * (nd + 1), dtype=bool)
        seen[opt_key] = True
        opt_keys = np.flatnonzero(seen)
        index = np.cumsum(seen) - 1
        rule_opt = index[opt_key]
    else:
        opt_keys, rule_opt = np.unique(opt_key, return_inverse=True)
        rule_opt = rule_opt.reshape(-1)
    opt_group = opt_keys // (nd + 1)
    opt_a = opt_keys % (nd + 1) - 1
    start, by_opt = rule_kernels.counting_order(rule_opt.astype(np.int64), opt_keys.shape[0])
    members = rule_fact[by_opt]
    if group_fallback.any():
        start, members = _match_fallback_covers(
            start, members, opt_group, opt_a, group_fallback, phi, uniq, fact_p, fact_a, nd
        )
    if cover == "all":
        chosen = np.arange(opt_keys.shape[0])
    else:
        chosen = rule_kernels.greedy_cover(start, members, length[opt_group], n_facts)

    merged: dict[int, set[int]] = {}
    support_of: dict[int, int] = {}
    for k in chosen.tolist():
        g = int(opt_group[k])
        merged.setdefault(g, set()).add(int(opt_a[k]))
        if g not in support_of:  # every pattern matching φ is a fact of each of its decisions
            support_of[g] = int(pat_count[fact_p[members[start[k] : start[k + 1]]]].sum())
    names = table.conditions
    rules = []
    used: set[int] = set(rule_cols)
    for g, acts in merged.items():
        cc, cv = phi(g)
        cond_cols, cond_vals = cc.tolist(), cv.tolist()
        used.update(cond_cols)
        if kind == "generalized":
            p = int(fact_p[rule_fact[rep[g]]])
            decisions = frozenset(table.dlabels[x] for x in gsets[pat_g[p]])
        else:
            decisions = frozenset(table.dlabels[x] for x in acts)
        conditions = tuple(
            (names[c], table.labels[c][v]) for c, v in zip(cond_cols, cond_vals, strict=True)
        )
        rules.append(Rule(conditions, decisions, support_of[g]))
    sort_rules(rules, names)
    used_cols = sorted(used)
    attrs = tuple(names[c] for c in used_cols)
    dom = table_domain(table, used_cols, uniq) if domain == "table" else None
    return RuleSet(rules, attrs, table.decision, kind, dom, attrs if dom is not None else ())


def sort_rules(rules: list[Rule], names: Sequence[str]) -> None:
    """The order rule sets list their rules in: by decisions, then length, then the conditions
    (attributes in column order, then labels)."""
    order_of = {a: i for i, a in enumerate(names)}
    rules.sort(
        key=lambda r: (
            sorted(label_key(x) for x in r.decisions),
            len(r.conditions),
            [(order_of[a], label_key(v)) for a, v in r.conditions],
        )
    )


def table_domain(
    table: DecisionTable, cols: Sequence[int], uniq: np.ndarray | None = None
) -> frozenset[tuple[Label, ...]]:
    """The value combinations the table shows on the columns ``cols`` (``uniq``: its distinct
    condition rows, if at hand)."""
    if uniq is None:
        uniq = row_patterns(np.asarray(table.codes, dtype=np.int64))[0]
    proj = row_patterns(uniq[:, list(cols)])[0]
    columns = [np.asarray(table.labels[c], dtype=object)[proj[:, k]] for k, c in enumerate(cols)]
    return frozenset(zip(*columns, strict=True)) if columns else frozenset({()})


class _Ticker:
    """Adapts chunk counts to ``progress(done, total)``; the total grows when facts the reduct
    cannot separate are searched again on all attributes."""

    def __init__(self, progress: Callable[[int, int], None], total: int) -> None:
        self.progress, self.total, self.done = progress, total, 0

    def __call__(self, n: int) -> None:
        self.done += n
        self.progress(self.done, self.total)


def _group_conditions(
    uniq: np.ndarray,
    rule_p: np.ndarray,
    sets: np.ndarray,
    regime: np.ndarray,
    cols0: np.ndarray,
    cols1: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """(candidate number of each rule, first rule of each candidate): rules with equal conditions
    share a number; numbers follow first appearance."""
    n = sets.shape[0]
    if n == 0:
        return np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64)
    # pack each column's code + 1 into one of two words when they fit
    widths = [int(v).bit_length() for v in uniq.max(axis=0, initial=0) + 1]
    word, shift, used = [], [], [0, 0]
    for w in widths:
        k = 0 if used[0] + w <= 64 else 1
        word.append(k)
        shift.append(used[k])
        used[k] += w
    if used[1] <= 64:
        keys = rule_kernels.condition_keys(
            uniq, rule_p, sets, regime, cols0, cols1,
            np.asarray(word, dtype=np.int64), np.asarray(shift, dtype=np.int64),
        )
        return rule_kernels.group_keys(keys)
    group, ng = rule_kernels.group_rows(rule_kernels.condition_rows(uniq, rule_p, sets, regime, cols0, cols1))
    rep = np.full(ng, -1, dtype=np.int64)
    rep[group[::-1]] = np.arange(n)[::-1]
    return group, rep


def _match_fallback_covers(
    start: np.ndarray,
    members: np.ndarray,
    opt_group: np.ndarray,
    opt_a: np.ndarray,
    group_fallback: np.ndarray,
    phi: Callable[[int], tuple[np.ndarray, np.ndarray]],
    uniq: np.ndarray,
    fact_p: np.ndarray,
    fact_a: np.ndarray,
    nd: int,
) -> tuple[np.ndarray, np.ndarray]:
    """Replace the covers of options found on all of C by the facts that match them."""
    fact_key = fact_p * (nd + 1) + (fact_a + 1)  # ascending: facts are ordered (pattern, a)
    sizes = np.diff(start)
    explicit: dict[int, np.ndarray] = {}
    for k in np.flatnonzero(group_fallback[opt_group]).tolist():
        cc, cv = phi(int(opt_group[k]))
        q = rule_kernels.matching_patterns(uniq, cc.astype(np.int64), cv.astype(np.int64))
        want = q * (nd + 1) + (opt_a[k] + 1)
        pos = np.searchsorted(fact_key, want)
        pos = pos[(pos < fact_key.shape[0]) & (fact_key[np.minimum(pos, fact_key.shape[0] - 1)] == want)]
        explicit[k] = pos.astype(np.int64)
        sizes[k] = pos.shape[0]
    new_start = np.concatenate(([0], np.cumsum(sizes)))
    new_members = np.empty(int(new_start[-1]), dtype=np.int64)
    keep = np.ones(opt_group.shape[0], dtype=bool)
    keep[list(explicit)] = False
    ks = np.flatnonzero(keep)
    lens = start[ks + 1] - start[ks]
    src = np.repeat(start[ks], lens) + _ramp(lens)
    dst = np.repeat(new_start[ks], lens) + _ramp(lens)
    new_members[dst] = members[src]
    for k, arr in explicit.items():
        new_members[new_start[k] : new_start[k + 1]] = arr
    return new_start, new_members


def _ramp(lens: np.ndarray) -> np.ndarray:
    """0..len-1 for each length, concatenated."""
    total = int(lens.sum())
    if total == 0:
        return np.zeros(0, dtype=np.int64)
    ends = np.cumsum(lens)
    return np.arange(total) - np.repeat(ends - lens, lens)

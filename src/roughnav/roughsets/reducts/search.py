"""Reducts and core.

* :func:`search_reducts` / :func:`all_reducts` — every reduct, exactly: the prime implicants of
  the method's absorbed discernibility function (minimal hitting sets of its entries), for any
  number of attributes, with guards (time, count) that stop an explosive search cleanly; the
  first returns what was found, the core and a greedy reduct, the second raises
  :class:`ReductSearchStopped` carrying that outcome.
* :func:`core` — the intersection of all reducts, computed without enumerating them: a ∈ core
  iff some discernibility entry is exactly {a}, iff C − {a} no longer preserves the invariant.
* :func:`greedy_reduct` — one short reduct for large tables: forward selection by a quality
  measure (dependency, gini, entropy), then backward elimination, so the result is a true reduct
  (or ε-approximate reduct) and not just a superset.

The invariant of each method (see :mod:`roughnav.roughsets.discernibility`): ``pos`` preserves
POS_C(D), ``gd`` preserves ∂_C(x) for every x, ``skowron`` keeps every decision-conflicting pair
that C discerns.
"""

from __future__ import annotations

import contextlib
import gc
import os
import time
from collections.abc import Iterator, Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from typing import Any

import numpy as np

from roughnav.errors import ConfigError, SearchLimitError
from roughnav.roughsets._compiled import hitting, partition
from roughnav.roughsets.basic.table import DecisionTable
from roughnav.roughsets.reducts.discernibility import (
    BITMAP_MAX_ATTRIBUTES,
    DEFAULT_METHOD,
    EntriesTimeout,
    absorb_words,
    check_method,
    entry_bitsets,
    entry_words,
    method_labels,
    minimal_hitting_sets_bitmap,
    minimal_hitting_sets_words,
    unique_labelled_rows,
    word_indices,
)


class _Scorer:
    """Scores attribute subsets by the method's invariant on the compiled kernels.

    The score of B is (objects in label-pure classes of U/IND(B), conflicting pairs left); B keeps
    the invariant iff its score equals that of all of C.
    """

    def __init__(self, table: DecisionTable, method: str) -> None:
        self.cards = table.cards
        self.codes_t = table.columns_t
        self.lab = np.ascontiguousarray(method_labels(table, method), dtype=np.int32)
        self.nlab = int(self.lab.max()) + 1
        self.mode = 1 if method == "skowron" else 0  # 1: also count conflicting pairs
        self.m = self.codes_t.shape[0]
        # pos and gd labels are pure on every C-class by construction
        self.target = self.of(range(self.m)) if self.mode == 1 else (int(self.lab.shape[0]), 0)

    def of(self, cols: Sequence[int] | np.ndarray) -> tuple[int, int]:
        return self.state(cols)[:2]

    def state(self, cols: Sequence[int] | np.ndarray) -> tuple:
        """(retired, pairs, cls, obj, alab, k) of U/IND(cols), from scratch."""
        cols_ = np.asarray(list(cols), dtype=np.int64)
        retired, pairs, *rest = partition.final_state(
            self.codes_t, self.cards, cols_, self.lab, self.nlab, self.mode
        )
        return (int(retired), int(pairs), *rest)

    def preserves(self, cols: Sequence[int] | np.ndarray) -> bool:
        return self.of(cols) == self.target


def preserves(
    table: DecisionTable, attributes: Sequence[str], method: str = DEFAULT_METHOD
) -> bool:
    """Does the attribute set keep the method's invariant of the full condition set?"""
    return _Scorer(table, check_method(method)).preserves(table.index_of(attributes))


def is_reduct(
    table: DecisionTable, attributes: Sequence[str], method: str = DEFAULT_METHOD
) -> bool:
    """Preserves the invariant, and no attribute can be dropped."""
    scorer = _Scorer(table, check_method(method))
    cols = table.index_of(attributes)
    if not scorer.preserves(cols):
        return False
    return all(not scorer.preserves([c for c in cols if c != a]) for a in cols)


def _sorted_names(table: DecisionTable, cols: Sequence[int]) -> list[str]:
    return sorted(table.conditions[c] for c in cols)


@dataclass(frozen=True)
class ReductSearch:
    """Outcome of the exact reduct search (:func:`search_reducts`), complete or cut short.

    reducts : the reducts, sorted lists of names, shortest first, then alphabetical. All of them
        when ``complete``; else those found before the cut — each a true reduct, but (beyond
        BITMAP_MAX_ATTRIBUTES attributes) not necessarily the shortest.
    core : the core (intersection of all reducts), always exact: a ∈ core iff some
        discernibility entry is exactly {a}, which needs no enumeration.
    complete : the search finished and ``reducts`` are all the reducts.
    cut : None, "time_limit" or "max_reducts": what stopped the search.
    message : one line saying what was cut (None when complete), for the command line.
    greedy : a reduct by :func:`greedy_reduct` (same method), filled when the search was cut.
    n_found : reducts found (the bitmap path finds all before the cut: then the exact count).
    elapsed : seconds spent.
    """

    method: str
    reducts: list[list[str]]
    core: list[str]
    complete: bool
    cut: str | None = None
    message: str | None = None
    greedy: list[str] | None = None
    n_found: int = 0
    elapsed: float = 0.0


class ReductSearchStopped(SearchLimitError):
    """:func:`all_reducts` stopped early; ``outcome`` holds the partial :class:`ReductSearch`."""

    def __init__(self, outcome: ReductSearch) -> None:
        hint = "raise time_limit" if outcome.cut == "time_limit" else "raise max_reducts"
        super().__init__(f"{outcome.message}; use the greedy search (--search greedy) or {hint}")
        self.outcome = outcome


def _reduct_lists(table: DecisionTable, sets: np.ndarray) -> list[list[str]]:
    """Attribute sets (rows of uint64 words) as sorted name lists, shortest first, then
    alphabetical — vectorised, since a search may return millions."""
    names = np.asarray(table.conditions, dtype=object)
    alpha = np.argsort(np.asarray(table.conditions, dtype=str), kind="stable")
    rank_of = np.empty(len(alpha), dtype=np.int64)
    rank_of[alpha] = np.arange(len(alpha))  # column -> its alphabetical rank
    m, k = len(names), sets.shape[0]
    rank_cols, row_ids = [], []
    words = np.ascontiguousarray(sets, dtype="<u8").reshape(k, -1)
    # the set bits found word by word: only nonzero words are expanded (expanding every bit
    # of 10^5 reducts of 10^5 attributes took 50 s, out of reach of the time limit)
    chunk = max(1, (1 << 24) // max(words.shape[1], 1))  # bounded memory on very wide tables
    for s in range(0, k, chunk):
        r, w = np.nonzero(words[s : s + chunk])
        bits = np.unpackbits(words[s : s + chunk][r, w].view(np.uint8).reshape(-1, 8), axis=1,
                             bitorder="little")
        rr, b = np.nonzero(bits)
        cols = w[rr].astype(np.int64) * 64 + b
        keep = cols < m
        row_ids.append(r[rr][keep] + s)
        rank_cols.append(rank_of[cols[keep]])
    ranks = np.concatenate(rank_cols) if rank_cols else np.zeros(0, dtype=np.int64)
    rows = np.concatenate(row_ids) if row_ids else np.zeros(0, dtype=np.int64)
    order = np.lexsort((ranks, rows))  # by row, ranks ascending within a row
    ranks, rows = ranks[order], rows[order]
    sizes = np.bincount(rows, minlength=k) if row_ids else np.zeros(0, int)
    starts = np.cumsum(sizes) - sizes
    sorted_names = names[alpha]
    out: list[list[str]] = []
    with _no_gc():  # millions of small lists: the cyclic collector would rescan them all
        for size in np.unique(sizes).tolist():
            sel = starts[sizes == size]
            if size == 0:
                out.extend([] for _ in range(sel.shape[0]))
                continue
            block = ranks[sel[:, None] + np.arange(size)]
            block = block[np.lexsort(block.T[::-1])]  # lexicographic = alphabetical lists
            flat = sorted_names[block.reshape(-1)].tolist()
            out.extend(flat[i : i + size] for i in range(0, len(flat), size))
    return out


@contextlib.contextmanager
def _no_gc() -> Iterator[None]:
    was = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if was:
            gc.enable()


def search_reducts(
    table: DecisionTable,
    method: str = DEFAULT_METHOD,
    *,
    max_reducts: int | None = 100_000,
    time_limit: float | None = 60.0,
) -> ReductSearch:
    """Every reduct, exactly, or — when the search hits a guard — what it found until then.

    The reducts are the prime implicants of the method's absorbed discernibility function
    (minimal hitting sets of its entries). The entries are built from pairs of distinct rows in
    slices, under the time limit. Up to BITMAP_MAX_ATTRIBUTES attributes the reducts are then
    found over all 2^m subsets at once (bounded work, not cut by time); beyond, by the MMCS
    depth-first search (Murakami & Uno 2014) over entries held as uint64-word bitsets, for any
    number of attributes, run in slices so that ``time_limit`` (seconds from the call, None = no
    limit) and ``max_reducts`` (None = no limit) stop it cleanly. It never raises on a guard:
    see :class:`ReductSearch` for the outcome (core, a greedy reduct and what was cut).

    For the command line: ``--time-limit`` and ``--max-reducts`` map to the two guards; print
    ``outcome.message``, ``outcome.core``, ``outcome.greedy`` and ``outcome.reducts`` when
    ``not outcome.complete``.
    """
    check_method(method)
    start = time.monotonic()
    deadline = None if time_limit is None else start + time_limit
    m = len(table.conditions)
    try:
        found, core_cols, complete, cut = _exact(table, method, max_reducts, deadline)
    except EntriesTimeout as late:
        message = (
            f"the exact reduct search stopped at its time limit ({time_limit:g} s) while building "
            f"the discernibility entries ({late}): no reducts listed"
        )
        the_core, greedy = core(table, method), greedy_reduct(table, method)
        return ReductSearch(
            method, [], the_core, False, "time_limit", message, greedy, 0, time.monotonic() - start
        )
    reds = _reduct_lists(table, found)
    n_found = len(reds)
    if max_reducts is not None and n_found > max_reducts:
        complete, cut = False, "max_reducts"
        reds = reds[:max_reducts]
    the_core = _sorted_names(table, core_cols)
    if complete:
        return ReductSearch(
            method, reds, the_core, True, n_found=n_found, elapsed=time.monotonic() - start
        )
    if cut == "time_limit":
        message = (
            f"the exact reduct search stopped at its time limit ({time_limit:g} s) after "
            f"{n_found} reducts: the list is incomplete"
        )
    elif m <= BITMAP_MAX_ATTRIBUTES:
        message = (
            f"the table has {n_found} reducts, more than max_reducts={max_reducts}: "
            f"the {max_reducts} shortest are listed"
        )
    else:
        message = (
            f"the table has more than max_reducts={max_reducts} reducts: the exact search "
            f"stopped and lists the first {len(reds)} found"
        )
    greedy = greedy_reduct(table, method)
    return ReductSearch(
        method, reds, the_core, False, cut, message, greedy, n_found, time.monotonic() - start
    )


def _exact(
    table: DecisionTable, method: str, max_reducts: int | None, deadline: float | None
) -> tuple[np.ndarray, list[int], bool, str | None]:
    """(reducts as uint64-word rows, core columns, complete, cut) of the exact search."""
    m = len(table.conditions)
    if m <= BITMAP_MAX_ATTRIBUTES:
        bitmap, _ = entry_bitsets(table, method, deadline)
        assert bitmap is not None  # a bitmap up to BITMAP_MAX_ATTRIBUTES
        hits = minimal_hitting_sets_bitmap(bitmap, m)
        found = hits.astype(np.int64).view(np.uint64)[:, None]
        core_cols = [a for a in range(m) if bitmap[1 << a]]
        return found, core_cols, True, None
    words = entry_words(table, method, deadline)
    singles = np.flatnonzero(hitting.popcount_rows(words) == 1)
    core_cols = sorted({word_indices(words[i])[0] for i in singles})
    hs = minimal_hitting_sets_words(absorb_words(words), m, max_sets=max_reducts, deadline=deadline)
    cut = "max_reducts" if hs.cut == "max_sets" else hs.cut
    return hs.sets, core_cols, hs.complete, cut


def all_reducts(
    table: DecisionTable,
    method: str = DEFAULT_METHOD,
    *,
    max_reducts: int | None = 100_000,
    time_limit: float | None = 60.0,
) -> list[list[str]]:
    """Every reduct, as sorted lists of attribute names, shortest first, then alphabetical.

    Raises :class:`ReductSearchStopped` (a SearchLimitError) when a guard stops the search; its
    ``outcome`` carries the core, a greedy reduct and the reducts found (see
    :func:`search_reducts`, which returns that outcome instead of raising).
    """
    outcome = search_reducts(table, method, max_reducts=max_reducts, time_limit=time_limit)
    if not outcome.complete:
        raise ReductSearchStopped(outcome)
    return outcome.reducts


def _core_by_removal(table: DecisionTable, method: str) -> list[str]:
    """a ∈ core iff C − {a} no longer keeps the invariant: m scorer passes over the table."""
    scorer = _Scorer(table, method)
    cols = np.arange(scorer.m)
    return _sorted_names(
        table, [a for a in range(scorer.m) if not scorer.preserves(np.delete(cols, a))]
    )


def _core_by_entries(table: DecisionTable, method: str) -> list[str]:
    """a ∈ core iff some discernibility entry is exactly {a}.

    Proof. The reducts are the minimal hitting sets of the family E of non-empty entries (the
    method's matrix as defined in :mod:`.discernibility`; pos, gd and skowron alike). If {a} ∈ E
    every hitting set contains a. If not, every entry e ∈ E has a member other than a, so
    C − {a} hits E; it contains a minimal hitting set, a reduct without a. So the intersection of
    all reducts is {a : {a} ∈ E} (E = ∅: the one reduct ∅, no singleton, empty core). Singleton
    entries come from pairs of unique labelled rows that differ on one attribute alone.
    """
    xu, lu = unique_labelled_rows(table, method)
    return _sorted_names(table, np.flatnonzero(partition.single_differences(xu, lu)).tolist())


def core(table: DecisionTable, method: str = DEFAULT_METHOD) -> list[str]:
    """The core (intersection of all reducts), sorted by name.

    Two exact ways, chosen by cost: from the discernibility entries (pairs of distinct rows, one
    pass each, cheap for short and wide tables: 20 × 100,000 in well under a second) or by
    removal (m passes over all n objects, cheap for long and narrow tables).
    """
    check_method(method)
    n, m = table.codes.shape
    # entries: at most n(n-1)/2 pairs, each read up to its second difference; removal: m passes
    # over n objects, each of up to m attributes
    if n - 1 <= 2 * m:
        return _core_by_entries(table, method)
    return _core_by_removal(table, method)


QUALITIES: dict[str, str] = {
    "dependency": "objects in label-pure classes (pairs left, for skowron): the positive region",
    "gini": "Gini impurity of the labels over the classes, weighted by class size",
    "entropy": "entropy (bits) of the labels over the classes, weighted by class size",
}
_MEASURE = {"gini": partition.MEASURE_GINI, "entropy": partition.MEASURE_ENTROPY}


def greedy_reduct(
    table: DecisionTable,
    method: str = DEFAULT_METHOD,
    *,
    quality: str = "dependency",
    epsilon: float = 0.0,
) -> list[str]:
    """One reduct (or ε-approximate reduct) by forward selection, then backward elimination.

    All three measures are computed on the method's labels ℓ (:func:`method_labels`: the
    decision for skowron, the decision or "boundary" for pos, the generalized decision for gd;
    on a consistent table all three are the decision). For B ⊆ C let H(B) be

    * ``dependency`` (the default): the number of objects in classes of U/IND(B) that mix labels
      — n·(1 − γ_B) in ℓ; for ``skowron``, whose invariant is about pairs, the number of pairs
      of different decision that B leaves undiscerned;
    * ``gini``: Σ_X |X|·(1 − Σ_l p_l²) over the classes X of U/IND(B), p_l the share of label l
      in X (R RoughSets' X.gini);
    * ``entropy``: Σ_X |X|·(−Σ_l p_l log2 p_l) (R's X.entropy, the information gain measure);

    and the quality Q(B) = H(∅) − H(B). Forward: from ∅, repeatedly add the attribute giving
    the lowest H (ties to the earlier column) until the stop rule holds. Backward: drop,
    latest-added first, every attribute whose removal keeps the stop rule. Stop rule:

    * ``epsilon = 0``: B keeps the method's invariant. The result is a reduct, for every
      quality measure; the measure only steers which one.
    * ``0 < epsilon < 1``: Q(B) ≥ (1 − ε)·Q(C), up to a relative rounding tolerance of 1e-9
      (the ε-approximate reduct of R's FS.greedy.heuristic.reduct.RST and Ślęzak 2002). H only
      falls as B grows, so the result is minimal: no attribute can be dropped.

    With the defaults the result is exactly that of earlier releases. Only objects in classes
    that still mix labels are ever revisited, which makes each step cheap once the partition is
    fine.

    For the command line: ``--quality {dependency,gini,entropy}`` and ``--epsilon E`` map to the
    two keywords; a bad value raises ConfigError (one line).
    """
    sc = _Scorer(table, check_method(method))
    if quality not in QUALITIES:
        raise ConfigError(f"unknown quality {quality!r} (choose from: {', '.join(QUALITIES)})")
    epsilon = float(epsilon)
    if not 0.0 <= epsilon < 1.0:
        raise ConfigError(f"epsilon must lie in [0, 1), got {epsilon!r}")
    n = int(sc.lab.shape[0])
    measure = _MEASURE.get(quality, 0)

    def impurity(st: tuple) -> float:
        retired, pairs, cls, obj, alab, k = st
        if measure == 0:
            return float(pairs if sc.mode == 1 else n - retired)
        if obj.shape[0] == 0:
            return 0.0
        return float(partition.state_impurity(cls, k, alab, sc.nlab, measure))

    # The steps below call only the kernels final_state, score_candidates and refine_all (and
    # positive_region calls final_state too): each kernel a command calls costs it a load from
    # numba's cache, ~10 ms.
    # states[i]: (retired so far, pairs, active cls, obj, alab, k) after the first i chosen attributes
    states = [sc.state([])]
    retired, pairs = states[0][:2]
    if epsilon == 0.0:

        def enough(st: tuple) -> bool:
            return (int(st[0]), int(st[1])) == sc.target
    else:
        full = sc.state(range(sc.m))
        h_empty = impurity(states[0])
        q_full = h_empty - impurity(full)
        floor = (1.0 - epsilon) * q_full - 1e-9 * abs(q_full)

        def enough(st: tuple) -> bool:
            return h_empty - impurity(st) >= floor

    chosen: list[int] = []
    remaining = np.ones(sc.m, dtype=bool)
    while not enough(states[-1]) and remaining.any():
        _, _, cls, obj, alab, k = states[-1]
        candidates = np.flatnonzero(remaining).astype(np.int64)
        big = obj.shape[0] >= partition.PARALLEL_MIN_OBJECTS
        if measure == 0:
            scorer = partition.score_candidates_parallel if big else partition.score_candidates
            scores = scorer(cls, k, obj, alab, sc.codes_t, sc.cards, sc.nlab, sc.mode, candidates)
            best = np.argmin(scores) if sc.mode == 1 else np.argmax(scores)
        else:
            scorer = (
                partition.impurity_candidates_parallel if big else partition.impurity_candidates
            )
            best = np.argmin(
                scorer(cls, k, obj, alab, sc.codes_t, sc.cards, sc.nlab, measure, candidates)
            )
        a = int(candidates[int(best)])
        r, p, *rest = partition.refine_all(
            cls, k, obj, alab, pairs, sc.codes_t, sc.cards, np.asarray([a], dtype=np.int64),
            sc.nlab, sc.mode,
        )
        retired += int(r)
        pairs = int(p)
        chosen.append(a)
        remaining[a] = False
        states.append((retired, pairs, *rest))

    # Backward: the prefix before position i is untouched by removals after it, so each removal
    # is tested from the stored prefix state. On large tables all positions are tested at once in
    # threads (the kernels release the GIL), latest first; after a removal the earlier ones are
    # tested again, so the result is that of the sequential procedure.
    def removable(i: int) -> bool:
        retired, pairs, cls, obj, alab, k = states[i]
        rest = np.asarray(chosen[i + 1 :], dtype=np.int64)
        r, p, *st = partition.refine_all(
            cls, k, obj, alab, pairs, sc.codes_t, sc.cards, rest, sc.nlab, sc.mode
        )
        return enough((retired + int(r), int(p), *st))

    top = len(chosen) - 1
    if len(sc.lab) >= partition.PARALLEL_MIN_OBJECTS and top > 0:
        with ThreadPoolExecutor(max_workers=os.cpu_count() or 1) as pool:
            while top >= 0:
                order = list(range(top, -1, -1))
                hit = next(
                    (i for i, ok in zip(order, pool.map(removable, order), strict=True) if ok), None
                )
                if hit is None:
                    break
                del chosen[hit]
                top = hit - 1
    else:
        for i in range(top, -1, -1):
            if removable(i):
                del chosen[i]
    return _sorted_names(table, chosen)


def reducts(
    table: DecisionTable,
    method: str = DEFAULT_METHOD,
    search: str = "exact",
    **options: Any,
) -> list[list[str]]:
    """All reducts (``search="exact"``; options max_reducts, time_limit) or the one greedy
    reduct (``search="greedy"``; options quality, epsilon)."""
    if search == "exact":
        return all_reducts(table, method, **options)
    if search == "greedy":
        return [greedy_reduct(table, method, **options)]
    raise ConfigError(f"unknown search {search!r} (choose from: exact, greedy)")


__all__ = [
    "BITMAP_MAX_ATTRIBUTES",
    "QUALITIES",
    "ReductSearch",
    "ReductSearchStopped",
    "all_reducts",
    "core",
    "greedy_reduct",
    "is_reduct",
    "preserves",
    "reducts",
    "search_reducts",
]

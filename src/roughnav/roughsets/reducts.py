"""Reducts and core.

* :func:`all_reducts` — every reduct, exactly: the prime implicants of the method's absorbed
  discernibility function (minimal hitting sets of its entries), with a guard that stops an
  explosive search with a clear :class:`SearchLimitError` instead of running for hours.
* :func:`core` — the intersection of all reducts, computed without enumerating them:
  a ∈ core iff C − {a} no longer preserves the method's invariant.
* :func:`greedy_reduct` — one short reduct for large tables: forward selection by the invariant's
  score, then backward elimination, so the result is a true reduct and not just a superset.

The invariant of each method (see :mod:`roughnav.roughsets.discernibility`): ``pos`` preserves
POS_C(D), ``gd`` preserves ∂_C(x) for every x, ``skowron`` keeps every decision-conflicting pair
that C discerns.
"""

from __future__ import annotations

import os
import time
from collections.abc import Sequence
from concurrent.futures import ThreadPoolExecutor

import numpy as np

from roughnav.errors import SearchLimitError
from roughnav.roughsets import _kernels
from roughnav.roughsets.discernibility import (
    BITMAP_MAX_ATTRIBUTES,
    DEFAULT_METHOD,
    absorb_masks,
    check_method,
    entry_bitsets,
    mask_names,
    method_labels,
    minimal_hitting_sets_berge,
    minimal_hitting_sets_bitmap,
)
from roughnav.roughsets.table import DecisionTable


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

    def of(self, cols: Sequence[int]) -> tuple[int, int]:
        cols_ = np.asarray(list(cols), dtype=np.int64)
        retired, pairs = _kernels.evaluate(
            self.codes_t, self.cards, cols_, self.lab, self.nlab, self.mode
        )
        return int(retired), int(pairs)

    def preserves(self, cols: Sequence[int]) -> bool:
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


def all_reducts(
    table: DecisionTable,
    method: str = DEFAULT_METHOD,
    *,
    max_reducts: int = 100_000,
    time_limit: float | None = 60.0,
) -> list[list[str]]:
    """Every reduct, as sorted lists of attribute names, shortest first, then alphabetical.

    Up to BITMAP_MAX_ATTRIBUTES attributes the search runs over all 2^m subsets at once (bounded
    work); beyond that Berge's algorithm runs under the ``max_reducts`` / ``time_limit`` guard.
    """
    check_method(method)
    m = len(table.conditions)
    names = table.conditions
    bitmap, masks = entry_bitsets(table, method)
    if bitmap is not None:
        found = [int(v) for v in minimal_hitting_sets_bitmap(bitmap, m)]
    else:
        deadline = None if time_limit is None else time.monotonic() + time_limit
        found = minimal_hitting_sets_berge(
            absorb_masks(masks),
            max_sets=max_reducts,
            deadline=deadline,  # type: ignore[arg-type]
        )
    if len(found) > max_reducts:
        raise SearchLimitError(
            f"the table has {len(found)} reducts, more than max_reducts={max_reducts}; "
            "use the greedy search (--search greedy)"
        )
    out = [sorted(mask_names(v, names)) for v in found]
    return sorted(out, key=lambda r: (len(r), r))


def core(table: DecisionTable, method: str = DEFAULT_METHOD) -> list[str]:
    """The core (intersection of all reducts), sorted by name."""
    scorer = _Scorer(table, check_method(method))
    cols = list(range(scorer.m))
    return _sorted_names(
        table, [a for a in cols if not scorer.preserves([c for c in cols if c != a])]
    )


def greedy_reduct(table: DecisionTable, method: str = DEFAULT_METHOD) -> list[str]:
    """One reduct by forward selection on the invariant's score, then backward elimination.

    Forward: from the empty set, repeatedly add the attribute that retires most objects into
    label-pure classes (for ``skowron``: leaves fewest conflicting pairs), ties to the earlier
    column, until the invariant holds. Backward: drop, latest-added first, every attribute whose
    removal keeps the invariant. The invariant is monotone, so the result is minimal: a reduct.
    Only objects in classes that still mix labels are ever revisited, which makes each step cheap
    once the partition is fine.
    """
    sc = _Scorer(table, check_method(method))
    state = _kernels.start_state(sc.lab, sc.nlab, sc.mode)
    retired, pairs = int(state[0]), int(state[1])
    chosen: list[int] = []
    # states[i]: (retired so far, pairs, active cls, obj, alab, k) after the first i chosen attributes
    states = [(retired, pairs, *state[2:])]
    while (retired, pairs) != sc.target:
        _, _, cls, obj, alab, k = states[-1]
        candidates = np.asarray([a for a in range(sc.m) if a not in chosen], dtype=np.int64)
        scorer = (
            _kernels.score_candidates_parallel
            if obj.shape[0] >= _kernels.PARALLEL_MIN_OBJECTS
            else _kernels.score_candidates
        )
        scores = scorer(cls, k, obj, alab, sc.codes_t, sc.cards, sc.nlab, sc.mode, candidates)
        a = int(candidates[int(np.argmin(scores) if sc.mode == 1 else np.argmax(scores))])
        r, p, *rest = _kernels.split(
            cls, k, obj, alab, sc.codes_t[a], int(sc.cards[a]), sc.nlab, sc.mode, True
        )
        retired += int(r)
        pairs = int(p) if rest[1].shape[0] else 0
        chosen.append(a)
        states.append((retired, pairs, *rest))

    # Backward: the prefix before position i is untouched by removals after it, so each removal
    # is tested from the stored prefix state. On large tables all positions are tested at once in
    # threads (the kernels release the GIL), latest first; after a removal the earlier ones are
    # tested again, so the result is that of the sequential procedure.
    def removable(i: int) -> bool:
        retired, pairs, cls, obj, alab, k = states[i]
        rest = np.asarray(chosen[i + 1 :], dtype=np.int64)
        r, p, *_ = _kernels.refine_all(
            cls, k, obj, alab, pairs, sc.codes_t, sc.cards, rest, sc.nlab, sc.mode
        )
        return (retired + int(r), int(p)) == sc.target

    top = len(chosen) - 1
    if len(sc.lab) >= _kernels.PARALLEL_MIN_OBJECTS and top > 0:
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
    **guard: float,
) -> list[list[str]]:
    """All reducts (``search="exact"``) or the one greedy reduct (``search="greedy"``)."""
    if search == "exact":
        return all_reducts(table, method, **guard)  # type: ignore[arg-type]
    if search == "greedy":
        return [greedy_reduct(table, method)]
    from roughnav.errors import ConfigError

    raise ConfigError(f"unknown search {search!r} (choose from: exact, greedy)")


__all__ = [
    "BITMAP_MAX_ATTRIBUTES",
    "all_reducts",
    "core",
    "greedy_reduct",
    "is_reduct",
    "preserves",
    "reducts",
]

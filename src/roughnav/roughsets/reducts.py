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

import time
from collections.abc import Sequence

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
    """Scores attribute subsets by the method's invariant on the compiled kernels."""

    def __init__(self, table: DecisionTable, method: str) -> None:
        self.codes = np.ascontiguousarray(table.codes, dtype=np.int64)
        self.cards = np.asarray([len(v) for v in table.labels], dtype=np.int64)
        self.lab = np.ascontiguousarray(method_labels(table, method), dtype=np.int64)
        self.nlab = int(self.lab.max()) + 1
        self.mode = 1 if method == "skowron" else 0  # 0: consistent objects, 1: conflicting pairs
        self.zero = np.zeros(self.codes.shape[0], dtype=np.int64)
        self.m = self.codes.shape[1]
        self.target = self.of(range(self.m))

    def of(self, cols: Sequence[int]) -> int:
        cls, k = _kernels.partition_of(self.codes, self.cards, np.asarray(list(cols), dtype=np.int64))
        return int(_kernels.score(cls, k, self.zero, 1, self.lab, self.nlab, self.mode))

    def preserves(self, cols: Sequence[int]) -> bool:
        return self.of(cols) == self.target


def preserves(table: DecisionTable, attributes: Sequence[str], method: str = DEFAULT_METHOD) -> bool:
    """Does the attribute set keep the method's invariant of the full condition set?"""
    return _Scorer(table, check_method(method)).preserves(table.index_of(attributes))


def is_reduct(table: DecisionTable, attributes: Sequence[str], method: str = DEFAULT_METHOD) -> bool:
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
            absorb_masks(masks), max_sets=max_reducts, deadline=deadline  # type: ignore[arg-type]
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
    return _sorted_names(table, [a for a in cols if not scorer.preserves([c for c in cols if c != a])])


def greedy_reduct(table: DecisionTable, method: str = DEFAULT_METHOD) -> list[str]:
    """One reduct by forward selection on the invariant's score, then backward elimination.

    Forward: start from the core, repeatedly add the attribute that best improves the score
    (most objects in consistent classes; for ``skowron`` fewest conflicting pairs), ties to the
    earlier column, until the invariant holds. Backward: drop, latest-added first, every attribute
    whose removal keeps the invariant. The invariant is monotone, so the result is minimal.
    """
    scorer = _Scorer(table, check_method(method))
    m = scorer.m
    cols = list(range(m))
    chosen = [a for a in cols if not scorer.preserves([c for c in cols if c != a])]  # the core
    cls, k = _kernels.partition_of(scorer.codes, scorer.cards, np.asarray(chosen, dtype=np.int64))
    current = int(_kernels.score(cls, k, scorer.zero, 1, scorer.lab, scorer.nlab, scorer.mode))
    while current != scorer.target:
        candidates = np.asarray([a for a in cols if a not in chosen], dtype=np.int64)
        scores = _kernels.score_candidates(
            cls, k, scorer.codes, scorer.cards, scorer.lab, scorer.nlab, scorer.mode, candidates
        )
        best = int(np.argmin(scores) if scorer.mode == 1 else np.argmax(scores))
        a = int(candidates[best])
        chosen.append(a)
        current = int(scores[best])
        cls, k = _kernels.refine(cls, k, scorer.codes[:, a], int(scorer.cards[a]))
    for a in reversed(list(chosen)):
        rest = [c for c in chosen if c != a]
        if scorer.preserves(rest):
            chosen = rest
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

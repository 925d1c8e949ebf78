"""Missing values: counting them, and completing a table that has them (R RoughSets' MV.* family).

The strategies, after J. Grzymala-Busse & W. Grzymala-Busse, "Handling Missing Attribute
Values" (Data Mining and Knowledge Discovery Handbook, 2010), the reference of R's
``MV.missingValueCompletion(decision.table, type.method)``:

``raise`` (the default)
    refuse: one line counting every missing cell, per column, naming the first.
``keep``
    a missing value is a value of its own, labelled ``"?"`` (a "special value").
``delete``
    drop the objects with a missing value, decision included (R: ``deletionCases``).
``most_common``
    the attribute's most common value (R: ``mostCommonVal``).
``concept_most_common``
    its most common value among the objects of the same decision
    (R: ``mostCommonValResConcept``).
``global_closest_fit``
    the value of the closest object that has one (R: ``globalClosestFit``).
``concept_closest_fit``
    the same among the objects of the same decision (R: ``conceptClosestFit``).

R's names are accepted too (``check_strategy("mostCommonVal") == "most_common"``).

Details, and where R differs:

* Values are label codes: a numeric column is discretised first (missing cells left out of
  fitting), so "most common" is the most common interval where R takes the mean, and the closest
  fit compares intervals as labels where R uses |x − y| / range on the raw numbers.
* Ties go to the smallest code (the first label in sorted order; R: the first factor level),
  and among equally close objects to the earliest (R: ``which.min``).
* Closest fit: the distance between two objects is the number of condition attributes on which
  they differ or either is missing (R's, for nominal attributes); the candidates are the other
  objects *with a known value* of the attribute (R also takes an object whose value is missing
  and so may fill in NA). ``concept_closest_fit`` searches the objects of the same decision class
  as Grzymala-Busse and R's documentation say (R 1.3's code searches the *other* classes).
* A decision class without a known value of the attribute takes the global value
  (``most_common`` or ``global_closest_fit``); an attribute without any known value cannot be
  filled: an InputError.
* A missing decision is filled by no strategy: only ``delete`` drops such objects, the others
  refuse them.

Library use — on an (objects × attributes) matrix of codes, −1 marking a missing cell, as
:meth:`Discretizer.transform <roughnav.roughsets.discretize.Discretizer.transform>` gives with
``missing="keep"`` (the scikit-learn estimators use it this way)::

    done = complete(codes, decisions, "concept_most_common", cards=cards)
    done.codes, done.rows, done.filled       # completed codes, the input rows kept, cells filled

    mv = MissingValues("global_closest_fit")
    train = mv.fit_complete(codes, decisions, cards=cards)   # training objects, completed
    mv.transform(new_codes)                                  # new objects: no decision known

Tables: ``DecisionTable.from_file(path, missing="most_common")`` (also ``from_rows`` and
``from_dataframe``); the command line: ``roughnav reduce … --missing STRATEGY``.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any, NamedTuple

import numpy as np

from roughnav.errors import ConfigError, InputError

STRATEGIES: dict[str, str] = {
    "raise": "refuse missing values (the default): one error counting them all",
    "keep": "a missing value is a value of its own, labelled '?'",
    "delete": "drop every object with a missing value (R: MV.deletionCases)",
    "most_common": "the attribute's most common value (R: MV.mostCommonVal)",
    "concept_most_common": "the attribute's most common value among the objects of the same "
    "decision (R: MV.mostCommonValResConcept)",
    "global_closest_fit": "the value of the closest object that has one (R: MV.globalClosestFit)",
    "concept_closest_fit": "the value of the closest object of the same decision that has one "
    "(R: MV.conceptClosestFit)",
}
#: R RoughSets' names (``type.method`` of MV.missingValueCompletion) for the same strategies.
R_NAMES: dict[str, str] = {
    "deletionCases": "delete",
    "mostCommonVal": "most_common",
    "mostCommonValResConcept": "concept_most_common",
    "globalClosestFit": "global_closest_fit",
    "conceptClosestFit": "concept_closest_fit",
}
#: The label of a missing value under ``keep``.
MISSING_LABEL = "?"
#: How many missing columns a message names before "… more".
MESSAGE_COLUMNS = 8


def check_strategy(strategy: str) -> str:
    """The strategy's name (R's names mapped to ours); ConfigError for an unknown one."""
    name = R_NAMES.get(strategy, strategy)
    if name not in STRATEGIES:
        raise ConfigError(
            f"unknown missing-value strategy {strategy!r} (choose from: {', '.join(STRATEGIES)}; "
            f"or R's {', '.join(R_NAMES)})"
        )
    return name


# ---------------------------------------------------------------------------------- counting
class MissingCount(NamedTuple):
    """How many cells are missing, in which columns, and the first (earliest row, then
    leftmost column)."""

    cells: int
    per_column: dict[str, int]
    first_row: int
    first_column: str


def count_missing(mask: np.ndarray, names: Sequence[str]) -> MissingCount | None:
    """The count of an (objects × columns) boolean mask of missing cells; None if none."""
    mask = np.asarray(mask, dtype=bool)
    per = mask.sum(axis=0)
    if not per.any():
        return None
    rows = np.flatnonzero(mask.any(axis=1))
    r = int(rows[0])
    c = int(np.argmax(mask[r]))
    return MissingCount(
        int(per.sum()),
        {str(a): int(k) for a, k in zip(names, per.tolist(), strict=True) if k},
        r,
        str(names[c]),
    )


def missing_message(
    count: MissingCount,
    *,
    where: str = "",
    place: Callable[[int], str] = lambda i: f"row {i + 1}",
    what: str | None = None,
    hint: str = "",
) -> str:
    """One line: the first missing cell's place and column (``what`` names its text), then how
    many cells are missing in how many columns, per column, then ``hint``."""
    first = f"{where}{place(count.first_row)}, column {count.first_column!r}: missing value"
    first += f" ({what})" if what else ""
    if count.cells == 1:
        return f"{first}, the only one{hint}"
    cols = list(count.per_column.items())
    shown = ", ".join(f"{a}: {k:,}" for a, k in cols[:MESSAGE_COLUMNS])
    if len(cols) > MESSAGE_COLUMNS:
        shown += f", … {len(cols) - MESSAGE_COLUMNS} more columns"
    n_cols = f"{len(cols)} column" + ("s" if len(cols) > 1 else "")
    return f"{first}; {count.cells:,} missing cells in {n_cols} ({shown}){hint}"


def strategy_hint() -> str:
    """What to say after a refusal: the strategies that handle missing values."""
    names = [s for s in STRATEGIES if s != "raise"]
    return f"; handle them with --missing (missing=): {', '.join(names[:-1])} or {names[-1]}"


# ---------------------------------------------------------------------------------- completing
class Completion(NamedTuple):
    """Completed codes: ``codes`` (objects kept × attributes, int64, no −1 left), ``rows`` the
    input rows kept (ascending; all but with ``delete``), ``filled`` the cells given a value."""

    codes: np.ndarray
    rows: np.ndarray
    filled: int


def _as_codes(codes: Any, name: str = "codes") -> np.ndarray:
    x = np.asarray(codes)
    if x.ndim != 2 or not np.issubdtype(x.dtype, np.integer):
        raise InputError(f"{name} must be an (objects × attributes) integer matrix, −1 for missing")
    if (x < -1).any():
        raise InputError(f"{name}: codes are 0, 1, … with −1 for a missing value; got {int(x.min())}")
    return x.astype(np.int64, copy=False)


class MissingValues:
    """A missing-value strategy fitted on training objects and applied to new ones.

    Parameters (scikit-learn style: stored as given, checked in :meth:`fit_complete`)
    ----------
    strategy : a key of STRATEGIES (or R's name, see R_NAMES).

    Learned attributes: ``strategy_`` (the canonical name), ``cards_`` (codes per attribute),
    ``modes_`` (each attribute's most common code, −1 if it has none), ``pool_`` (the training
    codes, for the closest fit of new objects).

    ``fit_complete(codes, decisions=None, cards=None) -> Completion`` completes the training
    objects (the ``concept_*`` strategies need ``decisions``: one integer code per object, −1 for
    a missing one, which only ``delete`` accepts); ``transform(codes) -> ndarray`` fills new
    objects, whose decision is unknown: ``concept_most_common`` and ``concept_closest_fit`` then
    use their global counterparts, ``delete`` leaves −1 (no rule matches it), ``keep`` gives the
    code ``cards_[j]`` (a label after the training ones), ``raise`` refuses.
    """

    def __init__(self, strategy: str = "most_common") -> None:
        self.strategy = strategy

    def fit_complete(
        self,
        codes: Any,
        decisions: Any = None,
        cards: Sequence[int] | None = None,
        names: Sequence[str] | None = None,
    ) -> Completion:
        """Learn from the training objects and complete them. ``cards``: the number of codes of
        each attribute (default: its largest code + 1); ``names``: for messages."""
        strategy = check_strategy(self.strategy)
        x = _as_codes(codes)
        n, m = x.shape
        names = [f"a{j}" for j in range(m)] if names is None else [str(a) for a in names]
        if len(names) != m:
            raise InputError(f"{m} attributes but {len(names)} names")
        y = None
        if decisions is not None:
            yd = np.asarray(decisions)
            if not np.issubdtype(yd.dtype, np.integer) or (yd < -1).any():
                # (a float code would be truncated silently, a code below −1 index backwards)
                raise InputError("decisions must be integer codes 0, 1, … with −1 for a "
                                 f"missing one (got {yd.dtype})")
            y = yd.astype(np.int64, copy=False).reshape(-1)
            if y.shape[0] != n:
                raise InputError(f"{n} objects but {y.shape[0]} decisions")
        elif strategy.startswith("concept"):
            raise InputError(f"strategy {strategy!r} needs the decisions")
        k = np.maximum(x.max(axis=0, initial=-1) + 1, 0) if cards is None else np.asarray(cards)
        if k.shape != (m,) or (x >= k[None, :]).any():
            raise InputError("cards must give, per attribute, more codes than its largest code")
        self.strategy_, self.cards_ = strategy, k.astype(np.int64)
        self.pool_ = x
        self.modes_ = np.asarray([_mode(x[:, j], int(k[j])) for j in range(m)], dtype=np.int64)
        miss = x < 0
        dmiss = np.zeros(n, dtype=bool) if y is None else y < 0
        if strategy == "raise":
            count = count_missing(np.column_stack([miss, dmiss]), [*names, "decision"])
            if count is not None:
                raise InputError(missing_message(count, hint=strategy_hint()))
            return Completion(x.copy(), np.arange(n), 0)
        if strategy == "delete":
            rows = np.flatnonzero(~miss.any(axis=1) & ~dmiss)
            return Completion(x[rows], rows, 0)
        if dmiss.any():
            raise InputError(f"{int(dmiss.sum()):,} objects have no decision (the first: row "
                             f"{int(np.argmax(dmiss)) + 1}): only strategy 'delete' drops them")
        out = x.copy()
        if strategy == "keep":
            out[miss] = np.broadcast_to(self.cards_, x.shape)[miss]
            return Completion(out, np.arange(n), 0)
        self._check_fillable(miss, names)
        if strategy == "most_common":
            out[miss] = np.broadcast_to(self.modes_, x.shape)[miss]
        elif strategy == "concept_most_common":
            assert y is not None
            for c in np.unique(y).tolist():
                of = y == c
                for j in np.flatnonzero(miss[of].any(axis=0)).tolist():
                    mode = _mode(x[of, j], int(k[j]))
                    out[of & miss[:, j], j] = self.modes_[j] if mode < 0 else mode
        else:
            concept = y if strategy == "concept_closest_fit" else None
            _closest_fit(x, x, out, miss, concept, concept, self_pool=True)
        return Completion(out, np.arange(n), int(miss.sum()))

    def _check_fillable(self, miss: np.ndarray, names: Sequence[str]) -> None:
        empty = np.flatnonzero(miss.all(axis=0) & (miss.shape[0] > 0))
        if empty.size:
            raise InputError(f"column {names[int(empty[0])]!r}: every value is missing, so "
                             f"strategy {self.strategy_!r} has nothing to fill it with")

    def transform(self, codes: Any) -> np.ndarray:
        """Fill the missing codes of new objects (see the class docstring)."""
        if not hasattr(self, "strategy_"):
            raise ConfigError("this MissingValues is not fitted yet: call fit_complete() first")
        x = _as_codes(codes)
        if x.shape[1] != self.cards_.shape[0]:
            raise InputError(f"expected {self.cards_.shape[0]} attributes, got {x.shape[1]}")
        miss = x < 0
        out = x.copy()
        if not miss.any() or self.strategy_ == "delete":
            return out
        if self.strategy_ == "raise":
            count = count_missing(miss, [f"a{j}" for j in range(x.shape[1])])
            assert count is not None
            raise InputError(missing_message(count, hint=strategy_hint()))
        if self.strategy_ == "keep":
            out[miss] = np.broadcast_to(self.cards_, x.shape)[miss]
        elif self.strategy_.endswith("most_common"):
            out[miss] = np.broadcast_to(self.modes_, x.shape)[miss]
        else:
            _closest_fit(x, self.pool_, out, miss, None, None, self_pool=False)
        return out


def complete(
    codes: Any,
    decisions: Any = None,
    strategy: str = "most_common",
    *,
    cards: Sequence[int] | None = None,
    names: Sequence[str] | None = None,
) -> Completion:
    """Complete a matrix of codes (−1 = missing) by ``strategy``: see the module docstring.

    ``codes``: (n, m) integers; ``decisions``: n integer codes (needed by the ``concept_*``
    strategies; −1 = missing, which only ``delete`` accepts); ``cards``: codes per attribute
    (default: largest + 1; ``keep`` gives a missing cell of attribute j the code ``cards[j]``).
    Returns :class:`Completion` (codes, rows kept, cells filled)."""
    return MissingValues(strategy).fit_complete(codes, decisions, cards, names)


def _mode(col: np.ndarray, k: int) -> int:
    """The most common code ≥ 0 (the smallest on a tie); −1 if there is none."""
    known = col[col >= 0]
    if known.size == 0:
        return -1
    return int(np.argmax(np.bincount(known, minlength=k)))


def _closest_fit(
    queries: np.ndarray,
    pool: np.ndarray,
    out: np.ndarray,
    miss: np.ndarray,
    query_class: np.ndarray | None,
    pool_class: np.ndarray | None,
    *,
    self_pool: bool,
) -> None:
    """For every missing cell (i, j) of ``queries``, ``out[i, j]`` = the value of attribute j
    of the closest pool object with a known value of j (restricted to the same class when
    classes are given, falling back to all objects), ties to the earliest. The distance counts
    the attributes on which two objects differ or either is missing; with ``self_pool`` the
    queries are the pool and an object is not its own candidate."""
    n_pool, m = pool.shape
    pmiss = pool < 0
    todo = np.flatnonzero(miss.any(axis=1))
    big = m + 1
    block = max(1, (1 << 23) // max(1, n_pool * m))  # bounded memory: block × pool × m cells
    for s in range(0, todo.size, block):
        rows = todo[s : s + block]
        q = queries[rows]
        dist = ((q[:, None, :] != pool[None, :, :]) | (q[:, None, :] < 0) | pmiss[None]).sum(
            axis=2, dtype=np.int64)
        if self_pool:
            dist[np.arange(rows.size), rows] = big
        for k, i in enumerate(rows.tolist()):
            for j in np.flatnonzero(miss[i]).tolist():
                d = np.where(pmiss[:, j], big, dist[k])
                if query_class is not None and pool_class is not None:
                    same = np.where(pool_class == query_class[i], d, big)
                    if same.min() < big:
                        d = same
                best = int(np.argmin(d))
                if d[best] < big:
                    out[i, j] = pool[best, j]


__all__ = [
    "MISSING_LABEL",
    "R_NAMES",
    "STRATEGIES",
    "Completion",
    "MissingCount",
    "MissingValues",
    "check_strategy",
    "complete",
    "count_missing",
    "missing_message",
]

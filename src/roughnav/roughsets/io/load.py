"""Loading a table file: read, select columns, count or complete missing values, discretise,
encode; the pipeline behind ``DecisionTable.from_file`` and the commands."""

from __future__ import annotations

import os
from collections.abc import Callable, Iterable, Sequence
from typing import TYPE_CHECKING, Any, NamedTuple

import numpy as np

import roughnav.roughsets.io.read as tio  # the module, not the package (which imports this one)
from roughnav.errors import ConfigError, InputError
from roughnav.roughsets.labels import DECIMAL_RE, label_key

if TYPE_CHECKING:
    from roughnav.roughsets.preprocess.discretize import Discretizer



def select_columns(
    columns: Sequence[str],
    decision: str | None,
    conditions: Sequence[str] | None,
    where: str,
    count: str | None = None,
) -> tuple[list[str], str]:
    """Validate the column names and the choice of decision and conditions (the ``count``
    column, if any, is neither)."""
    tio.check_names(columns, where)
    seen = set(columns)
    if count is not None:
        if count not in seen:
            raise InputError(
                f"{where}count column {count!r} not found (columns: {', '.join(columns)})")
        if decision == count or (decision is None and columns[-1] == count):
            raise InputError(f"{where}column {count!r} cannot be both the count and the decision")
        if conditions is not None and count in [str(c).strip() for c in conditions]:
            raise InputError(f"{where}column {count!r} cannot be both the count and a condition")
        columns = [c for c in columns if c != count]
    if decision is None:
        decision = columns[-1]
    if decision not in seen:
        raise InputError(
            f"{where}decision column {decision!r} not found (columns: {', '.join(columns)})"
        )
    if conditions is None:
        conds = [c for c in columns if c != decision]
    else:
        conds = [str(c).strip() for c in conditions]
        dup = {c for c in conds if conds.count(c) > 1}
        if dup:
            raise InputError(f"{where}condition attribute {sorted(dup)[0]!r} listed twice")
        for c in conds:
            if c not in seen:
                raise InputError(
                    f"{where}condition column {c!r} not found (columns: {', '.join(columns)})"
                )
        if decision in conds:
            raise InputError(
                f"{where}attribute {decision!r} cannot be both a condition and the decision"
            )
    if not conds:
        raise InputError(f"{where}the table has no condition attributes")
    return conds, decision


class MissingReport(NamedTuple):
    """What a missing-value strategy did: how many cells were missing, per column, how many
    objects were dropped and how many cells filled."""

    strategy: str
    cells: int
    per_column: dict[str, int]
    dropped: int
    filled: int


class ReadReport(NamedTuple):
    """What reading did to a table: what the missing-value strategy did (None when nothing was
    missing); the discretiser used (None if none) and the columns it discretised; each object's
    count (a ``count`` column's values; None without one); the rows left out because their count
    is 0."""

    missing: MissingReport | None
    discretizer: Discretizer | None
    discretized: tuple[str, ...]
    counts: np.ndarray | None
    zero_counts: int = 0


class LoadedColumns(NamedTuple):
    """A table file as read, before it is a table: the encoded columns (decision last), the
    source's name and what reading did."""

    columns: list[tio.Column]
    source: str
    report: ReadReport


def load_columns(
    source: str | os.PathLike[str] | tio.Source,
    decision: str | None = None,
    conditions: Sequence[str] | None = None,
    *,
    na: Iterable[str] = tio.DEFAULT_NA,
    labels: str = "strings",
    comment: str | None = None,
    missing: str = "raise",
    discretizer: Discretizer | None = None,
    nominal: Sequence[str] = (),
    count: str | None = None,
    progress: Callable[[int, int], None] | None = None,
) -> LoadedColumns:
    """Read a table file (or columns already read, a :class:`~roughnav.roughsets.io.Source`)
    as :meth:`DecisionTable.from_file` does — read → discretised → encoded → completed — and say
    what was done to it.

    ``count``: a column holding how many objects each row stands for (non-negative integers; not
    a condition); rows with count 0 are left out. The counts come back in ``Loaded.counts``, one
    per object of the table; the table itself holds each row once (reducts and the core do not
    depend on multiplicities; the command line weights the reduced table and the rules' supports
    by them)."""
    from roughnav.roughsets.preprocess.missing import check_strategy

    missing = check_strategy(missing)
    src = source if isinstance(source, tio.Source) else tio.read_source(source, comment=comment)
    where = f"{src.name}: "
    conds, decision = select_columns(src.columns, decision, conditions, where, count)
    if not src.arrays or len(src.arrays[0]) == 0:
        raise InputError(f"{where}the table is empty (no objects)")
    index = {c: i for i, c in enumerate(src.columns)}
    na_set = set(na)
    total = len(conds) + 1 + (count is not None)
    done = [0]

    def encoded(c: str) -> tio.Column:
        col = tio.encode(src.arrays[index[c]], c, na=na_set, labels=labels, where=where,
                         place=src.place)
        tick()
        return col

    def tick() -> None:
        done[0] += 1
        if progress is not None:
            progress(done[0], total)

    dcol = encoded(decision)
    counts = None if count is None else _counts(src, count, where, na_set)
    keep, zero = None, 0
    if counts is not None and (counts == 0).any():
        keep = np.flatnonzero(counts > 0)
        zero = int(counts.size - keep.size)
        if keep.size == 0:
            raise InputError(f"{where}every row has count 0 (column {count!r}): no objects")
    numeric: dict[str, tio.Numbers] = {}
    if discretizer is not None:
        numeric = _numeric_columns(src, conds, index, discretizer, nominal, na_set, where)
        done[0] += len(numeric)
    cols = {c: encoded(c) for c in conds if c not in numeric}
    if numeric:
        if missing == "raise":  # refused before fitting, with every column's missing cells
            probe = {c: tio.Column(c, np.where(np.isnan(v.values), -1, 0), (0,), v.missing)
                     for c, v in numeric.items()}
            _missing_count([{**cols, **probe}[c] for c in conds] + [dcol], where, src.place,
                           na_set, missing, keep)
        assert discretizer is not None  # numeric columns are found only with one
        cols.update(_discretise(discretizer, numeric, dcol, keep))
    ordered = [cols[c] for c in conds] + [dcol]
    done_ = complete_columns(ordered, where, src.place, na_set, missing, keep)
    if counts is not None:
        counts = counts[done_.rows]
    return LoadedColumns(done_.columns, src.name, ReadReport(
        done_.report, discretizer if numeric else None, tuple(c for c in conds if c in numeric),
        counts, zero))


class Completed(NamedTuple):
    columns: list[tio.Column]
    report: MissingReport | None
    rows: np.ndarray


def _missing_count(
    cols: list[tio.Column],
    where: str,
    place: Callable[[int], str],
    na: Iterable[str],
    missing: str,
    keep: np.ndarray | None = None,
) -> Any:
    """The count of the missing cells of the columns (rows ``keep``; default all), None if
    there are none; refused in one line under strategy 'raise', and a missing decision under
    any strategy but 'delete'."""
    from roughnav.roughsets.preprocess import missing as mv

    rows = np.arange(cols[0].codes.shape[0]) if keep is None else keep
    mask = [(c.codes if keep is None else c.codes[keep]) < 0 for c in cols]
    if not any(m.any() for m in mask):
        return None
    count = mv.count_missing(np.column_stack(mask), [c.name for c in cols])
    assert count is not None  # some cell is missing (checked above)

    def at(i: int) -> str:
        return place(int(rows[i]))

    first = next(c for c in cols if c.name == count.first_column)
    what = "empty cell" if first.missing == "" else first.missing if first.missing in (
        "null", "NaN") else repr(first.missing)
    if missing == "raise":
        tokens = ", ".join("the empty cell" if t == "" else repr(t) for t in sorted(set(na)))
        hint = f"; missing-value tokens: {tokens} (--na){mv.strategy_hint()}"
        raise InputError(mv.missing_message(count, where=where, place=at, what=what, hint=hint))
    if mask[-1].any() and missing != "delete":
        k = int(mask[-1].sum())
        raise InputError(
            f"{where}{at(int(np.argmax(mask[-1])))}, column {cols[-1].name!r} (the decision): "
            f"missing value; {k:,} object{'s' if k > 1 else ''} without a decision: strategy "
            f"{missing!r} fills conditions only (--missing delete drops such objects)")
    return count


def complete_columns(
    cols: list[tio.Column],
    where: str,
    place: Callable[[int], str],
    na: Iterable[str],
    missing: str,
    keep: np.ndarray | None = None,
) -> Completed:
    """The encoded columns (decision last) after the missing-value strategy, on the
    rows ``keep`` (default: all)."""
    from roughnav.roughsets.preprocess import missing as mv

    strategy = mv.check_strategy(missing)
    count = _missing_count(cols, where, place, na, strategy, keep)
    rows = np.arange(cols[0].codes.shape[0]) if keep is None else keep
    if keep is not None:
        cols = _drop_unused([c._replace(codes=c.codes[keep]) for c in cols])
    if count is None:
        return Completed(cols, None, rows)
    conds = cols[:-1]
    if strategy == "keep":
        new = [_keep_missing(c, where) if (c.codes < 0).any() else c for c in conds]
        report = MissingReport(strategy, count.cells, count.per_column, 0, 0)
        return Completed([*new, cols[-1]], report, rows)
    codes = np.column_stack([c.codes for c in conds]).astype(np.int64)
    done = mv.complete(codes, cols[-1].codes, strategy, cards=[len(c.labels) for c in conds],
                       names=[c.name for c in conds])
    if done.rows.size == 0:
        raise InputError(f"{where}every object has a missing value: strategy 'delete' leaves "
                         "no objects")
    new = _drop_unused([c._replace(codes=done.codes[:, j]) for j, c in enumerate(conds)]
                       + [cols[-1]._replace(codes=cols[-1].codes[done.rows])])
    report = MissingReport(strategy, count.cells, count.per_column,
                           int(rows.size - done.rows.size), done.filled)
    return Completed(new, report, rows[done.rows])


def _keep_missing(col: tio.Column, where: str) -> tio.Column:
    """The column with its missing cells as the label MISSING_LABEL, in sorted label order."""
    from roughnav.roughsets.preprocess.missing import MISSING_LABEL

    if MISSING_LABEL in col.labels:
        raise InputError(
            f"{where}column {col.name!r} has the label {MISSING_LABEL!r} and also missing cells: "
            f"strategy 'keep' would merge them (declare {MISSING_LABEL!r} missing too: --na "
            f"{MISSING_LABEL!r})")
    labels = sorted([*col.labels, MISSING_LABEL], key=label_key)
    at = labels.index(MISSING_LABEL)
    codes = col.codes.astype(np.int64)
    codes = np.where(codes < 0, at, codes + (codes >= at))
    return tio.Column(col.name, codes, tuple(labels), None)


def _drop_unused(cols: list[tio.Column]) -> list[tio.Column]:
    """Each column recoded to the labels it still shows (deleting objects may remove some)."""
    out = []
    for c in cols:
        used = np.zeros(len(c.labels), dtype=bool)
        used[c.codes] = True
        if used.all():
            out.append(c)
            continue
        rank = np.cumsum(used) - 1
        out.append(tio.Column(c.name, rank[c.codes],
                              tuple(lab for lab, u in zip(c.labels, used, strict=True) if u), None))
    return out


def _counts(src: tio.Source, name: str, where: str, na: set[str]) -> np.ndarray:
    """The values of a count column: non-negative integers, none missing."""
    arr = src.arrays[src.columns.index(name)]
    col = tio.numbers(arr, name, na=na, where=where, place=src.place)
    if col is None:  # text: name the first cell that is no number
        text = tio.encode(arr, name, na=na, where=where, place=src.place)
        bad = [k for k, lab in enumerate(text.labels) if not DECIMAL_RE.fullmatch(str(lab))]
        i = int(np.argmax(np.isin(text.codes, bad) | (text.codes < 0)))
        value = "missing value" if text.codes[i] < 0 else f"{text.labels[int(text.codes[i])]!r}"
        raise InputError(f"{where}{src.place(i)}, column {name!r} (the count): {value} is not a "
                         "non-negative integer")
    v = col.values
    miss = np.isnan(v)
    if miss.any():
        i, k = int(np.argmax(miss)), int(miss.sum())
        raise InputError(f"{where}{src.place(i)}, column {name!r} (the count): missing value; "
                         f"{k:,} row{'s' if k > 1 else ''} without a count")
    bad_cells = (v < 0) | (v != np.floor(v))
    if bad_cells.any():
        i, k = int(np.argmax(bad_cells)), int(bad_cells.sum())
        raise InputError(f"{where}{src.place(i)}, column {name!r} (the count): {float(v[i]):g} "
                         f"is not a non-negative integer ({k:,} such row{'s' if k > 1 else ''})")
    return v.astype(np.int64)


def _numeric_columns(
    src: tio.Source,
    conds: list[str],
    index: dict[str, int],
    discretizer: Discretizer,
    nominal: Sequence[str],
    na: set[str],
    where: str,
) -> dict[str, tio.Numbers]:
    """The condition columns to discretise, as numbers: those the fitted cuts name, or (not yet
    fitted) every column whose known cells are all numbers, except the ``nominal`` ones."""
    for c in nominal:
        if c not in conds:
            raise InputError(f"{where}nominal column {c!r} is not a condition attribute "
                             f"(conditions: {', '.join(conds)})")
    fitted = getattr(discretizer, "cuts_", None) is not None
    wanted = list(discretizer.attributes_) if fitted else [c for c in conds if c not in nominal]
    out = {}
    for c in wanted:
        if c not in conds:
            raise InputError(f"{where}the cuts name attribute {c!r}, which is not a condition "
                             f"attribute of the table (conditions: {', '.join(conds)})")
        col = tio.numbers(src.arrays[index[c]], c, na=na, where=where, place=src.place)
        if col is None and fitted:
            raise InputError(f"{where}column {c!r} holds labels that are not numbers, but the "
                             "cuts discretise it")
        if col is not None:
            out[c] = col
    return out


def _discretise(
    discretizer: Discretizer,
    numeric: dict[str, tio.Numbers],
    dcol: tio.Column,
    keep: np.ndarray | None,
) -> dict[str, tio.Column]:
    """Fit (unless fitted; on the rows ``keep`` with a known decision) and apply the cuts: the
    numeric columns as interval labels (only the intervals that occur, in sorted label order),
    missing cells still missing."""
    from roughnav.roughsets.preprocess.discretize import Discretizer as _D

    names = list(numeric)
    x = np.column_stack([numeric[c].values for c in names])
    if getattr(discretizer, "cuts_", None) is None:
        fit_rows = dcol.codes >= 0
        if keep is not None:
            fit_rows &= np.isin(np.arange(fit_rows.size), keep)
        # fitted on a copy that leaves missing cells out; the caller's object gets the cuts
        fit = _D(discretizer.method, bins=discretizer.bins, max_cuts=discretizer.max_cuts,
                 missing="keep").fit(x[fit_rows], dcol.codes[fit_rows], names)
        discretizer.attributes_, discretizer.cuts_ = fit.attributes_, fit.cuts_
    apply = _D(discretizer.method, missing="keep")
    apply.attributes_, apply.cuts_ = tuple(discretizer.attributes_), tuple(discretizer.cuts_)
    codes = apply.transform(x)
    out = {}
    for j, c in enumerate(names):
        labels_all = apply.interval_labels(j)
        used = np.unique(codes[:, j][codes[:, j] >= 0])
        shown = sorted((labels_all[k] for k in used.tolist()), key=label_key)
        lookup = np.full(len(labels_all), -1, dtype=np.int64)
        for rank, lab in enumerate(shown):
            lookup[labels_all.index(lab)] = rank
        coded = np.where(codes[:, j] >= 0, lookup[np.maximum(codes[:, j], 0)], -1)
        out[c] = tio.Column(c, coded, tuple(shown), numeric[c].missing)
    return out


class FittedCuts(NamedTuple):
    """What :func:`fit_cuts` fitted: the discretiser (fitted in place), the numeric columns it
    cut (float values, NaN where missing), the condition columns kept as labels, and the number
    of objects fitted on (those with a known decision)."""

    discretizer: Discretizer
    numeric: dict[str, tio.Numbers]
    labels: dict[str, int]
    objects: int


def fit_cuts(
    path: str | os.PathLike[str],
    discretizer: Discretizer,
    decision: str | None = None,
    conditions: Sequence[str] | None = None,
    *,
    na: Iterable[str] = tio.DEFAULT_NA,
    comment: str | None = None,
    nominal: Sequence[str] = (),
) -> FittedCuts:
    """Fit ``discretizer`` on a table file's numeric condition columns (every condition column
    whose known cells are all numbers, except the ``nominal`` ones) and decision, as
    :meth:`DecisionTable.from_file` with a discretiser would; missing cells are left out of
    fitting, objects without a decision too. Nothing else is encoded or checked."""
    src = tio.read_source(path, comment=comment)
    where = f"{src.name}: "
    conds, decision = select_columns(src.columns, decision, conditions, where)
    if not src.arrays or len(src.arrays[0]) == 0:
        raise InputError(f"{where}the table is empty (no objects)")
    index = {c: i for i, c in enumerate(src.columns)}
    na_set = set(na)
    if getattr(discretizer, "cuts_", None) is not None:
        raise ConfigError("fit_cuts fits new cuts: give a Discretizer that is not fitted yet")
    numeric = _numeric_columns(src, conds, index, discretizer, nominal, na_set, where)
    if not numeric:
        raise InputError(f"{where}no condition column holds numbers only: nothing to discretise "
                         f"(conditions: {', '.join(conds)})")
    dcol = tio.encode(src.arrays[index[decision]], decision, na=na_set, where=where,
                      place=src.place)
    known = int((dcol.codes >= 0).sum())
    if known == 0:
        raise InputError(f"{where}every object's decision is missing: nothing to fit the cuts on")
    _discretise(discretizer, numeric, dcol, None)
    kept = {c: len(tio.encode(src.arrays[index[c]], c, na=na_set, where=where,
                              place=src.place).labels) for c in conds if c not in numeric}
    return FittedCuts(discretizer, numeric, kept, known)

"""Decision tables S = (U, C ∪ D, V, f): validated, label-encoded, immutable.

Values are discrete labels (ints or strings). Internally every attribute's labels are coded
0..k-1 in sorted label order (integers numerically, text by code point), so the algorithms work
on a small integer matrix while results are reported with the original names and labels.
Files and data frames are read by :mod:`roughnav.roughsets.io` (labels are the file's strings;
see there for the rules).
"""

from __future__ import annotations

import csv
import functools
import math
import os
import re
from collections.abc import Callable, Hashable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from roughnav.errors import InputError
from roughnav.roughsets import io as tio

Label = Hashable
_DECIMAL = re.compile(tio._DECIMAL)


def _sort_key(label: Label) -> tuple[int, Any]:
    # ints before strings, each in natural order, so codes follow the labels' own order
    return (0, label) if isinstance(label, int) else (1, str(label))


def _clean_cell(value: Any, column: str, row: int, where: str, na: set[str], labels: str) -> Label | None:
    """One Python cell of a column that mixes types: a label, or None for a missing value."""

    def bad(problem: str) -> InputError:
        return InputError(f"{where}row {row}, column {column!r}: {problem}")

    discretise = "attribute values must be discrete labels; discretise the column first"
    if value is None:
        return None
    if isinstance(value, bool | np.bool_):
        return int(value)
    if isinstance(value, int | np.integer):
        return int(value)
    if isinstance(value, float | np.floating):
        f = float(value)
        if math.isnan(f):
            return None
        if math.isinf(f) or not f.is_integer():
            raise bad(f"continuous value {f!r}: {discretise}")
        return int(f)
    if isinstance(value, str):
        text = value.strip(" \t\r")
        if text in na:
            return None
        if _DECIMAL.match(text):
            if labels == "numbers":
                f = float(text)
                if not f.is_integer():
                    raise bad(f"continuous value {text!r}: {discretise}")
                return int(f) if ("." in text or "e" in text.lower()) else int(text)
            if re.fullmatch(r"-?\d+", text) and str(int(text)) == text:  # canonical: lossless
                return int(text)
        return text
    raise bad(f"unsupported value type {type(value).__name__}")


def _python_column(col: list[Any], column: str, where: str, na: set[str], labels: str) -> tio.Column:
    """A column of mixed Python values, cell by cell (ints before strings in the label order)."""
    cells = [_clean_cell(v, column, r, where, na, labels) for r, v in enumerate(col, start=1)]
    present = sorted({c for c in cells if c is not None}, key=_sort_key)
    lookup = {lab: k for k, lab in enumerate(present)}
    codes = np.fromiter((-1 if c is None else lookup[c] for c in cells), dtype=np.int64, count=len(cells))
    first = next((v for v, c in zip(col, cells, strict=True) if c is None), None)
    missing = None if (codes >= 0).all() else ("NaN" if isinstance(first, float) else repr(first)
                                                if not isinstance(first, str) else first)
    return tio.Column(column, codes, tuple(present), missing)


def _select(
    columns: Sequence[str], decision: str | None, conditions: Sequence[str] | None, where: str
) -> tuple[list[str], str]:
    """Validate the column names and the choice of decision and conditions."""
    tio._check_names(columns, where)
    seen = set(columns)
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


@dataclass(frozen=True, eq=False)
class DecisionTable:
    """A decision table with named condition attributes and one decision attribute.

    Build it with :meth:`from_rows`, :meth:`from_csv` or :meth:`from_dataframe`.

    Attributes
    ----------
    conditions : tuple of condition attribute names, in column order.
    decision : the decision attribute's name.
    codes : (n_objects, n_conditions) int array of label codes.
    dcodes : (n_objects,) int array of decision codes.
    labels : per condition attribute, its labels in code order.
    dlabels : the decision's labels in code order.
    """

    conditions: tuple[str, ...]
    decision: str
    codes: np.ndarray
    dcodes: np.ndarray
    labels: tuple[tuple[Label, ...], ...]
    dlabels: tuple[Label, ...]
    source: str | None = field(default=None, compare=False)

    # ---------------------------------------------------------------- construction
    @classmethod
    def from_rows(
        cls,
        rows: Iterable[Sequence[Any] | Mapping[str, Any]],
        columns: Sequence[str] | None = None,
        decision: str | None = None,
        conditions: Sequence[str] | None = None,
        *,
        source: str | None = None,
        na: Iterable[str] = tio.DEFAULT_NA,
        labels: str = "strings",
    ) -> DecisionTable:
        """Rows as sequences (with ``columns``) or as mappings (column -> value).

        ``decision`` defaults to the last column; ``conditions`` to all other columns. Text
        cells follow the same label rules as files (:mod:`roughnav.roughsets.io`); ``None``,
        NaN and the ``na`` tokens are missing values, which are refused.
        """
        where = f"{source}: " if source else ""
        rows = list(rows)
        if columns is None:
            if rows and isinstance(rows[0], Mapping):
                columns = list(rows[0].keys())
            else:
                raise InputError(f"{where}column names are required for rows given as sequences")
        columns = [str(c).strip() for c in columns]
        conds, decision = _select(columns, decision, conditions, where)
        if not rows:
            raise InputError(f"{where}the table is empty (no objects)")
        index = {c: i for i, c in enumerate(columns)}
        wanted = [*conds, decision]
        raw: list[list[Any]] = [[] for _ in wanted]
        for r, row in enumerate(rows, start=1):
            if isinstance(row, Mapping):
                for j, c in enumerate(wanted):
                    raw[j].append(row.get(c))
            else:
                if len(row) != len(columns):
                    raise InputError(
                        f"{where}row {r} has {len(row)} values, expected {len(columns)}"
                    )
                for j, c in enumerate(wanted):
                    raw[j].append(row[index[c]])
        na_set = set(na)
        cols = []
        for col, c in zip(raw, wanted, strict=True):
            arr = tio.python_column(col)
            if arr is None:
                cols.append(_python_column(col, c, where, na_set, labels))
            else:
                cols.append(tio.encode(arr, c, na=na_set, labels=labels, where=where,
                                       place=lambda i: f"row {i + 1}"))
        return cls._from_encoded(conds, decision, cols, source, where, lambda i: f"row {i + 1}", na_set)

    @classmethod
    def from_arrays(
        cls,
        codes: np.ndarray,
        decisions: np.ndarray,
        conditions: Sequence[str] | None = None,
        decision: str = "d",
    ) -> DecisionTable:
        """From an integer matrix (objects × attributes) and an integer decision vector."""
        x = np.asarray(codes)
        y = np.asarray(decisions)
        if x.ndim != 2 or y.ndim != 1 or x.shape[0] != y.shape[0]:
            raise InputError("from_arrays needs an (n, m) matrix and an (n,) decision vector")
        if not (np.issubdtype(x.dtype, np.integer) and np.issubdtype(y.dtype, np.integer)):
            raise InputError(
                "from_arrays needs integer arrays (discretise continuous values first)"
            )
        if x.shape[0] == 0:
            raise InputError("the table is empty (no objects)")
        names = list(conditions) if conditions is not None else [f"a{j}" for j in range(x.shape[1])]
        if len(names) != x.shape[1] or len(set(names)) != len(names) or decision in names:
            raise InputError(
                "from_arrays: condition names must be distinct, one per column, "
                "and differ from the decision's"
            )
        cols = [x[:, j] for j in range(x.shape[1])] + [y]
        coded, labels = [], []
        for col in cols:
            uniq, inv = np.unique(col, return_inverse=True)
            coded.append(inv.astype(np.int64).reshape(-1))
            labels.append(tuple(int(v) for v in uniq))
        codes_ = np.ascontiguousarray(np.stack(coded[:-1], axis=1))
        codes_.setflags(write=False)
        coded[-1].setflags(write=False)
        return cls(tuple(names), decision, codes_, coded[-1], tuple(labels[:-1]), labels[-1])

    @classmethod
    def _from_encoded(
        cls,
        conditions: Sequence[str],
        decision: str,
        cols: list[tio.Column],
        source: str | None,
        where: str,
        place: Callable[[int], str],
        na: Iterable[str],
    ) -> DecisionTable:
        for col in cols:
            if col.missing is not None or (col.codes < 0).any():
                raise tio.missing_error(col, where, place, na)
        # narrow codes are interleaved (cheap), then widened in one contiguous pass
        codes = np.column_stack([col.codes for col in cols[:-1]]).astype(np.int64)
        codes.setflags(write=False)
        dcodes = np.ascontiguousarray(cols[-1].codes, dtype=np.int64)
        dcodes.setflags(write=False)
        return cls(
            conditions=tuple(conditions),
            decision=decision,
            codes=codes,
            dcodes=dcodes,
            labels=tuple(col.labels for col in cols[:-1]),
            dlabels=cols[-1].labels,
            source=source,
        )

    @classmethod
    def _from_source(
        cls,
        src: tio.Source,
        decision: str | None,
        conditions: Sequence[str] | None,
        na: Iterable[str],
        labels: str,
        progress: Callable[[int, int], None] | None = None,
    ) -> DecisionTable:
        where = f"{src.name}: "
        conds, decision = _select(src.columns, decision, conditions, where)
        if not src.arrays or len(src.arrays[0]) == 0:
            raise InputError(f"{where}the table is empty (no objects)")
        index = {c: i for i, c in enumerate(src.columns)}
        wanted = [*conds, decision]
        na_set = set(na)
        cols = []
        for k, c in enumerate(wanted):
            cols.append(tio.encode(src.arrays[index[c]], c, na=na_set, labels=labels, where=where,
                                   place=src.place))
            if progress is not None:
                progress(k + 1, len(wanted))
        return cls._from_encoded(conds, decision, cols, src.name, where, src.place, na_set)

    @classmethod
    def from_file(
        cls,
        path: str | os.PathLike[str],
        decision: str | None = None,
        conditions: Sequence[str] | None = None,
        *,
        na: Iterable[str] = tio.DEFAULT_NA,
        labels: str = "strings",
        comment: str | None = None,
        progress: Callable[[int, int], None] | None = None,
    ) -> DecisionTable:
        """Read a table file: CSV with a header row (comma, semicolon or tab separated), Parquet
        (``.parquet``) or Feather/Arrow IPC (``.feather``, ``.arrow``); the format is told by
        the file's first bytes, else its suffix.

        ``na``: the cells that mean "missing" (default: the empty cell only); ``labels``:
        "strings" (the file's text; canonical integers as ints) or "numbers" (every all-numeric
        column as numbers); ``comment``: a prefix marking comment lines (default: none).
        ``progress(done, total)`` is called as columns are encoded.
        """
        src = tio.read_source(path, comment=comment)
        return cls._from_source(src, decision, conditions, na, labels, progress)

    # the name users of earlier versions know: the same reader
    from_csv = from_file

    @classmethod
    def from_dataframe(
        cls,
        df: Any,
        decision: str | None = None,
        conditions: Sequence[str] | None = None,
        *,
        na: Iterable[str] = tio.DEFAULT_NA,
        labels: str = "strings",
    ) -> DecisionTable:
        """From a pandas or polars DataFrame or a pyarrow Table (neither pandas nor polars is a
        dependency), column by column through Arrow; any other object with ``columns`` and
        ``itertuples`` is read row by row."""
        src = tio.frame_source(df)
        if src is not None:
            return cls._from_source(src, decision, conditions, na, labels)
        try:
            columns = [str(c) for c in df.columns]
            rows = [tuple(r) for r in df.itertuples(index=False, name=None)]
        except AttributeError:
            raise InputError("from_dataframe needs a pandas or polars DataFrame") from None
        return cls.from_rows(rows, columns=columns, decision=decision, conditions=conditions,
                             na=na, labels=labels)

    def to_csv(self, path: str | os.PathLike[str]) -> None:
        """Write the table as CSV (header row; labels as text) so that :meth:`from_csv` reads it
        back unchanged; written to a temporary name and renamed."""
        from roughnav.fileio import atomic_open

        with atomic_open(path, "w", encoding="utf-8", newline="") as fh:
            w = csv.writer(fh, lineterminator="\n")
            w.writerow([*self.conditions, self.decision])
            cols = [np.asarray(lab, dtype=object)[self.codes[:, j]] for j, lab in enumerate(self.labels)]
            dec = np.asarray(self.dlabels, dtype=object)[self.dcodes]
            for i in range(self.n_objects):
                w.writerow([*(c[i] for c in cols), dec[i]])

    # ---------------------------------------------------------------- views
    @functools.cached_property
    def cards(self) -> np.ndarray:
        """Number of distinct values of each condition attribute."""
        return np.asarray([len(v) for v in self.labels], dtype=np.int64)

    @functools.cached_property
    def columns_t(self) -> np.ndarray:
        """The codes transposed (one contiguous row per attribute) in the narrowest integer
        type: what the compiled passes read, made once per table."""
        small = np.int8 if self.cards.max(initial=0) <= 127 else np.int32
        return np.ascontiguousarray(self.codes.T, dtype=small)

    @property
    def n_objects(self) -> int:
        return int(self.codes.shape[0])

    def __len__(self) -> int:
        return self.n_objects

    def index_of(self, names: Iterable[str]) -> list[int]:
        """Column indices of condition attributes given by name."""
        pos = {a: i for i, a in enumerate(self.conditions)}
        out = []
        for a in names:
            if a not in pos:
                raise InputError(
                    f"unknown condition attribute {a!r} (have: {', '.join(self.conditions)})"
                )
            out.append(pos[a])
        return out

    def value(self, obj: int, attr: int) -> Label:
        return self.labels[attr][int(self.codes[obj, attr])]

    def row(self, obj: int) -> dict[str, Label]:
        out = {a: self.labels[j][int(self.codes[obj, j])] for j, a in enumerate(self.conditions)}
        out[self.decision] = self.dlabels[int(self.dcodes[obj])]
        return out

    def rows(self) -> list[dict[str, Label]]:
        return [self.row(i) for i in range(self.n_objects)]

    def code_of(self, attr: int, label: Label) -> int | None:
        """Code of a label of condition attribute ``attr``; None if the table never shows it."""
        try:
            return self.labels[attr].index(label)
        except ValueError:
            return None

    def project(self, attributes: Sequence[str]) -> DecisionTable:
        """The table restricted to some condition attributes (duplicates kept)."""
        cols = self.index_of(attributes)
        codes = np.ascontiguousarray(self.codes[:, cols])
        codes.setflags(write=False)
        return DecisionTable(
            conditions=tuple(attributes),
            decision=self.decision,
            codes=codes,
            dcodes=self.dcodes,
            labels=tuple(self.labels[c] for c in cols),
            dlabels=self.dlabels,
            source=self.source,
        )

    def merged_rows(
        self, attributes: Sequence[str] | None = None
    ) -> list[tuple[dict[str, Label], int]]:
        """Distinct rows over ``attributes`` + decision, in first-appearance order, with counts
        (how the paper turns Table 1 into Table 2)."""
        cols = (
            self.index_of(attributes)
            if attributes is not None
            else list(range(len(self.conditions)))
        )
        names = [self.conditions[c] for c in cols]
        order: dict[tuple[int, ...], int] = {}
        for i in range(self.n_objects):
            key = (*(int(self.codes[i, c]) for c in cols), int(self.dcodes[i]))
            order[key] = order.get(key, 0) + 1
        out = []
        for key, count in order.items():
            row = {
                a: self.labels[c][key[k]] for k, (a, c) in enumerate(zip(names, cols, strict=True))
            }
            row[self.decision] = self.dlabels[key[-1]]
            out.append((row, count))
        return out

    def __repr__(self) -> str:
        return (
            f"DecisionTable({self.n_objects} objects, conditions={list(self.conditions)}, "
            f"decision={self.decision!r})"
        )

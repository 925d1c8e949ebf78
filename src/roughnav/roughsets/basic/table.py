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
import os
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, NamedTuple

import numpy as np

from roughnav.errors import InputError
from roughnav.roughsets.io import read as tio
from roughnav.roughsets.io.load import ReadReport, complete_columns, load_columns, select_columns
from roughnav.roughsets.labels import Label, cell_label, label_key

if TYPE_CHECKING:
    from roughnav.roughsets.preprocess.discretize import Discretizer



def _python_column(col: list[Any], column: str, where: str, na: set[str], labels: str) -> tio.Column:
    """A column of mixed Python values, cell by cell (ints before strings in the label order)."""
    cells = [cell_label(v, column, r, where, na, labels) for r, v in enumerate(col, start=1)]
    present = sorted({c for c in cells if c is not None}, key=label_key)
    lookup = {lab: k for k, lab in enumerate(present)}
    codes = np.fromiter((-1 if c is None else lookup[c] for c in cells), dtype=np.int64, count=len(cells))
    first = next((v for v, c in zip(col, cells, strict=True) if c is None), None)
    missing = None if (codes >= 0).all() else ("NaN" if isinstance(first, float) else repr(first)
                                                if not isinstance(first, str) else first)
    return tio.Column(column, codes, tuple(present), missing)


def _check_codes(col: np.ndarray, k: int, name: str) -> None:
    if col.size and (int(col.min()) < 0 or int(col.max()) >= k):
        bad = int(col[(col < 0) | (col >= k)][0])
        raise InputError(f"DecisionTable: attribute {name!r} has code {bad}, outside its {k} "
                         f"labels (codes 0..{k - 1})")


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

    def __post_init__(self) -> None:
        """Check what the compiled kernels rely on, whoever built the table: integer codes,
        each within its attribute's labels (a code outside them indexes past a kernel's arrays:
        a segfault), one decision per object. Codes are stored as read-only int64."""
        codes, dcodes = np.asarray(self.codes), np.asarray(self.dcodes)
        if codes.ndim != 2 or dcodes.ndim != 1 or codes.shape[0] != dcodes.shape[0]:
            raise InputError("DecisionTable needs an (objects x conditions) code matrix and one "
                             f"decision code per object (got shapes {codes.shape} and "
                             f"{dcodes.shape})")
        for what, arr in (("condition", codes), ("decision", dcodes)):
            if not (np.issubdtype(arr.dtype, np.integer) or np.issubdtype(arr.dtype, np.bool_)):
                raise InputError(f"DecisionTable: {what} codes must be integers (got "
                                 f"{arr.dtype}); encode labels with from_rows or from_arrays")
        if len(self.conditions) != codes.shape[1] or len(self.labels) != codes.shape[1]:
            raise InputError(f"DecisionTable: {codes.shape[1]} code columns, "
                             f"{len(self.conditions)} condition names and {len(self.labels)} "
                             "label tuples")
        if codes.size:  # one pass over the matrix; the column is found only when one is bad
            cards = np.asarray([len(lab) for lab in self.labels], dtype=np.int64)
            bad = (codes.min(axis=0) < 0) | (codes.max(axis=0) >= cards)
            for j in np.flatnonzero(bad).tolist():
                _check_codes(codes[:, j], int(cards[j]), self.conditions[j])
        _check_codes(dcodes, len(self.dlabels), self.decision)
        for name, arr in (("codes", codes), ("dcodes", dcodes)):
            if arr.dtype != np.int64 or not arr.flags.c_contiguous or arr.flags.writeable:
                arr = np.ascontiguousarray(arr, dtype=np.int64)
                arr.setflags(write=False)
                object.__setattr__(self, name, arr)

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
        missing: str = "raise",
    ) -> DecisionTable:
        """Rows as sequences (with ``columns``) or as mappings (column -> value).

        ``decision`` defaults to the last column; ``conditions`` to all other columns. Text
        cells follow the same label rules as files (:mod:`roughnav.roughsets.io`); ``None``,
        NaN, ``pd.NA`` and the ``na`` tokens are missing values, handled by ``missing`` (a
        strategy of :mod:`roughnav.roughsets.missing`; default: refused).
        """
        where = f"{source}: " if source else ""
        rows = list(rows)
        if columns is None:
            if rows and isinstance(rows[0], Mapping):
                columns = list(rows[0].keys())
            else:
                raise InputError(f"{where}column names are required for rows given as sequences")
        columns = [str(c).strip() for c in columns]
        conds, decision = select_columns(columns, decision, conditions, where)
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
        return cls._from_complete(
            complete_columns(cols, where, lambda i: f"row {i + 1}", na_set, missing).columns, source)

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
    def _from_complete(cls, cols: list[tio.Column], source: str | None) -> DecisionTable:
        """From encoded columns without missing cells, the decision last."""
        # narrow codes are interleaved (cheap), then widened in one contiguous pass
        codes = np.column_stack([col.codes for col in cols[:-1]]).astype(np.int64)
        codes.setflags(write=False)
        dcodes = np.ascontiguousarray(cols[-1].codes, dtype=np.int64)
        dcodes.setflags(write=False)
        return cls(
            conditions=tuple(col.name for col in cols[:-1]),
            decision=cols[-1].name,
            codes=codes,
            dcodes=dcodes,
            labels=tuple(col.labels for col in cols[:-1]),
            dlabels=cols[-1].labels,
            source=source,
        )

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
        missing: str = "raise",
        discretizer: Discretizer | None = None,
        nominal: Sequence[str] = (),
        progress: Callable[[int, int], None] | None = None,
    ) -> DecisionTable:
        """Read a table file: CSV with a header row (comma, semicolon or tab separated), Parquet
        (``.parquet``) or Feather/Arrow IPC (``.feather``, ``.arrow``); the format is told by
        the file's first bytes, else its suffix.

        ``na``: the cells that mean "missing" (default: the empty cell only); ``labels``:
        "strings" (the file's text; canonical integers as ints) or "numbers" (every all-numeric
        column as numbers); ``comment``: a prefix marking comment lines (default: none);
        ``missing``: what to do with missing values (:data:`missing.STRATEGIES`; default
        "raise"); ``discretizer``: a :class:`~roughnav.roughsets.discretize.Discretizer` for the
        numeric condition columns — fitted here on every condition column whose known cells are
        all numbers, except those named in ``nominal``, if it is not fitted yet (it is fitted in
        place: save its cuts with ``to_json``), or applied to the columns its cuts name.
        ``progress(done, total)`` is called as columns are encoded. See :func:`load_table`.
        """
        return load_table(path, decision, conditions, na=na, labels=labels, comment=comment,
                          missing=missing, discretizer=discretizer, nominal=nominal,
                          progress=progress).table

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
        missing: str = "raise",
        discretizer: Discretizer | None = None,
        nominal: Sequence[str] = (),
    ) -> DecisionTable:
        """From a pandas or polars DataFrame or a pyarrow Table (neither pandas nor polars is a
        dependency), column by column through Arrow; any other object with ``columns`` and
        ``itertuples`` is read row by row. ``None``, NaN, ``pd.NA`` and the ``na`` tokens are
        missing values; pandas Interval values (``pd.cut``, ``pd.qcut``) are labels, their text
        ``(4.3, 5.1]``. Other options as :meth:`from_file`."""
        src = tio.frame_source(df)
        if src is not None:
            return load_table(src, decision, conditions, na=na, labels=labels, missing=missing,
                              discretizer=discretizer, nominal=nominal).table
        if discretizer is not None:
            raise InputError("from_dataframe discretises pandas, polars and pyarrow tables only")
        try:
            columns = [str(c) for c in df.columns]
            rows = [tuple(r) for r in df.itertuples(index=False, name=None)]
        except AttributeError:
            raise InputError("from_dataframe needs a pandas or polars DataFrame") from None
        return cls.from_rows(rows, columns=columns, decision=decision, conditions=conditions,
                             na=na, labels=labels, missing=missing)

    def to_csv(self, path: str | os.PathLike[str]) -> None:
        """Write the table as CSV (header row; labels as text) so that :meth:`from_csv` reads it
        back unchanged — except a column that mixes integer and text labels: a CSV cell has no
        type, so there the integers come back as their text (``0`` as ``"0"``) and the codes
        follow the text order (write Parquet through pyarrow to keep the types). Written to a
        temporary name and renamed."""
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


# ---------------------------------------------------------------------------------- the pipeline


class Loaded(NamedTuple):
    """A table as read, and what reading did to it."""

    table: DecisionTable
    report: ReadReport


def load_table(
    source: str | os.PathLike[str] | tio.Source,
    decision: str | None = None,
    conditions: Sequence[str] | None = None,
    **options: Any,
) -> Loaded:
    """Read a table file (or columns already read, a :class:`~roughnav.roughsets.io.read.Source`)
    as :meth:`DecisionTable.from_file` does and say what was done to it; the options are
    :func:`roughnav.roughsets.io.load.load_columns`'s."""
    got = load_columns(source, decision, conditions, **options)
    return Loaded(DecisionTable._from_complete(got.columns, got.source), got.report)

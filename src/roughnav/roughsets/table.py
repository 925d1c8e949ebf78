"""Decision tables S = (U, C ∪ D, V, f): validated, label-encoded, immutable.

Values are discrete labels (ints or strings). Internally every attribute's labels are coded
0..k-1 in sorted label order, so the algorithms work on a small integer matrix while results are
reported with the original names and labels.
"""

from __future__ import annotations

import csv
import functools
import math
import os
from collections.abc import Hashable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from roughnav.errors import InputError

Label = Hashable

_MISSING_STRINGS = frozenset({"", "na", "nan", "null", "none", "?"})


def _sort_key(label: Label) -> tuple[int, Any]:
    # ints before strings, each in natural order, so codes follow the labels' own order
    return (0, label) if isinstance(label, int) else (1, str(label))


def _clean_cell(value: Any, column: str, row: int, where: str) -> Label:
    """Turn one raw cell into a discrete label, or raise naming the place."""

    def bad(problem: str) -> InputError:
        return InputError(f"{where}row {row}, column {column!r}: {problem}")

    discretise = "attribute values must be discrete labels; discretise the column first"
    if value is None:
        raise bad("missing value")
    if isinstance(value, bool | np.bool_):
        return int(value)
    if isinstance(value, int | np.integer):
        return int(value)
    if isinstance(value, float | np.floating):
        f = float(value)
        if math.isnan(f):
            raise bad("missing value (NaN)")
        if math.isinf(f) or not f.is_integer():
            raise bad(f"continuous value {f!r}: {discretise}")
        return int(f)
    if isinstance(value, str):
        text = value.strip()
        if text.lower() in _MISSING_STRINGS:
            raise bad(f"missing value ({value!r})")
        try:
            return int(text)
        except ValueError:
            pass
        try:
            f = float(text)
        except ValueError:
            return text
        if math.isnan(f):
            raise bad(f"missing value ({value!r})")
        if math.isinf(f) or not f.is_integer():
            raise bad(f"continuous value {text!r}: {discretise}")
        return int(f)
    raise bad(f"unsupported value type {type(value).__name__}")


def _clean_column(col: list[Any], column: str, where: str) -> list[Label]:
    """Clean a whole column; a vectorised path for plain integer columns, else cell by cell."""
    try:
        arr = np.asarray(col)
        if arr.dtype.kind in "iu":
            return arr.astype(np.int64).tolist()
        if arr.dtype.kind == "U" and arr.size:
            ints = arr.astype(np.int64)  # raises on anything but integer text
            return ints.tolist()
    except (ValueError, TypeError, OverflowError):
        pass
    return [_clean_cell(v, column, r, where) for r, v in enumerate(col, start=1)]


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
    ) -> DecisionTable:
        """Rows as sequences (with ``columns``) or as mappings (column -> value).

        ``decision`` defaults to the last column; ``conditions`` to all other columns.
        """
        where = f"{source}: " if source else ""
        rows = list(rows)
        if columns is None:
            if rows and isinstance(rows[0], Mapping):
                columns = list(rows[0].keys())
            else:
                raise InputError(f"{where}column names are required for rows given as sequences")
        columns = [str(c).strip() for c in columns]
        if not columns:
            raise InputError(f"{where}the table has no columns")
        for i, c in enumerate(columns):
            if c == "":
                raise InputError(f"{where}column {i + 1} has an empty name")
        seen: set[str] = set()
        for c in columns:
            if c in seen:
                raise InputError(f"{where}duplicate column {c!r}")
            seen.add(c)
        if decision is None:
            decision = columns[-1]
        if decision not in seen:
            raise InputError(
                f"{where}decision column {decision!r} not found (columns: {', '.join(columns)})"
            )
        if conditions is None:
            conditions = [c for c in columns if c != decision]
        else:
            conditions = [str(c).strip() for c in conditions]
            dup = {c for c in conditions if conditions.count(c) > 1}
            if dup:
                raise InputError(f"{where}condition attribute {sorted(dup)[0]!r} listed twice")
            for c in conditions:
                if c not in seen:
                    raise InputError(
                        f"{where}condition column {c!r} not found (columns: {', '.join(columns)})"
                    )
            if decision in conditions:
                raise InputError(
                    f"{where}attribute {decision!r} cannot be both a condition and the decision"
                )
        if not conditions:
            raise InputError(f"{where}the table has no condition attributes")
        if not rows:
            raise InputError(f"{where}the table is empty (no objects)")

        index = {c: i for i, c in enumerate(columns)}
        wanted = [*conditions, decision]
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
        cells = [_clean_column(col, c, where) for col, c in zip(raw, wanted, strict=True)]
        return cls._from_columns(conditions, decision, cells, source)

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
    def _from_columns(
        cls,
        conditions: Sequence[str],
        decision: str,
        cells: list[list[Label]],
        source: str | None,
    ) -> DecisionTable:
        n = len(cells[0])
        coded = []
        all_labels = []
        for col in cells:
            labels = sorted(set(col), key=_sort_key)
            lookup = {lab: k for k, lab in enumerate(labels)}
            coded.append(np.fromiter((lookup[v] for v in col), dtype=np.int64, count=n))
            all_labels.append(tuple(labels))
        codes = np.ascontiguousarray(np.stack(coded[:-1], axis=1))
        codes.setflags(write=False)
        dcodes = coded[-1]
        dcodes.setflags(write=False)
        return cls(
            conditions=tuple(conditions),
            decision=decision,
            codes=codes,
            dcodes=dcodes,
            labels=tuple(all_labels[:-1]),
            dlabels=all_labels[-1],
            source=source,
        )

    @classmethod
    def from_csv(
        cls,
        path: str | os.PathLike[str],
        decision: str | None = None,
        conditions: Sequence[str] | None = None,
    ) -> DecisionTable:
        """Read a CSV file with a header row (comma, semicolon or tab separated)."""
        p = Path(path)
        name = str(path)
        try:
            raw = p.read_bytes()
        except FileNotFoundError:
            raise InputError(f"{name}: file not found") from None
        except IsADirectoryError:
            raise InputError(f"{name}: is a directory, not a CSV file") from None
        except OSError as err:
            raise InputError(f"{name}: cannot read ({err.strerror})") from None
        if b"\x00" in raw:
            raise InputError(f"{name}: not a text CSV file (contains NUL bytes)")
        try:
            text = raw.decode("utf-8-sig")
        except UnicodeDecodeError as err:
            raise InputError(f"{name}: not UTF-8 text (byte {err.start})") from None
        lines = [ln for ln in text.splitlines() if ln.strip() and not ln.lstrip().startswith("#")]
        if not lines:
            raise InputError(f"{name}: empty file (no header row)")
        try:
            dialect = csv.Sniffer().sniff(lines[0], delimiters=",;\t")
            delimiter = dialect.delimiter
        except csv.Error:
            delimiter = ","
        try:
            records = list(csv.reader(lines, delimiter=delimiter, strict=True))
        except csv.Error as err:
            raise InputError(f"{name}: malformed CSV ({err})") from None
        header, body = records[0], records[1:]
        for r, rec in enumerate(body, start=2):
            if len(rec) != len(header):
                raise InputError(
                    f"{name}: line {r} has {len(rec)} fields, the header has {len(header)}"
                )
        return cls.from_rows(
            body, columns=header, decision=decision, conditions=conditions, source=name
        )

    @classmethod
    def from_dataframe(
        cls,
        df: Any,
        decision: str | None = None,
        conditions: Sequence[str] | None = None,
    ) -> DecisionTable:
        """From a pandas DataFrame (pandas is not a dependency; any object with ``columns`` and
        ``itertuples`` works)."""
        try:
            columns = [str(c) for c in df.columns]
            rows = [tuple(r) for r in df.itertuples(index=False, name=None)]
        except AttributeError:
            raise InputError("from_dataframe needs a pandas DataFrame") from None
        return cls.from_rows(rows, columns=columns, decision=decision, conditions=conditions)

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

"""Reading decision tables: CSV through pyarrow's compiled reader, Parquet, Feather/Arrow IPC, and
pandas, polars or pyarrow tables; every column becomes integer codes without a Python object
per cell.

Labels are the file's strings. A column whose every cell is a canonical integer (``str(int(s))
== s``: ``7``, ``-3``, not ``07``, ``+7``, ``7.0``) is read as integers, which loses nothing;
any other text stays exactly as written (``01``, ``001``, ``1`` and ``1.0`` are four labels).
``labels="numbers"`` reads every all-numeric column as numbers instead (then ``01``, ``1`` and
``1.0`` are the one label 1). Cells are stripped of surrounding spaces. ``none``, ``na``,
``null`` or ``#…`` are ordinary labels; the missing-value tokens are an explicit set (``na``,
default: the empty cell only), and a line is a comment only when a ``comment`` prefix is given.
A column of numbers with a fractional part is refused ("discretise the column first").

Every failure is one :class:`~roughnav.errors.InputError` line naming the file, the physical
line (blank lines counted) or row, the column and the bad value.
"""

from __future__ import annotations

import contextlib
import csv
import io
import os
import stat
from collections.abc import Callable, Iterable, Sequence
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

from roughnav.errors import InputError

#: Cells that mean "missing" unless the caller says otherwise: the empty cell only.
DEFAULT_NA: frozenset[str] = frozenset({""})
LABEL_MODES = ("strings", "numbers")
#: Files larger than this are refused before reading (a CSV this size would not fit in memory).
MAX_BYTES = 8 << 30
_DECIMAL = r"^[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?$"
_PARQUET_SUFFIXES = (".parquet", ".pq")
_ARROW_SUFFIXES = (".feather", ".arrow", ".ipc", ".arrows")


class Column(NamedTuple):
    """One attribute as codes: ``codes[i]`` indexes ``labels`` (sorted), −1 marks a missing cell;
    the narrowest signed integer type that holds them. ``missing`` is the text of the first
    missing cell (None if there is none)."""

    name: str
    codes: np.ndarray
    labels: tuple[Any, ...]
    missing: str | None


class Source(NamedTuple):
    """What was read: column names, their Arrow arrays, and how to name the place of row i."""

    name: str
    columns: list[str]
    arrays: list[Any]
    place: Callable[[int], str]


def _pa():  # type: ignore[no-untyped-def]
    import pyarrow as pa

    return pa


# ---------------------------------------------------------------------------------- files
def read_source(
    path: str | os.PathLike[str],
    *,
    comment: str | None = None,
    max_bytes: int = MAX_BYTES,
) -> Source:
    """Read a CSV, Parquet or Feather/Arrow file into Arrow columns (CSV cells as text)."""
    name = str(path)
    p = Path(path)
    try:
        st = p.stat()
    except FileNotFoundError:
        raise InputError(f"{name}: file not found") from None
    except OSError as err:
        raise InputError(f"{name}: cannot read ({err.strerror})") from None
    if stat.S_ISDIR(st.st_mode):
        raise InputError(f"{name}: is a directory, not a table file")
    if not stat.S_ISREG(st.st_mode):  # /dev/zero, a pipe or a socket would never end
        raise InputError(f"{name}: not a regular file (a device, pipe or socket); save it to a file first")
    if st.st_size > max_bytes:
        raise InputError(f"{name}: {st.st_size:,} bytes, more than the limit of {max_bytes:,}")
    try:
        with open(p, "rb") as fh:
            raw = fh.read(max_bytes + 1)
    except OSError as err:
        raise InputError(f"{name}: cannot read ({err.strerror})") from None
    if len(raw) > max_bytes:  # grew while we looked
        raise InputError(f"{name}: more than the limit of {max_bytes:,} bytes")
    suffix = p.suffix.lower()
    if raw[:4] == b"PAR1" or suffix in _PARQUET_SUFFIXES:
        return _read_parquet(name, raw)
    if raw[:6] == b"ARROW1" or raw[:4] == b"\xff\xff\xff\xff" or suffix in _ARROW_SUFFIXES:
        return _read_arrow(name, raw)
    return _read_csv(name, raw, comment)


def _arrow_error(err: Exception) -> str:
    return " ".join(str(err).split())


def _table_source(name: str, table: Any) -> Source:
    cols = [str(c) for c in table.column_names]
    return Source(name, cols, [table.column(i) for i in range(table.num_columns)],
                  lambda i: f"row {i + 1}")


def _read_parquet(name: str, raw: bytes) -> Source:
    pa = _pa()
    import pyarrow.parquet as pq

    if not raw:
        raise InputError(f"{name}: empty file (not a Parquet file)")
    try:
        table = pq.read_table(pa.BufferReader(raw))
    except (pa.ArrowException, OSError, ValueError) as err:
        raise InputError(f"{name}: not a valid Parquet file ({_arrow_error(err)})") from None
    return _table_source(name, table)


def _read_arrow(name: str, raw: bytes) -> Source:
    pa = _pa()
    import pyarrow.ipc as ipc

    if not raw:
        raise InputError(f"{name}: empty file (not a Feather/Arrow file)")
    try:
        table = ipc.open_file(pa.BufferReader(raw)).read_all()
    except (pa.ArrowException, OSError, ValueError):
        try:  # the IPC stream format, as pyarrow writes with new_stream
            table = ipc.open_stream(pa.BufferReader(raw)).read_all()
        except (pa.ArrowException, OSError, ValueError) as err:
            raise InputError(f"{name}: not a valid Feather/Arrow file ({_arrow_error(err)})") from None
    return _table_source(name, table)


def _read_csv(name: str, raw: bytes, comment: str | None) -> Source:
    pa = _pa()
    import pyarrow.csv as pcsv

    start = 3 if raw[:3] == b"\xef\xbb\xbf" else 0
    nul = raw.find(b"\x00")
    if nul >= 0:
        line = raw.count(b"\n", 0, nul) + 1
        raise InputError(f"{name}: line {line}: not a text CSV file (contains a NUL byte)")
    if not raw.isascii():  # (an ASCII file is UTF-8: no copy needed to know)
        try:
            raw.decode("utf-8")
        except UnicodeDecodeError as err:
            line = raw.count(b"\n", 0, err.start) + 1
            raise InputError(f"{name}: line {line}: not UTF-8 text (byte {err.start})") from None
    lines_of: list[int] | None = None  # physical line of each kept line, when comments are cut
    if comment:
        mark = comment.encode("utf-8")
        kept, lines_of = [], []
        for no, ln in enumerate(raw[start:].split(b"\n"), start=1):
            if not ln.lstrip().startswith(mark):
                kept.append(ln)
                lines_of.append(no)
        raw, start = b"\n".join(kept), 0

    # the header: the first line that is not blank (it may hold quoted line breaks)
    pos, line = start, 1
    while True:
        end = raw.find(b"\n", pos)
        stop = len(raw) if end < 0 else end
        if raw[pos:stop].strip():
            break
        if end < 0:
            raise InputError(f"{name}: empty file (no header row)")
        pos, line = end + 1, line + 1
    first = raw[pos:stop].decode("utf-8").rstrip("\r")
    try:
        delimiter = csv.Sniffer().sniff(first, delimiters=",;\t").delimiter
    except csv.Error:
        delimiter = ","
    # the header's own lines only: more than one when a quoted name holds a line break
    end = stop
    while raw.count(b'"', pos, end) % 2 and end < len(raw):
        nxt = raw.find(b"\n", end + 1)
        end = len(raw) if nxt < 0 else nxt
    reader = csv.reader(io.StringIO(raw[pos : end + 1].decode("utf-8"), newline=""),
                        delimiter=delimiter)
    try:
        header = next(reader)
    except csv.Error as err:
        raise InputError(f"{name}: line {line}: malformed header ({err})") from None
    header_lines = reader.line_num
    data_start = pos
    for _ in range(header_lines):
        nxt = raw.find(b"\n", data_start)
        data_start = len(raw) if nxt < 0 else nxt + 1
    header_line = line + header_lines - 1  # the header's last physical line (before comments)
    names = [c.strip() for c in header]
    _check_names(names, f"{name}: ")
    data = pa.py_buffer(raw).slice(data_start)  # no copy of the file

    def physical(kept_line: int) -> int:
        return lines_of[kept_line - 1] if lines_of is not None else kept_line

    def place(i: int) -> str:
        return f"line {physical(_line_of_row(raw[data_start:], i, delimiter) + header_line)}"

    if not raw[data_start : data_start + 65536].strip() and not raw[data_start:].strip():
        return Source(name, names, [pa.array([], pa.string()) for _ in names], place)
    quoted = raw.find(b'"', data_start) >= 0
    # each column straight into a dictionary of its distinct texts (no string per cell)
    convert = pcsv.ConvertOptions(
        column_types={c: pa.dictionary(pa.int32(), pa.string()) for c in names},
        strings_can_be_null=False,
        quoted_strings_can_be_null=False,
    )

    def parse(threads: bool, handler: Callable[[Any], str]) -> Any:
        return pcsv.read_csv(
            pa.BufferReader(data),
            read_options=pcsv.ReadOptions(
                column_names=names, use_threads=threads, block_size=1 << 24
            ),
            parse_options=pcsv.ParseOptions(
                delimiter=delimiter, newlines_in_values=quoted, invalid_row_handler=handler
            ),
            convert_options=convert,
        )

    try:
        table = parse(True, lambda row: "error")
    except pa.ArrowInvalid as err:
        bad: list[Any] = []

        def record(row: Any) -> str:
            bad.append(row)
            return "error"

        with contextlib.suppress(pa.ArrowInvalid):  # again in one thread, which numbers rows
            parse(False, record)
        if bad and bad[0].number is not None:
            row = bad[0]
            hint = ""
            if names[0].startswith("#"):
                hint = (f" (the header is line {header_line}, {first[:40]!r}; if lines starting "
                        "with # are comments, say so: --comment '#')")
            raise InputError(
                f"{name}: {place(row.number - 1)} has {row.actual_columns} fields, the header "
                f"has {row.expected_columns}{hint}"
            ) from None
        raise InputError(f"{name}: malformed CSV ({_arrow_error(err)})") from None
    table = table.unify_dictionaries()  # one dictionary per column across the parsed blocks
    return Source(name, names, [table.column(i) for i in range(len(names))], place)


def _line_of_row(data: bytes, i: int, delimiter: str) -> int:
    """The physical line (1-based, in ``data``) where data row ``i`` (0-based) starts, counting
    the blank lines that the reader skips and the line breaks inside quoted cells."""
    if b'"' not in data and b"\n\n" not in data and b"\n\r\n" not in data and not data.startswith(
        (b"\n", b"\r\n")
    ):
        return i + 1
    reader = csv.reader(io.StringIO(data.decode("utf-8"), newline=""), delimiter=delimiter)
    seen, line = -1, 1
    try:
        for rec in reader:
            if rec:
                seen += 1
                if seen == i:
                    return line
            line = reader.line_num + 1
    except csv.Error:
        pass
    return line


def _check_names(names: Sequence[str], where: str) -> None:
    if not names:
        raise InputError(f"{where}the table has no columns")
    seen: set[str] = set()
    for i, c in enumerate(names):
        if c == "":
            raise InputError(f"{where}column {i + 1} has an empty name")
        if any(ord(ch) < 32 or ord(ch) == 127 for ch in c):
            raise InputError(f"{where}column {i + 1} ({c!r}) has a control character in its name")
        if c in seen:
            raise InputError(f"{where}duplicate column {c!r}")
        seen.add(c)


# ---------------------------------------------------------------------------------- frames
def frame_source(df: Any, name: str = "DataFrame") -> Source | None:
    """A pandas, polars or pyarrow table as Arrow columns; None for other objects."""
    pa = _pa()
    if isinstance(df, pa.Table):
        table = df
    elif hasattr(df, "to_arrow") and type(df).__module__.startswith("polars"):
        table = df.to_arrow()
    elif type(df).__module__.startswith("pandas"):
        try:
            table = pa.Table.from_pandas(df, preserve_index=False)
        except (pa.ArrowException, TypeError, ValueError):
            return None  # e.g. an object column mixing ints and strings: cell by cell
    else:
        return None
    cols = [str(c).strip() for c in table.column_names]
    _check_names(cols, f"{name}: ")
    return Source(name, cols, [table.column(i) for i in range(table.num_columns)],
                  lambda i: f"row {i + 1}")


def python_column(values: Sequence[Any]) -> Any:
    """A list of Python values as an Arrow array of a type :func:`encode` takes, or None (mixed
    or other types: then the caller goes cell by cell)."""
    pa = _pa()
    try:
        arr = pa.array(values, from_pandas=True)
    except (pa.ArrowException, TypeError, ValueError, OverflowError):
        return None
    t = arr.type
    ok = (pa.types.is_string(t) or pa.types.is_integer(t) or pa.types.is_floating(t)
          or pa.types.is_boolean(t) or pa.types.is_null(t))
    return arr if ok else None


# ---------------------------------------------------------------------------------- encoding
def encode(
    arr: Any,
    name: str,
    *,
    na: Iterable[str] = DEFAULT_NA,
    labels: str = "strings",
    where: str,
    place: Callable[[int], str],
) -> Column:
    """Codes and sorted labels of one Arrow column (array or chunked array)."""
    pa = _pa()
    import pyarrow.compute as pc

    if labels not in LABEL_MODES:
        raise InputError(f"unknown label mode {labels!r} (choose from: {', '.join(LABEL_MODES)})")

    def bad(i: int, problem: str) -> InputError:
        return InputError(f"{where}{place(i)}, column {name!r}: {problem}")

    if isinstance(arr, pa.ChunkedArray):
        arr = arr.combine_chunks() if arr.num_chunks != 1 else arr.chunk(0)
    t = arr.type
    n = len(arr)
    if pa.types.is_dictionary(t):
        idx = _ints(arr.indices)
        # a bad dictionary entry is named by the first row that holds it
        inner = encode(arr.dictionary, name, na=na, labels=labels, where=where,
                       place=lambda e: place(int(np.argmax(idx == e))))
        codes = inner.codes[idx] if arr.null_count == 0 else (
            np.where(idx >= 0, inner.codes[np.maximum(idx, 0)], -1) if n else idx)
        missing = "null" if arr.null_count else inner.missing if (codes < 0).any() else None
        return Column(name, codes, inner.labels, missing)
    if pa.types.is_null(t):
        return Column(name, np.full(n, -1, dtype=np.int64), (), "null" if n else None)
    if pa.types.is_string(t) or pa.types.is_large_string(t):
        return _encode_text(arr, name, set(na), labels, bad)
    missing_text = "null"
    if pa.types.is_boolean(t):
        arr = pc.cast(arr, pa.int8())
        t = arr.type
    if pa.types.is_floating(t):
        values = arr.to_numpy(zero_copy_only=False).astype(np.float64)  # nulls come as NaN
        nan = np.isnan(values)
        frac = ~nan & ((values != np.floor(values)) | ~np.isfinite(values))
        if frac.any():
            i = int(np.argmax(frac))
            raise bad(i, f"continuous value {float(values[i])!r}: attribute values must be discrete "
                         "labels; discretise the column first")
        if nan.any():
            ints = np.where(nan, 0, values).astype(np.int64)
            arr = pa.array(ints, mask=nan)
            missing_text = "NaN"
        else:
            arr = pa.array(values.astype(np.int64))
        t = arr.type
    if pa.types.is_integer(t):
        enc = arr.dictionary_encode()
        idx = _ints(enc.indices)
        vals = enc.dictionary.to_numpy(zero_copy_only=False).astype(np.int64)
        order = np.argsort(vals, kind="stable")
        rank = np.empty(order.size, dtype=_code_type(order.size))
        rank[order] = np.arange(order.size)
        codes = rank[idx] if enc.indices.null_count == 0 else (
            np.where(idx >= 0, rank[np.maximum(idx, 0)], -1) if n else idx)
        missing = missing_text if arr.null_count else None
        return Column(name, codes, tuple(int(v) for v in vals[order]), missing)
    raise InputError(f"{where}column {name!r} has type {t}: attribute values must be text, "
                     "integers or integral numbers")


def _code_type(k: int) -> type:
    """The narrowest signed type for codes −1..k−1."""
    return np.int8 if k <= 127 else np.int16 if k <= 32767 else np.int32 if k < 2**31 else np.int64


def _ints(arr: Any) -> np.ndarray:
    """An Arrow integer array as int64, nulls as −1 (pyarrow's fill_null would import pandas)."""
    if arr.null_count == 0:
        return arr.to_numpy(zero_copy_only=False).astype(np.int64, copy=False)
    valid = ~arr.is_null().to_numpy(zero_copy_only=False)
    out = np.full(len(arr), -1, dtype=np.int64)
    out[valid] = arr.drop_null().to_numpy(zero_copy_only=False)
    return out


def _encode_text(arr: Any, name: str, na: set[str], labels: str,
                 bad: Callable[[int, str], InputError]) -> Column:
    pa = _pa()
    import pyarrow.compute as pc

    n = len(arr)
    enc = arr.dictionary_encode()
    idx = _ints(enc.indices)
    d = enc.dictionary
    trimmed = pc.utf8_trim(d, characters=" \t\r")
    if len(d) and not pc.all(pc.equal(trimmed, d)).as_py():  # stripping merged some entries
        enc2 = trimmed.dictionary_encode()
        remap = enc2.indices.to_numpy(zero_copy_only=False).astype(np.int64)
        d = enc2.dictionary
        idx = np.where(idx >= 0, remap[np.maximum(idx, 0)], -1)
    else:
        d = trimmed
    texts = d
    is_na = pc.is_in(d, value_set=pa.array(sorted(na), pa.string())).to_numpy(zero_copy_only=False)
    keep = np.flatnonzero(~is_na)
    vals = d.take(pa.array(keep, pa.int64())) if keep.size < len(d) else d
    entry_code = np.full(len(d), -1, dtype=_code_type(len(d)))
    label_values: tuple[Any, ...]
    numeric = len(vals) > 0 and pc.all(pc.match_substring_regex(vals, _DECIMAL)).as_py()
    if numeric:
        f = pc.cast(vals, pa.float64()).to_numpy(zero_copy_only=False)
        frac = (f != np.floor(f)) | ~np.isfinite(f)
        if frac.any():
            e = keep[int(np.argmax(frac))]
            i = int(np.argmax(idx == e))
            raise bad(i, f"continuous value {texts[int(e)].as_py()!r}: attribute values must be "
                         "discrete labels; discretise the column first")
    as_int = None
    if numeric and labels == "numbers":
        # one Python int per distinct text (not per cell): 01, 1, 1.0 and +1 become 1
        as_int = np.asarray([int(float(s)) if "." in s or "e" in s.lower() else int(s)
                             for s in vals.to_pylist()], dtype=object)
    elif numeric:
        try:
            ints = pc.cast(vals, pa.int64())
            if pc.all(pc.equal(pc.cast(ints, pa.string()), vals)).as_py():
                as_int = ints.to_numpy(zero_copy_only=False).astype(object)
        except pa.ArrowInvalid:
            as_int = None
    if as_int is not None:
        distinct = sorted(set(as_int.tolist()))
        pos = {v: k for k, v in enumerate(distinct)}
        entry_code[keep] = [pos[v] for v in as_int.tolist()]
        label_values = tuple(distinct)
    else:
        order = pc.sort_indices(vals).to_numpy(zero_copy_only=False)  # code-point order
        rank = np.empty(order.size, dtype=np.int64)
        rank[order] = np.arange(order.size)
        entry_code[keep] = rank
        label_values = tuple(vals.take(pa.array(order, pa.int64())).to_pylist())
    codes = entry_code[idx] if enc.indices.null_count == 0 else (
        np.where(idx >= 0, entry_code[np.maximum(idx, 0)], -1))
    missing = None
    if n and (is_na.any() or enc.indices.null_count) and (codes < 0).any():
        i = int(np.argmax(codes < 0))
        missing = "null" if idx[i] < 0 else texts[int(idx[i])].as_py()
    return Column(name, codes, label_values, missing)


def missing_error(col: Column, where: str, place: Callable[[int], str], na: Iterable[str]) -> InputError:
    """The one-line message for a column with missing cells: the first place, and how many."""
    miss = col.codes < 0
    i = int(np.argmax(miss))
    count = int(miss.sum())
    tokens = ", ".join("the empty cell" if t == "" else repr(t) for t in sorted(set(na)))
    what = "empty cell" if col.missing == "" else col.missing if col.missing in ("null", "NaN") \
        else repr(col.missing)
    more = f"; {count:,} missing cells in this column" if count > 1 else ""
    return InputError(
        f"{where}{place(i)}, column {col.name!r}: missing value ({what}{more}; missing-value "
        f"tokens: {tokens}; see --na)"
    )

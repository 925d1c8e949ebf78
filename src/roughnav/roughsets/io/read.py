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
import re
import stat
from collections.abc import Callable, Iterable, Sequence
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

from roughnav.errors import InputError
from roughnav.roughsets.labels import DECIMAL, DECIMAL_RE

#: Cells that mean "missing" unless the caller says otherwise: the empty cell only.
DEFAULT_NA: frozenset[str] = frozenset({""})
LABEL_MODES = ("strings", "numbers")
#: Files larger than this are refused before reading (a CSV this size would not fit in memory).
MAX_BYTES = 8 << 30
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


def _pa() -> Any:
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
        # the file reader in this thread, not read_table: read_table goes through Arrow's
        # dataset scanner, whose background threads can still be alive when the interpreter
        # exits, and Arrow then aborts the finished command ("terminate called without an
        # active exception", exit 134, a few runs in a hundred); the bytes are in memory already
        table = pq.ParquetFile(pa.BufferReader(raw)).read(use_threads=False)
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
    if b"\r" in raw and b"\n" not in raw:  # old Mac line endings (CR alone): once "empty"
        raw = raw.replace(b"\r", b"\n")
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
        # the header's start tells the delimiter (the sniffer's regular expressions over a
        # whole 10^6-name line take seconds in C, where no stop signal is handled)
        delimiter = csv.Sniffer().sniff(first[:4096], delimiters=",;\t").delimiter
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
    check_names(names, f"{name}: ")
    data = pa.py_buffer(raw).slice(data_start)  # no copy of the file

    def physical(kept_line: int) -> int:
        return lines_of[kept_line - 1] if lines_of is not None else kept_line

    def place(i: int) -> str:
        return f"line {physical(_line_of_row(raw[data_start:], i, delimiter) + header_line)}"

    if not raw[data_start : data_start + 65536].strip() and not raw[data_start:].strip():
        empty = _strings([])  # one empty column for all (immutable): 10^6 names took 20 s
        return Source(name, names, [empty] * len(names), place)
    if len(names) > WIDE_COLUMNS:
        return Source(name, names, _wide_rows(name, raw[data_start:], names, delimiter, place),
                      place)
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
    return Source(name, names, [table.column(i) for i in range(len(names))], place)


#: above this many columns a CSV is parsed row by row in Python's csv module instead of pyarrow's
#: reader: pyarrow parses a block (at least one whole row) in C++ with a builder per column,
#: 10 GB and minutes for one row of 10^6 columns, where a stop signal waits for the block's end
WIDE_COLUMNS = 20_000


def _wide_rows(name: str, data: bytes, names: Sequence[str], delimiter: str,
               place: Callable[[int], str]) -> list[Any]:
    """The text columns of a very wide CSV's data rows (blank lines skipped, as pyarrow does)."""
    reader = csv.reader(io.StringIO(data.decode("utf-8"), newline=""), delimiter=delimiter)
    rows: list[list[str]] = []
    try:
        for rec in reader:
            if not rec or rec == [""]:
                continue
            if len(rec) != len(names):
                raise InputError(f"{name}: {place(len(rows))} has {len(rec)} fields, the header "
                                 f"has {len(names)}")
            rows.append(rec)
    except csv.Error as err:
        raise InputError(f"{name}: malformed CSV ({err})") from None
    if not rows:
        return [_strings([])] * len(names)
    n = len(rows)
    # every cell column after column in one array, each column a slice of it (no copy)
    cells = _strings([cell for col in zip(*rows, strict=True) for cell in col])
    return [cells.slice(j * n, n) for j in range(len(names))]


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


_CONTROL_RE = re.compile(r"[\x00-\x1f\x7f]")


def check_names(names: Sequence[str], where: str) -> None:
    if not names:
        raise InputError(f"{where}the table has no columns")
    # the usual case checked in C, once over all names (a header of 10^6 names took 14 s
    # character by character, out of reach of a stop signal's timely handling)
    if "" not in names and not _CONTROL_RE.search("".join(names)) and \
            len(set(names)) == len(names):
        return
    seen: set[str] = set()
    for i, c in enumerate(names):
        if c == "":
            raise InputError(f"{where}column {i + 1} has an empty name")
        if _CONTROL_RE.search(c):
            raise InputError(f"{where}column {i + 1} ({c!r}) has a control character in its name")
        if c in seen:
            raise InputError(f"{where}duplicate column {c!r}")
        seen.add(c)


# ---------------------------------------------------------------------------------- frames
def frame_source(df: Any, name: str = "DataFrame") -> Source | None:
    """A pandas, polars or pyarrow table as Arrow columns; None for other objects. pandas
    Interval columns (what ``pd.cut`` and ``pd.qcut`` give) become their text, ``(4.3, 5.1]``."""
    pa = _pa()
    if isinstance(df, pa.Table):
        table = df
    elif hasattr(df, "to_arrow") and type(df).__module__.startswith("polars"):
        table = df.to_arrow()
    elif type(df).__module__.startswith("pandas"):
        try:
            table = pa.Table.from_pandas(_intervals_as_text(df), preserve_index=False)
        except (pa.ArrowException, TypeError, ValueError):
            return None  # e.g. an object column mixing ints and strings: cell by cell
    else:
        return None
    cols = [str(c).strip() for c in table.column_names]
    check_names(cols, f"{name}: ")
    return Source(name, cols, [table.column(i) for i in range(table.num_columns)],
                  lambda i: f"row {i + 1}")


def _intervals_as_text(df: Any) -> Any:
    """The frame with every Interval or Categorical-of-Interval column as a categorical of the
    intervals' text (missing cells stay missing)."""
    import pandas as pd  # the frame is a pandas object: pandas is loaded

    def interval(dtype: Any) -> bool:
        return isinstance(dtype, pd.IntervalDtype) or (
            isinstance(dtype, pd.CategoricalDtype) and isinstance(dtype.categories.dtype, pd.IntervalDtype))

    if not hasattr(df, "dtypes") or not any(interval(t) for t in df.dtypes):
        return df
    out = df.copy(deep=False)
    for c, t in zip(df.columns, df.dtypes, strict=True):
        if interval(t):
            cat = df[c].astype("category") if not isinstance(t, pd.CategoricalDtype) else df[c]
            out[c] = cat.cat.rename_categories([str(v) for v in cat.cat.categories])
    return out


def python_column(values: Sequence[Any]) -> Any:
    """A list of Python values as an Arrow array of a type :func:`encode` takes, or None (mixed
    or other types: then the caller goes cell by cell). None and NaN are nulls.

    Built from buffers, not by ``pa.array``, which imports pandas (when installed) to look for
    its missing-value objects."""
    kinds = set()
    for v in values:
        if v is None or (isinstance(v, float) and v != v):
            continue
        if isinstance(v, bool | np.bool_):
            kinds.add("bool")
        elif isinstance(v, int | np.integer):
            kinds.add("int")
        elif isinstance(v, float | np.floating):
            kinds.add("float")
        elif isinstance(v, str):
            kinds.add("str")
        else:
            return None
        if len(kinds) > 1 and not kinds <= {"int", "float"}:
            return None
    valid = np.fromiter((v is not None and not (isinstance(v, float) and v != v) for v in values),
                        dtype=bool, count=len(values))
    if kinds == {"str"}:
        return _strings([v if ok else "" for v, ok in zip(values, valid, strict=True)], valid)
    if not kinds:
        return _pa().nulls(len(values))
    if kinds == {"int"} or kinds == {"bool"}:
        try:
            ints = np.fromiter((int(v) if ok else 0 for v, ok in zip(values, valid, strict=True)),
                               dtype=np.int64, count=len(values))
        except OverflowError:
            return None
        return _arrow_numbers(ints, valid)
    floats = np.fromiter((float(v) if ok else np.nan for v, ok in zip(values, valid, strict=True)),
                         dtype=np.float64, count=len(values))
    return _arrow_numbers(floats, valid)


# ---------------------------------------------------------------------------------- arrays
# pyarrow's to_numpy and pa.array import pandas when it is installed (0.2–0.5 s at every start):
# fixed-width arrays are read and made through their buffers instead.
def _values(arr: Any) -> np.ndarray:
    """The values of a fixed-width (integer, float, boolean) Arrow array, whatever a null slot
    holds; a view where possible."""
    pa = _pa()
    n, off = len(arr), arr.offset
    buf = arr.buffers()[1]
    if pa.types.is_boolean(arr.type):
        if buf is None or n == 0:
            return np.zeros(n, dtype=bool)
        bits = np.frombuffer(buf, dtype=np.uint8)
        return np.unpackbits(bits, bitorder="little", count=off + n)[off:].astype(bool)
    dtype = np.dtype(arr.type.to_pandas_dtype())
    if buf is None or n == 0:
        return np.zeros(n, dtype=dtype)
    return np.frombuffer(buf, dtype=dtype, count=n, offset=off * dtype.itemsize)


def _valid(arr: Any) -> np.ndarray | None:
    """The validity of each slot (None when no slot is null)."""
    if arr.null_count == 0:
        return None
    n, off = len(arr), arr.offset
    if _pa().types.is_null(arr.type):
        return np.zeros(n, dtype=bool)
    bits = np.frombuffer(arr.buffers()[0], dtype=np.uint8)
    return np.unpackbits(bits, bitorder="little", count=off + n)[off:].astype(bool)


def _ints(arr: Any) -> np.ndarray:
    """An Arrow integer array as int64, nulls as −1."""
    out = _values(arr).astype(np.int64)
    valid = _valid(arr)
    if valid is not None:
        out[~valid] = -1
    return out


def _bitmap(valid: np.ndarray | None) -> Any:
    return None if valid is None or valid.all() else _pa().py_buffer(
        np.packbits(valid, bitorder="little"))


def _arrow_numbers(values: np.ndarray, valid: np.ndarray | None = None) -> Any:
    """An int64 or float64 Arrow array over a numpy array (no copy), nulls where not valid."""
    pa = _pa()
    values = np.ascontiguousarray(values)
    t = pa.int64() if values.dtype.kind in "iu" else pa.float64()
    values = values.astype(np.int64 if t == pa.int64() else np.float64, copy=False)
    return pa.Array.from_buffers(t, len(values), [_bitmap(valid), pa.py_buffer(values)])


def _strings(texts: Sequence[str], valid: np.ndarray | None = None) -> Any:
    """A string Arrow array of Python strings, nulls where not valid."""
    pa = _pa()
    data = [t.encode("utf-8") for t in texts]
    offsets = np.zeros(len(data) + 1, dtype=np.int64)
    np.cumsum([len(b) for b in data], out=offsets[1:])
    return pa.Array.from_buffers(pa.large_string(), len(data), [
        _bitmap(valid), pa.py_buffer(offsets), pa.py_buffer(b"".join(data))])


def _single(arr: Any) -> Any:
    """A chunked array as one array (a single chunk is taken as it is)."""
    pa = _pa()
    if isinstance(arr, pa.ChunkedArray):
        if arr.num_chunks == 1:
            return arr.chunk(0)
        if arr.num_chunks == 0:
            return _strings([]) if pa.types.is_string(arr.type) else arr.combine_chunks()
        if pa.types.is_dictionary(arr.type):
            arr = arr.unify_dictionaries()
        return arr.combine_chunks()
    return arr


# ---------------------------------------------------------------------------------- encoding
#: Up to this many distinct texts a column's dictionary is checked, parsed and sorted in Python;
#: beyond, by pyarrow.compute (whose import alone costs more than a small table's encoding).
PY_TEXTS_MAX = 4096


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
    if labels not in LABEL_MODES:
        raise InputError(f"unknown label mode {labels!r} (choose from: {', '.join(LABEL_MODES)})")

    def bad(i: int, problem: str) -> InputError:
        return InputError(f"{where}{place(i)}, column {name!r}: {problem}")

    arr = _single(arr)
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
        return _encode_text(_texts(arr, set(na)), name, labels, bad)
    if not (pa.types.is_boolean(t) or pa.types.is_integer(t) or pa.types.is_floating(t)):
        raise InputError(f"{where}column {name!r} has type {t}: attribute values must be text, "
                         "integers or integral numbers")
    if pa.types.is_uint64(t):  # above 2^63 - 1 the cast to int64 would wrap (2^64 - 1 -> -1)
        raw = _values(arr)
        big = raw > np.uint64(2**63 - 1)
        valid = _valid(arr)
        if valid is not None:
            big &= valid
        if big.any():
            i = int(np.argmax(big))
            raise bad(i, f"value {int(raw[i])} is beyond the 64-bit signed integers labels are "
                         "held in; give it as text")
    values, known, missing_text = _fixed_width(arr)
    if values.dtype.kind == "f":
        frac = known & ((values != np.floor(values)) | np.isinf(values))
        if frac.any():
            i = int(np.argmax(frac))
            raise bad(i, f"continuous value {float(values[i])!r}: attribute values must be "
                         "discrete labels; discretise the column first")
        # a whole float from 2^63 on has no int64 (the cast gives -2^63 for all of them, so
        # 1e19 and 2e19 would be one label)
        huge = known & (np.abs(values) >= 2.0**63)
        if huge.any():
            i = int(np.argmax(huge))
            raise bad(i, f"value {float(values[i])!r} is beyond the 64-bit integers labels are "
                         "held in; give it as text or discretise the column")
        values = np.where(known, values, 0).astype(np.int64)
    uniq, codes = _rank(values, known)
    missing = missing_text if not known.all() else None
    return Column(name, codes, tuple(int(v) for v in uniq), missing)


def _fixed_width(arr: Any) -> tuple[np.ndarray, np.ndarray, str]:
    """(values, known cells, how a missing cell is named) of a boolean, integer or float array:
    booleans as 0/1, floats as float64 (an infinity is known, and not integral)."""
    values = _values(arr)
    valid = _valid(arr)
    known = np.ones(len(arr), dtype=bool) if valid is None else valid
    if values.dtype.kind == "f":
        values = values.astype(np.float64)
        nan = np.isnan(values)
        known = known & ~nan
        return values, known, "NaN"  # nulls and NaN alike, as pandas writes them
    return values.astype(np.int64), known, "null"


def _rank(values: np.ndarray, known: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(sorted distinct known values, each cell's rank among them; −1 where unknown)."""
    kv = values[known]
    if kv.size and int(kv.max()) - int(kv.min()) < max(4 * kv.size, 1 << 16):
        lo = int(kv.min())  # a small range: count, don't sort
        present = np.zeros(int(kv.max()) - lo + 1, dtype=bool)
        present[kv - lo] = True
        uniq = np.flatnonzero(present) + lo
        rank = np.cumsum(present) - 1
        codes: np.ndarray = np.full(values.shape[0], -1, dtype=_code_type(uniq.size))
        codes[known] = rank[kv - lo]
        return uniq, codes
    uniq, inv = np.unique(kv, return_inverse=True)
    codes = np.full(values.shape[0], -1, dtype=_code_type(uniq.size))
    codes[known] = inv.reshape(-1)
    return uniq, codes


def _code_type(k: int) -> type:
    """The narrowest signed type for codes −1..k−1."""
    return np.int8 if k <= 127 else np.int16 if k <= 32767 else np.int32 if k < 2**31 else np.int64


# ---------------------------------------------------------------------------------- text


class _Texts(NamedTuple):
    """A text column as entries: ``cell_entry[i]`` is cell i's entry (−1: null), ``texts`` the
    entries' stripped texts (a list; an Arrow array above PY_TEXTS_MAX), ``na[e]`` whether
    entry e is a missing-value token, ``raw(e)`` its text as written."""

    cell_entry: np.ndarray
    texts: Any
    na: np.ndarray
    raw: Callable[[int], Any]


def _texts(arr: Any, na: set[str]) -> _Texts:
    n = len(arr)
    if n <= PY_TEXTS_MAX:  # few cells: each is an entry, no hashing
        entries = arr.to_pylist()
        index = np.arange(n, dtype=np.int64)
        if arr.null_count:
            valid = _valid(arr)
            assert valid is not None  # the array has nulls
            index[~valid] = -1
        texts = ["" if s is None else s.strip(" \t\r") for s in entries]
        # a null cell is no entry of its own (its index is −1): flagged, so it makes no label
        flags = np.fromiter((s is None or t in na for s, t in zip(entries, texts, strict=True)),
                            dtype=bool, count=n)
        return _Texts(index, texts, flags, lambda e: entries[e])
    enc = arr.dictionary_encode()
    index = _ints(enc.indices)
    d = enc.dictionary
    if len(d) <= PY_TEXTS_MAX:
        entries = d.to_pylist()
        texts = [s.strip(" \t\r") for s in entries]
        flags = np.fromiter((s in na for s in texts), dtype=bool, count=len(texts))
        return _Texts(index, texts, flags, lambda e: entries[e])
    import pyarrow.compute as pc

    trimmed = pc.utf8_trim(d, characters=" \t\r")
    flags = _values(pc.is_in(trimmed, value_set=_strings(sorted(na))))
    return _Texts(index, trimmed, flags, lambda e: d[e].as_py())


def _entry_numbers(tx: _Texts) -> np.ndarray | None:
    """Each entry's number (NaN for a missing-value token) when every other entry is a decimal
    number (``7``, ``-0.5``, ``1e3``), else None."""
    keep = np.flatnonzero(~tx.na)
    if keep.size == 0:
        return None
    out = np.full(len(tx.na), np.nan)
    if isinstance(tx.texts, list):
        for e in keep.tolist():
            s = tx.texts[e]
            if not DECIMAL_RE.fullmatch(s):
                return None
            out[e] = float(s)
        return out
    pa = _pa()
    import pyarrow.compute as pc

    vals = tx.texts.take(_arrow_numbers(keep))
    if not pc.all(pc.match_substring_regex(vals, DECIMAL)).as_py():
        return None
    out[keep] = _values(pc.cast(vals, pa.float64()))
    return out


def _encode_text(tx: _Texts, name: str, labels: str, bad: Callable[[int, str], InputError]) -> Column:
    n_entries = len(tx.na)
    keep = np.flatnonzero(~tx.na)
    numbers = _entry_numbers(tx)
    entry_code: np.ndarray = np.full(n_entries, -1, dtype=_code_type(n_entries))

    def first_cell(e: int) -> int:
        return int(np.argmax(tx.cell_entry == e))

    as_int: list[int] | None = None
    if numbers is not None:
        f = numbers[keep]
        frac = (f != np.floor(f)) | ~np.isfinite(f)
        if frac.any():
            # the first cell holding a non-integral entry
            cells = [first_cell(int(e)) for e in keep[frac]]
            i = min(cells)
            e = int(tx.cell_entry[i])
            text = str(tx.raw(e)).strip(" \t\r")
            raise bad(i, f"continuous value {text!r}: attribute values must be discrete labels; "
                         "discretise the column first")
        texts = tx.texts if isinstance(tx.texts, list) else None
        strs = [texts[e] for e in keep.tolist()] if texts is not None else \
            tx.texts.take(_arrow_numbers(keep)).to_pylist()
        if labels == "numbers":  # 01, 1, 1.0 and +1 become 1
            as_int = [int(float(s)) if "." in s or "e" in s.lower() else int(s) for s in strs]
        else:  # canonical integers only: lossless
            ints = [int(s) if "." not in s and "e" not in s.lower() else None for s in strs]
            if all(v is not None and str(v) == s and -(2**63) <= v < 2**63
                   for v, s in zip(ints, strs, strict=True)):
                as_int = ints  # type: ignore[assignment]  # no None: every v is an int (checked)
    label_values: tuple[Any, ...]
    if as_int is not None:
        distinct = sorted(set(as_int))
        pos = {v: k for k, v in enumerate(distinct)}
        entry_code[keep] = [pos[v] for v in as_int]
        label_values = tuple(distinct)
    elif isinstance(tx.texts, list):
        distinct_t = sorted({tx.texts[e] for e in keep.tolist()})  # code-point order
        pos_t = {v: k for k, v in enumerate(distinct_t)}
        entry_code[keep] = [pos_t[tx.texts[e]] for e in keep.tolist()]
        label_values = tuple(distinct_t)
    else:
        import pyarrow.compute as pc

        vals = tx.texts.take(_arrow_numbers(keep))
        enc = vals.dictionary_encode()  # stripping may have merged entries
        uniq = enc.dictionary
        order = _values(pc.sort_indices(uniq)).astype(np.int64)  # code-point order
        rank = np.empty(order.size, dtype=np.int64)
        rank[order] = np.arange(order.size)
        entry_code[keep] = rank[_ints(enc.indices)]
        label_values = tuple(uniq.take(_arrow_numbers(order)).to_pylist())
    idx = tx.cell_entry
    codes = np.append(entry_code, -1)[idx]  # a null cell (index −1) takes the appended −1
    missing = None
    if codes.size and (codes < 0).any():
        i = int(np.argmax(codes < 0))
        missing = "null" if idx[i] < 0 else str(tx.raw(int(idx[i]))).strip(" \t\r")
    return Column(name, codes.astype(_code_type(len(label_values)), copy=False), label_values, missing)


# ---------------------------------------------------------------------------------- numbers
class Numbers(NamedTuple):
    """A numeric column for a discretiser: float64 values, NaN where missing; ``missing``: the
    text of the first missing cell (None if none)."""

    name: str
    values: np.ndarray
    missing: str | None


def numbers(
    arr: Any,
    name: str,
    *,
    na: Iterable[str] = DEFAULT_NA,
    where: str,
    place: Callable[[int], str],
) -> Numbers | None:
    """The column as numbers when every known cell is one (text that reads as a decimal number,
    or an integer, float or boolean column), else None (a column of labels). An infinite value
    is an InputError naming its place."""
    pa = _pa()
    arr = _single(arr)
    t = arr.type
    if pa.types.is_dictionary(t):
        idx = _ints(arr.indices)
        inner = numbers(arr.dictionary, name, na=na, where=where,
                        place=lambda e: place(int(np.argmax(idx == e))))
        if inner is None:
            return None
        values = np.where(idx >= 0, inner.values[np.maximum(idx, 0)], np.nan)
        missing = "null" if arr.null_count else inner.missing
        return _checked(Numbers(name, values, missing if np.isnan(values).any() else None),
                        where, place)
    if pa.types.is_string(t) or pa.types.is_large_string(t):
        tx = _texts(arr, set(na))
        per_entry = _entry_numbers(tx)
        if per_entry is None:
            return None
        idx = tx.cell_entry
        values = np.where(idx >= 0, per_entry[np.maximum(idx, 0)], np.nan)
        missing = None
        if np.isnan(values).any():
            i = int(np.argmax(np.isnan(values)))
            missing = "null" if idx[i] < 0 else str(tx.raw(int(idx[i]))).strip(" \t\r")
        return _checked(Numbers(name, values, missing), where, place)
    if pa.types.is_boolean(t) or pa.types.is_integer(t) or pa.types.is_floating(t):
        values, known, missing_text = _fixed_width(arr)
        values = np.where(known, values.astype(np.float64), np.nan)
        return _checked(Numbers(name, values, None if known.all() else missing_text), where, place)
    return None


def _checked(col: Numbers, where: str, place: Callable[[int], str]) -> Numbers:
    inf = np.isinf(col.values)
    if inf.any():
        i = int(np.argmax(inf))
        raise InputError(f"{where}{place(i)}, column {col.name!r}: infinite value "
                         f"{float(col.values[i])!r} cannot be discretised")
    return col

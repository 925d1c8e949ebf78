"""The label codec, in one place: what a cell means as a label, how labels sort, how a column of
cells becomes codes and back.

Reading a table is strict (:func:`cell_label`; the vectorised reader of files,
:func:`roughnav.roughsets.io.read.encode`, applies the same rules to whole columns): labels are
discrete, a canonical integer text (``str(int(s)) == s``) is an integer, other text stays text,
``--labels numbers`` reads decimal text as numbers. Data to predict are read leniently
(:func:`normalize_label`, :func:`encode_labels`): any value becomes a label. Labels sort integers
first, then text by code point (:func:`label_key`), so codes follow the labels' own order.
"""

from __future__ import annotations

import math
import re
from collections.abc import Hashable, Sequence
from typing import Any

import numpy as np

from roughnav.errors import InputError

Label = Hashable
#: a decimal number's text (the pattern, for pyarrow, and compiled)
DECIMAL = r"^[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?$"
DECIMAL_RE = re.compile(DECIMAL, re.ASCII)
#: the same, with Unicode digits, as a table's Python cells have always been read
DECIMAL_UNICODE_RE = re.compile(DECIMAL)
_INTEGER_RE = re.compile(r"-?\d+")


def label_key(label: Label) -> tuple[int, Any]:
    # ints before strings, each in natural order, so codes follow the labels' own order
    return (0, label) if isinstance(label, int) else (1, str(label))


def is_canonical_int(text: str) -> bool:
    """Is ``text`` an integer written as Python writes it (so reading it loses nothing)?"""
    return bool(_INTEGER_RE.fullmatch(text)) and str(int(text)) == text


def cell_label(value: Any, column: str, row: int, where: str, na: set[str], labels: str) -> Label | None:
    """One Python cell of a table column that mixes types, read strictly (a table holds discrete
    labels): a label, or None for a missing value; ``labels`` as ``--labels`` says."""

    def bad(problem: str) -> InputError:
        return InputError(f"{where}row {row}, column {column!r}: {problem}")

    discretise = "attribute values must be discrete labels; discretise the column first"
    if value is None:
        return None
    kind = type(value)
    if kind.__module__.startswith("pandas"):  # (pandas is not a dependency: known by name)
        if kind.__name__ in ("NAType", "NaTType"):
            return None
        if kind.__name__ == "Interval":
            return str(value)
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
        if DECIMAL_UNICODE_RE.match(text):
            if labels == "numbers":
                f = float(text)
                if not f.is_integer():
                    raise bad(f"continuous value {text!r}: {discretise}")
                return int(f) if ("." in text or "e" in text.lower()) else int(text)
            if is_canonical_int(text):  # lossless
                return int(text)
        return text
    raise bad(f"unsupported value type {type(value).__name__}")


def normalize_label(value: Any) -> Label | None:
    """The label a cell of data to predict stands for, read leniently (any value becomes a label;
    see :mod:`roughnav.roughsets.rules.voting`); None for a missing value."""
    if value is None:
        return None
    if isinstance(value, bool | np.bool_ | int | np.integer):
        return int(value)
    if isinstance(value, float | np.floating):
        f = float(value)
        if math.isnan(f):
            return None
        return int(f) if f.is_integer() else f
    if isinstance(value, str):
        text = value.strip(" \t\r")
        if text == "":
            return None
        if is_canonical_int(text):
            return int(text)
        return text
    return str(value)


def encode_labels(values: np.ndarray) -> tuple[np.ndarray, list[Any]]:
    """One column of cells as (codes, normalised labels): ``labels[codes[i]]`` is cell i's label,
    code −1 a missing cell. Distinct cells are found first (by numpy where it can sort them),
    and only they are normalised; cells that normalise alike ("1" and 1) share a code."""
    col = np.asarray(values).reshape(-1)
    try:
        if col.dtype.kind == "O":
            # objects may mix types that do not sort: hash them below; so too text with NUL,
            # whose trailing NULs numpy's text arrays drop
            cells = col.tolist()
            if set(map(type, cells)) != {str} or "\x00" in "".join(cells):
                raise TypeError
            col = col.astype(str)  # text only (pandas' columns of str): numpy sorts it in C
        distinct, inv = np.unique(col, return_inverse=True)
        raw = distinct.tolist()
        inv = inv.reshape(-1)
    except TypeError:
        seen: dict[Any, int] = {}
        raw = []
        inv = np.empty(col.shape[0], dtype=np.int64)
        try:
            for i, v in enumerate(col.tolist()):
                k = seen.get(v)
                if k is None:
                    k = seen[v] = len(raw)
                    raw.append(v)
                inv[i] = k
        except TypeError:  # an unhashable cell (a dict, a list): normalise cell by cell
            raw = col.tolist()
            inv = np.arange(col.shape[0], dtype=np.int64)
    labels: list[Any] = []
    number: dict[Any, int] = {}
    remap = np.empty(len(raw) + 1, dtype=np.int64)
    remap[-1] = -1
    for k, v in enumerate(raw):
        lab = normalize_label(v)
        if lab is None:
            remap[k] = -1
            continue
        code = number.get(lab)
        if code is None:
            code = number[lab] = len(labels)
            labels.append(lab)
        remap[k] = code
    return remap[np.asarray(inv, dtype=np.int64)], labels


def labels_array(labels: Sequence[Label]) -> np.ndarray:
    """Labels as a numpy array: int64 or str when they share a type, else object."""
    if labels and all(isinstance(v, int) and -(2**63) <= v < 2**63 for v in labels):
        return np.asarray(labels, dtype=np.int64)  # (a label of 10^30 stays a Python int)
    if labels and all(isinstance(v, str) for v in labels):
        return np.asarray(labels, dtype=str)
    return np.asarray(list(labels), dtype=object)

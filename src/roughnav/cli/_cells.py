"""The condition cells of a table file as numbers and labels (shared by ``roughnav classify``
and ``roughnav reduce --fuzzy``)."""

from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np

from roughnav.errors import InputError
from roughnav.roughsets.basic.table import select_columns
from roughnav.roughsets.io import read as tio


class Cells:
    """The condition cells of a table file as the classifier's values: a column of numbers as
    float64 (NaN where missing), any other column as its labels (None where missing)."""

    def __init__(self, src: tio.Source, columns: list[str], na: set[str],
                 numeric: set[str] | None = None) -> None:
        self.where = f"{src.name}: "
        if not src.arrays or len(src.arrays[0]) == 0:
            raise InputError(f"{self.where}the table is empty (no rows)")
        index = {c: i for i, c in enumerate(src.columns)}
        for c in columns:
            if c not in index:
                raise InputError(f"{self.where}column {c!r} not found (columns: "
                                 f"{', '.join(src.columns)})")
        cols: list[np.ndarray] = []
        self.numeric: set[str] = set()
        for c in columns:
            arr = src.arrays[index[c]]
            nums = None
            if numeric is None or c in numeric:
                nums = tio.numbers(arr, c, na=na, where=self.where, place=src.place)
                if nums is None and numeric is not None:
                    raise InputError(f"{self.where}column {c!r} holds labels that are not "
                                     "numbers, but it holds numbers in the training table (if "
                                     "such a label means 'missing', name it with --na)")
            if nums is not None:
                self.numeric.add(c)
                cols.append(nums.values)
            else:
                col = tio.encode(arr, c, na=na, where=self.where, place=src.place)
                cols.append(np.asarray([*col.labels, None], dtype=object)[col.codes])
        # numbers only: a float array; with labels an object array (as pandas would give)
        self.x = np.column_stack(cols)


class Training(NamedTuple):
    """A training table read for a command: its condition columns, the decision's name, the
    cells, the decision column and which objects' decisions are known."""

    conditions: list[str]
    decision: str
    cells: Cells
    column: Any  # the decision's encoded column (codes, labels)
    known: np.ndarray  # bool: the decision is not missing


def read_training(path: Any, decision: str | None, conditions: list[str] | None, na: set[str],
                  comment: str | None, task: str) -> Training:
    """The table file at ``path`` as :class:`Training`; InputError if no object's decision is
    known (``task``: what there is then nothing to do, e.g. "learn")."""
    src = tio.read_source(path, comment=comment)
    conds, dname = select_columns(src.columns, decision, conditions, f"{src.name}: ")
    cells = Cells(src, conds, na)
    dcol = tio.encode(src.arrays[src.columns.index(dname)], dname, na=na, where=cells.where,
                      place=src.place)
    known = np.asarray(dcol.codes) >= 0
    if not known.any():
        raise InputError(f"{cells.where}every object's decision is missing: nothing to {task}")
    return Training(list(conds), dname, cells, dcol, known)

"""The condition cells of a table file as numbers and labels (shared by ``roughnav classify``
and ``roughnav reduce --fuzzy``)."""

from __future__ import annotations

import numpy as np

from roughnav.errors import InputError
from roughnav.roughsets import io as tio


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

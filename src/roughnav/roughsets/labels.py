"""The label codec: how cell values become labels, how labels sort and how they are coded."""

from __future__ import annotations

from collections.abc import Hashable
from typing import Any

Label = Hashable


def label_key(label: Label) -> tuple[int, Any]:
    # ints before strings, each in natural order, so codes follow the labels' own order
    return (0, label) if isinstance(label, int) else (1, str(label))

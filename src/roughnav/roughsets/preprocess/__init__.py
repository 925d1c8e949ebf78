"""Preparing a table: discretisation (R's D.*, :mod:`.discretize`) and missing values
(R's MV.*, :mod:`.missing`)."""

from roughnav.roughsets.preprocess.discretize import (
    Discretizer,
)
from roughnav.roughsets.preprocess.missing import (
    Completion,
    MissingValues,
    complete,
)

__all__ = [
    "Completion",
    "Discretizer",
    "MissingValues",
    "complete",
]

"""Compatibility: the module path the docs named for missing values;
the module is now :mod:`roughnav.roughsets.preprocess.missing`."""

from roughnav.roughsets.preprocess.missing import (
    MISSING_LABEL,
    R_NAMES,
    STRATEGIES,
    Completion,
    MissingCount,
    MissingValues,
    check_strategy,
    complete,
    count_missing,
    missing_message,
)

__all__ = [
    "MISSING_LABEL",
    "R_NAMES",
    "STRATEGIES",
    "Completion",
    "MissingCount",
    "MissingValues",
    "check_strategy",
    "complete",
    "count_missing",
    "missing_message",
]

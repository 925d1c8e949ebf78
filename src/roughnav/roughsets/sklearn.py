"""Compatibility: the module path the docs named for the scikit-learn estimators;
the module is now :mod:`roughnav.roughsets.classify.sklearn`."""

from roughnav.roughsets.classify.sklearn import (
    AUTO,
    CANDIDATES,
    ReductSelector,
    RoughSetClassifier,
    RoughSetDiscretizer,
    expected_failed_checks,
)

__all__ = [
    "AUTO",
    "CANDIDATES",
    "ReductSelector",
    "RoughSetClassifier",
    "RoughSetDiscretizer",
    "expected_failed_checks",
]

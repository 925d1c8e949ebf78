"""Compatibility: the module path the docs named for basic concepts;
the module is now :mod:`roughnav.roughsets.basic.concepts`."""

from roughnav.roughsets.basic.concepts import (
    boundary,
    class_ids,
    decision_classes,
    dependency,
    generalized_decision,
    generalized_decision_ids,
    is_consistent,
    lower_approximation,
    partition,
    pattern_gd,
    positive_region,
    positive_region_mask,
    row_keys,
    row_patterns,
    upper_approximation,
)

__all__ = [
    "boundary",
    "class_ids",
    "decision_classes",
    "dependency",
    "generalized_decision",
    "generalized_decision_ids",
    "is_consistent",
    "lower_approximation",
    "partition",
    "pattern_gd",
    "positive_region",
    "positive_region_mask",
    "row_keys",
    "row_patterns",
    "upper_approximation",
]

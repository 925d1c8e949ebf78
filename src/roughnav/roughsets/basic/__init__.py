"""Basic concepts (R's BC.*): the decision table, indiscernibility classes, lower and upper
approximations, the positive region, dependency, the generalized decision."""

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
from roughnav.roughsets.basic.table import (
    DecisionTable,
    Loaded,
    load_table,
)

__all__ = [
    "DecisionTable",
    "Loaded",
    "boundary",
    "class_ids",
    "decision_classes",
    "dependency",
    "generalized_decision",
    "generalized_decision_ids",
    "is_consistent",
    "load_table",
    "lower_approximation",
    "partition",
    "pattern_gd",
    "positive_region",
    "positive_region_mask",
    "row_keys",
    "row_patterns",
    "upper_approximation",
]

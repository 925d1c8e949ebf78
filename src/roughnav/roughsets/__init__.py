"""Rough-set engine: decision tables, approximations, discernibility, reducts, core, rules.

Vocabulary after R's RoughSets: basic concepts (:mod:`.concepts`), feature selection
(:mod:`.reducts`), rule induction (:mod:`.rules`).
"""

from roughnav.roughsets.concepts import (
    boundary,
    decision_classes,
    dependency,
    generalized_decision,
    is_consistent,
    lower_approximation,
    partition,
    positive_region,
    upper_approximation,
)
from roughnav.roughsets.discernibility import (
    DEFAULT_METHOD,
    METHODS,
    DiscernibilityFunction,
    discernibility_function,
    discernibility_matrix,
)
from roughnav.roughsets.reducts import (
    all_reducts,
    core,
    greedy_reduct,
    is_reduct,
    preserves,
    reducts,
)
from roughnav.roughsets.rules import KINDS, Rule, RuleCheck, RuleSet, check_rules, induce_rules
from roughnav.roughsets.table import DecisionTable

__all__ = [
    "DEFAULT_METHOD",
    "KINDS",
    "METHODS",
    "DecisionTable",
    "DiscernibilityFunction",
    "Rule",
    "RuleCheck",
    "RuleSet",
    "all_reducts",
    "boundary",
    "check_rules",
    "core",
    "decision_classes",
    "dependency",
    "discernibility_function",
    "discernibility_matrix",
    "generalized_decision",
    "greedy_reduct",
    "induce_rules",
    "is_consistent",
    "is_reduct",
    "lower_approximation",
    "partition",
    "positive_region",
    "preserves",
    "reducts",
    "upper_approximation",
]

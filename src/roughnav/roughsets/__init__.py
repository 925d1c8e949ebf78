"""Rough-set engine: decision tables, approximations, discernibility, reducts, core, rules.

Vocabulary after R's RoughSets: basic concepts (:mod:`.concepts`), feature selection
(:mod:`.reducts`), rule induction (:mod:`.rules`), discretisation (:mod:`.discretize`, R's D.*),
missing values (:mod:`.missing`, R's MV.*), prediction (:mod:`.predict`) and the rule classifier
(:mod:`.classifier`; its scikit-learn estimators in :mod:`.sklearn`). The fuzzy-rough family
(R's FRST functions: continuous data without cuts) is :mod:`.fuzzy`, loaded on first use of
``roughsets.fuzzy``: nothing of the crisp engine imports it.
"""

from typing import Any

from roughnav.roughsets.basic.concepts import (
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
from roughnav.roughsets.basic.table import DecisionTable
from roughnav.roughsets.preprocess.discretize import METHODS as DISCRETIZE_METHODS
from roughnav.roughsets.preprocess.discretize import Discretizer
from roughnav.roughsets.preprocess.missing import STRATEGIES as MISSING_STRATEGIES
from roughnav.roughsets.preprocess.missing import Completion, MissingValues, complete
from roughnav.roughsets.reducts.discernibility import (
    DEFAULT_METHOD,
    METHODS,
    DiscernibilityFunction,
    discernibility_function,
    discernibility_matrix,
)
from roughnav.roughsets.reducts.search import (
    QUALITIES,
    ReductSearch,
    ReductSearchStopped,
    all_reducts,
    core,
    greedy_reduct,
    is_reduct,
    preserves,
    reducts,
    search_reducts,
)
from roughnav.roughsets.rules.check import RuleCheck, check_rules
from roughnav.roughsets.rules.minimal import induce_rules
from roughnav.roughsets.rules.model import RuleSet
from roughnav.roughsets.rules.rule import KINDS, Rule


def __getattr__(name: str) -> Any:
    # the fuzzy family is a subpackage of its own, loaded when first named
    if name == "fuzzy":
        import importlib

        return importlib.import_module("roughnav.roughsets.fuzzy")
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


__all__ = [
    "DEFAULT_METHOD",
    "DISCRETIZE_METHODS",
    "KINDS",
    "METHODS",
    "MISSING_STRATEGIES",
    "QUALITIES",
    "Completion",
    "DecisionTable",
    "DiscernibilityFunction",
    "Discretizer",
    "MissingValues",
    "ReductSearch",
    "ReductSearchStopped",
    "Rule",
    "RuleCheck",
    "RuleSet",
    "all_reducts",
    "boundary",
    "check_rules",
    "complete",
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
    "search_reducts",
    "upper_approximation",
]

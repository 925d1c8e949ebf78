"""Classification (R's C.*): rule inducers, attribute choice and cross-validation (:mod:`.select`),
the rule classifier (:mod:`.classifier`); its scikit-learn estimators are :mod:`.sklearn`
(scikit-learn is optional, so they are not imported here)."""

from roughnav.roughsets.classify.select import (
    ATTRIBUTE_CHOICES,
    INDUCERS,
    RULE_KINDS,
    AttributeChoice,
    candidate_sets,
    choose_attributes,
    fit_rules,
    holdout_split,
    induce,
    lookup_classes,
    lookup_rules,
    stratified_folds,
    subtable,
    subtable_rules,
)

__all__ = [
    "ATTRIBUTE_CHOICES",
    "INDUCERS",
    "RULE_KINDS",
    "AttributeChoice",
    "candidate_sets",
    "choose_attributes",
    "fit_rules",
    "holdout_split",
    "induce",
    "lookup_classes",
    "lookup_rules",
    "stratified_folds",
    "subtable",
    "subtable_rules",
]

"""Compatibility: the module path the docs named for prediction by rule voting;
the module is now :mod:`roughnav.roughsets.rules.voting`."""

from roughnav.roughsets.rules.voting import (
    DEFAULT_VOTING,
    VOTING,
    Votes,
    decide,
    default_class,
    encode_labels,
    labels_array,
    normalize_label,
    predict,
    predict_proba,
    votes,
)

__all__ = [
    "DEFAULT_VOTING",
    "VOTING",
    "Votes",
    "decide",
    "default_class",
    "encode_labels",
    "labels_array",
    "normalize_label",
    "predict",
    "predict_proba",
    "votes",
]

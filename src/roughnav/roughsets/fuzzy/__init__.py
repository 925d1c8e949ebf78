"""Fuzzy-rough sets (FRST): continuous and mixed data without cuts, after R RoughSets' FRST half.

* :mod:`.relations` — similarity relations per attribute (``type_relation``), their aggregation
  (``type_aggregation``), t-norms and implicators (numpy and scipy only);
* :mod:`.approximations` — lower and upper approximations (implicator/t-norm, OWA, VQRS, FVPRS),
  the fuzzy positive region and dependency (numpy only);
* :mod:`.select` — fuzzy-rough QuickReduct (``FS.quickreduct.FRST``) and FRIS / FRPS instance
  selection (``IS.FRIS.FRST``, ``IS.FRPS.FRST``), as functions (numpy only);
* :mod:`.classify` — FRNN (with OWA weights), FRNN-O and POSNN scores (numpy; scikit-learn's
  NearestNeighbors only for ``algorithm="kd_tree"`` or ``"ball_tree"``);
* :mod:`.sklearn` — the scikit-learn estimators (``pip install 'roughnav[sklearn]'``):
  :class:`FRNNClassifier`, :class:`FRNNOClassifier`, :class:`POSNNClassifier`,
  :class:`FuzzyRoughSelector` and :class:`FuzzyRoughInstanceSelector`. They are loaded on first
  use of their names here, so that the numpy part imports without scikit-learn.
"""

from __future__ import annotations

from typing import Any

from roughnav.roughsets.fuzzy.approximations import (
    OWA_WEIGHTS,
    TYPES_LU,
    FuzzyRoughSet,
    approximations,
    dependency,
    owa_weights,
    positive_region,
    quantifier,
)
from roughnav.roughsets.fuzzy.relations import (
    IMPLICATORS,
    KERNELS,
    RELATIONS,
    TNORMS,
    TOLERANCE,
    FuzzyRelation,
    fit_relation,
)
from roughnav.roughsets.fuzzy.select import MEASURES, fris, frps, quickreduct

_ESTIMATORS = ("FRNNClassifier", "FRNNOClassifier", "POSNNClassifier", "FuzzyRoughSelector",
               "FuzzyRoughInstanceSelector")


def __getattr__(name: str) -> Any:
    # the estimators need scikit-learn, an optional dependency: loaded when first named
    if name in _ESTIMATORS:
        from roughnav.roughsets.fuzzy import sklearn as _sk

        return getattr(_sk, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


__all__ = [
    "IMPLICATORS",
    "KERNELS",
    "MEASURES",
    "OWA_WEIGHTS",
    "RELATIONS",
    "TNORMS",
    "TOLERANCE",
    "TYPES_LU",
    "FuzzyRelation",
    "FuzzyRoughSet",
    "approximations",
    "dependency",
    "fit_relation",
    "fris",
    "frps",
    "owa_weights",
    "positive_region",
    "quantifier",
    "quickreduct",
    *_ESTIMATORS,
]

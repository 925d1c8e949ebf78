"""scikit-learn estimators of the fuzzy-rough family (``pip install 'roughnav[sklearn]'``).

* :class:`FRNNClassifier` — fuzzy-rough nearest neighbours with OWA weights (R's
  ``C.FRNN.FRST``; Lenz, Bollaert & Cornelis' OWA-FRNN by default);
* :class:`POSNNClassifier` — positive-region nearest neighbours (R's ``C.POSNN.FRST``);
* :class:`FRNNOClassifier` — fuzzy-rough ownership nearest neighbours (R's ``C.FRNN.O.FRST``);
* :class:`FuzzyRoughSelector` — fuzzy-rough QuickReduct as a feature selector (``get_support()``;
  R's ``FS.quickreduct.FRST``);
* :class:`FuzzyRoughInstanceSelector` — FRPS or FRIS instance selection: ``fit_resample(X, y)``
  and ``get_support()`` over the training rows (R's ``IS.FRPS.FRST``, ``IS.FRIS.FRST``).

Parameters are named as R names them (``type_LU`` for ``type.LU``, ``k``, ``t_implicator``,
``type_relation``, …). Numeric attributes are scaled by their training range, so unscaled data
work; X may mix numbers and labels (``nominal``: ``"auto"`` — a column holding a non-number is
nominal —, ``"all"``, ``"none"``, a mask or column indices); a nominal attribute is compared by
equality, a label unseen in training equals nothing. They pass ``check_estimator``.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from sklearn.base import BaseEstimator, ClassifierMixin
from sklearn.feature_selection import SelectorMixin
from sklearn.utils.multiclass import check_classification_targets
from sklearn.utils.validation import check_is_fitted, validate_data

from roughnav.errors import ConfigError
from roughnav.roughsets.fuzzy.approximations import check_pair, owa_weights
from roughnav.roughsets.fuzzy.classify import (
    FRNN_TYPES,
    Neighbours,
    check_k,
    frnn_scores,
    frnno_scores,
    keller_memberships,
    posnn_scores,
    training_positive_region,
)
from roughnav.roughsets.fuzzy.relations import (
    IMPLICATORS,
    Encoded,
    FuzzyRelation,
    check_name,
    parse_relation,
)
from roughnav.roughsets.fuzzy.select import MEASURES, fris, frps, quickreduct


def _tags(est: BaseEstimator, tags: Any) -> Any:
    tags.input_tags.string = True
    return tags


class _Fuzzy(BaseEstimator):
    """Shared data handling: validate, encode the nominal columns, fit the relation."""

    def __sklearn_tags__(self) -> Any:
        return _tags(self, super().__sklearn_tags__())

    def _fit_data(self, X: Any, y: Any, type_relation: Any, type_aggregation: Any) -> Any:
        parse_relation(type_relation, type_aggregation)  # parameters first, as sklearn's do
        X, y = validate_data(self, X, y, dtype=None, accept_sparse=False)
        check_classification_targets(y)
        self.classes_, codes = np.unique(y, return_inverse=True)
        codes = codes.reshape(-1)
        self.encoder_, Z = Encoded.fit(X, self.nominal)
        self.relation_ = FuzzyRelation(type_relation, type_aggregation).fit(Z, self.encoder_.nominal)
        return Z, codes

    def _query(self, X: Any) -> np.ndarray:
        check_is_fitted(self)
        X = validate_data(self, X, dtype=None, accept_sparse=False, reset=False)
        return self.encoder_.transform(X)


class _Scores(ClassifierMixin, _Fuzzy):
    def _scores(self, Z: np.ndarray) -> np.ndarray:  # pragma: no cover - each class has its own
        raise NotImplementedError

    def predict_proba(self, X: Any) -> np.ndarray:
        """The class scores, normalised to sum 1 per row (uniform where all are 0)."""
        s = np.maximum(self._scores(self._query(X)), 0)
        total = s.sum(axis=1, keepdims=True)
        return np.where(total > 0, s / np.where(total > 0, total, 1), 1 / s.shape[1])

    def decision_function_scores(self, X: Any) -> np.ndarray:
        """The raw class scores (for FRNN: (lower + upper) / 2)."""
        return self._scores(self._query(X))

    def predict(self, X: Any) -> np.ndarray:
        scores = self._scores(self._query(X))  # checks that it is fitted first
        return self.classes_[np.argmax(scores, axis=1)]


class FRNNClassifier(_Scores):
    """Fuzzy-rough nearest-neighbour classifier (see :mod:`roughnav.roughsets.fuzzy.classify`).

    Parameters
    ----------
    k : neighbours per class for the upper approximation and among the other classes for the
        lower one (default 20).
    type_LU : "owa" (default: OWA weights ``w_owa``), "implicator.tnorm" (strict min/max: the
        exact fuzzy approximations) or "vqrs".
    w_owa : OWA weights: "linear" (default; = "additive"), "exponential", "invadd", "mean",
        "strict", or a vector.
    type_relation, type_aggregation : the relation (default ``("tolerance", "eq.1")`` combined
        by ``"mean"``: 1 − the mean range-scaled L1 distance, the Lenz et al. formulation).
    t_implicator : implicator of the lower approximation (default "lukasiewicz").
    q_some, q_most : quantifiers of "vqrs" (R's defaults).
    nominal : which columns are labels ("auto").
    algorithm : neighbour search, "auto", "brute", "kd_tree", "ball_tree".
    """

    def __init__(self, k: int = 20, type_LU: str = "owa", w_owa: Any = "linear",
                 type_relation: Any = ("tolerance", "eq.1"), type_aggregation: Any = "mean",
                 t_implicator: str = "lukasiewicz", q_some: Any = (0.1, 0.6),
                 q_most: Any = (0.2, 1.0), nominal: Any = "auto", algorithm: str = "auto") -> None:
        self.k = k
        self.type_LU = type_LU
        self.w_owa = w_owa
        self.type_relation = type_relation
        self.type_aggregation = type_aggregation
        self.t_implicator = t_implicator
        self.q_some = q_some
        self.q_most = q_most
        self.nominal = nominal
        self.algorithm = algorithm

    def fit(self, X: Any, y: Any) -> FRNNClassifier:
        check_k(self.k)
        check_name("type_LU", self.type_LU, FRNN_TYPES)
        check_name("t_implicator", self.t_implicator, list(IMPLICATORS))
        check_pair("q_some", self.q_some)
        check_pair("q_most", self.q_most)
        owa_weights(self.w_owa, 1)
        Z, codes = self._fit_data(X, y, self.type_relation, self.type_aggregation)
        self.neighbours_ = Neighbours(self.relation_, Z, codes, self.classes_.size, self.algorithm)
        return self

    def _scores(self, Z: np.ndarray) -> np.ndarray:
        return frnn_scores(self.neighbours_, Z, type_LU=self.type_LU, k=self.k, w_owa=self.w_owa,
                           t_implicator=self.t_implicator, q_some=self.q_some,
                           q_most=self.q_most)


class POSNNClassifier(_Scores):
    """Positive-region nearest neighbours: each of the ``k`` most similar training objects votes
    for its class with R(y, x) · POS(x) (see :mod:`roughnav.roughsets.fuzzy.classify`).

    Parameters: ``k`` (default 20), ``type_relation``, ``type_aggregation`` (default "mean"),
    ``t_implicator`` (of the positive region), ``nominal``, ``algorithm`` as for
    :class:`FRNNClassifier`. Attribute ``positive_region_``: POS of each training object.
    """

    def __init__(self, k: int = 20, type_relation: Any = ("tolerance", "eq.1"),
                 type_aggregation: Any = "mean", t_implicator: str = "lukasiewicz",
                 nominal: Any = "auto", algorithm: str = "auto") -> None:
        self.k = k
        self.type_relation = type_relation
        self.type_aggregation = type_aggregation
        self.t_implicator = t_implicator
        self.nominal = nominal
        self.algorithm = algorithm

    def fit(self, X: Any, y: Any) -> POSNNClassifier:
        check_k(self.k)
        check_name("t_implicator", self.t_implicator, list(IMPLICATORS))
        Z, codes = self._fit_data(X, y, self.type_relation, self.type_aggregation)
        self.neighbours_ = Neighbours(self.relation_, Z, codes, self.classes_.size, self.algorithm)
        pos = training_positive_region(self.neighbours_, self.t_implicator)
        self.pos_sorted_ = pos
        self.positive_region_ = np.empty_like(pos)
        self.positive_region_[self.neighbours_.order] = pos
        return self

    def _scores(self, Z: np.ndarray) -> np.ndarray:
        return posnn_scores(self.neighbours_, self.pos_sorted_, Z, self.k)


class FRNNOClassifier(_Scores):
    """Fuzzy-rough ownership nearest neighbours (Sarkar 2007; see
    :mod:`roughnav.roughsets.fuzzy.classify`).

    Parameters
    ----------
    k : nearest training objects considered (default 20; None: all of them, as R's
        ``C.FRNN.O.FRST`` — much less accurate on unscaled data such as wine or breast cancer,
        where the far objects' small weights add up to the class sizes).
    m : the weight of distance (default 2, R's).
    type_membership : "gradual" (Keller's, default) or "crisp".
    k_membership : neighbours of a training object for its gradual memberships (default 10).
    nominal : which columns are labels ("auto").
    """

    def __init__(self, k: int | None = 20, m: float = 2.0, type_membership: str = "gradual",
                 k_membership: int = 10, nominal: Any = "auto") -> None:
        self.k = k
        self.m = m
        self.type_membership = type_membership
        self.k_membership = k_membership
        self.nominal = nominal

    def fit(self, X: Any, y: Any) -> FRNNOClassifier:
        check_k(self.k, allow_none=True)
        check_k(self.k_membership)
        check_name("type_membership", self.type_membership, ["gradual", "crisp"])
        if not isinstance(self.m, int | float) or isinstance(self.m, bool) or not self.m > 1:
            raise ConfigError(f"m must be a number > 1, not {self.m!r}")
        Z, codes = self._fit_data(X, y, ("tolerance", "eq.1"), "mean")
        self.train_ = Z
        self.memberships_ = keller_memberships(self.relation_, Z, codes, self.classes_.size,
                                               self.k_membership, self.type_membership)
        return self

    def _scores(self, Z: np.ndarray) -> np.ndarray:
        return frnno_scores(self.relation_, self.train_, self.memberships_, Z, self.k, self.m)


class FuzzyRoughSelector(SelectorMixin, _Fuzzy):
    """Fuzzy-rough QuickReduct as a feature selector (see
    :func:`roughnav.roughsets.fuzzy.select.quickreduct`).

    Parameters
    ----------
    measure : R's ``type.method``: "fuzzy.dependency" (default), "fuzzy.boundary.reg", "vqrs",
        "owa", "min.positive.reg", "fuzzy.discernibility".
    type_relation, type_aggregation : the relation (default eq.1 under the Łukasiewicz t-norm,
        R's defaults; the aggregation must be a t-norm).
    t_implicator, q_most, m_owa : of the measures (R's defaults).
    epsilon : stop within ``epsilon`` of the measure of all attributes (default 0).
    max_attributes : stop after this many (default None).
    nominal : which columns are labels ("auto").

    Attributes
    ----------
    support_ : mask of the kept columns (at least one is kept); attributes_ : their indices in
    the order chosen; measures_ : the measure after each; full_measure_ : that of all columns;
    reached_ : whether it was reached.
    """

    def __init__(self, measure: str = "fuzzy.dependency",
                 type_relation: Any = ("tolerance", "eq.1"),
                 type_aggregation: Any = ("t.tnorm", "lukasiewicz"),
                 t_implicator: str = "lukasiewicz", q_most: Any = (0.2, 1.0),
                 m_owa: int | None = None, epsilon: float = 0.0,
                 max_attributes: int | None = None, nominal: Any = "auto") -> None:
        self.measure = measure
        self.type_relation = type_relation
        self.type_aggregation = type_aggregation
        self.t_implicator = t_implicator
        self.q_most = q_most
        self.m_owa = m_owa
        self.epsilon = epsilon
        self.max_attributes = max_attributes
        self.nominal = nominal

    def __sklearn_tags__(self) -> Any:
        tags = super().__sklearn_tags__()
        tags.target_tags.required = True
        return tags

    def fit(self, X: Any, y: Any) -> FuzzyRoughSelector:
        check_name("measure", self.measure, list(MEASURES))
        parse_relation(self.type_relation, self.type_aggregation)
        X, y = validate_data(self, X, y, dtype=None, accept_sparse=False)
        check_classification_targets(y)
        res = quickreduct(X, y, self.measure, type_relation=self.type_relation,
                          type_aggregation=self.type_aggregation, t_implicator=self.t_implicator,
                          q_most=self.q_most, m_owa=self.m_owa, epsilon=self.epsilon,
                          max_attributes=self.max_attributes, nominal=self.nominal)
        chosen = res.attributes or [0]  # a selector keeps at least one column
        self.attributes_ = chosen
        self.measures_ = res.measures
        self.full_measure_ = res.full
        self.reached_ = res.reached
        self.support_ = np.zeros(X.shape[1], dtype=bool)
        self.support_[chosen] = True
        return self

    def _get_support_mask(self) -> np.ndarray:
        check_is_fitted(self)
        return self.support_


class FuzzyRoughInstanceSelector(_Fuzzy):
    """FRPS (default) or FRIS instance selection over the training rows.

    ``fit(X, y)`` learns ``support_`` (the mask of the kept rows; ``get_support()``,
    ``get_support(indices=True)``); ``fit_resample(X, y)`` returns the kept rows (X, y) as an
    imbalanced-learn sampler does.

    Parameters
    ----------
    method : "frps" (Verbiest et al. 2013, default) or "fris" (Jensen & Cornelis 2010).
    threshold_tau, alpha : of FRIS (R's defaults 0.95 and 1).
    w_owa : OWA weights of FRPS's quality (default "invadd").
    nominal : which columns are labels ("auto").
    """

    def __init__(self, method: str = "frps", threshold_tau: float = 0.95, alpha: float = 1.0,
                 w_owa: Any = "invadd", nominal: Any = "auto") -> None:
        self.method = method
        self.threshold_tau = threshold_tau
        self.alpha = alpha
        self.w_owa = w_owa
        self.nominal = nominal

    def __sklearn_tags__(self) -> Any:
        tags = super().__sklearn_tags__()
        tags.target_tags.required = True
        return tags

    def fit(self, X: Any, y: Any) -> FuzzyRoughInstanceSelector:
        check_name("method", self.method, ["frps", "fris"])
        X, y = validate_data(self, X, y, dtype=None, accept_sparse=False)
        check_classification_targets(y)
        if self.method == "fris":
            mask = fris(X, y, threshold_tau=self.threshold_tau, alpha=self.alpha,
                        nominal=self.nominal)
        else:
            mask = frps(X, y, w_owa=self.w_owa, nominal=self.nominal)
        self.support_ = np.asarray(mask, dtype=bool)
        return self

    def get_support(self, indices: bool = False) -> np.ndarray:
        check_is_fitted(self)
        return np.flatnonzero(self.support_) if indices else self.support_

    def fit_resample(self, X: Any, y: Any) -> tuple[Any, Any]:
        self.fit(X, y)
        keep = self.support_
        Xa = X.iloc[keep] if hasattr(X, "iloc") else np.asarray(X)[keep]
        ya = y.iloc[keep] if hasattr(y, "iloc") else np.asarray(y)[keep]
        return Xa, ya


__all__ = [
    "FRNNClassifier",
    "FRNNOClassifier",
    "FuzzyRoughInstanceSelector",
    "FuzzyRoughSelector",
    "POSNNClassifier",
]

"""scikit-learn estimators of the rough-set engine (``pip install 'roughnav[sklearn]'``).

* :class:`RoughSetClassifier` — discretise, choose the attributes, induce rules, vote;
* :class:`ReductSelector` — keep the attributes of a reduct (a feature selector,
  ``get_support()``);
* :class:`RoughSetDiscretizer` — the cuts of :class:`~roughnav.roughsets.discretize.Discretizer`
  as a transformer (interval codes).

They follow scikit-learn's conventions: the constructor stores its parameters, ``fit`` checks
them and learns attributes ending in ``_``; they clone, pickle, work in ``Pipeline``,
``GridSearchCV`` and ``cross_val_score``, and pass ``check_estimator`` except for the checks in
:func:`expected_failed_checks` (each with its reason).

**Columns.** X may hold numbers and labels (strings, or any value; a pandas DataFrame keeps its
column names); which columns are labels and which are discretised is said in
:mod:`roughnav.roughsets.classifier`, the classifier without scikit-learn that
:class:`RoughSetClassifier` wraps (``categorical``, ``max_labels``, ``discretizer``).

scikit-learn is optional: nothing else in roughnav imports this module.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from sklearn.base import BaseEstimator, ClassifierMixin, TransformerMixin
from sklearn.feature_selection import SelectorMixin
from sklearn.utils.multiclass import check_classification_targets
from sklearn.utils.validation import check_is_fitted, validate_data

from roughnav.errors import InputError
from roughnav.roughsets.basic.table import DecisionTable
from roughnav.roughsets.classify.classifier import (
    AUTO,
    CANDIDATES,
    ClassifierParams,
    Coder,
    check_choice,
    fit_classifier,
)
from roughnav.roughsets.preprocess.discretize import Discretizer
from roughnav.roughsets.reducts.search import QUALITIES, greedy_reduct, search_reducts


def _names(est: BaseEstimator, m: int) -> list[str]:
    names = getattr(est, "feature_names_in_", None)
    return [str(c) for c in names] if names is not None else [f"x{j}" for j in range(m)]


def _discretizer(d: Any) -> Any:
    """A RoughSetDiscretizer as the Discretizer of its settings (any other value as given)."""
    if isinstance(d, RoughSetDiscretizer):
        return Discretizer(d.method, bins=d.bins, max_cuts=d.max_cuts)
    return d


#: the one declaration of the classifier's parameters (names, defaults, checks) that this
#: estimator and `roughnav classify` both read
_DEFAULTS = ClassifierParams()


class RoughSetClassifier(ClassifierMixin, BaseEstimator):
    """Rough-set rule classifier: discretise continuous columns, choose the attributes, induce
    rules, classify by their votes.

    Parameters
    ----------
    inducer : "auto" (default: choose by cross-validation, below), "lem2", "minimal",
        "exhaustive", "cn2" or "lookup" (see :mod:`roughnav.roughsets.classify`).
    candidates : the configurations "auto" chooses among (names of :data:`CANDIDATES`; default
        lookup, lem2, dynamic, cn2).
    cv : folds of the internal cross-validation of "auto" (default 5).
    cv_repeats : how many times that cross-validation is run, on folds drawn anew each time
        (default 3).
    kind : "certain" (rules of the lower approximations, default) or "possible" (of the upper
        approximations).
    voting : how a matching rule votes (:data:`roughnav.roughsets.predict.VOTING`); default
        "laplace". A decision list (cn2) votes its first matching rule's class counts.
    partial : where no rule matches completely, let rules vote in proportion to the share of
        their conditions the row satisfies (LERS' partial matching; default True).
    attributes : "all" (default), "reduct", "best" (by held-out accuracy) or a list of column
        names or indices; the same for every candidate.
    n_reducts, validation : for attributes="best": how many exact reducts to try, and the share
        of the training data held out.
    n_subtables, subtable_fraction : Bazan's dynamic rules (:func:`~roughnav.roughsets.classify.
        subtable_rules`): rules are also induced on ``n_subtables`` random subtables, each of
        ``subtable_fraction`` of the training objects, and measured on all of them; the
        probabilities are half those of the whole table's rules, half the mean of the
        subtables' (default 0; the "dynamic" candidate uses 10).
    discretizer : a method name ("md_local", default: at most 2 MD cuts per attribute;
        "md_global", "equal_width", "quantiles"), a :class:`RoughSetDiscretizer` (its settings
        are used), or None (no continuous columns allowed).
    categorical, max_labels : which columns are labels (see
        :mod:`roughnav.roughsets.classifier`, which also says how missing cells are read).
    random_state : seed of the cross-validation folds, of the held-out split
        (attributes="best") and of the subtables; the only randomness.

    **How "auto" chooses.** The training objects are dealt into ``cv`` stratified folds
    (:func:`~roughnav.roughsets.classify.stratified_folds`, drawn from ``random_state``); each
    candidate is fitted on all folds but one — discretisation included — and predicts the one
    left out, so that every object is predicted once by every candidate; this is repeated
    ``cv_repeats`` times on new folds, and a candidate's accuracy is the share of all these
    predictions that are right (repeats make the choice less a matter of one draw of the
    folds). Of the rule learners
    (every candidate but "lookup") the one with the highest accuracy wins, ties to the one listed
    first. The lookup table — R's indiscernibility classifier: a row seen in training gets its
    granule's class, any other the majority class — is the null model: it is chosen instead
    unless the winner's accuracy exceeds its own by more than one standard error of the paired
    per-prediction difference (rules must show that they generalise). A rule learner with no error
    ends the search early (none can beat it). With fewer objects in the largest class than
    ``cv`` (or one class) there is no cross-validation: the first rule learner listed is used.

    Attributes
    ----------
    classes_, n_features_in_, feature_names_in_ (pandas input) : as every classifier.
    chosen_ : the configuration used: a name of :data:`CANDIDATES` ("auto") or the inducer.
    chosen_params_ : its five parameters (inducer, kind, voting, partial, n_subtables).
    cv_scores_ : cross-validated accuracy of each candidate evaluated ({} without
        cross-validation); cv_folds_ : the folds used (0: none).
    rules_ : the measured :class:`~roughnav.roughsets.rules.RuleSet`, on integer codes.
    subtable_rules_ : the rule sets of the subtables, measured on the training data (empty
        without subtables).
    attributes_ : names of the columns the rules were induced on.
    label_columns_ : boolean mask of the label columns.
    discretizer_ : the fitted Discretizer of the continuous columns (None if there are none).
    """

    def __init__(
        self,
        inducer: str = _DEFAULTS.inducer,
        candidates: Sequence[str] = _DEFAULTS.candidates,
        cv: int = _DEFAULTS.cv,
        cv_repeats: int = _DEFAULTS.cv_repeats,
        kind: str = _DEFAULTS.kind,
        voting: str = _DEFAULTS.voting,
        partial: bool = _DEFAULTS.partial,
        attributes: Any = _DEFAULTS.attributes,
        n_reducts: int = _DEFAULTS.n_reducts,
        validation: float = _DEFAULTS.validation,
        n_subtables: int = _DEFAULTS.n_subtables,
        subtable_fraction: float = _DEFAULTS.subtable_fraction,
        discretizer: Any = _DEFAULTS.discretizer,
        categorical: Any = _DEFAULTS.categorical,
        max_labels: int = _DEFAULTS.max_labels,
        random_state: int = _DEFAULTS.random_state,
    ) -> None:
        self.inducer = inducer
        self.candidates = candidates
        self.cv = cv
        self.cv_repeats = cv_repeats
        self.kind = kind
        self.voting = voting
        self.partial = partial
        self.attributes = attributes
        self.n_reducts = n_reducts
        self.validation = validation
        self.n_subtables = n_subtables
        self.subtable_fraction = subtable_fraction
        self.discretizer = discretizer
        self.categorical = categorical
        self.max_labels = max_labels
        self.random_state = random_state

    def __sklearn_tags__(self) -> Any:
        tags = super().__sklearn_tags__()
        tags.input_tags.string = True
        tags.input_tags.categorical = True
        tags.input_tags.allow_nan = True  # a missing cell is a value of its own
        return tags

    def _params(self) -> ClassifierParams:
        p = self.get_params(deep=False)
        return ClassifierParams(**{**p, "discretizer": _discretizer(p["discretizer"])})

    def fit(self, X: Any, y: Any) -> RoughSetClassifier:
        params = self._params()
        params.check()  # before the data's checks, as scikit-learn's estimators do
        X, y = validate_data(self, X, y, dtype=None, accept_sparse=False,
                             ensure_all_finite="allow-nan")
        check_classification_targets(y)
        self.classes_, ycodes = np.unique(y, return_inverse=True)
        m = fit_classifier(X, ycodes.reshape(-1), params, _names(self, X.shape[1]))
        self.fitted_ = m
        self.coder_ = m.coder
        self.chosen_, self.cv_scores_, self.cv_folds_ = m.chosen, m.cv_scores, m.cv_folds
        self.chosen_params_ = m.chosen_params
        self.label_columns_ = m.coder.labels_
        self.discretizer_ = m.coder.discretizer_
        self.rules_, self.subtable_rules_ = m.rules, m.subtable_rules
        self.attributes_ = m.attributes
        return self

    def predict_proba(self, X: Any) -> np.ndarray:
        check_is_fitted(self)
        X = validate_data(self, X, dtype=None, accept_sparse=False, reset=False,
                          ensure_all_finite="allow-nan")
        return self.fitted_.predict_proba(X)

    def predict(self, X: Any) -> np.ndarray:
        check_is_fitted(self)
        return self.classes_[np.argmax(self.predict_proba(X), axis=1)]


class ReductSelector(SelectorMixin, BaseEstimator):
    """Keep the columns of a reduct: a subset of the attributes that discerns the classes as
    well as all of them (for the ``pos`` method: keeps the positive region).

    Parameters
    ----------
    method : discernibility method ("pos", "gd", "skowron").
    search : "greedy" (default: :func:`greedy_reduct`) or "exact" (the first — shortest, then
        alphabetical — of all reducts; can be slow on wide tables).
    quality, epsilon : of the greedy search (``epsilon > 0``: an ε-approximate reduct).
    discretizer, categorical, max_labels : as for :class:`RoughSetClassifier`.

    Attributes
    ----------
    support_ : boolean mask of the kept columns (``get_support()``); reduct_ : their names.
    """

    def __init__(
        self,
        method: str = "pos",
        search: str = "greedy",
        quality: str = "dependency",
        epsilon: float = 0.0,
        discretizer: Any = "md_global",
        categorical: Any = "auto",
        max_labels: int = 10,
    ) -> None:
        self.method = method
        self.search = search
        self.quality = quality
        self.epsilon = epsilon
        self.discretizer = discretizer
        self.categorical = categorical
        self.max_labels = max_labels

    def __sklearn_tags__(self) -> Any:
        tags = super().__sklearn_tags__()
        tags.input_tags.string = True
        tags.input_tags.categorical = True
        tags.input_tags.allow_nan = True  # a missing cell is a value of its own
        tags.target_tags.required = True
        return tags

    def fit(self, X: Any, y: Any) -> ReductSelector:
        check_choice("search", self.search, ["greedy", "exact"])
        check_choice("quality", self.quality, list(QUALITIES))
        X, y = validate_data(self, X, y, dtype=None, accept_sparse=False,
                             ensure_all_finite="allow-nan")
        check_classification_targets(y)
        _, ycodes = np.unique(y, return_inverse=True)
        names = _names(self, X.shape[1])
        coder = Coder(_discretizer(self.discretizer), self.categorical,
                      self.max_labels).fit(X, ycodes, names)
        table = DecisionTable.from_arrays(coder.transform(X), ycodes.reshape(-1), names, "__y")
        if self.search == "greedy":
            red = greedy_reduct(table, self.method, quality=self.quality, epsilon=self.epsilon)
        else:
            red = search_reducts(table, self.method, max_reducts=1, time_limit=None).reducts[0]
        self.reduct_ = red
        self.support_ = np.isin(np.asarray(names, dtype=object), np.asarray(red, dtype=object))
        return self

    def _get_support_mask(self) -> np.ndarray:
        check_is_fitted(self)
        return self.support_


class RoughSetDiscretizer(TransformerMixin, BaseEstimator):
    """Interval codes from cuts fitted on training data
    (:class:`~roughnav.roughsets.discretize.Discretizer`): code k = the number of an attribute's
    cuts at or below the value.

    Parameters
    ----------
    method : "md_global" (default), "md_local", "equal_width" or "quantiles".
    bins, max_cuts : as for Discretizer.

    Attributes
    ----------
    discretizer_ : the fitted Discretizer (``cuts_``: per column its sorted cuts).
    """

    def __init__(self, method: str = "md_global", bins: int = 4, max_cuts: int | None = None) -> None:
        self.method = method
        self.bins = bins
        self.max_cuts = max_cuts

    def __sklearn_tags__(self) -> Any:
        tags = super().__sklearn_tags__()
        tags.target_tags.required = isinstance(self.method, str) and self.method.startswith("md")
        tags.transformer_tags.preserves_dtype = []
        return tags

    def fit(self, X: Any, y: Any = None) -> RoughSetDiscretizer:
        X = validate_data(self, X, dtype=np.float64, accept_sparse=False)
        if y is None and isinstance(self.method, str) and self.method.startswith("md"):
            raise InputError(f"{type(self).__name__} requires y to be passed, but the target y is "
                             f"None (method {self.method!r} is supervised)")
        if y is not None:
            _, y = np.unique(np.asarray(y).reshape(-1), return_inverse=True)
        self.discretizer_ = Discretizer(self.method, bins=self.bins, max_cuts=self.max_cuts).fit(
            X, y, _names(self, X.shape[1]))
        return self

    def transform(self, X: Any) -> np.ndarray:
        check_is_fitted(self)
        X = validate_data(self, X, dtype=np.float64, accept_sparse=False, reset=False)
        return self.discretizer_.transform(X)

    def get_feature_names_out(self, input_features: Any = None) -> np.ndarray:
        check_is_fitted(self)
        return np.asarray(_names(self, self.n_features_in_) if input_features is None
                          else [str(f) for f in input_features], dtype=object)


def expected_failed_checks(estimator: BaseEstimator) -> dict[str, str]:
    """The ``check_estimator`` checks each estimator is expected to fail, with the reason (pass
    as ``check_estimator(est, expected_failed_checks=expected_failed_checks(est))``)."""
    return {}


__all__ = [
    "AUTO",
    "CANDIDATES",
    "ReductSelector",
    "RoughSetClassifier",
    "RoughSetDiscretizer",
    "expected_failed_checks",
]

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
column names). With ``categorical="auto"`` a column is a *label* column when it holds a value
that is not a number, or when its numbers are all integers with at most ``max_labels``
distinct values (a code such as MONK's 1..4, a 0/1 flag); every other column is *continuous*
and discretised, with cuts fitted on the training data (``discretizer``). ``categorical`` may
instead be "all", "none", a boolean mask or column indices. A label never seen in training
satisfies no rule condition; a continuous value outside the training range falls into an outer
interval.

scikit-learn is optional: nothing else in roughnav imports this module.
"""

from __future__ import annotations

import numbers
from collections.abc import Sequence
from typing import Any

import numpy as np
from sklearn.base import BaseEstimator, ClassifierMixin, TransformerMixin
from sklearn.feature_selection import SelectorMixin
from sklearn.utils.multiclass import check_classification_targets
from sklearn.utils.validation import check_is_fitted, validate_data

from roughnav.errors import ConfigError, InputError
from roughnav.roughsets.classify import (
    ATTRIBUTE_CHOICES,
    INDUCERS,
    RULE_KINDS,
    fit_rules,
    lookup_classes,
    stratified_folds,
    subtable,
    subtable_rules,
)
from roughnav.roughsets.discretize import METHODS, Discretizer
from roughnav.roughsets.predict import VOTING, encode_labels, predict_proba
from roughnav.roughsets.reducts import QUALITIES, greedy_reduct, search_reducts
from roughnav.roughsets.rules import RuleSet
from roughnav.roughsets.table import DecisionTable


def _is_number(v: Any) -> bool:
    return isinstance(v, numbers.Real) and not isinstance(v, bool | np.bool_)


def _label_columns(x: np.ndarray, categorical: Any, max_labels: int) -> np.ndarray:
    """Which columns are label columns (see the module docstring)."""
    m = x.shape[1]
    if isinstance(categorical, str):
        if categorical == "all":
            return np.ones(m, dtype=bool)
        if categorical == "none":
            return np.zeros(m, dtype=bool)
        if categorical != "auto":
            raise ConfigError(
                f"categorical must be 'auto', 'all', 'none', a boolean mask or column indices, "
                f"got {categorical!r}"
            )
        out = np.zeros(m, dtype=bool)
        for j in range(m):
            col = x[:, j]
            if col.dtype.kind in "fiub" or all(_is_number(v) for v in col):
                vals = col.astype(np.float64)
            else:
                out[j] = True
                continue
            if col.dtype.kind == "b":
                out[j] = True
            else:
                finite = vals[np.isfinite(vals)]
                out[j] = bool(np.all(finite == np.round(finite))) and np.unique(finite).size <= max_labels
        return out
    mask = np.asarray(categorical)
    if mask.dtype == bool:
        if mask.shape != (m,):
            raise ConfigError(f"the categorical mask must have one entry per column ({m})")
        return mask.copy()
    out = np.zeros(m, dtype=bool)
    try:
        idx = [int(i) for i in mask.reshape(-1)]
    except (TypeError, ValueError):
        raise ConfigError("categorical column indices must be integers") from None
    if any(not -m <= i < m for i in idx):
        raise ConfigError(f"a categorical column index is out of range (the data have {m} columns)")
    out[idx] = True
    return out


class _Coder:
    """Turns X into integer codes: label columns by their (normalised) labels, continuous columns
    by the fitted cuts. Shared by the classifier and the selector."""

    def __init__(self, discretizer: Any, categorical: Any, max_labels: int) -> None:
        self.discretizer = discretizer
        self.categorical = categorical
        self.max_labels = max_labels

    def fit(self, x: np.ndarray, y: np.ndarray) -> _Coder:
        if not isinstance(self.max_labels, numbers.Integral) or self.max_labels < 0:
            raise ConfigError(f"max_labels must be a non-negative integer, got {self.max_labels!r}")
        self.labels_ = _label_columns(x, self.categorical, int(self.max_labels))
        cont = np.flatnonzero(~self.labels_)
        self.discretizer_ = None
        if cont.size:
            d = self.discretizer
            if d is None:
                raise ConfigError(
                    "the data have continuous columns but discretizer=None: give a "
                    "discretisation method or mark the columns categorical"
                )
            if isinstance(d, str):
                d = Discretizer(d)
            elif isinstance(d, RoughSetDiscretizer):
                d = Discretizer(d.method, bins=d.bins, max_cuts=d.max_cuts)
            elif not isinstance(d, Discretizer):
                raise ConfigError(
                    f"discretizer must be a method name ({', '.join(METHODS)}), a "
                    f"RoughSetDiscretizer or None, got {d!r}"
                )
            else:
                d = Discretizer(d.method, bins=d.bins, max_cuts=d.max_cuts, missing=d.missing)
            self.discretizer_ = d.fit(x[:, cont].astype(np.float64), y)
        self.categories_: list[dict[Any, int] | None] = []
        for j in range(x.shape[1]):
            if self.labels_[j]:
                _, labels = encode_labels(x[:, j])
                self.categories_.append({v: k for k, v in enumerate(labels)})
            else:
                self.categories_.append(None)
        return self

    def transform(self, x: np.ndarray) -> np.ndarray:
        """Codes (n, m) int64; a label not seen in training gets a code no rule names."""
        out = np.empty(x.shape, dtype=np.int64)
        cont = np.flatnonzero(~self.labels_)
        if cont.size:
            assert self.discretizer_ is not None
            out[:, cont] = self.discretizer_.transform(x[:, cont].astype(np.float64))
        for j, cats in enumerate(self.categories_):
            if cats is not None:
                codes, labels = encode_labels(x[:, j])
                lut = np.asarray([cats.get(v, len(cats)) for v in labels] + [len(cats)],
                                 dtype=np.int64)  # unseen and missing: a code no rule names
                out[:, j] = lut[codes]
        return out


def _check_choice(name: str, value: Any, choices: Sequence[str]) -> None:
    if not isinstance(value, str) or value not in choices:
        raise ConfigError(f"{name} must be one of {', '.join(choices)}, got {value!r}")


def _names(est: BaseEstimator, m: int) -> list[str]:
    names = getattr(est, "feature_names_in_", None)
    return [str(c) for c in names] if names is not None else [f"x{j}" for j in range(m)]


#: The configurations ``inducer="auto"`` chooses among, by name: the parameters each sets (the
#: others are the estimator's own). "lookup" is the null model: it does not generalise.
CANDIDATES: dict[str, dict[str, Any]] = {
    "lookup": {"inducer": "lookup", "kind": "possible", "partial": False, "n_subtables": 0},
    "lem2": {"inducer": "lem2"},
    "dynamic": {"inducer": "lem2", "n_subtables": 10},
    "cn2": {"inducer": "cn2"},
}
AUTO = ("lookup", "lem2", "dynamic", "cn2")
#: The five parameters a candidate configuration consists of.
CONFIG_KEYS = ("inducer", "kind", "voting", "partial", "n_subtables")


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
    categorical, max_labels : which columns are labels (see the module docstring).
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
        inducer: str = "auto",
        candidates: Sequence[str] = AUTO,
        cv: int = 5,
        cv_repeats: int = 3,
        kind: str = "certain",
        voting: str = "laplace",
        partial: bool = True,
        attributes: Any = "all",
        n_reducts: int = 5,
        validation: float = 0.3,
        n_subtables: int = 0,
        subtable_fraction: float = 0.5,
        discretizer: Any = "md_local",
        categorical: Any = "auto",
        max_labels: int = 10,
        random_state: int = 0,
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

    def __sklearn_tags__(self):  # type: ignore[no-untyped-def]
        tags = super().__sklearn_tags__()
        tags.input_tags.string = True
        tags.input_tags.categorical = True
        return tags

    def _check_params(self) -> None:
        _check_choice("inducer", self.inducer, ["auto", *INDUCERS])
        if self.inducer == "auto":
            cands = self.candidates
            if (isinstance(cands, str) or not isinstance(cands, Sequence) or not cands
                    or any(not isinstance(c, str) or c not in CANDIDATES for c in cands)
                    or len(set(cands)) != len(cands)):
                raise ConfigError(
                    f"candidates must be a non-empty sequence of distinct names from "
                    f"{', '.join(CANDIDATES)}, got {cands!r}")
            if (not isinstance(self.cv, numbers.Integral) or isinstance(self.cv, bool)
                    or self.cv < 2):
                raise ConfigError(f"cv must be an integer of at least 2, got {self.cv!r}")
            if (not isinstance(self.cv_repeats, numbers.Integral)
                    or isinstance(self.cv_repeats, bool) or self.cv_repeats < 1):
                raise ConfigError(
                    f"cv_repeats must be an integer of at least 1, got {self.cv_repeats!r}")
        _check_choice("kind", self.kind, RULE_KINDS)
        _check_choice("voting", self.voting, list(VOTING))
        if not isinstance(self.partial, bool | np.bool_):
            raise ConfigError(f"partial must be True or False, got {self.partial!r}")
        if not isinstance(self.n_reducts, numbers.Integral) or self.n_reducts < 0:
            raise ConfigError(f"n_reducts must be a non-negative integer, got {self.n_reducts!r}")
        if not isinstance(self.n_subtables, numbers.Integral) or self.n_subtables < 0:
            raise ConfigError(f"n_subtables must be a non-negative integer, got {self.n_subtables!r}")
        if (not isinstance(self.subtable_fraction, numbers.Real)
                or not 0.0 < float(self.subtable_fraction) <= 1.0):
            raise ConfigError(
                f"subtable_fraction must lie in (0, 1], got {self.subtable_fraction!r}")
        if not isinstance(self.random_state, numbers.Integral):
            raise ConfigError(f"random_state must be an integer, got {self.random_state!r}")

    def _attribute_choice(self, names: list[str]) -> Any:
        a = self.attributes
        if isinstance(a, str):
            _check_choice("attributes", a, ATTRIBUTE_CHOICES)
            return a
        try:
            items = list(a)
        except TypeError:
            raise ConfigError("attributes must be 'all', 'reduct', 'best' or a list of columns") from None
        out = []
        for item in items:
            if isinstance(item, numbers.Integral) and not isinstance(item, bool):
                if not 0 <= item < len(names):
                    raise ConfigError(f"attribute index {item} is out of range")
                out.append(names[int(item)])
            elif str(item) in names:
                out.append(str(item))
            else:
                raise ConfigError(f"unknown attribute {item!r}")
        return out

    # ------------------------------------------------------------------ one configuration
    def _config(self, name: str | None) -> dict[str, Any]:
        """The five parameters of candidate ``name`` (None: the estimator's own)."""
        own = {k: getattr(self, k) for k in CONFIG_KEYS}
        return own if name is None else {**own, **CANDIDATES[name]}

    def _encode(self, X: np.ndarray, y: np.ndarray, names: list[str]) -> tuple[_Coder, DecisionTable]:
        coder = _Coder(self.discretizer, self.categorical, self.max_labels).fit(X, y)
        return coder, DecisionTable.from_arrays(coder.transform(X), y, names, "__y")

    def _rules(self, table: DecisionTable, attributes: Any, config: dict[str, Any]) -> tuple[
        RuleSet, list[RuleSet]
    ]:
        rules = fit_rules(
            table, inducer=config["inducer"], kind=config["kind"], voting=config["voting"],
            attributes=attributes, n_reducts=int(self.n_reducts), validation=self.validation,
            seed=int(self.random_state),
        )
        subs = subtable_rules(
            table, int(config["n_subtables"]), float(self.subtable_fraction),
            np.random.default_rng([int(self.random_state), 1]),  # not best's held-out draw
            inducer=config["inducer"], kind=config["kind"], attributes=list(rules.attributes),
        )
        return rules, subs

    @staticmethod
    def _proba(codes: np.ndarray, names: list[str], rules: RuleSet, subs: list[RuleSet],
               config: dict[str, Any]) -> np.ndarray:
        # the rules know the training classes 0..k-1 in order: columns match classes_
        whole, *parts = [predict_proba(r, codes, columns=names, voting=config["voting"],
                                       partial=bool(config["partial"]))
                         for r in [rules, *subs]]
        return 0.5 * whole + 0.5 * np.mean(parts, axis=0) if parts else whole

    # ------------------------------------------------------------------ choosing by CV
    def _select(self, X: np.ndarray, y: np.ndarray, names: list[str], attributes: Any,
                coder: _Coder, table: DecisionTable) -> tuple[str, dict[str, float], int]:
        """(chosen candidate, cross-validated accuracy per candidate evaluated, folds);
        ``coder`` and ``table``: those of all the training data."""
        cands = list(self.candidates)
        learners = [c for c in cands if c != "lookup"]
        k = int(self.cv)
        if len(cands) == 1 or np.bincount(y).max() < k or np.unique(y).size < 2:
            return (learners or cands)[0], {}, 0
        order = (["lookup"] if "lookup" in cands else []) + learners
        reps = int(self.cv_repeats)
        right = {c: np.zeros((reps, y.size), dtype=np.int64) for c in order}
        encoded: dict[int, list[tuple[np.ndarray, np.ndarray, DecisionTable]]] = {}

        def repeat(r: int) -> list[tuple[np.ndarray, np.ndarray, DecisionTable]]:
            """The folds of repeat r: (held-out objects, their codes, the table of the rest)."""
            if r not in encoded:
                # repeat 0 has the seed of a single cross-validation (cv_repeats=1)
                folds = stratified_folds(y, k, [int(self.random_state), 2, *([r] if r else [])])
                encoded[r] = []
                for f in range(k):
                    fit, held = np.flatnonzero(folds != f), np.flatnonzero(folds == f)
                    if coder.discretizer_ is None:  # labels only: a fold's coder would code alike
                        encoded[r].append((held, np.asarray(table.codes[held]), subtable(table, fit)))
                    else:  # cuts fitted without the held-out objects
                        c_f, t_f = self._encode(X[fit], y[fit], names)
                        encoded[r].append((held, c_f.transform(X[held]), t_f))
            return encoded[r]

        scores: dict[str, float] = {}
        ran: dict[str, int] = {}  # repeats run per candidate
        for c in order:
            config = self._config(c)
            for r in range(reps):
                for held, codes, t_f in repeat(r):
                    # a fold's table may lack a class (one of a single object, held out): its
                    # decision codes and probability columns are those of the classes it has
                    if c == "lookup" and isinstance(attributes, str) and attributes == "all":
                        # what its rules predict, quicker
                        guess = np.asarray(t_f.dlabels, dtype=np.int64)[lookup_classes(t_f, codes)]
                    else:
                        rules, subs = self._rules(t_f, attributes, config)
                        proba = self._proba(codes, names, rules, subs, config)
                        guess = np.asarray(rules.class_labels, dtype=np.int64)[
                            np.argmax(proba, axis=1)]
                    right[c][r, held] = guess == y[held]
                ran[c] = r + 1
                if c != "lookup" and right[c][: r + 1].all():
                    break  # no error in a whole cross-validation: the repeats can only confirm it
            scores[c] = float(right[c][:ran[c]].mean())
            if c != "lookup" and scores[c] == 1.0:
                break  # no rule learner can beat it, and ties go to the earlier
        done = [c for c in learners if c in scores]
        if not done:
            return "lookup", scores, k
        best = max(done, key=lambda c: (scores[c], -done.index(c)))
        if "lookup" in scores:
            n = min(ran[best], ran["lookup"])
            diff = (right[best][:n] - right["lookup"][:n]).reshape(-1)
            se = float(diff.std(ddof=1) / np.sqrt(diff.size))  # (size >= cv >= 2)
            if scores["lookup"] >= scores[best] - se:
                return "lookup", scores, k
        return best, scores, k

    # ------------------------------------------------------------------ the estimator API
    def fit(self, X: Any, y: Any) -> RoughSetClassifier:
        self._check_params()
        X, y = validate_data(self, X, y, dtype=None, accept_sparse=False)
        check_classification_targets(y)
        self.classes_, ycodes = np.unique(y, return_inverse=True)
        ycodes = ycodes.reshape(-1)
        names = _names(self, X.shape[1])
        attributes = self._attribute_choice(names)
        self.coder_, table = self._encode(X, ycodes, names)
        if self.inducer == "auto":
            self.chosen_, self.cv_scores_, self.cv_folds_ = self._select(
                X, ycodes, names, attributes, self.coder_, table)
            self.chosen_params_ = self._config(self.chosen_)
        else:
            self.chosen_, self.cv_scores_, self.cv_folds_ = self.inducer, {}, 0
            self.chosen_params_ = self._config(None)
        self.label_columns_ = self.coder_.labels_
        self.discretizer_ = self.coder_.discretizer_
        self.rules_, self.subtable_rules_ = self._rules(table, attributes, self.chosen_params_)
        self.attributes_ = list(self.rules_.attributes) if self.rules_.rules else []
        return self

    def predict_proba(self, X: Any) -> np.ndarray:
        check_is_fitted(self)
        X = validate_data(self, X, dtype=None, accept_sparse=False, reset=False)
        return self._proba(self.coder_.transform(X), _names(self, X.shape[1]), self.rules_,
                           self.subtable_rules_, self.chosen_params_)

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

    def __sklearn_tags__(self):  # type: ignore[no-untyped-def]
        tags = super().__sklearn_tags__()
        tags.input_tags.string = True
        tags.input_tags.categorical = True
        tags.target_tags.required = True
        return tags

    def fit(self, X: Any, y: Any) -> ReductSelector:
        _check_choice("search", self.search, ["greedy", "exact"])
        _check_choice("quality", self.quality, list(QUALITIES))
        X, y = validate_data(self, X, y, dtype=None, accept_sparse=False)
        check_classification_targets(y)
        _, ycodes = np.unique(y, return_inverse=True)
        coder = _Coder(self.discretizer, self.categorical, self.max_labels).fit(X, ycodes)
        names = _names(self, X.shape[1])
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

    def __sklearn_tags__(self):  # type: ignore[no-untyped-def]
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

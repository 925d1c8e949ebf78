"""The rough-set rule classifier without scikit-learn: code the columns, choose a rule learner by
repeated cross-validation, induce its rules, classify by their votes.

:func:`fit_classifier` fits it on a value array and integer class codes and returns a
:class:`FittedClassifier`; ``RoughSetClassifier`` (:mod:`roughnav.roughsets.sklearn`) is its
scikit-learn face and ``roughnav classify`` its command line, and both give the same
predictions for the same values and parameters. :class:`ClassifierParams` holds the parameters,
documented on ``RoughSetClassifier``; its defaults are that estimator's.

**Columns.** X may hold numbers and labels. With ``categorical="auto"`` a column is a *label*
column when it holds a value that is not a number, or when its numbers are all integers with at
most ``max_labels`` distinct values (a code such as MONK's 1..4, a 0/1 flag); every other column
is *continuous* and discretised, with cuts fitted on the training data (``discretizer``).
``categorical`` may instead be "all", "none", a boolean mask or column indices. A label never
seen in training satisfies no rule condition; a continuous value outside the training range
falls into an outer interval.

**Missing cells** (None or NaN, in any column) are a value of their own, "missing" (the ``keep``
strategy of :mod:`roughnav.roughsets.missing`): the cuts are fitted without them, a rule may
name "missing" as a condition where the training data bear it out, and a missing cell of a new
row satisfies exactly such conditions.
"""

from __future__ import annotations

import numbers
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from roughnav.errors import ConfigError
from roughnav.roughsets.basic.table import DecisionTable
from roughnav.roughsets.classify.select import (
    ATTRIBUTE_CHOICES,
    INDUCERS,
    RULE_KINDS,
    fit_rules,
    lookup_classes,
    stratified_folds,
    subtable,
    subtable_rules,
)
from roughnav.roughsets.preprocess.discretize import METHODS, Discretizer
from roughnav.roughsets.rules.model import RuleSet
from roughnav.roughsets.rules.voting import VOTING, encode_labels, predict_proba

#: The configurations ``inducer="auto"`` chooses among, by name: the parameters each sets (the
#: others are the classifier's own). "lookup" is the null model: it does not generalise.
CANDIDATES: dict[str, dict[str, Any]] = {
    "lookup": {"inducer": "lookup", "kind": "possible", "partial": False, "n_subtables": 0},
    "lem2": {"inducer": "lem2"},
    "dynamic": {"inducer": "lem2", "n_subtables": 10},
    "cn2": {"inducer": "cn2"},
}
AUTO = ("lookup", "lem2", "dynamic", "cn2")
#: The five parameters a candidate configuration consists of.
CONFIG_KEYS = ("inducer", "kind", "voting", "partial", "n_subtables")

#: ``progress(done, total, what)``: called as the cross-validation of "auto" goes on.
Progress = Callable[[int, int, str], None]


def _is_number(v: Any) -> bool:
    return isinstance(v, numbers.Real) and not isinstance(v, bool | np.bool_)


def label_columns(x: np.ndarray, categorical: Any, max_labels: int) -> np.ndarray:
    """Which columns of ``x`` are label columns (see the module docstring)."""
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


class Coder:
    """Turns X into integer codes: label column j by its (normalised) labels 0..k-1, continuous
    column j by the fitted cuts, 0..k-1 for its k intervals; in both, code k is "missing" and
    code k + 1 a label not seen in training (which no rule names). ``discretizer``: a method
    name or a :class:`Discretizer` (its settings are used)."""

    # set by fit
    labels_: np.ndarray
    discretizer_: Discretizer | None
    categories_: list[dict[Any, int] | None]

    def __init__(self, discretizer: Any, categorical: Any, max_labels: int) -> None:
        self.discretizer = discretizer
        self.categorical = categorical
        self.max_labels = max_labels

    def fit(self, x: np.ndarray, y: np.ndarray, names: Sequence[str] | None = None) -> Coder:
        if not isinstance(self.max_labels, numbers.Integral) or self.max_labels < 0:
            raise ConfigError(f"max_labels must be a non-negative integer, got {self.max_labels!r}")
        names = [f"x{j}" for j in range(x.shape[1])] if names is None else list(names)
        self.labels_ = label_columns(x, self.categorical, int(self.max_labels))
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
            elif not isinstance(d, Discretizer):
                raise ConfigError(
                    f"discretizer must be a method name ({', '.join(METHODS)}), a "
                    f"RoughSetDiscretizer or None, got {d!r}"
                )
            # a fresh one of the same settings; NaN is "missing", a value of its own
            d = Discretizer(d.method, bins=d.bins, max_cuts=d.max_cuts, missing="keep")
            self.discretizer_ = d.fit(x[:, cont].astype(np.float64), y,
                                      [names[j] for j in cont.tolist()])
        self.categories_ = []
        for j in range(x.shape[1]):
            if self.labels_[j]:
                _, labels = encode_labels(x[:, j])
                self.categories_.append({v: k for k, v in enumerate(labels)})
            else:
                self.categories_.append(None)
        return self

    def transform(self, x: np.ndarray) -> np.ndarray:
        """Codes (n, m) int64 (see the class docstring)."""
        out = np.empty(x.shape, dtype=np.int64)
        cont = np.flatnonzero(~self.labels_)
        if cont.size:
            assert self.discretizer_ is not None
            codes = self.discretizer_.transform(x[:, cont].astype(np.float64))
            missing = np.asarray([c.size + 1 for c in self.discretizer_.cuts_], dtype=np.int64)
            out[:, cont] = np.where(codes < 0, missing, codes)  # NaN: "missing", code k
        for j, cats in enumerate(self.categories_):
            if cats is not None:
                codes, labels = encode_labels(x[:, j])
                k = len(cats)
                lut = np.asarray([cats.get(v, k + 1) for v in labels] + [k], dtype=np.int64)
                out[:, j] = lut[codes]  # code -1 (missing) picks the last entry, k
        return out

    def describe(self, j: int, code: int) -> str:
        """What code ``code`` of column j stands for: a label, an interval, "missing"."""
        cats = self.categories_[j]
        if cats is not None:
            return "missing" if code == len(cats) else str(list(cats)[code])  # codes in order
        assert self.discretizer_ is not None
        i = int(np.searchsorted(np.flatnonzero(~self.labels_), j))
        labels = self.discretizer_.interval_labels(i)
        return labels[code] if 0 <= code < len(labels) else "missing"


def check_choice(name: str, value: Any, choices: Sequence[str]) -> None:
    if not isinstance(value, str) or value not in choices:
        raise ConfigError(f"{name} must be one of {', '.join(choices)}, got {value!r}")


@dataclass(frozen=True)
class ClassifierParams:
    """The classifier's parameters (each is documented on ``RoughSetClassifier``, whose
    constructor has these defaults)."""

    inducer: str = "auto"
    candidates: Sequence[str] = AUTO
    cv: int = 5
    cv_repeats: int = 3
    kind: str = "certain"
    voting: str = "laplace"
    partial: bool = True
    attributes: Any = "all"
    n_reducts: int = 5
    validation: float = 0.3
    n_subtables: int = 0
    subtable_fraction: float = 0.5
    discretizer: Any = "md_local"
    categorical: Any = "auto"
    max_labels: int = 10
    random_state: int = 0

    def check(self) -> None:
        """Every parameter that does not depend on the data; a ConfigError names the first bad one."""
        check_choice("inducer", self.inducer, ["auto", *INDUCERS])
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
        check_choice("kind", self.kind, RULE_KINDS)
        check_choice("voting", self.voting, list(VOTING))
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

    def config(self, name: str | None) -> dict[str, Any]:
        """The five parameters of candidate ``name`` (None: the classifier's own)."""
        own = {k: getattr(self, k) for k in CONFIG_KEYS}
        return own if name is None else {**own, **CANDIDATES[name]}

    def attribute_choice(self, names: list[str]) -> Any:
        """``attributes`` checked against the column names (a list: names)."""
        a = self.attributes
        if isinstance(a, str):
            check_choice("attributes", a, ATTRIBUTE_CHOICES)
            return a
        try:
            items = list(a)
        except TypeError:
            raise ConfigError("attributes must be 'all', 'reduct', 'best' or a list of columns") from None
        out = []
        for item in items:
            if isinstance(item, numbers.Integral) and not isinstance(item, bool):
                if not 0 <= int(item) < len(names):
                    raise ConfigError(f"attribute index {item} is out of range")
                out.append(names[int(item)])
            elif str(item) in names:
                out.append(str(item))
            else:
                raise ConfigError(f"unknown attribute {item!r}")
        return out


@dataclass
class FittedClassifier:
    """A fitted classifier: how it codes X, what it chose, its rules. ``predict_proba`` gives one
    column per class code 0..k-1 of the training labels."""

    names: list[str]
    coder: Coder
    chosen: str
    chosen_params: dict[str, Any]
    cv_scores: dict[str, float]
    cv_folds: int
    rules: RuleSet
    subtable_rules: list[RuleSet] = field(default_factory=list)

    @property
    def attributes(self) -> list[str]:
        """Names of the columns the rules were induced on ([] without rules)."""
        return list(self.rules.attributes) if self.rules.rules else []

    def predict_proba(self, x: np.ndarray) -> np.ndarray:
        return _proba(self.coder.transform(x), self.names, self.rules, self.subtable_rules,
                      self.chosen_params)


def _encode(p: ClassifierParams, x: np.ndarray, y: np.ndarray, names: list[str]) -> tuple[
    Coder, DecisionTable
]:
    coder = Coder(p.discretizer, p.categorical, p.max_labels).fit(x, y, names)
    return coder, DecisionTable.from_arrays(coder.transform(x), y, names, "__y")


def _rules(p: ClassifierParams, table: DecisionTable, attributes: Any,
           config: dict[str, Any]) -> tuple[RuleSet, list[RuleSet]]:
    rules = fit_rules(
        table, inducer=config["inducer"], kind=config["kind"], voting=config["voting"],
        attributes=attributes, n_reducts=int(p.n_reducts), validation=p.validation,
        seed=int(p.random_state),
    )
    subs = subtable_rules(
        table, int(config["n_subtables"]), float(p.subtable_fraction),
        np.random.default_rng([int(p.random_state), 1]),  # not best's held-out draw
        inducer=config["inducer"], kind=config["kind"], attributes=list(rules.attributes),
    )
    return rules, subs


def _proba(codes: np.ndarray, names: list[str], rules: RuleSet, subs: list[RuleSet],
           config: dict[str, Any]) -> np.ndarray:
    # the rules know the training classes 0..k-1 in order: columns match the class codes
    whole, *parts = [predict_proba(r, codes, columns=names, voting=config["voting"],
                                   partial=bool(config["partial"]))
                     for r in [rules, *subs]]
    return 0.5 * whole + 0.5 * np.mean(parts, axis=0) if parts else whole


def _select(p: ClassifierParams, x: np.ndarray, y: np.ndarray, names: list[str], attributes: Any,
            coder: Coder, table: DecisionTable, progress: Progress | None) -> tuple[
    str, dict[str, float], int
]:
    """(chosen candidate, cross-validated accuracy per candidate evaluated, folds); ``coder`` and
    ``table``: those of all the training data."""
    cands = list(p.candidates)
    learners = [c for c in cands if c != "lookup"]
    k = int(p.cv)
    if len(cands) == 1 or np.bincount(y).max() < k or np.unique(y).size < 2:
        return (learners or cands)[0], {}, 0
    order = (["lookup"] if "lookup" in cands else []) + learners
    reps = int(p.cv_repeats)
    right = {c: np.zeros((reps, y.size), dtype=np.int64) for c in order}
    encoded: dict[int, list[tuple[np.ndarray, np.ndarray, DecisionTable]]] = {}

    def repeat(r: int) -> list[tuple[np.ndarray, np.ndarray, DecisionTable]]:
        """The folds of repeat r: (held-out objects, their codes, the table of the rest)."""
        if r not in encoded:
            # repeat 0 has the seed of a single cross-validation (cv_repeats=1)
            folds = stratified_folds(y, k, [int(p.random_state), 2, *([r] if r else [])])
            encoded[r] = []
            for f in range(k):
                fit, held = np.flatnonzero(folds != f), np.flatnonzero(folds == f)
                if coder.discretizer_ is None:  # labels only: a fold's coder would code alike
                    encoded[r].append((held, np.asarray(table.codes[held]), subtable(table, fit)))
                else:  # cuts fitted without the held-out objects
                    c_f, t_f = _encode(p, x[fit], y[fit], names)
                    encoded[r].append((held, c_f.transform(x[held]), t_f))
        return encoded[r]

    scores: dict[str, float] = {}
    ran: dict[str, int] = {}  # repeats run per candidate
    total, done_cv = len(order) * reps, 0
    for c in order:
        config = p.config(c)
        for r in range(reps):
            for held, codes, t_f in repeat(r):
                # a fold's table may lack a class (one of a single object, held out): its
                # decision codes and probability columns are those of the classes it has
                if c == "lookup" and isinstance(attributes, str) and attributes == "all":
                    # what its rules predict, quicker
                    guess = np.asarray(t_f.dlabels, dtype=np.int64)[lookup_classes(t_f, codes)]
                else:
                    rules, subs = _rules(p, t_f, attributes, config)
                    proba = _proba(codes, names, rules, subs, config)
                    guess = np.asarray(rules.class_labels, dtype=np.int64)[
                        np.argmax(proba, axis=1)]
                right[c][r, held] = guess == y[held]
            ran[c] = r + 1
            done_cv += 1
            if progress is not None:
                progress(done_cv, total, "cross-validations")
            if c != "lookup" and right[c][: r + 1].all():
                break  # no error in a whole cross-validation: the repeats can only confirm it
        done_cv += reps - ran[c]  # repeats skipped count as done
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


def fit_classifier(x: np.ndarray, y: np.ndarray, params: ClassifierParams | None = None,
                   names: Sequence[str] | None = None, *,
                   progress: Progress | None = None) -> FittedClassifier:
    """Fit the classifier on values ``x`` (n, m) and class codes ``y`` (n,) in 0..k-1, each
    class present; ``names``: the column names (default x0, x1, ...)."""
    p = params if params is not None else ClassifierParams()
    p.check()
    x = np.asarray(x)
    y = np.asarray(y, dtype=np.int64).reshape(-1)
    cols = [str(c) for c in names] if names is not None else [f"x{j}" for j in range(x.shape[1])]
    attributes = p.attribute_choice(cols)
    coder, table = _encode(p, x, y, cols)
    if p.inducer == "auto":
        chosen, scores, folds = _select(p, x, y, cols, attributes, coder, table, progress)
        chosen_params = p.config(chosen)
    else:
        chosen, scores, folds = p.inducer, {}, 0
        chosen_params = p.config(None)
    rules, subs = _rules(p, table, attributes, chosen_params)
    return FittedClassifier(cols, coder, chosen, chosen_params, scores, folds, rules, subs)


__all__ = [
    "AUTO",
    "CANDIDATES",
    "CONFIG_KEYS",
    "ClassifierParams",
    "Coder",
    "FittedClassifier",
    "fit_classifier",
    "label_columns",
]

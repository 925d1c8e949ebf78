"""Classification with a :class:`~roughnav.roughsets.rules.RuleSet`: rules vote, the votes decide.

Every rule whose conditions a row satisfies votes for each decision it names with a weight set by
``voting`` (:data:`VOTING`, from the measures of :mod:`roughnav.roughsets.quality`); the row gets
the class with the largest sum. Ties go to the class first in label order (as ``numpy.argmax``
over ``RuleSet.class_labels``, so that :func:`predict` is the arg-max of :func:`predict_proba`).
In a decision list (``RuleSet.ordered``, CN2's) only the first rule a row matches votes, for its
class counts (its support per decision, whatever ``voting`` says), and partial matching does not
apply.
Where no rule fires (or every vote weighs 0) the row gets the default class: ``default=`` if
given, else the rule set's (the majority class of the training table, stored by
:func:`~roughnav.roughsets.quality.measure_rules`), else — for a rule file without classes — the
class with the largest summed support of its rules. Its probabilities are then the training
class frequencies when the default is their most frequent class, else all mass on the default.

**Open world.** Rules fire wherever their conditions match, on value combinations the training
table never showed too: a classifier must answer for new rows. The training domain that
:class:`RuleSet` carries is the shield's reading (the paper consults its table only inside it);
``within_domain=True`` applies it here as well (rows outside it get the default class).

**Labels.** Rows and rules are compared after one normalisation, the reader's rule for integers
(:mod:`roughnav.roughsets.io`): an ``int`` (or numpy integer, or bool) is that integer; a float
with an integral value is that integer; a string is stripped of surrounding spaces, and a
*canonical* integer text (``str(int(s)) == s``: ``"7"``, ``"-3"``) is that integer; any other
string stays as it is. So ``{"a": "1"}`` matches a rule ``a=1`` whose value is the integer 1, and
a row holding the integer 1 matches a rule whose value is the text ``"1"``; but ``"01"``,
``"+1"`` and ``"1.0"`` are other labels, as in the reader. ``None``, NaN and the empty string are
missing values: they satisfy no condition, except a condition on the missing-value label ``?``
(:data:`~roughnav.roughsets.missing.MISSING_LABEL`) of rules induced with ``missing="keep"``,
which is what a missing cell became in training.

Rows may be a :class:`DecisionTable`, a pandas or polars DataFrame or pyarrow Table, a sequence
of mappings (attribute -> value), or a 2-D array with ``columns=`` naming its columns. Columns the
rules do not use are ignored; a column they use must be there.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping, Sequence
from concurrent.futures import ThreadPoolExecutor
from typing import Any, NamedTuple

import numpy as np

from roughnav.errors import ConfigError, InputError
from roughnav.roughsets._compiled import rules as rule_kernels
from roughnav.roughsets.basic.table import DecisionTable
from roughnav.roughsets.labels import Label, encode_labels, label_key, labels_array, normalize_label
from roughnav.roughsets.preprocess.missing import MISSING_LABEL
from roughnav.roughsets.rules.measures import rule_quality
from roughnav.roughsets.rules.rule import RuleSetFields

VOTING: dict[str, str] = {
    "support": "the rule's support for the decision: training objects matching it with that "
    "decision",
    "confidence": "its confidence, support / matches",
    "coverage": "its coverage, support / the class's training objects",
    "laplace": "its Laplace estimate (support + 1) / (matches + k), k classes (R: X.laplace)",
    "count": "1: the number of matching rules (R: X.rulesCounting)",
    "strength": "support × number of conditions (R: X.ruleStrength)",
}
DEFAULT_VOTING = "support"
#: Rows are matched in blocks of this many, in threads (the kernel releases the GIL).
BLOCK_ROWS = 20_000


class Votes(NamedTuple):
    """The vote sums of each row (n × classes, columns in ``classes`` order), the number of rules
    that matched it completely, and — for rows no rule matched completely, with ``partial`` —
    the number that matched it in part (else 0)."""

    classes: tuple[Label, ...]
    scores: np.ndarray
    fired: np.ndarray
    partly: np.ndarray


# ---------------------------------------------------------------------- reading the rows
def _columns(rows: Any, names: Sequence[str], columns: Sequence[str] | None,
             na: frozenset[str] | set[str] = frozenset({""})) -> tuple[
    list[tuple[np.ndarray, Sequence[Any]]], int
]:
    """For each name, (codes, labels) of that column of ``rows`` (code −1: missing), and n.
    ``na``: the cell texts that mean "missing" in a file or frame (default: the empty cell)."""
    from roughnav.roughsets.io import read as tio

    if isinstance(rows, DecisionTable):
        have = {a: j for j, a in enumerate(rows.conditions)}
        out: list[tuple[np.ndarray, Sequence[Any]]] = []
        for a in names:
            if a in have:
                out.append((np.asarray(rows.codes[:, have[a]]), rows.labels[have[a]]))
            elif a == rows.decision:
                out.append((np.asarray(rows.dcodes), rows.dlabels))
            else:
                raise InputError(f"the data lack attribute {a!r}, which the rules use")
        return out, rows.n_objects
    if isinstance(rows, np.ndarray) and rows.dtype.kind in "iu":  # codes: no object per cell
        if rows.ndim != 2 or columns is None or len(columns) != rows.shape[1]:
            raise InputError("a 2-D array of rows needs columns= naming each of its columns")
        index = {str(c): j for j, c in enumerate(columns)}
        out = []
        for a in names:
            u, inv = np.unique(rows[:, _need(index, a)], return_inverse=True)
            out.append((inv.reshape(-1), [int(v) for v in u]))
        return out, rows.shape[0]
    if isinstance(rows, np.ndarray) or columns is not None:
        arr = np.asarray(rows)
        if arr.ndim != 2 or columns is None or len(columns) != arr.shape[1]:
            raise InputError("a 2-D array of rows needs columns= naming each of its columns")
        index = {str(c): j for j, c in enumerate(columns)}
        return [encode_labels(arr[:, _need(index, a)]) for a in names], arr.shape[0]
    src = rows if isinstance(rows, tio.Source) else tio.frame_source(rows)
    if src is not None:
        index = {c: j for j, c in enumerate(src.columns)}
        out = []
        for a in names:
            col = tio.encode(src.arrays[_need(index, a)], a, na=na, where=f"{src.name}: ",
                             place=src.place)
            out.append((np.asarray(col.codes), col.labels))
        n = len(src.arrays[0]) if src.arrays else 0
        return out, n
    if isinstance(rows, Mapping):
        raise InputError("rows must be a sequence of mappings, a table or a frame, not one mapping")
    rows = list(rows)
    for i, r in enumerate(rows):
        if not isinstance(r, Mapping):
            raise InputError(f"row {i + 1} is a {type(r).__name__}, not a mapping of attribute: value")
    out = []
    for a in names:
        try:
            out.append(encode_labels(np.asarray([r[a] for r in rows], dtype=object)))
        except KeyError:
            i = next(i for i, r in enumerate(rows) if a not in r)
            raise InputError(f"row {i + 1} lacks attribute {a!r}, which the rules use") from None
    return out, len(rows)


def _need(index: Mapping[str, int], a: str) -> int:
    if a not in index:
        raise InputError(f"the data lack column {a!r}, which the rules use")
    return index[a]


def _lookup(codes: np.ndarray, labels: Sequence[Any], index: Mapping[Any, int]) -> np.ndarray:
    """The codes of one column re-coded to ``index`` (value -> number); −1 where the value is
    missing or named by no rule."""
    lut = np.full(len(labels) + 1, -1, dtype=np.int32)  # the last entry serves code −1
    for k, lab in enumerate(labels):
        lut[k] = index.get(normalize_label(lab), -1)
    # a missing cell is the label '?' that missing="keep" gave missing cells in training
    lut[-1] = index.get(MISSING_LABEL, -1)
    return lut[np.asarray(codes, dtype=np.int64)]


# ---------------------------------------------------------------------- voting
def _weights(rules: RuleSetFields, voting: str, classes: Sequence[Label]) -> tuple[
    np.ndarray, np.ndarray, np.ndarray
]:
    """Per rule its votes as CSR: (start, class numbers, weights)."""
    if voting not in VOTING:
        raise ConfigError(f"unknown voting {voting!r} (choose from: {', '.join(VOTING)})")
    number = {v: i for i, v in enumerate(classes)}
    start, cls, w = [0], [], []
    for r in rules.rules:
        if voting == "count":
            pairs = [(v, 1.0) for v in r.sorted_decisions]
        elif voting == "support" and r.counts is None:
            pairs = [(v, float(r.support)) for v in r.sorted_decisions]
        else:
            q = rule_quality(rules, r)
            if voting == "support":
                pairs = [(x.decision, float(x.support)) for x in q]
            elif voting == "strength":
                pairs = [(x.decision, float(x.support * len(r.conditions))) for x in q]
            else:
                if any(getattr(x, voting) is None for x in q):  # coverage needs class sizes
                    raise InputError(
                        f"voting by {voting} needs the training class sizes, which these rules "
                        "do not carry (a rule file without 'classes'); measure them on their "
                        "training table (measure_rules) or vote by support or confidence")
                pairs = [(x.decision, float(getattr(x, voting))) for x in q]
        for v, weight in pairs:
            if v in number:
                cls.append(number[v])
                w.append(weight)
        start.append(len(cls))
    return (np.asarray(start, dtype=np.int64), np.asarray(cls, dtype=np.int32),
            np.asarray(w, dtype=np.float64))


def _compile(rules: RuleSetFields) -> tuple[list[str], list[dict[Any, int]], np.ndarray, np.ndarray,
                                       np.ndarray]:
    """The attributes the conditions use, per attribute its condition values (normalised) ->
    number, and the conditions as CSR (start, attribute numbers, value numbers)."""
    attrs: list[str] = []
    where: dict[str, int] = {}
    values: list[dict[Any, int]] = []
    start, cattr, cval = [0], [], []
    for r in rules.rules:
        for a, v in r.conditions:
            if a not in where:
                where[a] = len(attrs)
                attrs.append(a)
                values.append({})
            j = where[a]
            lab = normalize_label(v)
            cattr.append(j)
            cval.append(values[j].setdefault(lab, len(values[j])))
        start.append(len(cattr))
    return (attrs, values, np.asarray(start, dtype=np.int64), np.asarray(cattr, dtype=np.int32),
            np.asarray(cval, dtype=np.int32))


def votes(
    rules: RuleSetFields,
    rows: Any,
    *,
    voting: str = DEFAULT_VOTING,
    partial: bool = True,
    within_domain: bool = False,
    columns: Sequence[str] | None = None,
    na: Iterable[str] = ("",),
    progress: Callable[[int, int], None] | None = None,
) -> Votes:
    """The vote sums per row and class (``rules.class_labels`` order) and how many rules
    matched each row.

    ``voting``: see :data:`VOTING`; ``partial``: LERS' partial matching for rows no rule matches
    completely; in a decision list (``rules.ordered``) only the first matching rule votes, with
    its class counts whatever ``voting`` says, and a row no rule matches gets the default
    class; ``within_domain``: rows outside the rules' training domain get no votes;
    ``columns``: the column names of a 2-D array of rows; ``na``: the cell texts that mean
    "missing" in a file or frame; ``progress(done, total)``: called as blocks of rows are done.
    """
    classes = rules.class_labels
    attrs, values, start, cattr, cval = _compile(rules)
    dattrs = list(rules.domain_attributes) if within_domain and rules.domain is not None else []
    cols, n = _columns(rows, list(dict.fromkeys([*attrs, *dattrs])), columns, set(na))
    by_name = dict(zip(dict.fromkeys([*attrs, *dattrs]), cols, strict=True))
    codes = np.full((n, max(1, len(attrs))), -1, dtype=np.int32)
    for j, a in enumerate(attrs):
        codes[:, j] = _lookup(*by_name[a], values[j])
    vstart, vcls, vw = _weights(rules, "support" if rules.ordered else voting, classes)
    scores = np.zeros((n, len(classes)), dtype=np.float64)
    fired = np.zeros(n, dtype=np.int32)
    blocks = [(lo, min(n, lo + BLOCK_ROWS)) for lo in range(0, n, BLOCK_ROWS)]

    partly = np.zeros(n, dtype=np.int32)

    def run(block: tuple[int, int]) -> tuple[int, int]:
        lo, hi = block
        s, f = rule_kernels.rule_votes(codes[lo:hi], start, cattr, cval, vstart, vcls, vw, len(classes),
                            rules.ordered)
        if partial and not rules.ordered and (f == 0).any():
            rows = np.flatnonzero(f == 0).astype(np.int64)
            ps, pf = rule_kernels.partial_votes(codes[lo:hi], rows, start, cattr, cval, vstart, vcls, vw,
                                     len(classes))
            s[rows] = ps
            partly[lo + rows] = pf
        scores[lo:hi], fired[lo:hi] = s, f
        return block

    done = 0
    with ThreadPoolExecutor(max_workers=min(len(blocks), 2) or 1) as pool:
        for lo, hi in pool.map(run, blocks):
            done += hi - lo
            if progress is not None:
                progress(done, n)
    if dattrs:
        inside = _in_domain(rules, [by_name[a] for a in dattrs], n)
        scores[~inside] = 0.0
        fired[~inside] = 0
        partly[~inside] = 0
    return Votes(classes, scores, fired, partly)


def _in_domain(rules: RuleSetFields, cols: list[tuple[np.ndarray, Sequence[Any]]], n: int) -> np.ndarray:
    """Rows whose values on the domain attributes form a combination of the rules' domain."""
    assert rules.domain is not None
    index = [dict[Any, int]() for _ in cols]
    tuples = []
    for t in rules.domain:
        tuples.append([index[j].setdefault(normalize_label(v), len(index[j])) for j, v in enumerate(t)])
    # each row's and each domain tuple's combination as one int64 key, built column by column
    # in mixed radix; whenever the next radix could overflow int64 (9 attributes of 255 values
    # already do), the keys seen so far are renumbered densely (at most n + len(tuples) of them)
    keys = np.zeros(n, dtype=np.int64)
    want = np.zeros(len(tuples), dtype=np.int64)
    bound = 1  # every key so far is < bound
    ok = np.ones(n, dtype=bool)
    for j, (codes, labels) in enumerate(cols):
        radix = len(index[j]) + 1
        if bound > (2**62) // radix:
            _, inv = np.unique(np.concatenate([keys, want]), return_inverse=True)
            inv = inv.reshape(-1).astype(np.int64)
            keys, want, bound = inv[:n], inv[n:], int(inv.max(initial=0)) + 1
        c = _lookup(codes, labels, index[j]).astype(np.int64)
        ok &= c >= 0
        keys = keys * radix + (c + 1)
        want = want * radix + (np.asarray([t[j] for t in tuples], dtype=np.int64) + 1)
        bound *= radix
    return ok & np.isin(keys, want)


def default_class(rules: RuleSetFields, default: Label | None = None) -> Label:
    """The class given where no rule fires (see the module docstring)."""
    classes = rules.class_labels
    if default is not None:
        lab = normalize_label(default)
        match = [v for v in classes if normalize_label(v) == lab]
        if not match:
            raise ConfigError(
                f"default class {default!r} is not a class of the rules "
                f"({', '.join(map(str, classes))})"
            )
        return match[0]
    if rules.default is not None:
        return rules.default
    if not classes:
        raise InputError("the rule set has no rules and no classes: nothing to predict")
    total: dict[Label, int] = dict.fromkeys(classes, 0)
    for r in rules.rules:
        for v in r.decisions:
            total[v] += r.support
    return max(sorted(total, key=label_key), key=lambda v: total[v])


def _fallback(rules: RuleSetFields, default: Label | None) -> np.ndarray:
    """The probabilities of a row without votes: the training class frequencies when their
    arg-max is the default class, else all mass on the default class."""
    classes = rules.class_labels
    d = default_class(rules, default)
    if rules.classes is not None:
        counts = np.asarray([c for _, c in rules.classes], dtype=np.float64)
        if counts.sum() > 0 and classes[int(np.argmax(counts))] == d:
            return counts / counts.sum()
    p = np.zeros(len(classes))
    p[classes.index(d)] = 1.0
    return p


def predict_proba(rules: RuleSetFields, rows: Any, *, default: Label | None = None,
                  **options: Any) -> np.ndarray:
    """(n, len(rules.class_labels)) probabilities: each row's votes over their sum; a row
    without votes gets :func:`default_class`'s (see the module docstring). ``options``: those of
    :func:`votes`."""
    v = votes(rules, rows, **options)
    return _proba(rules, v, default)


def _proba(rules: RuleSetFields, v: Votes, default: Label | None) -> np.ndarray:
    total = v.scores.sum(axis=1)
    out = np.empty_like(v.scores)
    some = total > 0
    out[some] = v.scores[some] / total[some, None]
    out[~some] = _fallback(rules, default)
    return out


def predict(rules: RuleSetFields, rows: Any, *, default: Label | None = None,
            **options: Any) -> np.ndarray:
    """The predicted class of each row, the arg-max of :func:`predict_proba` (an array of
    labels; object dtype when they mix types)."""
    return labels_array(rules.class_labels)[np.argmax(
        predict_proba(rules, rows, default=default, **options), axis=1)]


def decide(rules: RuleSetFields, v: Votes, default: Label | None = None) -> tuple[np.ndarray, np.ndarray]:
    """(class number of each row in ``rules.class_labels``, probabilities) from its votes."""
    proba = _proba(rules, v, default)
    return np.argmax(proba, axis=1), proba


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

"""Rules for classification: which inducer, on which attributes.

:func:`induce` runs one inducer and returns the rules measured on the table (open world: no
domain, so they fire on new value combinations):

``lem2``
    LEM2's covering rules (:mod:`roughnav.roughsets.lem2`; R: RI.LEM2Rules.RST).
``minimal``
    Minimal rules (local reducts) with a greedy set cover (:func:`induce_rules`,
    ``cover="minimal"``).
``exhaustive``
    Every minimal rule (``cover="all"``): the "exhaustive" rule set of RSES/Rseslib, which votes
    with many overlapping rules.
``cn2``
    CN2's decision list (:mod:`roughnav.roughsets.cn2`; R: RI.CN2Rules.RST): the first rule a row
    matches decides (``kind`` does not apply: its rules are found by their Laplace estimate).
``lookup``
    One rule per indiscernibility class of the training table, on all the attributes, deciding
    what its objects decide (R: RI.indiscernibilityBasedRules.RST on all attributes): a lookup
    table, for a closed world. Predicted without partial matching, a row equal to a training
    granule gets that granule's most frequent class and every other row the default class.

``kind`` is ``certain`` (rules of the lower approximations) or ``possible`` (of the upper
approximations: on inconsistent data, rules for the boundary too).

:func:`choose_attributes` picks the attribute set the rules are induced on:

``"all"``
    every condition attribute;
``"reduct"``
    one reduct (the greedy reduct of the ``pos`` method);
``"best"``
    the best of several candidates — all attributes, the greedy reducts of the three quality
    measures, and up to ``n_reducts`` shortest reducts of the exact search — by accuracy on a
    held-out part of the table (``validation``, stratified, drawn from ``seed``): each candidate's
    rules are induced on the rest and predict the held-out objects; ties go to the candidate
    listed first (all attributes, then the greedy reducts, then the exact ones);
a list of names
    exactly those attributes.

:func:`subtable_rules` gives Bazan's *dynamic* rules (J. Bazan, "A comparison of dynamic and
non-dynamic rough set methods for extracting laws from decision tables", 1998): rules induced on
random subtables and measured on the whole table, so that a rule found in many subtables votes
many times (its stability) and an accidental rule of one subtable votes with its true, lower
quality. ``RoughSetClassifier`` (``n_subtables``) gives the whole table's rules and these dynamic rules
equal say: its probabilities are half the whole table's rules' and half the mean of the
subtables' rule sets'.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any, NamedTuple

import numpy as np

from roughnav.errors import ConfigError
from roughnav.roughsets.basic.concepts import row_keys
from roughnav.roughsets.basic.table import DecisionTable
from roughnav.roughsets.labels import label_key
from roughnav.roughsets.reducts.search import QUALITIES, greedy_reduct, search_reducts
from roughnav.roughsets.rules.cn2 import cn2_rules
from roughnav.roughsets.rules.lem2 import lem2_rules
from roughnav.roughsets.rules.minimal import induce_rules
from roughnav.roughsets.rules.model import RuleSet
from roughnav.roughsets.rules.quality import majority, measure_rules, table_patterns
from roughnav.roughsets.rules.rule import Rule
from roughnav.roughsets.rules.voting import DEFAULT_VOTING, predict

INDUCERS: dict[str, str] = {
    "lem2": "LEM2 covering rules (Grzymala-Busse; R: RI.LEM2Rules.RST)",
    "minimal": "minimal rules with a greedy set cover (induce_rules, cover='minimal')",
    "exhaustive": "every minimal rule (induce_rules, cover='all'; RSES' exhaustive rules)",
    "cn2": "CN2's decision list, beam search by Laplace (R: RI.CN2Rules.RST)",
    "lookup": "one rule per training granule (R: RI.indiscernibilityBasedRules.RST)",
}
RULE_KINDS = ("certain", "possible")
ATTRIBUTE_CHOICES = ("all", "reduct", "best")


def induce(
    table: DecisionTable,
    inducer: str = "lem2",
    kind: str = "certain",
    attributes: Sequence[str] | None = None,
) -> RuleSet:
    """Rules of ``inducer`` and ``kind`` on ``attributes`` (default: all), measured on the table,
    without a domain (open world)."""
    if inducer not in INDUCERS:
        raise ConfigError(f"unknown inducer {inducer!r} (choose from: {', '.join(INDUCERS)})")
    if kind not in RULE_KINDS:
        raise ConfigError(f"unknown rule kind {kind!r} (choose from: {', '.join(RULE_KINDS)})")
    if inducer == "lem2":
        return lem2_rules(table, kind, attributes, domain=None)
    if inducer == "lookup":
        return lookup_rules(table, kind, attributes)
    if inducer == "cn2":
        return cn2_rules(table, attributes)
    cover = "minimal" if inducer == "minimal" else "all"
    return measure_rules(induce_rules(table, kind, attributes, cover=cover, domain=None), table)


def lookup_rules(table: DecisionTable, kind: str = "certain",
                 attributes: Sequence[str] | None = None) -> RuleSet:
    """One rule per indiscernibility class on ``attributes`` (default: all): its values ⇒ the
    decisions of its objects, measured (counts from the class itself, so no matching pass).
    ``certain``: only the classes inside a lower approximation (one decision); ``possible``:
    every class (a rule of the upper approximations, voting for its most frequent decision)."""
    cols = sorted(set(range(len(table.conditions)) if attributes is None
                      else table.index_of(attributes)))
    sub = table.project([table.conditions[c] for c in cols])
    uniq, per = table_patterns(sub)
    names = sub.conditions
    out = []
    for row, counts in zip(uniq.tolist(), per.tolist(), strict=True):
        held = [d for d, c in enumerate(counts) if c > 0]
        if kind == "certain" and len(held) > 1:
            continue
        conditions = tuple((names[j], sub.labels[j][v]) for j, v in enumerate(row))
        order = sorted(held, key=lambda d: label_key(table.dlabels[d]))
        out.append(Rule(conditions, frozenset(table.dlabels[d] for d in held), sum(counts),
                        tuple(counts[d] for d in order)))
    sizes = np.bincount(np.asarray(table.dcodes), minlength=len(table.dlabels))
    classes = tuple((v, int(c)) for v, c in zip(table.dlabels, sizes.tolist(), strict=True))
    return RuleSet(out, tuple(names), table.decision, kind, None, (), classes, majority(classes))


def lookup_classes(table: DecisionTable, codes: np.ndarray) -> np.ndarray:
    """What :func:`lookup_rules` (``possible``, no partial matching) predicts for rows of codes
    on the table's condition columns, as decision codes, without building the rules: a row equal
    to a training granule gets the granule's most frequent decision, any other the table's
    majority decision (ties: the first in label order). For choosing by cross-validation, where
    rules for every granule of every fold would cost more than the rest of the search."""
    train = np.asarray(table.codes, dtype=np.int64)
    both = np.concatenate([train, np.asarray(codes, dtype=np.int64)])
    _, inv = np.unique(row_keys(both), return_inverse=True)
    inv = inv.reshape(-1)
    nd = len(table.dlabels)
    per = np.zeros((int(inv.max(initial=-1)) + 1, nd), dtype=np.int64)
    np.add.at(per, (inv[: train.shape[0]], np.asarray(table.dcodes)), 1)
    # decision codes in label order, so that argmax ties go to the first label
    order = np.asarray(sorted(range(nd), key=lambda d: label_key(table.dlabels[d])), dtype=np.int64)
    sizes = np.bincount(np.asarray(table.dcodes), minlength=nd)
    guess = order[np.argmax(per[:, order], axis=1)]
    guess[per.sum(axis=1) == 0] = order[int(np.argmax(sizes[order]))]
    return guess[inv[train.shape[0]:]]


class AttributeChoice(NamedTuple):
    """The chosen attributes, and for ``"best"`` every candidate with its held-out accuracy."""

    attributes: list[str]
    candidates: list[tuple[str, list[str], float]]  # (where from, attributes, accuracy)


def candidate_sets(table: DecisionTable, n_reducts: int = 5) -> list[tuple[str, list[str]]]:
    """All attributes, the greedy reducts of each quality measure, then up to ``n_reducts``
    shortest reducts (exact search, no time limit: the same on every machine), without
    repeats."""
    out: list[tuple[str, list[str]]] = [("all", list(table.conditions))]
    seen = {tuple(sorted(table.conditions))}
    for q in QUALITIES:
        red = greedy_reduct(table, "pos", quality=q)
        if tuple(red) not in seen:
            seen.add(tuple(red))
            out.append((f"greedy {q}", red))
    if n_reducts > 0:
        found = search_reducts(table, "pos", max_reducts=n_reducts, time_limit=None)
        for red in found.reducts[:n_reducts]:
            if tuple(red) not in seen:
                seen.add(tuple(red))
                out.append(("exact", red))
    return out


def holdout_split(dcodes: np.ndarray, fraction: float, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """(fit, held-out) object numbers: ``fraction`` of each class held out (at least one object
    of a class with two or more), drawn from ``seed``."""
    rng = np.random.default_rng(seed)
    fit, held = [], []
    for c in np.unique(dcodes):
        objs = rng.permutation(np.flatnonzero(dcodes == c))
        k = round(fraction * objs.size) if objs.size > 1 else 0
        k = min(max(k, 1 if objs.size > 1 else 0), objs.size - 1)
        held.append(objs[:k])
        fit.append(objs[k:])
    return np.sort(np.concatenate(fit)), np.sort(np.concatenate(held))


def stratified_folds(dcodes: np.ndarray, k: int, seed: int | Sequence[int]) -> np.ndarray:
    """The fold, 0..k-1, of each object for k-fold cross-validation: each class's objects, in an
    order drawn from ``seed``, are dealt to the folds in turn, each class going on where the
    previous one stopped, so that fold sizes differ by at most one and every fold holds its
    share of each class (a class smaller than k is in some folds only)."""
    rng = np.random.default_rng(seed)
    dcodes = np.asarray(dcodes)
    out = np.empty(dcodes.size, dtype=np.int64)
    start = 0
    for c in np.unique(dcodes):
        objs = rng.permutation(np.flatnonzero(dcodes == c))
        out[objs] = (start + np.arange(objs.size)) % k
        start += objs.size
    return out


def subtable(table: DecisionTable, objects: np.ndarray) -> DecisionTable:
    """The objects' rows as a table with the same labels (codes unchanged)."""
    codes = np.ascontiguousarray(table.codes[objects])
    dcodes = np.ascontiguousarray(table.dcodes[objects])
    codes.setflags(write=False)
    dcodes.setflags(write=False)
    return DecisionTable(table.conditions, table.decision, codes, dcodes, table.labels,
                         table.dlabels, table.source)


def choose_attributes(
    table: DecisionTable,
    attributes: str | Sequence[str] = "all",
    *,
    inducer: str = "lem2",
    kind: str = "certain",
    voting: str = DEFAULT_VOTING,
    n_reducts: int = 5,
    validation: float = 0.3,
    seed: int = 0,
) -> AttributeChoice:
    """The attribute set to induce rules on (see the module docstring)."""
    if not isinstance(attributes, str):
        names = list(attributes)
        table.index_of(names)  # unknown names: one InputError
        return AttributeChoice(names, [])
    if attributes not in ATTRIBUTE_CHOICES:
        raise ConfigError(
            f"unknown attribute choice {attributes!r} (choose from: {', '.join(ATTRIBUTE_CHOICES)}, "
            "or a list of attribute names)"
        )
    if attributes == "all":
        return AttributeChoice(list(table.conditions), [])
    if attributes == "reduct":
        return AttributeChoice(greedy_reduct(table, "pos"), [])
    if not 0.0 < validation < 1.0:
        raise ConfigError(f"validation must lie strictly between 0 and 1, got {validation!r}")
    cands = candidate_sets(table, n_reducts)
    fit, held = holdout_split(np.asarray(table.dcodes), validation, seed)
    if held.size == 0 or fit.size == 0:
        return AttributeChoice(list(table.conditions), [(w, a, float("nan")) for w, a in cands])
    train, test = subtable(table, fit), subtable(table, held)
    truth = np.asarray(test.dlabels, dtype=object)[test.dcodes]
    scored = []
    for where, names in cands:
        rules = induce(train, inducer, kind, names)
        guess = predict(rules, test, voting=voting)
        scored.append((where, names, float(np.mean(guess.astype(object) == truth))))
    best = max(range(len(scored)), key=lambda i: (scored[i][2], -i))
    return AttributeChoice(scored[best][1], scored)


def fit_rules(
    table: DecisionTable,
    *,
    inducer: str = "lem2",
    kind: str = "certain",
    attributes: str | Sequence[str] = "all",
    voting: str = DEFAULT_VOTING,
    **choice: Any,
) -> RuleSet:
    """Choose the attributes, then induce and measure the rules on the whole table."""
    chosen = choose_attributes(table, attributes, inducer=inducer, kind=kind, voting=voting,
                               **choice)
    return induce(table, inducer, kind, chosen.attributes)


def subtable_rules(
    table: DecisionTable,
    n_subtables: int,
    fraction: float,
    rng: np.random.Generator,
    *,
    inducer: str = "lem2",
    kind: str = "certain",
    attributes: Sequence[str] | None = None,
) -> list[RuleSet]:
    """Rules of ``inducer`` and ``kind`` induced on each of ``n_subtables`` random subtables
    (``fraction`` of the objects, drawn without replacement from ``rng``), each measured on the
    whole ``table``."""
    if not 0.0 < fraction <= 1.0:
        raise ConfigError(f"the subtable fraction must lie in (0, 1], got {fraction!r}")
    n = table.n_objects
    size = min(n, max(1, round(fraction * n)))
    out = []
    for _ in range(n_subtables):
        objects = np.sort(rng.permutation(n)[:size])
        rules = induce(subtable(table, objects), inducer, kind, attributes)
        out.append(measure_rules(rules, table))
    return out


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

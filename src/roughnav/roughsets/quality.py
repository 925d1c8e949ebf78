"""Rule quality measures, counted on a training table and stored with the rules.

For a rule ``φ ⇒ v`` and a training table U with k decision classes, X_v the objects of class v
and [φ] the objects matching φ:

================  ==========================================  ======================================
measure           definition                                  stored as
================  ==========================================  ======================================
matches           |[φ]|                                       ``Rule.support`` (as before)
support           |[φ] ∩ X_v|                                 ``Rule.counts`` (one per decision)
confidence        |[φ] ∩ X_v| / |[φ]|  (0 when [φ] = ∅)       derived
coverage          |[φ] ∩ X_v| / |X_v|                         derived (needs ``RuleSet.classes``)
laplace           (|[φ] ∩ X_v| + 1) / (|[φ]| + k)             derived (R RoughSets' X.laplace)
================  ==========================================  ======================================

``Rule.support`` keeps the meaning it always had, the objects matching the conditions; for a
certain rule every one of them has the rule's decision, so there support and matches coincide. A
set-valued rule (kinds ``possible`` and ``generalized``) has one count per decision it names.

:func:`measure_rules` counts all of it on a table and also stores the table's class sizes
(``RuleSet.classes``) and its majority class (``RuleSet.default``, ties to the first label), which
prediction uses when no rule fires.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from roughnav.errors import InputError
from roughnav.roughsets import _rule_kernels as K
from roughnav.roughsets.rules import Rule, RuleSet, _label_key, _patterns
from roughnav.roughsets.table import DecisionTable, Label

MEASURES = ("support", "confidence", "coverage", "laplace")


class RuleQuality(NamedTuple):
    """The measures of one rule for one of its decisions (see the module docstring)."""

    decision: Label
    matches: int
    support: int
    confidence: float
    coverage: float | None  # None without the training class sizes
    laplace: float


def measures(matches: int, support: int, class_size: int | None, n_classes: int) -> tuple[
    float, float | None, float
]:
    """(confidence, coverage, laplace) from the counts; the one place they are defined."""
    confidence = support / matches if matches else 0.0
    coverage = None if class_size is None else (support / class_size if class_size else 0.0)
    laplace = (support + 1) / (matches + n_classes) if matches + n_classes else 0.0
    return confidence, coverage, laplace


def rule_quality(rules: RuleSet, rule: Rule) -> list[RuleQuality]:
    """The measures of ``rule`` (one of ``rules``) for each of its decisions, in label order.

    Rules without counts (rule files of version 1, rules written by hand): a certain rule's
    support is its matches; other kinds raise, as their per-decision support is unknown.
    """
    decisions = rule.sorted_decisions
    counts = rule.counts
    if counts is None:
        if rules.kind != "certain":
            raise InputError(
                f"the rules ({rules.kind}) carry no per-decision counts (a version 1 rule file); "
                "measure them on their training table (measure_rules) or vote by support"
            )
        counts = (rule.support,) * len(decisions)
    sizes = dict(rules.classes) if rules.classes is not None else None
    k = len(rules.class_labels)
    out = []
    for v, s in zip(decisions, counts, strict=True):
        conf, cov, lap = measures(rule.support, s, None if sizes is None else sizes.get(v, 0), k)
        out.append(RuleQuality(v, rule.support, s, conf, cov, lap))
    return out


def table_patterns(table: DecisionTable) -> tuple[np.ndarray, np.ndarray]:
    """Distinct condition rows of the table and, per row, its objects of each decision."""
    codes = np.asarray(table.codes, dtype=np.int64)
    uniq, _, _, inv = _patterns(codes)
    per = np.zeros((uniq.shape[0], len(table.dlabels)), dtype=np.int64)
    np.add.at(per, (inv, np.asarray(table.dcodes)), 1)
    return uniq, per


def measure_rules(rules: RuleSet, table: DecisionTable) -> RuleSet:
    """The same rules with their measures counted on ``table`` (each rule's support becomes the
    objects of ``table`` matching it — for a decision list, ``rules.ordered``, matching it and no
    earlier rule), the table's class sizes and its majority class."""
    col = {a: j for j, a in enumerate(table.conditions)}
    uniq, per = table_patterns(table)
    if rules.ordered:
        per = per.copy()  # rows a rule decides are taken from the later ones
    dindex = {v: i for i, v in enumerate(table.dlabels)}
    out = []
    for r in rules.rules:
        cc, cv = [], []
        matched: np.ndarray | None = None
        for a, v in r.conditions:
            if a not in col:
                raise InputError(f"the rules use attribute {a!r}, which the table does not have")
            code = table.code_of(col[a], v)
            if code is None:  # a value the table never shows: the rule matches nothing
                matched = np.zeros(0, dtype=np.int64)
                break
            cc.append(col[a])
            cv.append(code)
        if matched is None:
            matched = K.matching_patterns(uniq, np.asarray(cc, dtype=np.int64),
                                          np.asarray(cv, dtype=np.int64))
        by_decision = per[matched].sum(axis=0)
        if rules.ordered:
            per[matched] = 0
        counts = tuple(int(by_decision[dindex[v]]) if v in dindex else 0 for v in r.sorted_decisions)
        out.append(Rule(r.conditions, r.decisions, int(by_decision.sum()), counts))
    sizes = np.bincount(np.asarray(table.dcodes), minlength=len(table.dlabels))
    classes = tuple((v, int(c)) for v, c in zip(table.dlabels, sizes.tolist(), strict=True))
    return RuleSet(out, rules.attributes, rules.decision, rules.kind, rules.domain,
                   rules.domain_attributes, classes, majority(classes), rules.ordered)


def majority(classes: tuple[tuple[Label, int], ...]) -> Label:
    """The most frequent class; ties go to the first in label order."""
    ordered = sorted(classes, key=lambda vc: _label_key(vc[0]))
    return max(ordered, key=lambda vc: vc[1])[0]


__all__ = ["MEASURES", "RuleQuality", "majority", "measure_rules", "measures", "rule_quality"]

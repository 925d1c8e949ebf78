"""Measuring rules on their training table (counts per decision, classes, default)."""

from __future__ import annotations

import numpy as np

from roughnav.errors import InputError
from roughnav.roughsets._compiled import rules as rule_kernels
from roughnav.roughsets.basic.concepts import row_patterns
from roughnav.roughsets.basic.table import DecisionTable
from roughnav.roughsets.labels import Label, label_key
from roughnav.roughsets.rules.model import RuleSet
from roughnav.roughsets.rules.rule import Rule


def table_patterns(table: DecisionTable) -> tuple[np.ndarray, np.ndarray]:
    """Distinct condition rows of the table and, per row, its objects of each decision."""
    codes = np.asarray(table.codes, dtype=np.int64)
    uniq, _, _, inv = row_patterns(codes)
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
            matched = rule_kernels.matching_patterns(uniq, np.asarray(cc, dtype=np.int64),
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
    ordered = sorted(classes, key=lambda vc: label_key(vc[0]))
    return max(ordered, key=lambda vc: vc[1])[0]


__all__ = ["majority", "measure_rules", "table_patterns"]

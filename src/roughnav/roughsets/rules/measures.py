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

from roughnav.errors import InputError
from roughnav.roughsets.labels import Label
from roughnav.roughsets.rules.rule import Rule, RuleSetFields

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


def rule_quality(rules: RuleSetFields, rule: Rule) -> list[RuleQuality]:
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

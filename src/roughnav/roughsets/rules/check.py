"""Is a rule set sound and complete on a table; rules written as rows; subsumption."""

from __future__ import annotations

from collections.abc import Hashable, Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from roughnav.errors import InputError
from roughnav.roughsets._compiled import rules as rule_kernels
from roughnav.roughsets.basic.concepts import pattern_gd, row_patterns
from roughnav.roughsets.basic.table import DecisionTable
from roughnav.roughsets.labels import Label
from roughnav.roughsets.rules.model import RuleSet
from roughnav.roughsets.rules.rule import Rule


# ---------------------------------------------------------------------- checks
@dataclass(frozen=True)
class RuleCheck:
    """Soundness and coverage of a rule set against a table (under the rule set's kind)."""

    sound: bool
    complete: bool
    violations: tuple[tuple[int, int], ...]  # (rule index, object index) asserting a contradiction
    uncovered: tuple[tuple[int, Label], ...]  # (object index, decision) no rule states


def check_rules(rules: RuleSet, table: DecisionTable) -> RuleCheck:
    """Does every rule hold on the table (sound), and is every fact stated by some rule?

    Facts: ``possible``: (x, a) for a ∈ ∂_C(x); ``certain``: (x, d(x)) for x ∈ POS_C(D);
    ``generalized``: x with its ∂_C(x). Worked out on the distinct rows, then reported per object.
    """
    nd = len(table.dlabels)
    uniq, _, _, inv = row_patterns(np.asarray(table.codes, dtype=np.int64))
    n_pat = uniq.shape[0]
    pat_g, gsets = pattern_gd(inv, np.asarray(table.dcodes), n_pat, nd)
    has = np.zeros((len(gsets), nd), dtype=bool)
    for g, members in enumerate(gsets):
        has[g, list(members)] = True
    gd = has[pat_g]  # (n_pat, nd): ∂_C of each distinct row
    col = {a: j for j, a in enumerate(table.conditions)}

    def codes_of(conditions: Iterable[tuple[str, Any]]) -> tuple[np.ndarray, np.ndarray] | None:
        cc, cv = [], []
        for a, v in conditions:
            if a not in col:
                raise InputError(f"rules use attribute {a!r}, which the table does not have")
            code = table.code_of(col[a], v)
            if code is None:
                return None  # a value the table never shows: matches nothing
            cc.append(col[a])
            cv.append(code)
        return np.asarray(cc, dtype=np.int64), np.asarray(cv, dtype=np.int64)

    inside = np.ones(n_pat, dtype=bool)
    if rules.domain is not None:
        dcols = [col.get(a, -1) for a in rules.domain_attributes]
        if -1 in dcols:
            raise InputError("rules use a domain attribute the table does not have")
        proj = {tuple(r) for r in uniq[:, dcols].tolist()}
        allowed = set()
        for t in rules.domain:
            codes = [table.code_of(c, v) for c, v in zip(dcols, t, strict=True)]
            if None not in codes and tuple(codes) in proj:
                allowed.add(tuple(codes))
        inside = np.fromiter((tuple(r) in allowed for r in uniq[:, dcols].tolist()), dtype=bool,
                             count=n_pat)
    stated = np.zeros((n_pat, nd), dtype=bool)
    exact = np.zeros(n_pat, dtype=bool)  # generalized: some rule states exactly ∂_C(x)
    n_gd = has.shape[0]
    bad_rows: list[tuple[int, np.ndarray]] = []
    for k, r in enumerate(rules.rules):
        cond = codes_of(r.conditions)
        if cond is None:
            continue  # matches no row of the table
        q = rule_kernels.matching_patterns(uniq, cond[0], cond[1])
        q = q[inside[q]]
        if q.size == 0:
            continue
        dec = np.zeros(nd, dtype=bool)
        unknown = False
        for v in r.decisions:
            if v in table.dlabels:
                dec[table.dlabels.index(v)] = True
            else:
                unknown = True
        # whether a row with each distinct ∂ may match the rule
        if unknown:  # a decision the table never shows: asserted nowhere truthfully
            ok_g = np.zeros(n_gd, dtype=bool)
        elif rules.kind == "possible":
            ok_g = ~np.any(dec & ~has, axis=1)
        elif rules.kind == "certain":  # per object: its own decision is the rule's one
            ok_g = ~np.any(has & ~dec, axis=1) if dec.sum() == 1 else np.zeros(n_gd, dtype=bool)
        else:
            ok_g = np.all(has == dec, axis=1)
        ok = ok_g[pat_g[q]]
        if not ok.all():
            wrong = np.zeros(n_pat, dtype=bool)
            wrong[q[~ok]] = True
            if rules.kind == "certain":  # only the objects whose decision differs
                bad_obj = wrong[inv] & (~dec[table.dcodes] | (dec.sum() != 1))
            else:
                bad_obj = wrong[inv]
            bad_rows.append((k, bad_obj))
        stated[q] |= dec
        if rules.kind == "generalized":
            exact[q[ok]] = True
    violations = tuple((k, int(i)) for k, bad_obj in bad_rows for i in np.flatnonzero(bad_obj))
    uncovered: list[tuple[int, Label]] = []
    if rules.kind == "possible":
        for i, a in zip(*np.nonzero((gd & ~stated)[inv]), strict=True):
            uncovered.append((int(i), table.dlabels[a]))
    elif rules.kind == "certain":
        pos = gd.sum(axis=1) == 1
        miss = pos & ~np.any(stated & gd, axis=1)
        for i in np.flatnonzero(miss[inv]):
            uncovered.append((int(i), table.dlabels[table.dcodes[i]]))
    else:
        for i in np.flatnonzero(~exact[inv]):
            uncovered.append((int(i), tuple(table.dlabels[a] for a in np.flatnonzero(gd[inv[i]]))))
    return RuleCheck(not violations, not uncovered, violations, tuple(uncovered))


def rules_from_rows(
    rows: Iterable[Mapping[str, Any]],
    attributes: Sequence[str],
    decision: str,
    *,
    omitted: Hashable = "_",
    kind: str = "possible",
    domain: Iterable[tuple[Label, ...]] | None = None,
) -> RuleSet:
    """Rules written as table rows (the paper's Table 3), ``omitted`` marking a dropped condition."""
    rules = []
    for r in rows:
        conditions = tuple((a, r[a]) for a in attributes if r[a] != omitted)
        rules.append(Rule(conditions, frozenset([r[decision]]), 0))
    dom = None if domain is None else frozenset(tuple(t) for t in domain)
    return RuleSet(rules, tuple(attributes), decision, kind, dom, tuple(attributes) if dom else ())


def subsumes(general: Rule, specific: Rule) -> bool:
    """``general`` states at least what ``specific`` does, wherever ``specific`` fires:
    its conditions are a subset and its decisions a superset (the set-valued reading)."""
    return (
        set(general.conditions) <= set(specific.conditions)
        and general.decisions >= specific.decisions
    )

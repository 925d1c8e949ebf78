"""Value reduction into minimal decision rules, and the :class:`RuleSet` a controller uses.

Three kinds of rule, each ``if φ then ...`` with φ a conjunction of attribute = value:

``certain``
    ``φ ⇒ d = v`` for objects in POS_C(D) (Pawlak's value reducts): every object matching φ has
    decision v.
``generalized``
    ``φ ⇒ d ∈ ∂_C(x)``: φ is a minimal part of x's description that keeps its generalized decision
    (every object matching φ has the same ∂_C as x).
``possible`` (the set-valued reading this method needs)
    ``φ ⇒ a ∈ ∂`` for every state matching φ. With the paper's table, whose decision is a
    *forbidden action*, it reads "in every state matching φ, action a is forbidden". Valid iff
    a ∈ ∂_C(y) for every object y matching φ, so a rule never asserts what the table contradicts.

Each rule's φ is a local reduct: a minimal hitting set of the attributes that discern the object
from the objects that would violate the rule, found with the same exact machinery as the
reducts. Rules are searched on the attributes of a reduct first (the paper's Table 2), falling
back to all condition attributes for an object the reduct cannot separate. A greedy set cover
then keeps a small subset that still covers every fact of the table (``cover="all"`` keeps every
minimal rule). ``possible`` rules with the same φ are merged into one rule with a set of decisions.

Where rules apply. The paper consults the table only "if the current state belongs to the
condition attributes of the decision table". A RuleSet therefore carries a *domain*: the value
combinations, on its attributes, that the table actually describes. Outside it no rule fires,
even one with omitted attributes whose remaining conditions match; ``domain=None`` (open world)
lets rules fire wherever their conditions match.
"""

from __future__ import annotations

import heapq
import json
import os
from collections.abc import Hashable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from roughnav.errors import ConfigError, InputError
from roughnav.fileio import atomic_write_json
from roughnav.roughsets.concepts import generalized_decision_ids, positive_region_mask
from roughnav.roughsets.discernibility import (
    BITMAP_MAX_ATTRIBUTES,
    absorb_masks,
    minimal_hitting_sets_berge,
    minimal_hitting_sets_bitmap,
)
from roughnav.roughsets.table import DecisionTable, Label

KINDS = ("possible", "certain", "generalized")
FORMAT = "roughnav-rules"


@dataclass(frozen=True)
class Rule:
    """``if conditions then decisions``; ``decisions`` is a set (one value for certain rules)."""

    conditions: tuple[tuple[str, Label], ...]
    decisions: frozenset[Label]
    support: int = 0

    def matches(self, state: Mapping[str, Any]) -> bool:
        return all(state[a] == v for a, v in self.conditions)

    @property
    def condition_dict(self) -> dict[str, Label]:
        return dict(self.conditions)

    def describe(self, decision: str = "D", kind: str = "certain") -> str:
        """``Disleft=1 ⇒ D=1`` (certain), ``⇒ D ∈ {…}`` (generalized), ``⇒ ∂(D) ⊇ {…}`` (possible)."""
        lhs = " ∧ ".join(f"{a}={v}" for a, v in self.conditions) or "TRUE"
        ds = ", ".join(map(str, sorted(self.decisions, key=_label_key)))
        if kind == "possible":
            rhs = f"∂({decision}) ⊇ {{{ds}}}"
        elif kind == "generalized":
            rhs = f"{decision} ∈ {{{ds}}}"
        else:
            rhs = f"{decision}={ds}"
        return f"{lhs} ⇒ {rhs}"


def _label_key(v: Label) -> tuple[int, Any]:
    return (0, v) if isinstance(v, int) else (1, str(v))


@dataclass
class RuleSet:
    """Rules with their domain of applicability; what a controller (the shield) consults.

    ``decisions(state)`` (alias ``forbidden``) is the union of the decisions of the rules that
    match ``state`` — with the paper's table, the forbidden actions — and is empty outside the
    domain.
    """

    rules: list[Rule]
    attributes: tuple[str, ...]
    decision: str = "D"
    kind: str = "possible"
    domain: frozenset[tuple[Label, ...]] | None = None
    domain_attributes: tuple[str, ...] = field(default=())

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise ConfigError(f"unknown rule kind {self.kind!r} (choose from: {', '.join(KINDS)})")
        if self.domain is not None and not self.domain_attributes:
            self.domain_attributes = self.attributes

    def __len__(self) -> int:
        return len(self.rules)

    def __iter__(self):  # type: ignore[no-untyped-def]
        return iter(self.rules)

    def _check_state(self, state: Mapping[str, Any]) -> None:
        needed = set(self.domain_attributes if self.domain is not None else ()) | {
            a for r in self.rules for a, _ in r.conditions
        }
        missing = sorted(a for a in needed if a not in state)
        if missing:
            raise InputError(f"state lacks attribute {missing[0]!r} needed by the rules")

    def applies(self, state: Mapping[str, Any]) -> bool:
        """Is the state inside the domain the table describes (always True for domain=None)?"""
        self._check_state(state)
        if self.domain is None:
            return True
        return tuple(state[a] for a in self.domain_attributes) in self.domain

    def matching(self, state: Mapping[str, Any]) -> list[Rule]:
        if not self.applies(state):
            return []
        return [r for r in self.rules if r.matches(state)]

    def decisions(self, state: Mapping[str, Any]) -> frozenset[Label]:
        out: set[Label] = set()
        for r in self.matching(state):
            out |= r.decisions
        return frozenset(out)

    forbidden = decisions

    # ------------------------------------------------------------------ files
    def to_dict(self) -> dict[str, Any]:
        return {
            "format": FORMAT,
            "version": 1,
            "kind": self.kind,
            "decision": self.decision,
            "attributes": list(self.attributes),
            "domain": None
            if self.domain is None
            else {
                "attributes": list(self.domain_attributes),
                "values": [
                    list(t) for t in sorted(self.domain, key=lambda t: [_label_key(v) for v in t])
                ],
            },
            "rules": [
                {
                    "if": dict(r.conditions),
                    "then": sorted(r.decisions, key=_label_key)
                    if self.kind != "certain"
                    else next(iter(r.decisions)),
                    "support": r.support,
                }
                for r in self.rules
            ],
        }

    def to_json(self, path: str | os.PathLike[str]) -> None:
        atomic_write_json(path, self.to_dict())

    @classmethod
    def from_dict(cls, data: Any, *, source: str = "rules") -> RuleSet:
        return _parse_ruleset(data, source)

    @classmethod
    def from_json(cls, path: str | os.PathLike[str]) -> RuleSet:
        name = str(path)
        try:
            text = Path(path).read_text(encoding="utf-8")
        except FileNotFoundError:
            raise InputError(f"{name}: file not found") from None
        except (OSError, UnicodeDecodeError) as err:
            raise InputError(f"{name}: cannot read as UTF-8 text ({err})") from None
        try:
            data = json.loads(text)
        except json.JSONDecodeError as err:
            raise InputError(
                f"{name}: invalid JSON at line {err.lineno}, column {err.colno}: {err.msg}"
            ) from None
        except RecursionError:
            raise InputError(f"{name}: JSON nested too deeply") from None
        return _parse_ruleset(data, name)


def _is_label(v: Any) -> bool:
    return (isinstance(v, int) and not isinstance(v, bool)) or (isinstance(v, str) and v != "")


def _parse_ruleset(data: Any, name: str) -> RuleSet:
    def bad(msg: str) -> InputError:
        return InputError(f"{name}: {msg}")

    if not isinstance(data, dict):
        raise bad("top level must be a JSON object")
    allowed = {"format", "version", "kind", "decision", "attributes", "domain", "rules"}
    unknown = sorted(set(data) - allowed)
    if unknown:
        raise bad(f"unknown key {unknown[0]!r}")
    if data.get("format", FORMAT) != FORMAT:
        raise bad(f"'format' must be {FORMAT!r}")
    if data.get("version", 1) != 1:
        raise bad("unsupported 'version' (this roughnav reads version 1)")
    kind = data.get("kind", "possible")
    if kind not in KINDS:
        raise bad(f"'kind' must be one of {', '.join(KINDS)}")
    decision = data.get("decision", "D")
    if not isinstance(decision, str) or not decision:
        raise bad("'decision' must be a non-empty string")
    attrs = data.get("attributes")
    if not isinstance(attrs, list) or not all(isinstance(a, str) and a for a in attrs):
        raise bad("'attributes' must be a list of attribute names")
    if len(set(attrs)) != len(attrs):
        raise bad("'attributes' lists a name twice")
    raw_rules = data.get("rules")
    if not isinstance(raw_rules, list):
        raise bad("'rules' must be a list")
    rules = []
    for i, r in enumerate(raw_rules):
        where = f"rules[{i}]"
        if not isinstance(r, dict):
            raise bad(f"{where} must be an object")
        extra = sorted(set(r) - {"if", "then", "support"})
        if extra:
            raise bad(f"{where}: unknown key {extra[0]!r}")
        cond = r.get("if", {})
        if not isinstance(cond, dict):
            raise bad(f"{where}.if must be an object of attribute: value")
        for a, v in cond.items():
            if a not in attrs:
                raise bad(f"{where}.if uses attribute {a!r} not in 'attributes'")
            if not _is_label(v):
                raise bad(f"{where}.if.{a} must be an integer or a non-empty string")
        if "then" not in r:
            raise bad(f"{where}: missing 'then'")
        then = r["then"]
        values = then if isinstance(then, list) else [then]
        if not values or not all(_is_label(v) for v in values):
            raise bad(f"{where}.then must be a decision value or a non-empty list of them")
        if kind == "certain" and len(values) != 1:
            raise bad(f"{where}.then: a certain rule has exactly one decision")
        support = r.get("support", 0)
        if not isinstance(support, int) or isinstance(support, bool) or support < 0:
            raise bad(f"{where}.support must be a non-negative integer")
        conditions = tuple((a, cond[a]) for a in attrs if a in cond)
        rules.append(Rule(conditions, frozenset(values), support))
    dom = data.get("domain")
    domain = None
    dattrs: tuple[str, ...] = ()
    if dom is not None:
        if not isinstance(dom, dict) or set(dom) - {"attributes", "values"}:
            raise bad("'domain' must be null or an object with 'attributes' and 'values'")
        dattrs_raw = dom.get("attributes", attrs)
        if not isinstance(dattrs_raw, list) or not all(
            isinstance(a, str) and a for a in dattrs_raw
        ):
            raise bad("domain.attributes must be a list of attribute names")
        vals = dom.get("values")
        if not isinstance(vals, list):
            raise bad("domain.values must be a list of value lists")
        tuples = set()
        for j, t in enumerate(vals):
            if (
                not isinstance(t, list)
                or len(t) != len(dattrs_raw)
                or not all(_is_label(v) for v in t)
            ):
                raise bad(f"domain.values[{j}] must list one value per domain attribute")
            tuples.add(tuple(t))
        domain = frozenset(tuples)
        dattrs = tuple(dattrs_raw)
    return RuleSet(rules, tuple(attrs), decision, kind, domain, dattrs)


# ---------------------------------------------------------------------- induction
def _local_reducts(x: np.ndarray, violators: np.ndarray, cols: Sequence[int]) -> list[int] | None:
    """Minimal sets of positions in ``cols`` on which ``x`` differs from every violator.

    None if some violator agrees with ``x`` on all of ``cols``.
    """
    m = len(cols)
    if violators.shape[0] == 0:
        return [0]
    diff = violators[:, cols] != x[cols]
    weights = (1 << np.arange(m, dtype=np.int64)).astype(np.int64)
    masks = np.unique(diff.astype(np.int64) @ weights)
    if masks[0] == 0:
        return None
    if m <= BITMAP_MAX_ATTRIBUTES:
        bitmap = np.zeros(1 << m, dtype=bool)
        bitmap[masks] = True
        return [int(v) for v in minimal_hitting_sets_bitmap(bitmap, m)]
    return minimal_hitting_sets_berge(absorb_masks(masks), max_sets=100_000, deadline=None)


def induce_rules(
    table: DecisionTable,
    kind: str = "possible",
    attributes: Sequence[str] | None = None,
    *,
    cover: str = "minimal",
    domain: str | None = "table",
) -> RuleSet:
    """Minimal rules of ``kind`` from ``table``, searched on ``attributes`` (a reduct; default:
    all condition attributes). ``cover``: "minimal" (greedy set cover) or "all" (every minimal
    rule). ``domain``: "table" (rules apply only to value combinations the table shows on the
    rule attributes) or None (open world)."""
    if kind not in KINDS:
        raise ConfigError(f"unknown rule kind {kind!r} (choose from: {', '.join(KINDS)})")
    if cover not in ("minimal", "all"):
        raise ConfigError(f"unknown cover {cover!r} (choose from: minimal, all)")
    if domain not in ("table", None):
        raise ConfigError(f"unknown domain {domain!r} (choose from: table, none)")
    all_cols = list(range(len(table.conditions)))
    rule_cols = all_cols if attributes is None else table.index_of(attributes)
    codes = np.asarray(table.codes, dtype=np.int64)
    gid, gsets = generalized_decision_ids(codes, table.dcodes, len(table.dlabels), all_cols)

    # Patterns: distinct condition rows (over all C), each with its ∂_C (as an id into gsets)
    # and its object count. Facts are what the rules must state: (pattern, decision code).
    uniq, first = np.unique(codes, axis=0, return_index=True)
    pat_g = gid[first]
    n_pat = uniq.shape[0]
    has = np.zeros((len(gsets), len(table.dlabels)), dtype=bool)  # has[g, a]: a ∈ gsets[g]
    for g, members in enumerate(gsets):
        has[g, list(members)] = True
    singleton = has.sum(axis=1) == 1
    if kind == "possible":
        fact_p, fact_a = np.nonzero(has[pat_g])
    elif kind == "certain":
        fact_p = np.flatnonzero(singleton[pat_g])
        fact_a = np.argmax(has[pat_g[fact_p]], axis=1)
    else:
        fact_p = np.arange(n_pat)
        fact_a = np.full(n_pat, -1)

    def violators(p: int, a: int) -> np.ndarray:
        if kind == "possible":
            bad = ~has[pat_g, a]
        elif kind == "certain":
            bad = ~(singleton[pat_g] & has[pat_g, a])
        else:
            bad = pat_g != pat_g[p]
        return uniq[bad]

    candidates: dict[tuple[tuple[int, int], ...], set[int]] = {}  # φ (col, code) -> decisions
    for p, a in zip(fact_p.tolist(), fact_a.tolist(), strict=True):
        viol = violators(p, a)
        cols = rule_cols
        found = _local_reducts(uniq[p], viol, cols)
        if found is None:  # the reduct cannot separate this object: use all attributes
            cols = all_cols
            found = _local_reducts(uniq[p], viol, cols)
        assert found is not None  # all of C always separates: violators differ in ∂_C
        for mask in found:
            phi = tuple((c, int(uniq[p, c])) for k, c in enumerate(cols) if mask >> k & 1)
            candidates.setdefault(phi, set()).add(a)

    def matches(phi: tuple[tuple[int, int], ...], rows: np.ndarray) -> np.ndarray:
        m = np.ones(rows.shape[0], dtype=bool)
        for c, v in phi:
            m &= rows[:, c] == v
        return m

    # Coverage as Python-int bitsets over patterns: one per (attribute, value), AND-ed per rule.
    def bitset(mask: np.ndarray) -> int:
        return int.from_bytes(np.packbits(mask, bitorder="little").tobytes(), "little")

    value_bits = {
        (c, v): bitset(uniq[:, c] == v) for c in all_cols for v in np.unique(uniq[:, c]).tolist()
    }
    everything = (1 << n_pat) - 1
    if kind == "generalized":
        universe = {-1: everything}
    else:
        # the facts of each decision value, as a bitset over patterns
        universe = {
            a: bitset(np.isin(np.arange(n_pat), fact_p[fact_a == a]))
            for a in np.unique(fact_a).tolist()
        }

    options = [(phi, a) for phi, acts in candidates.items() for a in sorted(acts)]
    covers = []
    for phi, a in options:
        b = everything
        for cv in phi:
            b &= value_bits[cv]
        covers.append(b & universe[a])
    chosen = list(range(len(options))) if cover == "all" else _greedy_cover(options, covers, universe)

    merged: dict[tuple[tuple[int, int], ...], set[int]] = {}
    for k in chosen:
        phi, a = options[k]
        merged.setdefault(phi, set()).add(a)

    used_cols = sorted(set(rule_cols) | {c for phi in merged for c, _ in phi})
    names = table.conditions
    rules = []
    for phi, acts in merged.items():
        if kind == "generalized":
            p = int(np.flatnonzero(matches(phi, uniq))[0])
            decisions = frozenset(table.dlabels[x] for x in gsets[pat_g[p]])
        else:
            decisions = frozenset(table.dlabels[x] for x in acts)
        conditions = tuple((names[c], table.labels[c][v]) for c, v in sorted(phi))
        rules.append(Rule(conditions, decisions, int(matches(phi, codes).sum())))
    order = {a: i for i, a in enumerate(names)}
    rules.sort(
        key=lambda r: (
            sorted(_label_key(x) for x in r.decisions),
            len(r.conditions),
            [(order[a], _label_key(v)) for a, v in r.conditions],
        )
    )
    attrs = tuple(names[c] for c in used_cols)
    dom = None
    if domain == "table":
        proj = np.unique(codes[:, used_cols], axis=0)
        dom = frozenset(
            tuple(table.labels[c][int(v)] for c, v in zip(used_cols, row, strict=True)) for row in proj
        )
    return RuleSet(rules, attrs, table.decision, kind, dom, attrs if dom is not None else ())


def _greedy_cover(
    options: list[tuple[tuple[tuple[int, int], ...], int]],
    covers: list[int],
    universe: dict[int, int],
) -> list[int]:
    """Greedy set cover of the facts (lazy evaluation on bitsets), then removal of rules the
    others make redundant, latest pick first. Ties prefer fewer conditions, then the earlier
    option."""
    left = dict(universe)
    heap = [(-c.bit_count(), len(options[k][0]), k) for k, c in enumerate(covers)]
    heapq.heapify(heap)
    chosen: list[int] = []
    while any(left.values()) and heap:
        _, ln, k = heapq.heappop(heap)
        a = options[k][1]
        gain = (covers[k] & left[a]).bit_count()
        if gain == 0:
            continue
        if heap and gain < -heap[0][0]:  # stale: re-queue with its true gain
            heapq.heappush(heap, (-gain, ln, k))
            continue
        chosen.append(k)
        left[a] &= ~covers[k]
    for k in reversed(list(chosen)):
        a = options[k][1]
        others = 0
        for j in chosen:
            if j != k and options[j][1] == a:
                others |= covers[j]
        if covers[k] & ~others == 0:
            chosen.remove(k)
    return chosen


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
    ``generalized``: x with its ∂_C(x).
    """
    all_cols = list(range(len(table.conditions)))
    n, nd = table.n_objects, len(table.dlabels)
    gid, gsets = generalized_decision_ids(table.codes, table.dcodes, nd, all_cols)
    gd = np.zeros((n, nd), dtype=bool)
    for g, members in enumerate(gsets):
        gd[np.ix_(gid == g, list(members))] = True
    pos = positive_region_mask(table, all_cols)
    col = {a: j for j, a in enumerate(table.conditions)}

    def where(conditions: Iterable[tuple[str, Any]]) -> np.ndarray:
        m = np.ones(n, dtype=bool)
        for a, v in conditions:
            if a not in col:
                raise InputError(f"rules use attribute {a!r}, which the table does not have")
            code = table.code_of(col[a], v)
            m &= False if code is None else table.codes[:, col[a]] == code
        return m

    inside = np.ones(n, dtype=bool)
    if rules.domain is not None:
        keys = [tuple(table.value(i, col[a]) for a in rules.domain_attributes) for i in range(n)]
        inside = np.fromiter((k in rules.domain for k in keys), dtype=bool, count=n)
    stated = np.zeros((n, nd), dtype=bool)
    exact = np.zeros(n, dtype=bool)  # generalized: some rule states exactly ∂_C(x)
    violations = []
    for k, r in enumerate(rules.rules):
        hit = where(r.conditions) & inside
        dec = np.zeros(nd, dtype=bool)
        unknown = False
        for v in r.decisions:
            if v in table.dlabels:
                dec[table.dlabels.index(v)] = True
            else:
                unknown = True
        if unknown:  # a decision the table never shows: asserted nowhere truthfully
            ok = np.zeros(n, dtype=bool)
        elif rules.kind == "possible":
            ok = ~np.any(dec & ~gd, axis=1)
        elif rules.kind == "certain":
            ok = dec[table.dcodes] & (dec.sum() == 1)
        else:
            ok = np.all(gd == dec, axis=1)
        violations.extend((k, int(i)) for i in np.flatnonzero(hit & ~ok))
        stated[hit] |= dec
        if rules.kind == "generalized":
            exact |= hit & ok
    uncovered: list[tuple[int, Label]] = []
    if rules.kind == "possible":
        for i, a in zip(*np.nonzero(gd & ~stated), strict=True):
            uncovered.append((int(i), table.dlabels[a]))
    elif rules.kind == "certain":
        for i in np.flatnonzero(pos & ~stated[np.arange(n), table.dcodes]):
            uncovered.append((int(i), table.dlabels[table.dcodes[i]]))
    else:
        for i in np.flatnonzero(~exact):
            uncovered.append((int(i), tuple(table.dlabels[a] for a in np.flatnonzero(gd[i]))))
    return RuleCheck(not violations, not uncovered, tuple(violations), tuple(uncovered))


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

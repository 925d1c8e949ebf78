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

import json
import os
import sys
from collections.abc import Callable, Collection, Hashable, Iterable, Mapping, Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from roughnav.errors import ConfigError, InputError, SearchLimitError
from roughnav.fileio import atomic_open, read_text
from roughnav.roughsets import _rule_kernels as K
from roughnav.roughsets.discernibility import (
    BITMAP_MAX_ATTRIBUTES,
    absorb_masks,
    minimal_hitting_sets_berge,
)
from roughnav.roughsets.table import DecisionTable, Label

KINDS = ("possible", "certain", "generalized")
FORMAT = "roughnav-rules"


@dataclass(frozen=True)
class Rule:
    """``if conditions then decisions``; ``decisions`` is a set (one value for certain rules).

    ``support``: the training objects matching the conditions. ``counts`` (None until measured,
    see :mod:`roughnav.roughsets.quality`): per decision, in label order, those of them with that
    decision.
    """

    conditions: tuple[tuple[str, Label], ...]
    decisions: frozenset[Label]
    support: int = 0
    counts: tuple[int, ...] | None = None

    def matches(self, state: Mapping[str, Any]) -> bool:
        return all(state[a] == v for a, v in self.conditions)

    @property
    def sorted_decisions(self) -> tuple[Label, ...]:
        return tuple(sorted(self.decisions, key=_label_key))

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

    As a classifier (:meth:`predict`, :meth:`predict_proba`, see
    :mod:`roughnav.roughsets.predict`) the rules vote and the domain is ignored unless asked for.
    ``classes`` (the training decision labels with their object counts, in label order) and
    ``default`` (the class predicted where no rule fires) are set when the rules are measured on
    their training table (:func:`roughnav.roughsets.quality.measure_rules`).

    ``ordered``: the rules are a decision list (CN2's, :mod:`roughnav.roughsets.cn2`): only the
    first rule matching a state applies, and a rule's counts are those of the training objects
    it decides (matching it and no earlier rule).
    """

    rules: list[Rule]
    attributes: tuple[str, ...]
    decision: str = "D"
    kind: str = "possible"
    domain: frozenset[tuple[Label, ...]] | None = None
    domain_attributes: tuple[str, ...] = field(default=())
    classes: tuple[tuple[Label, int], ...] | None = None
    default: Label | None = None
    ordered: bool = False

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
        if self.ordered:
            return next(([r] for r in self.rules if r.matches(state)), [])
        return [r for r in self.rules if r.matches(state)]

    def decisions(self, state: Mapping[str, Any]) -> frozenset[Label]:
        out: set[Label] = set()
        for r in self.matching(state):
            out |= r.decisions
        return frozenset(out)

    forbidden = decisions

    # ------------------------------------------------------------------ prediction
    @property
    def class_labels(self) -> tuple[Label, ...]:
        """The classes a prediction can give, in label order: the training classes when known,
        else the decisions the rules name (and the default)."""
        if self.classes is not None:
            return tuple(v for v, _ in self.classes)
        found = {v for r in self.rules for v in r.decisions}
        if self.default is not None:
            found.add(self.default)
        return tuple(sorted(found, key=_label_key))

    @property
    def measured(self) -> bool:
        """Do the rules carry their quality measures (counts and the training class sizes)?"""
        return self.classes is not None and all(r.counts is not None for r in self.rules)

    def predict(self, rows: Any, **options: Any) -> np.ndarray:
        """The class of each row by rule voting; see :func:`roughnav.roughsets.predict.predict`
        (``voting``, ``default``, ``within_domain``, ``columns``)."""
        from roughnav.roughsets.predict import predict

        return predict(self, rows, **options)

    def predict_proba(self, rows: Any, **options: Any) -> np.ndarray:
        """(n, len(class_labels)) class probabilities from the votes; see
        :func:`roughnav.roughsets.predict.predict_proba`."""
        from roughnav.roughsets.predict import predict_proba

        return predict_proba(self, rows, **options)

    # ------------------------------------------------------------------ files
    def _header(self) -> dict[str, Any]:
        head: dict[str, Any] = {
            "format": FORMAT,
            "version": 2 if self.measured else 1,
            "kind": self.kind,
            "decision": self.decision,
            "attributes": list(self.attributes),
        }
        if self.ordered:  # only then: the files of unordered rules stay as they were
            head["ordered"] = True
        if self.measured:  # version 2: the training classes, the default and rule measures
            assert self.classes is not None
            head["classes"] = {"values": [v for v, _ in self.classes],
                               "counts": [c for _, c in self.classes]}
            head["default"] = self.default
        return head

    def _domain_values(self) -> list[tuple[Label, ...]] | None:
        if self.domain is None:
            return None
        return sorted(self.domain, key=lambda t: [_label_key(v) for v in t])

    def rule_dicts(self) -> Iterable[dict[str, Any]]:
        """The rules as the JSON file lists them, one at a time (with their measures when the
        rule set is measured: scalars for a certain rule, else lists in the order of "then")."""
        measured = self.measured
        if measured:
            from roughnav.roughsets.quality import rule_quality
        for r in self.rules:
            single = self.kind == "certain"
            out = {
                "if": dict(r.conditions),
                "then": next(iter(r.decisions)) if single else list(r.sorted_decisions),
                "support": r.support,
            }
            if measured:
                q = rule_quality(self, r)
                for key in ("counts", "confidence", "coverage", "laplace"):
                    vals = [x.support if key == "counts" else getattr(x, key) for x in q]
                    out[key] = vals[0] if single else vals
            yield out

    def to_dict(self) -> dict[str, Any]:
        values = self._domain_values()
        return {
            **self._header(),
            "domain": None
            if values is None
            else {"attributes": list(self.domain_attributes), "values": [list(t) for t in values]},
            "rules": list(self.rule_dicts()),
        }

    def write_json(self, fh: Any) -> None:
        """Write the rule file to an open text file piece by piece (a large rule set is never
        held as one string)."""
        head = json.dumps(self._header(), indent=2)[:-2]  # without the closing "\n}"
        fh.write(head + ",\n")
        values = self._domain_values()
        if values is None:
            fh.write('  "domain": null,\n')
        else:
            fh.write('  "domain": {\n    "attributes": ')
            fh.write(json.dumps(list(self.domain_attributes)) + ',\n    "values": ')
            write_json_list(fh, (list(t) for t in values), indent=4)
            fh.write("\n  },\n")
        fh.write('  "rules": ')
        write_json_list(fh, self.rule_dicts(), indent=2)
        fh.write("\n}\n")

    def to_json(self, path: str | os.PathLike[str]) -> None:
        with atomic_open(path, "w", encoding="utf-8") as fh:
            self.write_json(fh)

    @classmethod
    def from_dict(cls, data: Any, *, source: str = "rules") -> RuleSet:
        return _parse_ruleset(data, source)

    @classmethod
    def from_json(cls, path: str | os.PathLike[str]) -> RuleSet:
        name = str(path)
        text = read_text(path, MAX_RULE_FILE_BYTES, "rule file")  # bounded: /dev/zero ends
        try:
            data = json.loads(text)
        except json.JSONDecodeError as err:
            raise InputError(
                f"{name}: invalid JSON at line {err.lineno}, column {err.colno}: {err.msg}"
            ) from None
        except RecursionError:
            raise InputError(f"{name}: JSON nested too deeply") from None
        except ValueError:  # Python's limit on the digits of an integer (4300)
            raise InputError(f"{name}: a number with more digits than any rule file needs "
                             f"(over {sys.get_int_max_str_digits()})") from None
        return _parse_ruleset(data, name)


def write_json_list(fh: Any, items: Iterable[Any], indent: int) -> None:
    """``[...]`` of JSON items, one item per line at ``indent`` + 2 spaces, written as they come."""
    pad = " " * (indent + 2)
    first = True
    for item in items:
        fh.write(("[\n" if first else ",\n") + pad + json.dumps(item))
        first = False
    fh.write("[]" if first else "\n" + " " * indent + "]")


def _is_label(v: Any) -> bool:
    return (isinstance(v, int) and not isinstance(v, bool)) or (isinstance(v, str) and v != "")


def _parse_ruleset(data: Any, name: str) -> RuleSet:
    def bad(msg: str) -> InputError:
        return InputError(f"{name}: {msg}")

    if not isinstance(data, dict):
        raise bad("top level must be a JSON object")
    allowed = {"format", "version", "kind", "decision", "attributes", "domain", "rules",
               "classes", "default", "ordered"}
    unknown = sorted(set(data) - allowed)
    if unknown:
        raise bad(f"unknown key {unknown[0]!r}")
    if data.get("format", FORMAT) != FORMAT:
        raise bad(f"'format' must be {FORMAT!r}")
    version = data.get("version", 1)
    if version not in (1, 2) or isinstance(version, bool):
        raise bad("unsupported 'version' (this roughnav reads versions 1 and 2)")
    if version == 1 and ("classes" in data or "default" in data):
        raise bad("'classes' and 'default' need 'version': 2")
    kind = data.get("kind", "possible")
    if kind not in KINDS:
        raise bad(f"'kind' must be one of {', '.join(KINDS)}")
    ordered = data.get("ordered", False)
    if not isinstance(ordered, bool):
        raise bad("'ordered' must be true or false")
    decision = data.get("decision", "D")
    if not isinstance(decision, str) or not decision:
        raise bad("'decision' must be a non-empty string")
    attrs = data.get("attributes")
    if not isinstance(attrs, list) or not all(isinstance(a, str) and a for a in attrs):
        raise bad("'attributes' must be a list of attribute names")
    if len(set(attrs)) != len(attrs):
        raise bad("'attributes' lists a name twice")
    classes = _parse_classes(data, version, bad)
    raw_rules = data.get("rules")
    if not isinstance(raw_rules, list):
        raise bad("'rules' must be a list")
    rules = []
    measured_keys = ("counts", "confidence", "coverage", "laplace")
    for i, r in enumerate(raw_rules):
        where = f"rules[{i}]"
        if not isinstance(r, dict):
            raise bad(f"{where} must be an object")
        extra = sorted(set(r) - {"if", "then", "support", *(measured_keys if version == 2 else ())})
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
        if version == 2 and len(set(values)) != len(values):
            raise bad(f"{where}.then lists a decision twice")
        if kind == "certain" and len(values) != 1:
            raise bad(f"{where}.then: a certain rule has exactly one decision")
        support = r.get("support", 0)
        if not _count(support):
            raise bad(f"{where}.support must be an integer from 0 to 2^53")
        conditions = tuple((a, cond[a]) for a in attrs if a in cond)
        counts = None
        if version == 2:
            counts = _parse_measures(r, values, support, classes, where, bad)
        rules.append(Rule(conditions, frozenset(values), support, counts))
    default = data.get("default")
    if version == 2 and (classes is None or not _is_label(default) or default not in dict(classes)):
        raise bad("'default' must be one of the classes")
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
    return RuleSet(rules, tuple(attrs), decision, kind, domain, dattrs, classes,
                   default if version == 2 else None, ordered)


#: the largest count a rule file may give (counts are summed and weighted as int64 and float64)
MAX_COUNT = 2**53


def _count(v: Any) -> bool:
    return isinstance(v, int) and not isinstance(v, bool) and 0 <= v <= MAX_COUNT


def _parse_classes(
    data: dict[str, Any], version: int, bad: Callable[[str], InputError]
) -> tuple[tuple[Label, int], ...] | None:
    """The training classes of a version 2 file: labels in label order with object counts."""
    if version == 1:
        return None
    raw = data.get("classes")
    if not isinstance(raw, dict) or set(raw) != {"values", "counts"}:
        raise bad("'classes' must be an object with 'values' and 'counts'")
    values, counts = raw["values"], raw["counts"]
    if not isinstance(values, list) or not values or not all(_is_label(v) for v in values):
        raise bad("classes.values must be a non-empty list of decision values")
    if len(set(values)) != len(values) or values != sorted(values, key=_label_key):
        raise bad("classes.values must list distinct values in label order")
    if not isinstance(counts, list) or len(counts) != len(values) or not all(map(_count, counts)):
        raise bad("classes.counts must give a non-negative integer per class")
    return tuple(zip(values, counts, strict=True))


def _parse_measures(
    r: dict[str, Any],
    values: list[Label],
    support: int,
    classes: tuple[tuple[Label, int], ...] | None,
    where: str,
    bad: Callable[[str], InputError],
) -> tuple[int, ...]:
    """A version 2 rule's counts (per decision, in label order), checked against its measures,
    which must be what the counts give (a file edited by hand is not trusted half-way)."""
    from roughnav.roughsets.quality import measures

    single = not isinstance(r["then"], list)
    sizes = dict(classes or ())
    got: dict[str, list[Any]] = {}
    for key in ("counts", "confidence", "coverage", "laplace"):
        if key not in r:
            raise bad(f"{where}: missing {key!r} (a version 2 rule carries its measures)")
        v = r[key]
        v = [v] if single else v
        if not isinstance(v, list) or len(v) != len(values):
            raise bad(f"{where}.{key} must give one value per decision of 'then'")
        got[key] = v
    counts = got["counts"]
    if not all(_count(c) and c <= support for c in counts):
        raise bad(f"{where}.counts must be integers from 0 to the rule's support")
    for j, v in enumerate(values):
        if v not in sizes:
            raise bad(f"{where}.then names {v!r}, which is not one of the classes")
        want = measures(support, counts[j], sizes[v], len(sizes))
        for key, w in zip(("confidence", "coverage", "laplace"), want, strict=True):
            x = got[key][j]
            if isinstance(x, bool) or not isinstance(x, int | float) or not abs(x - w) <= 1e-9:
                raise bad(f"{where}.{key} must be {w!r} (from the counts), got {x!r}")
    order = sorted(range(len(values)), key=lambda j: _label_key(values[j]))
    return tuple(counts[j] for j in order)


# ---------------------------------------------------------------------- induction
#: Rules are searched per distinct condition row against all the others (quadratic work): above
#: this many distinct rows induce_rules stops at once with a SearchLimitError.
MAX_PATTERNS = 100_000
#: Rule files larger than this are refused (read at most this + 1 bytes).
MAX_RULE_FILE_BYTES = 256 * 2**20
#: Candidate rules (minimal local reducts) kept for the cover step before it stops cleanly.
MAX_CANDIDATES = 5_000_000
#: From this many facts the candidate count is first estimated on a sample of ESTIMATE_SAMPLE
#: (see _foresee_candidates); below, the search is quick and the limit is checked as it goes.
ESTIMATE_MIN_FACTS = 1_024
ESTIMATE_SAMPLE = 64


def _patterns(codes: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Distinct rows in lexicographic order, the first object of each, their counts, and each
    object's row number."""
    radix = codes.max(axis=0, initial=0).astype(np.int64) + 1
    if codes.shape[1] and np.sum(np.log2(radix)) < 62:
        key = np.zeros(codes.shape[0], dtype=np.int64)
        for j in range(codes.shape[1]):
            key = key * radix[j] + codes[:, j]
        _, first, inv, counts = np.unique(
            key, return_index=True, return_inverse=True, return_counts=True
        )
        return np.ascontiguousarray(codes[first]), first, counts, inv.reshape(-1)
    uniq, first, inv, counts = np.unique(
        codes, axis=0, return_index=True, return_inverse=True, return_counts=True
    )
    return uniq, first, counts, inv.reshape(-1)


def _pattern_gd(inv: np.ndarray, dcodes: np.ndarray, n_pat: int, nd: int):  # type: ignore[no-untyped-def]
    """Per pattern the number of its generalized decision ∂_C, and the distinct ∂ sets."""
    if nd <= 62:
        bits = np.zeros(n_pat, dtype=np.int64)
        np.bitwise_or.at(bits, inv, np.left_shift(np.int64(1), dcodes.astype(np.int64)))
        keys, pat_g = np.unique(bits, return_inverse=True)
        gsets = [frozenset(d for d in range(nd) if int(v) >> d & 1) for v in keys]
        return pat_g.reshape(-1).astype(np.int64), gsets
    present = np.zeros((n_pat, nd), dtype=bool)
    present[inv, dcodes] = True
    rows, pat_g = np.unique(present, axis=0, return_inverse=True)
    return pat_g.reshape(-1).astype(np.int64), [frozenset(np.flatnonzero(r).tolist()) for r in rows]


def _search(
    uniq: np.ndarray,
    cols: Sequence[int],
    violates: Callable[[int], np.ndarray],
    facts: np.ndarray,
    fact_p: np.ndarray,
    fact_c: np.ndarray,
    budget: list[int],
    progress: Callable[[int], None] | None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Local reducts of ``facts`` on ``cols``: (fact of each set, the sets, the facts that
    ``cols`` cannot separate from a violator). Sets are bitsets over positions in ``cols``, in
    fact order and, per fact, ascending (the order of the hitting-set bitmap); beyond
    BITMAP_MAX_ATTRIBUTES positions they come, as always, from Berge's algorithm on the absorbed
    bitsets, in its order. ``violates(c)`` is the mask of patterns violating a class-c fact."""
    r = len(cols)
    if r > K.MAX_POSITIONS:
        raise SearchLimitError(
            f"rule induction handles at most {K.MAX_POSITIONS} attributes at once, the rules "
            f"need {r}; induce them on a reduct"
        )
    python_berge = r > BITMAP_MAX_ATTRIBUTES
    small = np.int8 if uniq.max(initial=0) <= 127 else np.int32
    n = facts.shape[0]
    # Facts of one class share their violators: one block per class, cut into chunks of about
    # 2·10^7 cell comparisons; progress and the budget are checked between chunks.
    tasks: list[tuple[K.FactBlock, np.ndarray]] = []
    for c in np.unique(fact_c[facts]).tolist():
        mine = facts[fact_c[facts] == c]
        viol = np.flatnonzero(violates(c))
        vt = np.ascontiguousarray(uniq[np.ix_(viol, list(cols))].T, dtype=small)
        rows = np.ascontiguousarray(uniq[np.ix_(fact_p[mine], list(cols))], dtype=small)
        step = int(min(8192, max(16, 20_000_000 // max(1, viol.size * r))))
        for lo in range(0, mine.size, step):
            tasks.append((K.FactBlock(vt, rows[lo : lo + step]), mine[lo : lo + step]))

    def run(task: tuple[K.FactBlock, np.ndarray]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        return K.local_rules(task[0], python_berge)

    owners, sets, lost = [], [], []
    done = 0
    workers = max(1, min(os.cpu_count() or 1, len(tasks)))
    with ThreadPoolExecutor(max_workers=workers) as pool:
        for (_, who), (cnt, found, sep) in zip(tasks, pool.map(run, tasks), strict=True):
            if python_berge:  # today's order of Berge's sets, fact by fact
                starts = np.concatenate(([0], np.cumsum(cnt)))
                per = []
                for i in range(who.size):
                    masks = found[starts[i] : starts[i + 1]]
                    if not sep[i]:
                        per.append([])
                    elif masks.size == 0:
                        per.append([0])
                    else:
                        per.append(
                            minimal_hitting_sets_berge(
                                absorb_masks(masks), max_sets=100_000, deadline=None
                            )
                        )
                cnt = np.asarray([len(x) for x in per], dtype=np.int64)
                found = np.asarray([v for x in per for v in x], dtype=np.int64)
            owners.append(np.repeat(who, cnt))
            sets.append(found)
            lost.append(who[sep == 0])
            done += who.size
            budget[0] -= int(found.shape[0])
            if budget[0] < 0:
                raise SearchLimitError(
                    f"rule induction stopped: more than {budget[1]:,} candidate rules after "
                    f"{done:,} of {n:,} facts (objects with very many minimal rules, as in long "
                    "random-like rows); induce on fewer attributes, or skip rules (--rules none)"
                )
            if progress is not None:
                progress(who.size)
    if not tasks:
        empty = np.zeros(0, dtype=np.int64)
        return empty, empty, empty
    return np.concatenate(owners), np.concatenate(sets), np.concatenate(lost)


def _foresee_candidates(
    uniq: np.ndarray,
    cols: Sequence[int],
    violates: Callable[[int], np.ndarray],
    fact_p: np.ndarray,
    fact_c: np.ndarray,
    max_candidates: int,
) -> None:
    """Stop at once, with the count, when the candidate rules would clearly exceed the limit.

    On random-like rows every fact has thousands of minimal rules (random 100,000 × 20: about
    1,700 each, 1.3·10^8 distinct), and the search would only find that out after seconds at the
    limit. The minimal rules of an evenly spaced sample of ESTIMATE_SAMPLE facts (the same on
    every run) are counted; the search stops when their lower quartile, times the number of
    facts, is over twice the limit — so most facts would each bring more than their share.
    Facts the searched attributes cannot separate count as none (an underestimate)."""
    n = fact_p.shape[0]
    if n < ESTIMATE_MIN_FACTS or len(cols) > BITMAP_MAX_ATTRIBUTES:
        return
    sample = np.unique(np.linspace(0, n - 1, ESTIMATE_SAMPLE).astype(np.int64))
    unlimited = np.iinfo(np.int64).max
    owners, _, _ = _search(uniq, cols, violates, sample, fact_p, fact_c, [unlimited] * 2, None)
    counts = np.bincount(np.searchsorted(sample, owners), minlength=sample.size)
    if np.quantile(counts, 0.25) * n <= 2 * max_candidates:
        return
    total = float(f"{counts.mean() * n:.3g}")
    raise SearchLimitError(
        f"rule induction stopped before the search: about {int(np.median(counts)):,} minimal "
        f"rules per object (a sample of {sample.size} of {n:,} facts), some {total:,.0f} "
        f"candidates in all, over max_candidates={max_candidates:,}: rows this random-like have "
        "no small rule set; induce rules on fewer attributes (--conditions) or on a sample of "
        "the rows, or skip them (--rules none)"
    )


def induce_rules(
    table: DecisionTable,
    kind: str = "possible",
    attributes: Sequence[str] | None = None,
    *,
    cover: str = "minimal",
    domain: str | None = "table",
    max_patterns: int = MAX_PATTERNS,
    max_candidates: int = MAX_CANDIDATES,
    progress: Callable[[int, int], None] | None = None,
    decisions: Collection[Label] | None = None,
) -> RuleSet:
    """Minimal rules of ``kind`` from ``table``, searched on ``attributes`` (a reduct; default:
    all condition attributes). ``cover``: "minimal" (greedy set cover) or "all" (every minimal
    rule). ``domain``: "table" (rules apply only to value combinations the table shows on the
    rule attributes) or None (open world). ``decisions``: only the rules of these decision
    values (certain and possible rules; as R's per-class induction): a minimal cover of their
    facts alone (ties between equally good rules may fall otherwise than in the cover of all
    facts), found in a fraction of the time when the other classes hold most facts.
    """
    if kind not in KINDS:
        raise ConfigError(f"unknown rule kind {kind!r} (choose from: {', '.join(KINDS)})")
    if cover not in ("minimal", "all"):
        raise ConfigError(f"unknown cover {cover!r} (choose from: minimal, all)")
    if domain not in ("table", None):
        raise ConfigError(f"unknown domain {domain!r} (choose from: table, none)")
    m = len(table.conditions)
    nd = len(table.dlabels)
    all_cols = list(range(m))
    rule_cols = all_cols if attributes is None else table.index_of(attributes)
    codes = np.asarray(table.codes, dtype=np.int64)

    # Patterns: distinct condition rows (over all C) in lexicographic order, each with its ∂_C
    # (an id into gsets) and its object count. Facts are what the rules must state: (pattern,
    # decision code), ordered by pattern then decision.
    uniq, _, pat_count, inv = _patterns(codes)
    n_pat = uniq.shape[0]
    if n_pat > max_patterns:
        raise SearchLimitError(
            f"rule induction compares every distinct row with all others: the table has "
            f"{n_pat:,} distinct rows, more than max_patterns={max_patterns:,}; induce rules on "
            "a sample or on fewer attributes, or skip them (--rules none)"
        )
    pat_g, gsets = _pattern_gd(inv, np.asarray(table.dcodes), n_pat, nd)
    has = np.zeros((len(gsets), nd), dtype=bool)  # has[g, a]: a ∈ gsets[g]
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
    fact_p = fact_p.astype(np.int64)
    fact_a = fact_a.astype(np.int64)
    if decisions is not None:
        if kind == "generalized":
            raise ConfigError("decisions= selects certain or possible rules, not generalized")
        wanted = [table.dlabels.index(v) for v in decisions if v in table.dlabels]
        keep = np.isin(fact_a, wanted)
        fact_p, fact_a = fact_p[keep], fact_a[keep]
    fact_c = pat_g[fact_p] if kind == "generalized" else fact_a
    n_facts = fact_p.shape[0]

    def violates(c: int) -> np.ndarray:
        if kind == "possible":  # the rule's decision c is not in the pattern's ∂
            return ~has[pat_g, c]
        if kind == "certain":  # the pattern's ∂ is not exactly {c}
            return ~(singleton[pat_g] & has[pat_g, c])
        return pat_g != c  # generalized: the pattern's ∂ differs from the fact's (number c)

    _foresee_candidates(uniq, rule_cols, violates, fact_p, fact_c, max_candidates)
    tick = None if progress is None else _Ticker(progress, n_facts)
    budget = [max_candidates, max_candidates]
    rule_fact, sets, lost = _search(
        uniq, rule_cols, violates, np.arange(n_facts), fact_p, fact_c, budget, tick
    )
    regime = np.zeros(rule_fact.shape[0], dtype=np.int8)
    # a fact the reduct cannot separate from a violator: search all attributes for it
    if lost.size:
        if tick is not None:
            tick.total += lost.size
        lost = np.sort(lost)
        fact2, sets2, lost2 = _search(uniq, all_cols, violates, lost, fact_p, fact_c, budget, tick)
        assert lost2.size == 0  # all of C always separates: violators differ in ∂_C
        rule_fact = np.concatenate((rule_fact, fact2))
        sets = np.concatenate((sets, sets2))
        regime = np.concatenate((regime, np.ones(sets2.shape[0], dtype=np.int8)))
    order = np.argsort(rule_fact, kind="stable")  # fact order; per fact, the sets as found
    rule_fact, sets, regime = rule_fact[order], sets[order], regime[order]

    # Equal conditions are one candidate φ, numbered by first appearance.
    cols0, cols1 = np.asarray(rule_cols, dtype=np.int64), np.asarray(all_cols, dtype=np.int64)
    rule_p = fact_p[rule_fact]
    group, rep = _group_conditions(uniq, rule_p, sets, regime, cols0, cols1)
    group_fallback = regime[rep] == 1
    length = K.popcounts(np.ascontiguousarray(sets[rep]))

    def phi(g: int) -> tuple[np.ndarray, np.ndarray]:
        """Condition columns (ascending) and codes of candidate g."""
        j = rep[g]
        cols = cols1 if regime[j] else cols0
        on = (int(sets[j]) >> np.arange(cols.size)) & 1 == 1
        cc = np.sort(cols[on])
        return cc, uniq[rule_p[j], cc]

    # Options (φ, a) in candidate order, then decision: what the set cover picks from. Option k
    # covers the facts (pattern, a) whose patterns match φ; a fact generates every minimal rule
    # that covers it, so the generating facts are the cover — except for φ found on all of C for
    # an inseparable fact, whose cover is found by matching.
    rule_a = fact_a[rule_fact]
    opt_key = group * (nd + 1) + (rule_a + 1)
    if rep.size * (nd + 1) <= 8 * opt_key.size + 1024:  # dense keys: count, don't sort
        seen = np.zeros(rep.size * (nd + 1), dtype=bool)
        seen[opt_key] = True
        opt_keys = np.flatnonzero(seen)
        index = np.cumsum(seen) - 1
        rule_opt = index[opt_key]
    else:
        opt_keys, rule_opt = np.unique(opt_key, return_inverse=True)
        rule_opt = rule_opt.reshape(-1)
    opt_group = opt_keys // (nd + 1)
    opt_a = opt_keys % (nd + 1) - 1
    start, by_opt = K.counting_order(rule_opt.astype(np.int64), opt_keys.shape[0])
    members = rule_fact[by_opt]
    if group_fallback.any():
        start, members = _match_fallback_covers(
            start, members, opt_group, opt_a, group_fallback, phi, uniq, fact_p, fact_a, nd
        )
    if cover == "all":
        chosen = np.arange(opt_keys.shape[0])
    else:
        chosen = K.greedy_cover(start, members, length[opt_group], n_facts)

    merged: dict[int, set[int]] = {}
    support_of: dict[int, int] = {}
    for k in chosen.tolist():
        g = int(opt_group[k])
        merged.setdefault(g, set()).add(int(opt_a[k]))
        if g not in support_of:  # every pattern matching φ is a fact of each of its decisions
            support_of[g] = int(pat_count[fact_p[members[start[k] : start[k + 1]]]].sum())
    names = table.conditions
    rules = []
    used: set[int] = set(rule_cols)
    for g, acts in merged.items():
        cc, cv = phi(g)
        cond_cols, cond_vals = cc.tolist(), cv.tolist()
        used.update(cond_cols)
        if kind == "generalized":
            p = int(fact_p[rule_fact[rep[g]]])
            decisions = frozenset(table.dlabels[x] for x in gsets[pat_g[p]])
        else:
            decisions = frozenset(table.dlabels[x] for x in acts)
        conditions = tuple(
            (names[c], table.labels[c][v]) for c, v in zip(cond_cols, cond_vals, strict=True)
        )
        rules.append(Rule(conditions, decisions, support_of[g]))
    sort_rules(rules, names)
    used_cols = sorted(used)
    attrs = tuple(names[c] for c in used_cols)
    dom = table_domain(table, used_cols, uniq) if domain == "table" else None
    return RuleSet(rules, attrs, table.decision, kind, dom, attrs if dom is not None else ())


def sort_rules(rules: list[Rule], names: Sequence[str]) -> None:
    """The order rule sets list their rules in: by decisions, then length, then the conditions
    (attributes in column order, then labels)."""
    order_of = {a: i for i, a in enumerate(names)}
    rules.sort(
        key=lambda r: (
            sorted(_label_key(x) for x in r.decisions),
            len(r.conditions),
            [(order_of[a], _label_key(v)) for a, v in r.conditions],
        )
    )


def table_domain(
    table: DecisionTable, cols: Sequence[int], uniq: np.ndarray | None = None
) -> frozenset[tuple[Label, ...]]:
    """The value combinations the table shows on the columns ``cols`` (``uniq``: its distinct
    condition rows, if at hand)."""
    if uniq is None:
        uniq = _patterns(np.asarray(table.codes, dtype=np.int64))[0]
    proj = _patterns(uniq[:, list(cols)])[0]
    columns = [np.asarray(table.labels[c], dtype=object)[proj[:, k]] for k, c in enumerate(cols)]
    return frozenset(zip(*columns, strict=True)) if columns else frozenset({()})


class _Ticker:
    """Adapts chunk counts to ``progress(done, total)``; the total grows when facts the reduct
    cannot separate are searched again on all attributes."""

    def __init__(self, progress: Callable[[int, int], None], total: int) -> None:
        self.progress, self.total, self.done = progress, total, 0

    def __call__(self, n: int) -> None:
        self.done += n
        self.progress(self.done, self.total)


def _group_conditions(
    uniq: np.ndarray,
    rule_p: np.ndarray,
    sets: np.ndarray,
    regime: np.ndarray,
    cols0: np.ndarray,
    cols1: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """(candidate number of each rule, first rule of each candidate): rules with equal conditions
    share a number; numbers follow first appearance."""
    n = sets.shape[0]
    if n == 0:
        return np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64)
    # pack each column's code + 1 into one of two words when they fit
    widths = [int(v).bit_length() for v in uniq.max(axis=0, initial=0) + 1]
    word, shift, used = [], [], [0, 0]
    for w in widths:
        k = 0 if used[0] + w <= 64 else 1
        word.append(k)
        shift.append(used[k])
        used[k] += w
    if used[1] <= 64:
        keys = K.condition_keys(
            uniq, rule_p, sets, regime, cols0, cols1,
            np.asarray(word, dtype=np.int64), np.asarray(shift, dtype=np.int64),
        )
        return K.group_keys(keys)
    group, ng = K.group_rows(K.condition_rows(uniq, rule_p, sets, regime, cols0, cols1))
    rep = np.full(ng, -1, dtype=np.int64)
    rep[group[::-1]] = np.arange(n)[::-1]
    return group, rep


def _match_fallback_covers(
    start: np.ndarray,
    members: np.ndarray,
    opt_group: np.ndarray,
    opt_a: np.ndarray,
    group_fallback: np.ndarray,
    phi: Callable[[int], tuple[np.ndarray, np.ndarray]],
    uniq: np.ndarray,
    fact_p: np.ndarray,
    fact_a: np.ndarray,
    nd: int,
) -> tuple[np.ndarray, np.ndarray]:
    """Replace the covers of options found on all of C by the facts that match them."""
    fact_key = fact_p * (nd + 1) + (fact_a + 1)  # ascending: facts are ordered (pattern, a)
    sizes = np.diff(start)
    explicit: dict[int, np.ndarray] = {}
    for k in np.flatnonzero(group_fallback[opt_group]).tolist():
        cc, cv = phi(int(opt_group[k]))
        q = K.matching_patterns(uniq, cc.astype(np.int64), cv.astype(np.int64))
        want = q * (nd + 1) + (opt_a[k] + 1)
        pos = np.searchsorted(fact_key, want)
        pos = pos[(pos < fact_key.shape[0]) & (fact_key[np.minimum(pos, fact_key.shape[0] - 1)] == want)]
        explicit[k] = pos.astype(np.int64)
        sizes[k] = pos.shape[0]
    new_start = np.concatenate(([0], np.cumsum(sizes)))
    new_members = np.empty(int(new_start[-1]), dtype=np.int64)
    keep = np.ones(opt_group.shape[0], dtype=bool)
    keep[list(explicit)] = False
    ks = np.flatnonzero(keep)
    lens = start[ks + 1] - start[ks]
    src = np.repeat(start[ks], lens) + _ramp(lens)
    dst = np.repeat(new_start[ks], lens) + _ramp(lens)
    new_members[dst] = members[src]
    for k, arr in explicit.items():
        new_members[new_start[k] : new_start[k + 1]] = arr
    return new_start, new_members


def _ramp(lens: np.ndarray) -> np.ndarray:
    """0..len-1 for each length, concatenated."""
    total = int(lens.sum())
    if total == 0:
        return np.zeros(0, dtype=np.int64)
    ends = np.cumsum(lens)
    return np.arange(total) - np.repeat(ends - lens, lens)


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
    uniq, _, _, inv = _patterns(np.asarray(table.codes, dtype=np.int64))
    n_pat = uniq.shape[0]
    pat_g, gsets = _pattern_gd(inv, np.asarray(table.dcodes), n_pat, nd)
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
        q = K.matching_patterns(uniq, cond[0], cond[1])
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

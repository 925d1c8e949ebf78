"""The rule-file JSON (``roughnav-rules`` versions 1 and 2): writing it piece by piece and
reading it back, checked field by field."""

from __future__ import annotations

import json
import os
import sys
from collections.abc import Callable, Iterable
from typing import Any

from roughnav.errors import InputError
from roughnav.fileio import read_text
from roughnav.roughsets.labels import Label, label_key
from roughnav.roughsets.rules.measures import measures, rule_quality
from roughnav.roughsets.rules.rule import KINDS, Rule, RuleSetFields

#: Rule files larger than this are refused (read at most this + 1 bytes).
MAX_RULE_FILE_BYTES = 256 * 2**20

FORMAT = "roughnav-rules"


def header(rs: RuleSetFields) -> dict[str, Any]:
    head: dict[str, Any] = {
        "format": FORMAT,
        "version": 2 if rs.measured else 1,
        "kind": rs.kind,
        "decision": rs.decision,
        "attributes": list(rs.attributes),
    }
    if rs.ordered:  # only then: the files of unordered rules stay as they were
        head["ordered"] = True
    if rs.measured:  # version 2: the training classes, the default and rule measures
        assert rs.classes is not None
        head["classes"] = {"values": [v for v, _ in rs.classes],
                           "counts": [c for _, c in rs.classes]}
        head["default"] = rs.default
    return head

def domain_values(rs: RuleSetFields) -> list[tuple[Label, ...]] | None:
    if rs.domain is None:
        return None
    return sorted(rs.domain, key=lambda t: [label_key(v) for v in t])

def rule_dicts(rs: RuleSetFields) -> Iterable[dict[str, Any]]:
    """The rules as the JSON file lists them, one at a time (with their measures when the
    rule set is measured: scalars for a certain rule, else lists in the order of "then")."""
    measured = rs.measured
    for r in rs.rules:
        single = rs.kind == "certain"
        out = {
            "if": dict(r.conditions),
            "then": next(iter(r.decisions)) if single else list(r.sorted_decisions),
            "support": r.support,
        }
        if measured:
            q = rule_quality(rs, r)
            for key in ("counts", "confidence", "coverage", "laplace"):
                vals = [x.support if key == "counts" else getattr(x, key) for x in q]
                out[key] = vals[0] if single else vals
        yield out

def to_dict(rs: RuleSetFields) -> dict[str, Any]:
    values = domain_values(rs)
    return {
        **header(rs),
        "domain": None
        if values is None
        else {"attributes": list(rs.domain_attributes), "values": [list(t) for t in values]},
        "rules": list(rule_dicts(rs)),
    }

def write_json(rs: RuleSetFields, fh: Any) -> None:
    """Write the rule file to an open text file piece by piece (a large rule set is never
    held as one string)."""
    head = json.dumps(header(rs), indent=2)[:-2]  # without the closing "\n}"
    fh.write(head + ",\n")
    values = domain_values(rs)
    if values is None:
        fh.write('  "domain": null,\n')
    else:
        fh.write('  "domain": {\n    "attributes": ')
        fh.write(json.dumps(list(rs.domain_attributes)) + ',\n    "values": ')
        write_json_list(fh, (list(t) for t in values), indent=4)
        fh.write("\n  },\n")
    fh.write('  "rules": ')
    write_json_list(fh, rule_dicts(rs), indent=2)
    fh.write("\n}\n")

def read_json(path: str | os.PathLike[str]) -> dict[str, Any]:
    """The fields of a RuleSet from a rule file (bounded read: /dev/zero ends)."""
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
    return parse_ruleset(data, name)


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


def parse_ruleset(data: Any, name: str) -> dict[str, Any]:
    """The fields of a RuleSet from the JSON of a rule file, checked."""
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
    return {"rules": rules, "attributes": tuple(attrs), "decision": decision, "kind": kind,
            "domain": domain, "domain_attributes": dattrs, "classes": classes,
            "default": default if version == 2 else None, "ordered": ordered}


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
    if len(set(values)) != len(values) or values != sorted(values, key=label_key):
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
            assert w is not None  # the class sizes are known here
            if isinstance(x, bool) or not isinstance(x, int | float) or not abs(x - w) <= 1e-9:
                raise bad(f"{where}.{key} must be {w!r} (from the counts), got {x!r}")
    order = sorted(range(len(values)), key=lambda j: label_key(values[j]))
    return tuple(counts[j] for j in order)

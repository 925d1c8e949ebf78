"""The paper's tables as packaged data, and its Table 1 → 2 → 3 pipeline.

* :func:`paper_table` — Table 1, 40 objects (rows 1–13 and 40 verbatim, 14–39 reconstructed;
  see ``docs/paper_table.md``).
* :func:`paper_table2` — Table 2 as printed (12 objects over Disleft, Disright).
* :func:`paper_table3` — Table 3 as printed: 9 rules, read as "action D is forbidden".
* :func:`paper_rules` — our minimal set-valued rules, induced at run time from Table 1.
"""

from __future__ import annotations

import csv
from importlib import resources
from importlib.resources.abc import Traversable

from roughnav.roughsets.basic.table import DecisionTable
from roughnav.roughsets.reducts.search import all_reducts
from roughnav.roughsets.rules.check import rules_from_rows
from roughnav.roughsets.rules.minimal import induce_rules
from roughnav.roughsets.rules.model import RuleSet

CONDITIONS = ("Disgoal", "Disleft", "Disright", "Disahead")
DECISION = "D"
ACTIONS = {0: "forward (0°)", 1: "left 20°", 2: "left 45°", 3: "right 20°", 4: "right 45°"}
CODES = {0: "out of range", 1: "near", 2: "middle", 3: "far"}


def _data(name: str) -> Traversable:
    return resources.files("roughnav.data").joinpath(name)


def paper_table() -> DecisionTable:
    """Table 1: the initial, inconsistent obstacle-avoidance decision table (40 objects)."""
    with resources.as_file(_data("paper_table1.csv")) as path:
        table = DecisionTable.from_csv(path, decision=DECISION, conditions=CONDITIONS, comment="#")
    return table


def _rows(name: str) -> list[dict[str, int | str]]:
    text = _data(name).read_text(encoding="utf-8")
    lines = [ln for ln in text.splitlines() if ln.strip() and not ln.startswith("#")]
    out = []
    for rec in csv.DictReader(lines):
        out.append({k: (int(v) if v.lstrip("-").isdigit() else v) for k, v in rec.items()})
    return out


def paper_table2() -> DecisionTable:
    """Table 2 as printed: Table 1 without {Disgoal, Disahead}, duplicates merged (12 objects)."""
    rows = _rows("paper_table2.csv")
    return DecisionTable.from_rows(
        rows, columns=["Disleft", "Disright", DECISION], decision=DECISION, source="paper Table 2"
    )


def paper_table3() -> RuleSet:
    """Table 3 as printed: 9 rules "if Disleft, Disright then action D is forbidden".

    Its domain is Table 2's (Disleft, Disright) combinations, like that of :func:`paper_rules`,
    so both rule sources apply in exactly the same states.
    """
    attrs = ("Disleft", "Disright")
    domain = {(r["Disleft"], r["Disright"]) for r in _rows("paper_table2.csv")}
    rs = rules_from_rows(_rows("paper_table3.csv"), attrs, DECISION, domain=domain)
    table = paper_table()
    cols = table.index_of(attrs)
    for k, r in enumerate(rs.rules):
        support = sum(
            all(table.value(i, cols[attrs.index(a)]) == v for a, v in r.conditions)
            for i in range(table.n_objects)
        )
        rs.rules[k] = type(r)(r.conditions, r.decisions, support)
    return rs


def paper_reduct(method: str = "pos") -> list[str]:
    """The reduct the pipeline uses: the shortest (first) of all reducts."""
    return all_reducts(paper_table(), method)[0]


def paper_rules(method: str = "pos", kind: str = "possible", cover: str = "minimal") -> RuleSet:
    """Minimal rules induced from Table 1 on its reduct (the paper's Table 1 → 2 → 3)."""
    table = paper_table()
    return induce_rules(table, kind, paper_reduct(method), cover=cover)


def table3_comparison(ours: RuleSet | None = None) -> list[dict[str, object]]:
    """Row by row: each Table 3 rule, whether it is sound on Table 1, which of our minimal rules
    state it, and why they differ."""
    from roughnav.roughsets.rules.check import check_rules, subsumes

    table = paper_table()
    ours = paper_rules() if ours is None else ours
    t3 = paper_table3()
    out = []
    for k, rule in enumerate(t3.rules, start=1):
        alone = RuleSet(
            [rule], t3.attributes, t3.decision, t3.kind, t3.domain, t3.domain_attributes
        )
        sound = check_rules(alone, table).sound
        (action,) = rule.decisions
        by = [j for j, o in enumerate(ours.rules, start=1) if subsumes(o, rule)]
        if not by:
            why = "no rule of ours states it"
        else:
            o = ours.rules[by[0] - 1]
            dropped = [a for a, _ in rule.conditions if a not in o.condition_dict]
            if not dropped:
                why = "the same condition"
            else:
                kept = " ∧ ".join(f"{a}={v}" for a, v in o.conditions)
                where = f"with {kept}" if kept else "the table describes"
                why = (
                    f"not minimal: {', '.join(dropped)} can be omitted; action {action} is "
                    f"forbidden in every state {where}"
                )
        out.append({"row": k, "rule": rule, "sound": sound, "ours": by, "why": why})
    return out

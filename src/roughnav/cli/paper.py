"""The --paper part of ``roughnav reduce``: the paper's Table 3 beside the rules found, in JSON
and in text (the paper's tables themselves are :mod:`roughnav.roughsets.paper`)."""

from __future__ import annotations

from typing import Any, NamedTuple

import click

from roughnav.cli.common import fmt_table
from roughnav.roughsets import DecisionTable, RuleCheck, RuleSet, check_rules
from roughnav.roughsets.paper import paper_table3, table3_comparison


class PaperTable3(NamedTuple):
    """The paper's Table 3, whether it holds on Table 1, and each of its rows beside ours (None
    unless our rules are the possible ones)."""

    rules: RuleSet
    check: RuleCheck
    comparison: list[dict[str, Any]] | None


def paper_table3_beside(dt: DecisionTable, rules: RuleSet | None, kind: str) -> PaperTable3:
    t3 = paper_table3()
    return PaperTable3(t3, check_rules(t3, dt), table3_comparison(rules) if kind == "possible"
                       else None)


def paper_table3_json(t3: PaperTable3) -> dict[str, Any]:
    p3: dict[str, Any] = {
        "rules": list(t3.rules.rule_dicts()),
        "sound": t3.check.sound,
        "complete": t3.check.complete,
    }
    if t3.comparison is not None:
        p3["comparison"] = [
            {"row": c["row"], "sound": c["sound"], "stated_by": c["ours"], "why": c["why"]}
            for c in t3.comparison
        ]
    return p3


def paper_table3_lines(t3: PaperTable3, rules: RuleSet) -> list[str]:
    lines = [
        "",
        click.style("The paper's Table 3 beside our rules", bold=True),
        f"  Table 3 sound: {'yes' if t3.check.sound else 'NO'}; covers every fact: "
        f"{'yes' if t3.check.complete else 'NO'}; {len(t3.rules.rules)} rules vs our {len(rules.rules)}",
    ]
    if t3.comparison is None:
        return lines
    rows3 = []
    for c in t3.comparison:
        r = c["rule"]
        cond = r.condition_dict
        rows3.append(
            [
                c["row"],
                *(cond.get(a, "_") for a in t3.rules.attributes),
                next(iter(r.decisions)),
                "yes" if c["sound"] else "NO",
                ", ".join(f"#{j}" for j in c["ours"]) or "-",
                c["why"],
            ]
        )
    lines.append(fmt_table(["row", *t3.rules.attributes, "D", "sound", "ours", "difference"], rows3))
    lines += ["  " + line for line in (
        "Table 3 is sound and complete but neither minimal nor symmetric: it merges the",
        "left-20° rules into Disleft=1 and the right-20° rules into Disright=1, yet keeps the",
        "45° ones split, and splits 'forward is forbidden' over three rules that one empty",
        "condition states.",
    )]
    return lines

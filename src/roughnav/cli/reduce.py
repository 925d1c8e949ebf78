"""``roughnav reduce``: consistency, core, reducts, reduced table and minimal rules of a table."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import click

from roughnav.errors import ConfigError
from roughnav.roughsets import (
    DecisionTable,
    RuleSet,
    check_rules,
    core,
    dependency,
    discernibility_function,
    greedy_reduct,
    induce_rules,
    is_consistent,
    positive_region,
)
from roughnav.roughsets.discernibility import METHODS
from roughnav.roughsets.reducts import all_reducts
from roughnav.roughsets.rules import KINDS, _label_key


def _fmt_table(header: list[str], rows: list[list[Any]], indent: str = "  ") -> str:
    cells = [[str(c) for c in header]] + [[str(c) for c in r] for r in rows]
    widths = [max(len(r[i]) for r in cells) for i in range(len(header))]
    lines = [
        indent + "  ".join(c.ljust(w) for c, w in zip(r, widths, strict=True)).rstrip()
        for r in cells
    ]
    lines.insert(1, indent + "  ".join("-" * w for w in widths))
    return "\n".join(lines)


def _names(xs: list[str]) -> str:
    return "{" + ", ".join(xs) + "}" if xs else "∅"


def _rule_rows(rules: RuleSet) -> tuple[list[str], list[list[Any]]]:
    header = ["#", *rules.attributes, f"⇒ {rules.decision}", "support"]
    rows = []
    for k, r in enumerate(rules.rules, start=1):
        cond = r.condition_dict
        ds = sorted(r.decisions, key=_label_key)
        rows.append(
            [k, *(cond.get(a, "_") for a in rules.attributes), ", ".join(map(str, ds)), r.support]
        )
    return header, rows


def _rule_json(rules: RuleSet) -> list[dict[str, Any]]:
    return rules.to_dict()["rules"]


@click.command("reduce")
@click.argument("table", required=False, type=click.Path(dir_okay=False, path_type=Path))
@click.option(
    "--paper", is_flag=True, help="Run the paper's Table 1 → 2 → 3 pipeline on the packaged table."
)
@click.option("--decision", "-d", metavar="COL", help="Decision column (default: the last column).")
@click.option(
    "--conditions", "-c", metavar="A,B,...", help="Condition columns (default: all others)."
)
@click.option(
    "--method",
    type=click.Choice(list(METHODS)),
    default="pos",
    show_default=True,
    help="Discernibility matrix: pos (positive region, the default), gd (generalized decision), "
    "skowron (classical).",
)
@click.option(
    "--search",
    type=click.Choice(["exact", "greedy"]),
    default="exact",
    show_default=True,
    help="All reducts (exact) or one short reduct (greedy, for large tables).",
)
@click.option(
    "--rules",
    "kind",
    type=click.Choice(list(KINDS)),
    default="possible",
    show_default=True,
    help="possible: set-valued 'in every matching state, D=a occurs' (the forbidden-action "
    "reading); certain: Pawlak's rules for the positive region; generalized: 'D ∈ ∂'.",
)
@click.option(
    "--cover",
    type=click.Choice(["minimal", "all"]),
    default="minimal",
    show_default=True,
    help="Keep a small covering subset of the minimal rules, or all of them.",
)
@click.option(
    "--json", "as_json", is_flag=True, help="Print exactly one JSON object instead of text."
)
@click.option(
    "--out",
    "out",
    type=click.Path(dir_okay=False, path_type=Path),
    help="Also save the rules as a JSON rule file (usable by `roughnav train --rules FILE`).",
)
def reduce_cmd(
    table: Path | None,
    paper: bool,
    decision: str | None,
    conditions: str | None,
    method: str,
    search: str,
    kind: str,
    cover: str,
    as_json: bool,
    out: Path | None,
) -> None:
    """Reduce a decision table: consistency, core, reducts, reduced table and minimal rules.

    \b
    TABLE is a CSV file with a header row; values are discrete labels (ints or strings).
    Rules are induced on the first reduct (shortest, then alphabetical) and apply only to the
    value combinations the table shows on their attributes (the paper consults its table only
    "if the current state belongs to the condition attributes of the decision table").
    \b
    Examples:
      roughnav reduce --paper
      roughnav reduce data.csv --decision D --method gd --json
    """
    if paper == (table is not None):
        raise ConfigError("give either a TABLE.csv or --paper")
    if paper:
        from roughnav.roughsets.paper import CONDITIONS, DECISION, paper_table

        if decision not in (None, DECISION) or conditions is not None:
            raise ConfigError("--paper uses the packaged table; drop --decision/--conditions")
        dt = paper_table()
        conds = list(CONDITIONS)
        name = "paper Table 1"
    else:
        conds = [c.strip() for c in conditions.split(",")] if conditions else None
        if conds is not None and any(not c for c in conds):
            raise ConfigError("--conditions has an empty name")
        dt = DecisionTable.from_csv(table, decision=decision, conditions=conds)  # type: ignore[arg-type]
        name = str(table)

    cons = is_consistent(dt)
    pos = positive_region(dt)
    gamma = dependency(dt)
    reds = all_reducts(dt, method) if search == "exact" else [greedy_reduct(dt, method)]
    the_core = core(dt, method)
    chosen = reds[0]
    rules = induce_rules(dt, kind, chosen, cover=cover)
    check = check_rules(rules, dt)
    if out is not None:
        rules.to_json(out)

    merged = sorted(
        dt.merged_rows(chosen),
        key=lambda rc: (_label_key(rc[0][dt.decision]), [_label_key(rc[0][a]) for a in chosen]),
    )
    comparison = None
    if paper:
        from roughnav.roughsets.paper import paper_table3, table3_comparison

        t3 = paper_table3()
        t3check = check_rules(t3, dt)
        comparison = table3_comparison(rules) if kind == "possible" else None

    if as_json:
        obj: dict[str, Any] = {
            "table": name,
            "objects": dt.n_objects,
            "conditions": list(dt.conditions),
            "decision": dt.decision,
            "consistent": cons,
            "positive_region_size": int(pos.size),
            "dependency": gamma,
            "method": method,
            "search": search,
            "core": sorted(the_core),
            "reducts": sorted(sorted(r) for r in reds),
            "discernibility_function": str(discernibility_function(dt, method))
            if search == "exact"
            else None,
            "reduced_table": [dict(r, count=c) for r, c in merged],
            "rule_kind": kind,
            "rule_attributes": list(rules.attributes),
            "rules": _rule_json(rules),
            "rules_sound": check.sound,
            "rules_complete": check.complete,
        }
        if paper:
            obj["paper_table3"] = {
                "rules": _rule_json(t3),
                "sound": t3check.sound,
                "complete": t3check.complete,
            }
            if comparison is not None:
                obj["paper_table3"]["comparison"] = [
                    {"row": c["row"], "sound": c["sound"], "stated_by": c["ours"], "why": c["why"]}
                    for c in comparison
                ]
        click.echo(json.dumps(obj, indent=2))
        return

    echo = click.echo
    echo(click.style(f"Decision table: {name}", bold=True))
    echo(f"  {dt.n_objects} objects; conditions {', '.join(dt.conditions)}; decision {dt.decision}")
    echo(f"  consistent (Definition 2): {'yes' if cons else 'no'}")
    echo(f"  positive region POS_C(D): {pos.size} objects; dependency γ_C(D) = {gamma:.3f}")
    echo("")
    echo(click.style(f"Attribute reduction — method {method}: {METHODS[method]}", bold=True))
    if search == "exact":
        echo(f"  discernibility function: {discernibility_function(dt, method)}")
    echo(f"  core: {_names(the_core)}")
    label = "reducts" if search == "exact" else "greedy reduct"
    echo(
        f"  {label} ({len(reds)}): "
        + "; ".join(_names(r) for r in reds[:20])
        + (" …" if len(reds) > 20 else "")
    )
    removed = [a for a in dt.conditions if a not in chosen]
    echo(f"  removed attributes: {_names(removed)}")
    echo("")
    echo(
        click.style(
            f"Reduced table on {_names(chosen)}: {len(merged)} objects after merging duplicates",
            bold=True,
        )
    )
    echo(
        _fmt_table(
            ["U", *chosen, dt.decision, "count"],
            [
                [k, *(r[a] for a in chosen), r[dt.decision], c]
                for k, (r, c) in enumerate(merged, start=1)
            ],
        )
    )
    echo("")
    meaning = {
        "possible": "each listed decision occurs in every matching state (for the paper: is forbidden)",
        "certain": "every matching object has this decision",
        "generalized": "the decision of a matching object lies in the set",
    }[kind]
    echo(click.style(f"Minimal rules ({kind}: {meaning}); '_' = omitted", bold=True))
    header, rows = _rule_rows(rules)
    echo(_fmt_table(header, rows))
    echo(
        f"  sound: {'yes' if check.sound else 'NO'}; covers every fact of the table: "
        f"{'yes' if check.complete else 'NO'}"
    )
    if rules.domain is not None:
        dom = sorted(rules.domain, key=lambda t: [_label_key(v) for v in t])
        echo(
            f"  applies only where ({', '.join(rules.domain_attributes)}) ∈ {{"
            + ", ".join("(" + ", ".join(map(str, t)) + ")" for t in dom)
            + "}"
        )
    if paper:
        echo("")
        echo(click.style("The paper's Table 3 beside our rules", bold=True))
        echo(
            f"  Table 3 sound: {'yes' if t3check.sound else 'NO'}; covers every fact: "
            f"{'yes' if t3check.complete else 'NO'}; {len(t3.rules)} rules vs our {len(rules.rules)}"
        )
        if comparison is not None:
            rows3 = []
            for c in comparison:
                r = c["rule"]
                cond = r.condition_dict
                rows3.append(
                    [
                        c["row"],
                        *(cond.get(a, "_") for a in t3.attributes),
                        next(iter(r.decisions)),
                        "yes" if c["sound"] else "NO",
                        ", ".join(f"#{j}" for j in c["ours"]) or "-",
                        c["why"],
                    ]
                )
            echo(_fmt_table(["row", *t3.attributes, "D", "sound", "ours", "difference"], rows3))
            for line in (
                "Table 3 is sound and complete but neither minimal nor symmetric: it merges the",
                "left-20° rules into Disleft=1 and the right-20° rules into Disright=1, yet keeps the",
                "45° ones split, and splits 'forward is forbidden' over three rules that one empty",
                "condition states.",
            ):
                echo("  " + line)
    if out is not None:
        echo(f"\nrules written to {out}")

"""``roughnav reduce``: consistency, core, reducts, reduced table and minimal rules of a table."""

from __future__ import annotations

import dataclasses
import json
import sys
import time
from collections.abc import Iterable, Iterator
from pathlib import Path
from typing import IO, Any

import click
import numpy as np

from roughnav.cli import OutPath, report_beside_stdout, start_up
from roughnav.cli._cells import read_training
from roughnav.cli.common import (
    DISCRETIZE_METHODS,
    Progress,
    ctx_source_is_commandline,
    discretize_options,
    fmt_table,
    names_list,
    table_options,
)
from roughnav.cli.paper import (
    PaperTable3,
    paper_table3_beside,
    paper_table3_json,
    paper_table3_lines,
)
from roughnav.errors import ConfigError, InputError
from roughnav.fileio import is_stdout
from roughnav.roughsets import (
    QUALITIES,
    DecisionTable,
    ReductSearch,
    RuleCheck,
    RuleSet,
    check_rules,
    core,
    discernibility_function,
    greedy_reduct,
    induce_rules,
    positive_region,
    search_reducts,
)
from roughnav.roughsets.basic.table import Loaded, load_table
from roughnav.roughsets.fuzzy.select import MEASURES as FUZZY_MEASURES
from roughnav.roughsets.fuzzy.select import quickreduct as fuzzy_quickreduct
from roughnav.roughsets.io.load import ReadReport
from roughnav.roughsets.labels import label_key
from roughnav.roughsets.paper import DECISION, paper_table
from roughnav.roughsets.preprocess.discretize import Discretizer
from roughnav.roughsets.preprocess.missing import MISSING_LABEL, R_NAMES, STRATEGIES, check_strategy
from roughnav.roughsets.reducts.discernibility import METHODS, entries_kept
from roughnav.roughsets.rules.rule import KINDS
from roughnav.roughsets.rules.rulefile import write_json_list

#: Above this many objects rules are induced only when --rules names a kind.
RULES_MAX_OBJECTS = 100_000
#: Rows of the reduced table listed in --json (its size is always given) and in the text.
JSON_TABLE_ROWS = 10_000
TEXT_TABLE_ROWS = 50
TEXT_RULES = 100
TEXT_DOMAIN = 20
#: From this many objects the core is found by hashing (see _core); below, by the library.
CORE_FAST_MIN_OBJECTS = 50_000


def _names(xs: list[str]) -> str:
    return "{" + ", ".join(xs) + "}" if xs else "∅"


def _rule_rows(rules: RuleSet, limit: int) -> tuple[list[str], list[list[Any]]]:
    header = ["#", *rules.attributes, f"⇒ {rules.decision}", "support"]
    rows = []
    for k, r in enumerate(rules.rules[:limit], start=1):
        cond = r.condition_dict
        ds = sorted(r.decisions, key=label_key)
        rows.append(
            [k, *(cond.get(a, "_") for a in rules.attributes), ", ".join(map(str, ds)), r.support]
        )
    return header, rows


def _reduced_table(
    dt: DecisionTable, chosen: list[str], limit: int, weights: np.ndarray | None = None
) -> tuple[list[tuple[dict[str, Any], int]], int]:
    """The table on ``chosen`` with duplicates merged: (the first ``limit`` rows with their
    counts — each object counted ``weights[i]`` times when given — ordered by decision then the
    chosen attributes' labels; the number of rows)."""
    cols = dt.index_of(chosen)
    # codes follow each column's label order, so sorting codes sorts labels
    radix = np.asarray([len(dt.dlabels), *(int(dt.cards[c]) for c in cols)], dtype=np.int64)
    if np.sum(np.log2(np.maximum(radix, 1))) < 62:  # one int64 per row: a 1-D sort
        packed = np.asarray(dt.dcodes, dtype=np.int64).copy()
        for c in cols:
            packed *= int(dt.cards[c])
            packed += dt.columns_t[c]
        _, first, inv, counts = np.unique(
            packed, return_index=True, return_inverse=True, return_counts=True)
        first = first[:limit]  # only the rows that are listed
        rows = np.column_stack([np.asarray(dt.dcodes)[first], np.asarray(dt.codes)[first][:, cols]])
    else:
        keys = np.column_stack([np.asarray(dt.dcodes)[:, None], np.asarray(dt.codes)[:, cols]])
        rows, inv, counts = np.unique(keys, axis=0, return_inverse=True, return_counts=True)
    if weights is not None:
        counts = np.bincount(inv.reshape(-1), weights=weights, minlength=counts.shape[0])
        counts = counts.astype(np.int64)
    out = []
    for row, count in zip(rows[:limit].tolist(), counts[:limit].tolist(), strict=False):
        rec = {a: dt.labels[c][v] for a, c, v in zip(chosen, cols, row[1:], strict=True)}
        rec[dt.decision] = dt.dlabels[row[0]]
        out.append((rec, int(count)))
    return out, int(counts.shape[0])


def _core(dt: DecisionTable, method: str, reduct: list[str]) -> list[str]:
    """The core, as :func:`roughnav.roughsets.core` gives it, fast on large tables.

    The core lies in every reduct, so only the reduct's attributes are tested. a is in the core
    iff two objects that agree on C − {a} carry different method labels (pos and gd labels are
    constant on C-classes, so such objects differ on a): rows are hashed without a, sorted, and
    a conflicting neighbour pair is checked exactly; should the check fail (a hash collision) the
    library decides. Small tables and skowron go straight to the library.
    """
    if dt.n_objects < CORE_FAST_MIN_OBJECTS or method == "skowron":
        return core(dt, method)
    from roughnav.roughsets.reducts.discernibility import method_labels
    from roughnav.roughsets.reducts.search import preserves

    codes = np.asarray(dt.codes)
    lab = np.asarray(method_labels(dt, method))
    rng = np.random.default_rng(0x5EED)  # fixed: the result never depends on it, only speed
    tables = [rng.integers(0, 2**63, size=int(k), dtype=np.uint64) for k in dt.cards]
    h = np.zeros(dt.n_objects, dtype=np.uint64)
    for j, t in enumerate(tables):
        h += t[codes[:, j]]
    out = []
    small = int(lab.max(initial=0)) < 1 << 16
    for a in dt.index_of(reduct):
        k = h - tables[a][codes[:, a]]
        pair = None
        if small:  # the hash's top 48 bits and the label in one key: one plain sort
            ks = np.sort((k & ~np.uint64(0xFFFF)) | lab.astype(np.uint64))
            top = ks >> np.uint64(16)
            at = np.flatnonzero((top[1:] == top[:-1]) & (ks[1:] != ks[:-1]))
            if at.size:
                same = np.flatnonzero((k >> np.uint64(16)) == top[at[0]])
                lb = lab[same]
                pair = (same[0], same[np.argmax(lb != lb[0])])
        else:
            order = np.argsort(k)
            kk, ls = k[order], lab[order]
            at = np.flatnonzero((kk[1:] == kk[:-1]) & (ls[1:] != ls[:-1]))
            if at.size:
                pair = (order[at[0]], order[at[0] + 1])
        if pair is None:  # no two objects agree off a with different labels
            continue
        i, j = pair
        rest = np.arange(codes.shape[1]) != a
        if lab[i] != lab[j] and np.array_equal(codes[i, rest], codes[j, rest]):
            out.append(dt.conditions[a])
        elif not preserves(dt, [c for c in dt.conditions if c != dt.conditions[a]], method):
            out.append(dt.conditions[a])  # an unverified pair (a hash collision): decide exactly
    return sorted(out)


def _weighted_supports(dt: DecisionTable, rules: RuleSet, weights: np.ndarray) -> RuleSet:
    """The rules with each support counted in objects: the sum of the counts of the rows that
    match its conditions (a rule's support is the number of objects matching its conditions).
    Rules on the same attributes are looked up together."""
    by_attrs: dict[tuple[str, ...], list[int]] = {}
    for k, r in enumerate(rules.rules):
        by_attrs.setdefault(tuple(a for a, _ in r.conditions), []).append(k)
    support = [0] * len(rules.rules)
    w = np.asarray(weights, dtype=np.int64)
    for attrs, ks in by_attrs.items():
        cols = dt.index_of(attrs)
        keys = np.column_stack([np.asarray(dt.codes)[:, cols], np.zeros(dt.n_objects, np.int64)])
        uniq, inv = np.unique(keys, axis=0, return_inverse=True)
        total = np.bincount(inv.reshape(-1), weights=w, minlength=uniq.shape[0]).astype(np.int64)
        where = {tuple(row[:-1]): int(t) for row, t in zip(uniq.tolist(), total.tolist(), strict=True)}
        for k in ks:
            key = tuple(dt.code_of(c, v) for c, (_, v) in zip(cols, rules.rules[k].conditions,
                                                              strict=True))
            support[k] = where.get(key, 0)
    new = [dataclasses.replace(r, support=s) for r, s in zip(rules.rules, support, strict=True)]
    return dataclasses.replace(rules, rules=new)


def _json_out(out: IO[str], items: Iterable[tuple[str, Any]]) -> None:
    """One JSON object, key by key; a value that is an iterator is streamed as a list."""
    out.write("{")
    first = True
    for key, value in items:
        out.write(("\n" if first else ",\n") + f"  {json.dumps(key)}: ")
        first = False
        if isinstance(value, Iterator):
            write_json_list(out, value, indent=2)
        else:
            text = json.dumps(value, indent=2)
            out.write(text.replace("\n", "\n  "))
    out.write("\n}\n")


def _discretizer(
    method: str | None, cuts: Path | None, bins: int, max_cuts: int | None, nominal: str | None
) -> Discretizer | None:
    """The discretiser --discretize or --cuts asks for (None for neither)."""
    if method is not None and cuts is not None:
        raise ConfigError("--discretize fits new cuts and --cuts reapplies saved ones: give one")
    if method is None and (bins != 4 or max_cuts is not None or nominal is not None):
        raise ConfigError("--bins, --max-cuts and --nominal go with --discretize METHOD")
    if cuts is not None:
        return Discretizer.from_json(cuts)
    if method is None:
        return None
    return Discretizer(DISCRETIZE_METHODS[method], bins=bins, max_cuts=max_cuts)


def _reading_summary(loaded: Loaded, count: str | None) -> dict[str, Any]:
    """The --json keys that say what was done to the table while reading it."""
    out: dict[str, Any] = {}
    if count is not None:
        out.update(count_column=count, rows=loaded.table.n_objects,
                   rows_with_count_0=loaded.report.zero_counts)
    d = loaded.report.discretizer
    out["discretized"] = None if d is None else {
        "method": d.method,
        "attributes": [{"name": a, "cuts": c.tolist()} for a, c in zip(d.attributes_, d.cuts_,
                                                                        strict=True)],
    }
    m = loaded.report.missing
    out["missing"] = None if m is None else {
        "strategy": m.strategy, "cells": m.cells, "columns": m.per_column,
        "objects_dropped": m.dropped, "cells_filled": m.filled,
    }
    return out


def _reading_lines(loaded: Loaded) -> list[str]:
    lines = []
    d = loaded.report.discretizer
    if d is not None:
        parts = [f"{a} {c.size} cut{'' if c.size == 1 else 's'}"
                 for a, c in zip(d.attributes_, d.cuts_, strict=True)]
        lines.append(f"discretised ({d.method}): " + ", ".join(parts))
    if loaded.report.zero_counts:
        lines.append(f"{loaded.report.zero_counts:,} rows with count 0 left out")
    m = loaded.report.missing
    if m is not None:
        cols = ", ".join(f"{a}: {k:,}" for a, k in m.per_column.items())
        did = {"keep": f"kept as the value '{MISSING_LABEL}'",
               "delete": f"{m.dropped:,} objects dropped"}.get(
                   m.strategy, f"{m.filled:,} cells filled by {m.strategy}")
        lines.append(f"missing values: {m.cells:,} cells ({cols}); {did}")
    return lines


def _search_summary(
    outcome: Any, greedy: list[str] | None, quality: str, epsilon: float, search: str
) -> dict[str, Any]:
    """The --json keys of the reduct search: whether it finished, what was cut, the greedy
    reduct given when it stopped early; the greedy measure."""
    if search == "greedy":
        return {"quality": quality, "epsilon": epsilon}
    return {
        "search_complete": outcome.complete,
        "search_cut": outcome.cut,
        "search_message": outcome.message,
        "greedy_reduct": greedy,
        "reducts_found": outcome.n_found,
    }


#: What --discretize accepts: the Discretizer's methods, and "md" for md_global.
# the library's own defaults, shown in --help and used when an option is not given
_SEARCH_DEFAULTS: dict[str, Any] = search_reducts.__kwdefaults__ or {}


class _MissingChoice(click.ParamType):
    """A missing-value strategy: ours or R's name (see roughnav.roughsets.missing)."""

    name = "strategy"

    def convert(self, value: Any, param: Any, ctx: Any) -> str:
        try:
            return check_strategy(str(value))
        except ConfigError as err:
            self.fail(str(err), param, ctx)


def _fuzzy_reduce(table: Path, decision: str | None, conditions: str | None, na: set[str],
                  comment: str | None, measure: str, epsilon: float, as_json: bool,
                  quiet: bool) -> None:
    """``--fuzzy quickreduct``: :func:`roughnav.roughsets.fuzzy.quickreduct` on the cells."""
    with Progress(3, enabled=not quiet) as bar:
        bar.next("reading")
        conds, dname, data, dcol, known = read_training(
            table, decision, names_list(conditions, "--conditions"), na, comment, "reduce")
        nominal = np.asarray([c not in data.numeric for c in conds])
        bar.next("QuickReduct")
        t0 = time.perf_counter()
        try:
            res = fuzzy_quickreduct(data.x[known], np.asarray(dcol.codes)[known], measure,
                                    epsilon=epsilon, nominal=nominal, names=conds,
                                    progress=lambda d, t, w: bar.sub(d, t, w))
        except InputError as err:
            raise InputError(f"{data.where}{err}") from None
        seconds = time.perf_counter() - t0
        bar.next("writing")
    n = int(known.sum())
    if as_json:
        click.echo(json.dumps({
            "table": str(table), "objects": n, "conditions": conds, "decision": dname,
            "nominal": [c for c, f in zip(conds, nominal, strict=True) if f],
            "fuzzy": "quickreduct", "measure": measure, "epsilon": epsilon,
            "reduct": res.names, "measures": res.measures, "measure_all": res.full,
            "reached": res.reached, "seconds": round(seconds, 3),
        }, indent=2))
        return
    echo = click.echo
    echo(click.style(f"Decision table: {table}", bold=True))
    echo(f"  {n:,} objects; conditions {', '.join(conds)} ({int(nominal.sum())} label, "
         f"{len(conds) - int(nominal.sum())} numeric); decision {dname}")
    echo("")
    echo(click.style(f"Fuzzy-rough QuickReduct — measure {measure}: {FUZZY_MEASURES[measure]}",
                     bold=True))
    echo("  relation: tolerance eq.1 per numeric attribute (1 − |x − y| / range), equality per "
         "label, Łukasiewicz t-norm; implicator Łukasiewicz")
    echo(f"  measure of all {len(conds)} attributes: {res.full:.6g}")
    rows = [[k, a, f"{v:.6g}"] for k, (a, v) in enumerate(zip(res.names, res.measures,
                                                              strict=True), start=1)]
    echo(fmt_table(["step", "attribute added", measure], rows))
    state = "reached" if res.reached else "not reached"
    echo(f"  fuzzy reduct ({len(res.names)} of {len(conds)}): {_names(res.names)}; the measure of "
         f"all attributes {state}" + (f" (within ε = {epsilon:g})" if epsilon else "")
         + f"; {seconds:.2f} s")


@click.command("reduce")
@click.argument("table", required=False, type=click.Path(dir_okay=False, path_type=Path))
@click.option(
    "--paper", is_flag=True, help="Run the paper's Table 1 → 2 → 3 pipeline on the packaged table."
)
@table_options()
@click.option(
    "--count", "count", metavar="COL",
    help="A column holding how many objects each row stands for (not a condition): the "
    "object counts, positive region, reduced table and rule supports are weighted by it; "
    "reducts and core do not depend on it. Rows with count 0 are left out.",
)
@click.option(
    "--missing", type=_MissingChoice(), default="raise", show_default=True,
    help="What to do with missing values: " + ", ".join(STRATEGIES)
    + f" (R's names work too: {', '.join(R_NAMES)}). raise refuses them in one line counting "
    f"them all; keep makes '{MISSING_LABEL}' a value; delete drops the objects; the others fill "
    "a cell from the attribute's most common value or the closest object, concept_*: among "
    "the objects of the same decision.",
)
@click.option(
    "--discretize", "discretize", type=click.Choice(list(DISCRETIZE_METHODS)),
    help="Discretise the numeric condition columns first (md = md_global, maximal "
    "discernibility; equal_width; quantiles; md_local). See `roughnav discretize`.",
)
@discretize_options
@click.option(
    "--cuts", type=click.Path(dir_okay=False, path_type=Path),
    help="Reapply cuts saved by `roughnav discretize --out` to the columns they name.",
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
    "--time-limit", type=click.FloatRange(min=0, min_open=True), default=None,
    help=f"Exact search: stop after this many seconds [default: {_SEARCH_DEFAULTS['time_limit']:g}]; "
    "the core, the reducts found and a greedy reduct are still given.",
)
@click.option(
    "--max-reducts", type=click.IntRange(min=1), default=None,
    help=f"Exact search: list at most this many reducts [default: {_SEARCH_DEFAULTS['max_reducts']:,}].",
)
@click.option(
    "--quality", type=click.Choice(list(QUALITIES)), default="dependency", show_default=True,
    help="Greedy search: the measure that picks the next attribute ("
    + "; ".join(f"{k}: {v}" for k, v in QUALITIES.items())
    + "). With --search exact it steers the greedy reduct given when the search stops early.",
)
@click.option(
    "--epsilon", type=click.FloatRange(min=0, max=1, max_open=True), default=0.0,
    show_default=True,
    help="Greedy search: an ε-approximate reduct, keeping (1 − ε) of the full quality "
    "(0: an exact reduct).",
)
@click.option(
    "--rules",
    "kind",
    type=click.Choice([*KINDS, "none"]),
    default=None,
    help="possible: set-valued 'in every matching state, D=a occurs' (the forbidden-action "
    "reading); certain: Pawlak's rules for the positive region; generalized: 'D ∈ ∂'; none: "
    f"skip rule induction.  [default: possible; none above {RULES_MAX_OBJECTS:,} objects]",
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
    type=OutPath(),
    help="Also save the rules as a JSON rule file (usable by `roughnav train --rules FILE`; -: "
    "to standard output, the report then to standard error).",
)
@click.option(
    "--fuzzy", type=click.Choice(["quickreduct"]), default=None,
    help="Fuzzy-rough attribute reduction on the raw values, no cuts (R's FS.quickreduct.FRST): "
    "numeric columns compared by 1 − |x − y| / range, label columns by equality, combined by "
    "the Łukasiewicz t-norm; prints the attributes chosen and the measure after each. With "
    "--epsilon: stop within that of the measure of all attributes.",
)
@click.option(
    "--measure", type=click.Choice(list(FUZZY_MEASURES)), default="fuzzy.dependency",
    show_default=True,
    help="--fuzzy: the measure QuickReduct maximises (R's type.method): "
    + "; ".join(f"{k}: {v}" for k, v in FUZZY_MEASURES.items()) + ".",
)
@click.option("--quiet", is_flag=True, help="No progress bar.")
@report_beside_stdout
def reduce_cmd(
    table: Path | None,
    paper: bool,
    decision: str | None,
    conditions: str | None,
    na: tuple[str, ...],
    labels: str,
    comment: str | None,
    count: str | None,
    missing: str,
    discretize: str | None,
    bins: int,
    max_cuts: int | None,
    nominal: str | None,
    cuts: Path | None,
    method: str,
    search: str,
    time_limit: float | None,
    max_reducts: int | None,
    quality: str,
    epsilon: float,
    kind: str | None,
    cover: str,
    as_json: bool,
    out: Path | None,
    fuzzy: str | None,
    measure: str,
    quiet: bool,
) -> None:
    """Reduce a decision table: consistency, core, reducts, reduced table and minimal rules.

    \b
    TABLE is a CSV file with a header row, a Parquet file or a Feather/Arrow file; values are
    discrete labels (the file's text, or integers), or numbers to discretise (--discretize,
    --cuts). Rules are induced on the first reduct (shortest, then alphabetical;
    `rules_reduct` in --json) and apply only to the value combinations the table shows on
    their attributes (the paper consults its table only "if the current state belongs to the
    condition attributes of the decision table").
    \b
    Examples:
      roughnav reduce --paper
      roughnav reduce data.csv --decision D --method gd --json
      roughnav reduce big.parquet -d class --search greedy --rules none
      roughnav reduce lenses.csv -d class --na '?' --rules certain --out rules.json
      roughnav reduce iris.csv -d species --discretize md
      roughnav reduce votes.csv -d party --na '?' --missing concept_most_common
      roughnav reduce wide.csv -d class --time-limit 10
      roughnav reduce table.csv -d D --count support
      roughnav reduce wine.csv -d class --fuzzy quickreduct
    """
    if fuzzy is not None:
        ctx = click.get_current_context()
        for name in ("paper", "labels", "count", "missing", "discretize", "bins", "max_cuts",
                     "nominal", "cuts", "method", "search", "time_limit", "max_reducts",
                     "quality", "kind", "cover", "out"):
            if ctx.get_parameter_source(name) == click.core.ParameterSource.COMMANDLINE:
                opt = {"kind": "rules"}.get(name, name).replace("_", "-")
                raise ConfigError(f"--{opt} does not go with --fuzzy (the fuzzy-rough reduction "
                                  "reads numbers and labels as they are)")
        if table is None:
            raise ConfigError("--fuzzy needs a TABLE file")
        _fuzzy_reduce(table, decision, conditions, {"", *na}, comment, measure, epsilon,
                      as_json, quiet)
        return
    if ctx_source_is_commandline("measure"):
        raise ConfigError("--measure is the measure of --fuzzy quickreduct: add --fuzzy")
    _check_options(table, paper, kind, out, as_json, search, time_limit, max_reducts, epsilon)
    discretizer = _discretizer(discretize, cuts, bins, max_cuts, nominal)
    with Progress(6, enabled=not quiet) as bar:
        bar.next("reading")
        if paper:
            loaded, name = _paper_loaded(decision, conditions, count, discretizer, missing, na,
                                         comment, labels), "paper Table 1"
        else:
            assert table is not None
            loaded = load_table(
                table,
                decision=decision,
                conditions=names_list(conditions, "--conditions"),
                na={"", *na},
                labels=labels,
                comment=comment,
                missing=missing,
                discretizer=discretizer,
                nominal=names_list(nominal, "--nominal") or (),
                count=count,
                progress=lambda d, t: bar.sub(d, t, "columns"),
            )
            name = str(table)
        res = _reduce(loaded, bar, method=method, search=search, time_limit=time_limit,
                      max_reducts=max_reducts, quality=quality, epsilon=epsilon, kind=kind,
                      cover=cover, out=out, limit=JSON_TABLE_ROWS if as_json else TEXT_TABLE_ROWS)
    t3 = paper_table3_beside(res.dt, res.rules, res.kind) if paper else None
    if as_json:
        _json_report(name, loaded, count, res, method, search, quality, epsilon, t3)
    else:
        _text_report(name, loaded, count, res, method, search, quality, epsilon, t3)
        if out is not None and res.rules is not None:
            click.echo(f"\nrules written to {'standard output' if is_stdout(out) else out}")


def _check_options(table: Path | None, paper: bool, kind: str | None, out: Path | None,
                   as_json: bool, search: str, time_limit: float | None,
                   max_reducts: int | None, epsilon: float) -> None:
    """Refuse the combinations of options that do not go together."""
    if paper == (table is not None):
        raise ConfigError("give either a TABLE file or --paper")
    if out is not None and kind == "none":
        raise ConfigError("--out saves the rules: drop --rules none")
    if is_stdout(out) and as_json:
        raise ConfigError("--out - and --json would both print to standard output: give --out "
                          "a file name")
    if search == "greedy" and (time_limit is not None or max_reducts is not None):
        raise ConfigError("--time-limit and --max-reducts bound the exact search: drop them with "
                          "--search greedy")
    if search == "exact" and epsilon > 0:
        raise ConfigError("--epsilon gives an approximate reduct of the greedy search: add "
                          "--search greedy")


def _paper_loaded(decision: str | None, conditions: str | None, count: str | None,
                  discretizer: Discretizer | None, missing: str, na: tuple[str, ...],
                  comment: str | None, labels: str) -> Loaded:
    """--paper: the packaged Table 1, refusing the options that say how to read a file."""
    if decision not in (None, DECISION) or conditions is not None:
        raise ConfigError("--paper uses the packaged table; drop --decision/--conditions")
    if (count or discretizer is not None or missing != "raise" or na or comment
            or labels != "strings"):
        raise ConfigError("--paper uses the packaged table; drop the options that say "
                          "how to read a table")
    return Loaded(paper_table(), ReadReport(None, None, (), None))


@dataclasses.dataclass
class Reduced:
    """What ``reduce`` finds on a table, in the order it finds it."""

    dt: DecisionTable
    weights: np.ndarray | None
    n_objects: int
    consistent: bool
    pos_size: int
    gamma: float
    outcome: ReductSearch | None
    reds: list[list[str]]
    greedy: list[str] | None
    chosen: list[str]
    dfun: str | None
    core: list[str]
    kind: str
    skipped: str | None
    rules: RuleSet | None
    check: RuleCheck | None
    merged: list[tuple[dict[str, Any], int]]
    n_merged: int


def _reduce(loaded: Loaded, bar: Progress, *, method: str, search: str, time_limit: float | None,
            max_reducts: int | None, quality: str, epsilon: float, kind: str | None, cover: str,
            out: Path | None, limit: int) -> Reduced:
    """Positive region, reducts, core, rules and the reduced table, a stage of the bar each."""
    dt, weights = loaded.table, loaded.report.counts
    n_objects = dt.n_objects if weights is None else int(weights.sum())
    skipped = None
    if kind is None:
        if dt.n_objects > RULES_MAX_OBJECTS:
            skipped = (
                f"the table has {dt.n_objects:,} objects, over {RULES_MAX_OBJECTS:,}: rules "
                "were skipped (ask for them with --rules possible, certain or generalized)"
            )
            kind = "none"
        else:
            kind = "possible"
    bar.next("positive region")
    with start_up("compiled kernels"):  # the first compiled call: numba loads
        pos = positive_region(dt)  # consistency and γ follow from it (one pass, not three)
    cons = bool(pos.size == dt.n_objects)
    pos_size = int(pos.size) if weights is None else int(weights[pos].sum())
    gamma = pos_size / n_objects
    bar.next("reducts")
    outcome = None
    chosen: list[str]
    if search == "exact":
        with entries_kept():  # the search and the discernibility function read them once
            outcome = search_reducts(
                dt, method,
                max_reducts=_SEARCH_DEFAULTS["max_reducts"] if max_reducts is None else max_reducts,
                time_limit=_SEARCH_DEFAULTS["time_limit"] if time_limit is None else time_limit,
            )
            dfun = str(discernibility_function(dt, method)) if outcome.complete else None
        reds = outcome.reducts
        greedy = outcome.greedy
        if not outcome.complete and quality != "dependency":
            greedy = greedy_reduct(dt, method, quality=quality)
        # rules on the shortest reduct known (the first listed, else the greedy one)
        if reds and (greedy is None or len(reds[0]) <= len(greedy)):
            chosen = reds[0]
        else:
            assert greedy is not None  # a stopped search always gives its greedy reduct
            chosen = greedy
    else:
        reds = [greedy_reduct(dt, method, quality=quality, epsilon=epsilon)]
        chosen, greedy, dfun = reds[0], None, None
    bar.next("core")
    if outcome is not None:
        the_core = outcome.core
    else:  # an ε-approximate reduct need not hold the core: then test every attribute
        the_core = _core(dt, method, chosen if epsilon == 0 else list(dt.conditions))
    rules = check = None
    bar.next("rules")
    if kind != "none":
        rules = induce_rules(
            dt, kind, chosen, cover=cover, progress=lambda d, t: bar.sub(d, t, "facts")
        )
        check = check_rules(rules, dt)
        if weights is not None:
            rules = _weighted_supports(dt, rules, weights)
    bar.next("writing")
    if out is not None and rules is not None:
        rules.to_json(out)
    merged, n_merged = _reduced_table(dt, chosen, limit, weights)
    return Reduced(dt, weights, n_objects, cons, pos_size, gamma, outcome, reds, greedy, chosen,
                   dfun, the_core, kind, skipped, rules, check, merged, n_merged)


def _json_report(name: str, loaded: Loaded, count: str | None, res: Reduced, method: str,
                 search: str, quality: str, epsilon: float, t3: PaperTable3 | None) -> None:
    """The one JSON object of --json, written as it is produced."""
    dt, rules, check, chosen = res.dt, res.rules, res.check, res.chosen
    items: list[tuple[str, Any]] = [
        ("table", name),
        ("objects", res.n_objects),
        ("conditions", list(dt.conditions)),
        ("decision", dt.decision),
        *_reading_summary(loaded, count).items(),
        ("consistent", res.consistent),
        ("positive_region_size", res.pos_size),
        ("dependency", res.gamma),
        ("method", method),
        ("search", search),
        *_search_summary(res.outcome, res.greedy, quality, epsilon, search).items(),
        ("core", sorted(res.core)),
        ("reducts", sorted(sorted(r) for r in res.reds)),
        ("discernibility_function", res.dfun),
        ("reduced_table_size", res.n_merged),
        ("reduced_table", iter(dict(r, count=c) for r, c in res.merged)),
        ("reduced_table_truncated", res.n_merged > len(res.merged)),
        ("rule_kind", None if rules is None else res.kind),
        ("rules_reduct", None if rules is None else list(chosen)),
        ("rule_attributes", None if rules is None else list(rules.attributes)),
        ("rules", None if rules is None else rules.rule_dicts()),
        ("rules_sound", None if check is None else check.sound),
        ("rules_complete", None if check is None else check.complete),
    ]
    if res.skipped is not None:
        items.append(("rules_skipped", res.skipped))
    if t3 is not None:
        items.append(("paper_table3", paper_table3_json(t3)))
    _json_out(sys.stdout, items)


def _text_report(name: str, loaded: Loaded, count: str | None, res: Reduced, method: str,
                 search: str, quality: str, epsilon: float, t3: PaperTable3 | None) -> None:
    """The text report: the table, the reduction, the reduced table, the rules."""
    dt, rules, check, chosen, outcome = res.dt, res.rules, res.check, res.chosen, res.outcome
    echo = click.echo
    echo(click.style(f"Decision table: {name}", bold=True))
    rows_note = "" if res.weights is None else (
        f" in {dt.n_objects:,} rows (column {count!r} counts them)")
    echo(f"  {res.n_objects} objects{rows_note}; conditions {', '.join(dt.conditions)}; "
         f"decision {dt.decision}")
    for line in _reading_lines(loaded):
        echo(f"  {line}")
    echo(f"  consistent (Definition 2): {'yes' if res.consistent else 'no'}")
    echo(f"  positive region POS_C(D): {res.pos_size} objects; dependency γ_C(D) = {res.gamma:.3f}")
    echo("")
    echo(click.style(f"Attribute reduction — method {method}: {METHODS[method]}", bold=True))
    if outcome is not None and not outcome.complete:
        echo(click.style(f"  stopped early: {outcome.message}", bold=True))
    if res.dfun is not None:
        echo(f"  discernibility function: {res.dfun}")
    echo(f"  core: {_names(res.core)}")
    if search == "exact":
        label = "reducts" if outcome is not None and outcome.complete else "reducts found"
    else:
        label = "greedy reduct" if epsilon == 0 else f"greedy ε-approximate reduct (ε = {epsilon:g})"
        label += "" if quality == "dependency" else f", quality {quality}"
    reds = res.reds
    echo(
        f"  {label} ({len(reds)}): "
        + "; ".join(_names(r) for r in reds[:20])
        + (" …" if len(reds) > 20 else "")
    )
    if res.greedy is not None:
        q = "" if quality == "dependency" else f", quality {quality}"
        echo(f"  greedy reduct{q}: {_names(res.greedy)}"
             + (" (the rules use it)" if chosen is res.greedy else ""))
    removed = [a for a in dt.conditions if a not in chosen]
    echo(f"  removed attributes: {_names(removed)}")
    echo("")
    echo(
        click.style(
            f"Reduced table on {_names(chosen)}: {res.n_merged} objects after merging duplicates",
            bold=True,
        )
    )
    echo(
        fmt_table(
            ["U", *chosen, dt.decision, "count"],
            [
                [k, *(r[a] for a in chosen), r[dt.decision], c]
                for k, (r, c) in enumerate(res.merged, start=1)
            ],
        )
    )
    if res.n_merged > len(res.merged):
        echo(f"  … {res.n_merged - len(res.merged):,} more rows (--json lists {JSON_TABLE_ROWS:,})")
    echo("")
    if rules is None or check is None:
        echo(click.style("Minimal rules: " + (res.skipped or "not asked for (--rules none)"),
                         bold=True))
        return
    _text_rules(rules, check, chosen, res.kind)
    if t3 is not None:
        for line in paper_table3_lines(t3, rules):
            echo(line)


def _text_rules(rules: RuleSet, check: RuleCheck, chosen: list[str], kind: str) -> None:
    echo = click.echo
    meaning = {
        "possible": "each listed decision occurs in every matching state (for the paper: is forbidden)",
        "certain": "every matching object has this decision",
        "generalized": "the decision of a matching object lies in the set",
    }[kind]
    echo(
        click.style(
            f"Minimal rules on reduct {_names(chosen)} ({kind}: {meaning}); '_' = omitted",
            bold=True,
        )
    )
    header, rows = _rule_rows(rules, TEXT_RULES)
    echo(fmt_table(header, rows))
    if len(rules) > TEXT_RULES:
        echo(f"  … {len(rules) - TEXT_RULES:,} more rules ({len(rules):,} in all; --out FILE saves them)")
    echo(
        f"  sound: {'yes' if check.sound else 'NO'}; covers every fact of the table: "
        f"{'yes' if check.complete else 'NO'}"
    )
    if rules.domain is not None:
        dom = sorted(rules.domain, key=lambda t: [label_key(v) for v in t])
        more = f", … {len(dom) - TEXT_DOMAIN:,} more" if len(dom) > TEXT_DOMAIN else ""
        echo(
            f"  applies only where ({', '.join(rules.domain_attributes)}) ∈ {{"
            + ", ".join("(" + ", ".join(map(str, t)) + ")" for t in dom[:TEXT_DOMAIN])
            + more
            + "}"
        )

"""``roughnav predict``: classify the rows of a table file with a rule file."""

from __future__ import annotations

import csv
from collections.abc import Sequence
from pathlib import Path
from typing import IO, Any

import click
import numpy as np

from roughnav.cli import OutPath
from roughnav.cli.common import Progress
from roughnav.errors import InputError
from roughnav.fileio import atomic_open, is_stdout
from roughnav.roughsets.io import read as tio
from roughnav.roughsets.rules.model import RuleSet
from roughnav.roughsets.rules.voting import DEFAULT_VOTING, VOTING, decide, normalize_label, votes


def truth_labels(src: tio.Source, decision: str, na: set[str]) -> list[Any] | None:
    """The data's own decision column (normalised labels; None for a missing cell), if any."""
    if decision not in src.columns:
        return None
    col = tio.encode(src.arrays[src.columns.index(decision)], decision, na=na,
                     where=f"{src.name}: ", place=src.place)
    labels = [normalize_label(v) for v in col.labels]
    return [None if c < 0 else labels[c] for c in np.asarray(col.codes).tolist()]


def write_predictions(out: IO[str], decision: str, classes: Sequence[Any], pred: np.ndarray,
                      proba: np.ndarray | None, how: list[str] | None = None) -> None:
    """The predictions CSV: row number, predicted class, [how it was decided], [p(class)...]."""
    w = csv.writer(out, lineterminator="\n")
    w.writerow(["row", decision, *(["by"] if how is not None else []),
                *([f"p({c})" for c in classes] if proba is not None else [])])
    names = [str(c) for c in classes]
    for i, k in enumerate(pred.tolist()):
        rec: list[Any] = [i + 1, names[k], *([how[i]] if how is not None else [])]
        if proba is not None:
            rec += [f"{p:.6g}" for p in proba[i]]
        w.writerow(rec)


def accuracy_text(classes: Sequence[Any], pred: np.ndarray, truth: list[Any],
                  decision: str) -> str:
    """"; accuracy 98.62% (429/435) against column 'class'" over the rows whose truth is known
    (labels compared normalised), or "" if none is."""
    names = [normalize_label(c) for c in classes]
    known = [i for i, t in enumerate(truth) if t is not None]
    if not known:
        return ""
    right = sum(names[pred[i]] == truth[i] for i in known)
    return (f"; accuracy {100 * right / len(known):.2f}% ({right:,}/{len(known):,}) against "
            f"column {decision!r}")


@click.command("predict")
@click.argument("rules_file", metavar="RULES.json", type=click.Path(dir_okay=False, path_type=Path))
@click.argument("data", metavar="DATA", type=click.Path(dir_okay=False, path_type=Path))
@click.option("--out", type=OutPath(),
              help="Write the predictions here (CSV; written to a temporary name, then renamed). "
              "Default, and -: standard output.")
@click.option("--voting", type=click.Choice(list(VOTING)), default=DEFAULT_VOTING, show_default=True,
              help="How a matching rule votes: " + "; ".join(f"{k}: {v}" for k, v in VOTING.items()))
@click.option("--default", "default", metavar="LABEL",
              help="The class where no rule matches (default: the rule file's, the majority class "
              "of its training table).")
@click.option("--no-partial", is_flag=True,
              help="Where no rule matches completely, give the default class instead of letting "
              "partly matching rules vote (LERS' partial matching).")
@click.option("--within-domain", is_flag=True,
              help="Give the default class outside the value combinations the rules were induced "
              "on (the shield's reading; by default rules fire wherever their conditions match).")
@click.option("--proba", is_flag=True, help="Add one probability column per class.")
@click.option("--na", "na", multiple=True, metavar="TOKEN",
              help="A cell text that means 'missing' (repeatable; the empty cell always does). A "
              "missing value satisfies no condition.")
@click.option("--comment", metavar="PREFIX", help="Lines starting with PREFIX are comments.")
@click.option("--quiet", is_flag=True, help="No progress bar.")
def predict_cmd(rules_file: Path, data: Path, out: Path | None, voting: str, default: str | None,
                no_partial: bool, within_domain: bool, proba: bool, na: tuple[str, ...],
                comment: str | None, quiet: bool) -> None:
    """Classify every row of DATA with the rules of RULES.json.

    \b
    DATA is a CSV file with a header row, a Parquet or a Feather/Arrow file holding (at least)
    the columns the rules use. Each matching rule votes for its decision (--voting); the row gets
    the class with the most votes, ties to the first in label order. Labels are compared after
    one normalisation: a canonical integer text ("7", not "07") equals the integer.
    \b
    Output: one CSV row per data row: its number, the predicted class, and how it was decided
    ("rules": some rule matched completely; "partial": rules matched in part; "default": none).
    If DATA has the decision column, the summary gives the accuracy against it.
    \b
    Examples:
      roughnav predict rules.json test.csv --out predictions.csv
      roughnav predict rules.json test.parquet --voting support --proba
    """
    if is_stdout(out):
        out = None  # standard output is the default: the summary goes to stderr
    na_set = {"", *na}
    with Progress(4, enabled=not quiet) as bar:
        bar.next("reading rules")
        rules = RuleSet.from_json(rules_file)
        if not rules.class_labels:
            raise InputError(f"{rules_file}: the rule file has no rules and no classes")
        bar.next("reading data")
        src = tio.read_source(data, comment=comment)
        if not src.arrays or len(src.arrays[0]) == 0:
            raise InputError(f"{data}: the table is empty (no rows)")
        bar.next("predicting")
        v = votes(rules, src, voting=voting, partial=not no_partial, within_domain=within_domain,
                  na=na_set, progress=lambda d, t: bar.sub(d, t, "rows"))
        pred, p = decide(rules, v, default)
        how = np.where(v.fired > 0, "rules", np.where(v.partly > 0, "partial", "default")).tolist()
        truth = truth_labels(src, rules.decision, na_set)
        bar.next("writing")
        args = (rules.decision, rules.class_labels, pred, p if proba else None, how)
        # standard output through the same writer: a closed one is one line, not a traceback
        with atomic_open(out if out is not None else "-", "w", encoding="utf-8",
                         newline="") as fh:
            write_predictions(fh, *args)
    n = len(how)
    counts = {k: how.count(k) for k in ("rules", "partial", "default")}
    line = (f"{n:,} rows: {counts['rules']:,} by matching rules, {counts['partial']:,} by partial "
            f"matching, {counts['default']:,} by the default class")
    if truth is not None:
        line += accuracy_text(rules.class_labels, pred, truth, rules.decision)
    if out is not None:
        click.echo(line)
        click.echo(f"predictions written to {out}")
    else:
        click.echo(line, err=True)

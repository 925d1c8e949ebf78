"""``roughnav classify``: fit the rough-set rule classifier on a table file and predict another.

The classifier is :func:`roughnav.roughsets.classifier.fit_classifier`, the one behind
``RoughSetClassifier``, with the same defaults: this command gives what a scikit-learn user gets
from ``RoughSetClassifier().fit(X, y).predict(X_test)`` on the same cells, without importing
pandas or scikit-learn.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, cast

import click
import numpy as np

from roughnav.cli import OutPath
from roughnav.cli._cells import Cells as _Data
from roughnav.cli._cells import read_training
from roughnav.cli.common import Progress, fmt_table, names_list
from roughnav.cli.predict import accuracy_text, truth_labels, write_predictions
from roughnav.errors import ConfigError, InputError
from roughnav.fileio import atomic_open, is_stdout
from roughnav.roughsets.classify.classifier import (
    CANDIDATES,
    ClassifierParams,
    FittedClassifier,
    fit_classifier,
)
from roughnav.roughsets.classify.select import INDUCERS
from roughnav.roughsets.fuzzy.classify import METHODS as FUZZY_METHODS
from roughnav.roughsets.fuzzy.classify import FittedNN
from roughnav.roughsets.io import read as tio
from roughnav.roughsets.preprocess.discretize import METHODS
from roughnav.roughsets.rules.rule import Rule
from roughnav.roughsets.rules.voting import VOTING

DEFAULTS = ClassifierParams()
#: Rules listed in the text summary (the most supported first).
TEXT_RULES = 10


def describe_rule(model: FittedClassifier, rule: Rule, classes: tuple[Any, ...],
                  decision: str) -> str:
    """A rule of ``model`` (on codes) in the data's own labels and intervals."""
    parts = []
    for a, code in rule.conditions:
        j = model.names.index(a)
        what = model.coder.describe(j, int(cast(int, code)))  # the model's rules are on codes
        parts.append(f"{a}={what}" if model.coder.categories_[j] is not None or what == "missing"
                     else f"{a} ∈ {what}")
    lhs = " ∧ ".join(parts) or "TRUE"
    if len(rule.decisions) == 1 or rule.counts is None:
        ds = ", ".join(str(classes[int(cast(int, d))]) for d in rule.sorted_decisions)
        return f"{lhs} ⇒ {decision}={ds}   (support {rule.support:,})"
    # a rule of several classes (a decision list's, a possible rule): its objects per class
    per = ", ".join(f"{classes[k]} {c:,}" for k, c in enumerate(rule.counts) if c)
    return f"{lhs} ⇒ {decision}: {per}"


def _pct(x: float) -> str:
    return f"{100 * x:.2f}%"


@click.command("classify")
@click.argument("train", type=click.Path(dir_okay=False, path_type=Path))
@click.option("--test", "test", type=click.Path(dir_okay=False, path_type=Path),
              help="Predict the rows of this table file (CSV, Parquet or Feather/Arrow with the "
              "condition columns); with the decision column too, the accuracy is given.")
@click.option("--decision", "-d", metavar="COL", help="Decision column (default: the last column).")
@click.option("--conditions", "-c", metavar="A,B,...",
              help="Condition columns (default: all others).")
@click.option("--na", "na", multiple=True, metavar="TOKEN",
              help="A cell text that means 'missing' (repeatable; the empty cell always does). "
              "Missing is a value of its own, which rules may name; a training object without "
              "a decision is left out.")
@click.option("--comment", metavar="PREFIX", help="Lines starting with PREFIX are comments.")
@click.option("--inducer", type=click.Choice(["auto", *INDUCERS]), default=DEFAULTS.inducer,
              show_default=True,
              help="auto: choose among --candidates by repeated cross-validation; or one of: "
              + "; ".join(f"{k}: {v}" for k, v in INDUCERS.items()) + ".")
@click.option("--candidates", metavar="A,B,...", default=",".join(DEFAULTS.candidates),
              show_default=True,
              help=f"What auto chooses among (of: {', '.join(CANDIDATES)}).")
@click.option("--cv", type=click.IntRange(min=2), default=DEFAULTS.cv, show_default=True,
              help="Folds of auto's cross-validation.")
@click.option("--cv-repeats", type=click.IntRange(min=1), default=DEFAULTS.cv_repeats,
              show_default=True, help="How many times auto's cross-validation is run.")
@click.option("--discretizer", type=click.Choice(list(METHODS)), default=DEFAULTS.discretizer,
              show_default=True, help="Cuts of the continuous columns: " + "; ".join(
                  f"{k}: {v}" for k, v in METHODS.items()) + ".")
@click.option("--max-labels", type=click.IntRange(min=0), default=DEFAULTS.max_labels,
              show_default=True,
              help="A column of integers with at most this many values is a label column; any "
              "other column of numbers is discretised.")
@click.option("--voting", type=click.Choice(list(VOTING)), default=DEFAULTS.voting,
              show_default=True, help="How a matching rule votes.")
@click.option("--seed", type=int, default=DEFAULTS.random_state, show_default=True,
              help="Seed of the cross-validation folds and of the subtables (the only randomness).")
@click.option("--method", type=click.Choice(["rules", *FUZZY_METHODS]), default="rules",
              show_default=True,
              help="rules: the rough-set rule classifier (the options above); or a fuzzy-rough "
              "classifier on the raw values, no cuts (numbers scaled by their training range, "
              "labels compared by equality): " + "; ".join(
                  f"{k}: {v}" for k, v in FUZZY_METHODS.items()) + ".")
@click.option("--k", "k", type=click.IntRange(min=1), default=None,
              help="Neighbours of the fuzzy-rough classifiers [default: 20].")
@click.option("--out", type=OutPath(),
              help="Write the predictions of --test here (CSV: row, predicted class; written "
              "to a temporary name, then renamed; -: standard output, the summary then to "
              "standard error).")
@click.option("--proba", is_flag=True, help="Add one probability column per class to --out.")
@click.option("--quiet", is_flag=True, help="No progress bar.")
def classify_cmd(train: Path, test: Path | None, decision: str | None, conditions: str | None,
                 na: tuple[str, ...], comment: str | None, inducer: str, candidates: str,
                 cv: int, cv_repeats: int, discretizer: str, max_labels: int, voting: str,
                 seed: int, method: str, k: int | None, out: Path | None, proba: bool,
                 quiet: bool) -> None:
    """Fit the rough-set rule classifier on TRAIN and predict --test.

    \b
    TRAIN is a CSV file with a header row, a Parquet or a Feather/Arrow file. A column whose
    cells are all numbers with more than --max-labels values (or a fraction) is discretised by
    cuts fitted on TRAIN; every other column is a label column. The classifier is
    RoughSetClassifier's with the same defaults: auto chooses the rule learner by cross-validation
    on TRAIN, its rules vote, and each --test row gets the class with the most votes. With
    --method frnn (posnn, frnn-o) a fuzzy-rough nearest-neighbour classifier on the raw values
    decides instead (FRNNClassifier's defaults; no cuts).
    \b
    Examples:
      roughnav classify train.csv -d class --test test.csv --out predictions.csv
      roughnav classify mushroom.csv -d edibility --inducer lem2
      roughnav classify digits.csv -d target --test new.csv --method frnn
    """
    if (out is not None or proba) and test is None:
        raise ConfigError("--out and --proba need --test: the rows to predict")
    na_set = {"", *na}
    if method != "rules":
        ctx = click.get_current_context()
        for name in ("inducer", "candidates", "cv", "cv_repeats", "discretizer", "max_labels",
                     "voting", "seed"):
            if ctx.get_parameter_source(name) == click.core.ParameterSource.COMMANDLINE:
                raise ConfigError(f"--{name.replace('_', '-')} is an option of the rule "
                                  f"classifier: drop it with --method {method}")
        _fuzzy(train, test, decision, conditions, na_set, comment, method,
               20 if k is None else k, out, proba, quiet)
        return
    if k is not None:
        raise ConfigError("--k is the neighbours of a fuzzy-rough classifier: add --method frnn "
                          "(or posnn, frnn-o)")
    params = ClassifierParams(
        inducer=inducer, candidates=tuple(names_list(candidates, "--candidates") or ()), cv=cv,
        cv_repeats=cv_repeats, voting=voting, discretizer=discretizer, max_labels=max_labels,
        random_state=seed)
    params.check()
    with Progress(3 if test is None else 5, enabled=not quiet) as bar:
        bar.next("reading the training table")
        conds, dname, data, dcol, known = read_training(
            train, decision, names_list(conditions, "--conditions"), na_set, comment, "learn")
        classes = dcol.labels  # each one a known object's: the codes of those are 0..k-1
        bar.next("fitting")
        model = fit_classifier(data.x[known], np.asarray(dcol.codes)[known], params, conds,
                               progress=lambda d, t, w: bar.sub(d, t, w))
        bar.next("summing up")
        lines = _summary(train, int(known.sum()), int((~known).sum()), classes, model, dname,
                         params)
        if test is not None:
            bar.next("reading the test table")
            tsrc = tio.read_source(test, comment=comment)
            tdata = _Data(tsrc, conds, na_set, numeric=data.numeric)
            bar.next("predicting")
            p = model.predict_proba(tdata.x)
            _test_report(lines, test, tsrc, dname, na_set, classes, p, out, proba)
    _echo(lines, out)


def _test_report(lines: list[str], test: Path, tsrc: Any, dname: str, na_set: set[str],
                 classes: Any, p: np.ndarray, out: Path | None, proba: bool) -> None:
    """The test table's accuracy line (where it holds the decision) and the predictions file."""
    pred = np.argmax(p, axis=1)
    truth = truth_labels(tsrc, dname, na_set)
    lines.append(f"Test {test}: {pred.size:,} rows" + (
        accuracy_text(classes, pred, truth, dname) if truth is not None else ""))
    if out is not None:
        with atomic_open(out, "w", encoding="utf-8", newline="") as fh:
            write_predictions(fh, dname, classes, pred, p if proba else None)


def _echo(lines: list[str], out: Path | None) -> None:
    """The summary on stdout, or on stderr when the predictions go to stdout (``--out -``)."""
    to_stdout = is_stdout(out)
    click.echo("\n".join(lines), err=to_stdout)
    if out is not None and not to_stdout:
        click.echo(f"predictions written to {out}")


def _fuzzy(train: Path, test: Path | None, decision: str | None, conditions: str | None,
           na_set: set[str], comment: str | None, method: str, k: int, out: Path | None,
           proba: bool, quiet: bool) -> None:
    """``--method frnn|posnn|frnn-o``: :class:`~roughnav.roughsets.fuzzy.classify.FittedNN`,
    the scores of the fuzzy-rough estimators at their defaults (with ``k``)."""
    with Progress(3 if test is None else 5, enabled=not quiet) as bar:
        bar.next("reading the training table")
        conds, dname, data, dcol, known = read_training(
            train, decision, names_list(conditions, "--conditions"), na_set, comment, "learn")
        classes = dcol.labels
        nominal = np.asarray([c not in data.numeric for c in conds])
        bar.next("fitting")
        try:
            model = FittedNN(method, data.x[known], np.asarray(dcol.codes)[known], len(classes),
                             k=k, nominal=nominal)
        except InputError as err:
            raise InputError(f"{data.where}{err}") from None
        n, m = int(known.sum()), len(conds)
        bar.next("summing up")
        lines = [click.style(
            f"{method} on {train}: {n:,} objects, {m} attribute{'' if m == 1 else 's'} "
            f"({int(nominal.sum())} label, {m - int(nominal.sum())} numeric, scaled by their "
            f"range), {len(classes)} class{'' if len(classes) == 1 else 'es'} of {dname!r}",
            bold=True), f"  {FUZZY_METHODS[method]}; k = {k}"]
        if (~known).any():
            lines.append(f"  {int((~known).sum()):,} objects without a decision left out")
        if test is not None:
            bar.next("reading the test table")
            tsrc = tio.read_source(test, comment=comment)
            tdata = _Data(tsrc, conds, na_set, numeric=data.numeric)
            bar.next("predicting")
            rows = tdata.x.shape[0]
            step = 2_000
            parts = []
            for a in range(0, rows, step):
                try:
                    parts.append(model.predict_proba(tdata.x[a:a + step]))
                except InputError as err:
                    raise InputError(f"{tdata.where}{err}") from None
                bar.sub(min(rows, a + step), rows, "rows")
            p = np.concatenate(parts) if parts else np.zeros((0, len(classes)))
            _test_report(lines, test, tsrc, dname, na_set, classes, p, out, proba)
    _echo(lines, out)


def _summary(train: Path, n: int, unlabelled: int, classes: tuple[Any, ...],
             model: FittedClassifier, decision: str, params: ClassifierParams) -> list[str]:
    m = len(model.names)
    cont = int((~model.coder.labels_).sum())
    lines = [click.style(
        f"Classifier on {train}: {n:,} objects, {m} attribute{'' if m == 1 else 's'} "
        f"({m - cont} label, {cont} discretised), {len(classes)} class{'' if len(classes) == 1 else 'es'} "
        f"of {decision!r}", bold=True)]
    if unlabelled:
        lines.append(f"  {unlabelled:,} objects without a decision left out")
    if model.cv_scores:
        reps = f"up to {params.cv_repeats} repeats" if params.cv_repeats > 1 else "one run"
        lines.append(f"  chose {model.chosen} by cross-validation on the training objects "
                     f"({model.cv_folds} folds, {reps}):")
        rows = [[c + (" ←" if c == model.chosen else ""), _pct(s).rjust(7)]
                for c, s in model.cv_scores.items()]
        lines.append(fmt_table(["candidate", "accuracy"], rows, indent="    "))
    elif params.inducer == "auto":
        lines.append(f"  {model.chosen} (too few objects per class for a {params.cv}-fold "
                     "cross-validation)")
    if model.coder.discretizer_ is not None:
        d = model.coder.discretizer_
        lines.append(f"  cuts ({d.method}): " + ", ".join(
            f"{model.names[j]} {c.size}" for j, c in zip(
                np.flatnonzero(~model.coder.labels_).tolist(), d.cuts_, strict=True)))
    rules = model.rules.rules
    subs = f" + {len(model.subtable_rules)} subtables' rule sets" if model.subtable_rules else ""
    order = "in order (a decision list: the first that matches decides)" if model.rules.ordered \
        else "the most supported"
    lines.append(f"  {len(rules):,} rule{'' if len(rules) == 1 else 's'} on the whole training "
                 f"table{subs}" + (f"; {order}:" if rules else ""))
    top = rules[:TEXT_RULES] if model.rules.ordered else sorted(
        rules, key=lambda r: -r.support)[:TEXT_RULES]
    for r in top:
        lines.append(f"    {describe_rule(model, r, classes, decision)}")
    if len(rules) > len(top):
        lines.append(f"    … {len(rules) - len(top):,} more")
    return lines

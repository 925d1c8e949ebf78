"""``roughnav discretize``: fit cuts on a table's numeric columns and save them as JSON."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import click
import numpy as np

from roughnav.cli import OutPath, report_beside_stdout
from roughnav.cli.common import (
    DISCRETIZE_METHODS,
    discretize_options,
    fmt_table,
    names_list,
    table_options,
)
from roughnav.errors import ConfigError
from roughnav.fileio import is_stdout
from roughnav.roughsets.io.load import fit_cuts
from roughnav.roughsets.preprocess.discretize import Discretizer

#: Cuts listed per attribute in the text summary (all of them are in the file).
TEXT_CUTS = 6


@click.command("discretize")
@click.argument("table", type=click.Path(dir_okay=False, path_type=Path))
@table_options(labels=False)
@click.option(
    "--method", type=click.Choice(list(DISCRETIZE_METHODS)), default="md", show_default=True,
    help="md (= md_global): maximal discernibility over all attributes (Nguyen & Skowron; R's "
    "D.global.discernibility.heuristic.RST); md_local: the same per attribute; equal_width; "
    "quantiles.",
)
@discretize_options
@click.option("--out", type=OutPath(),
              help="Save the cuts here (JSON; reapply them with `roughnav reduce --cuts FILE`; "
              "-: to standard output, the summary then to standard error).")
@click.option("--json", "as_json", is_flag=True, help="Print the cuts file's JSON instead of text.")
@report_beside_stdout
def discretize_cmd(
    table: Path,
    decision: str | None,
    conditions: str | None,
    na: tuple[str, ...],
    comment: str | None,
    method: str,
    bins: int,
    max_cuts: int | None,
    nominal: str | None,
    out: Path | None,
    as_json: bool,
) -> None:
    """Fit cuts on the numeric condition columns of TABLE and print them per attribute.

    \b
    Every condition column whose cells are all numbers is cut into intervals [c_i, c_i+1)
    (open-ended at both ends), except those named with --nominal; the other columns are
    labels and are left alone. Missing cells (the empty cell and each --na token) are left out
    of fitting. The cuts are fitted on the decision too for md and md_local.
    \b
    Examples:
      roughnav discretize iris.csv -d species --out cuts.json
      roughnav reduce iris.csv -d species --cuts cuts.json
      roughnav discretize heart.csv -d num --method quantiles --bins 3 --nominal sex,cp
    """
    if is_stdout(out) and as_json:
        raise ConfigError("--out - and --json would both print the cuts to standard output: "
                          "give one of them")
    # missing cells are left out of fitting and coded -1 (counted below)
    d = Discretizer(DISCRETIZE_METHODS[method], bins=bins, max_cuts=max_cuts, missing="keep")
    fitted = fit_cuts(
        table, d, decision, names_list(conditions, "--conditions"), na={"", *na},
        comment=comment, nominal=names_list(nominal, "--nominal") or (),
    )
    if out is not None:
        d.to_json(out)
    if as_json:
        json.dump(d.to_dict(), sys.stdout, indent=2)
        sys.stdout.write("\n")
        return
    echo = click.echo
    n_cuts = sum(c.size for c in d.cuts_)
    k = len(d.cuts_)
    echo(click.style(f"Cuts ({d.method}) on {table}: {n_cuts} cut{'' if n_cuts == 1 else 's'} in "
                     f"{k} attribute{'' if k == 1 else 's'}, fitted on {fitted.objects:,} objects",
                     bold=True))
    x = np.column_stack([fitted.numeric[a].values for a in d.attributes_])
    codes = d.transform(x)
    rows = []
    for j, (a, cuts) in enumerate(zip(d.attributes_, d.cuts_, strict=True)):
        shown = ", ".join(f"{c:.6g}" for c in cuts[:TEXT_CUTS].tolist())
        if cuts.size > TEXT_CUTS:
            shown += f", … {cuts.size - TEXT_CUTS} more"
        per = np.bincount(codes[:, j][codes[:, j] >= 0], minlength=cuts.size + 1)
        miss = int((codes[:, j] < 0).sum())
        rows.append([a, cuts.size, shown or "-", " / ".join(map(str, per.tolist()))
                     + (f" (+{miss} missing)" if miss else "")])
    echo(fmt_table(["attribute", "cuts", "at", "objects per interval"], rows))
    if fitted.labels:
        echo("  left as labels: " + ", ".join(f"{a} ({k} labels)" for a, k in fitted.labels.items()))
    if out is not None:
        echo(f"\ncuts written to {'standard output' if is_stdout(out) else out}")


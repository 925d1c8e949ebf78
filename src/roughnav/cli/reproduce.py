"""``roughnav reproduce``: the paper's experiments over many seeds, with figures, a report and
statistics; local worker processes or Ray."""

from __future__ import annotations

import errno
import os
from pathlib import Path
from typing import Any

import click

from roughnav.agents.methods import DEFAULT_METHODS, METHODS
from roughnav.cli import OutPath
from roughnav.errors import ConfigError, OutputError

# a full disk, an exhausted quota, a file-size limit
_FULL = {errno.ENOSPC, errno.EDQUOT, errno.EFBIG}


def experiment_config(config_file: str | None, **options: Any) -> Any:
    """ExperimentConfig from the YAML file's overrides, then the command-line options that were
    given (None = not given)."""
    from roughnav.experiments.config import ExperimentConfig, load_config_file

    data = load_config_file(config_file) if config_file else {}
    if config_file:  # the file on its own first, so that its errors name it
        ExperimentConfig.from_dict(data, where=config_file)
    data.update({k: v for k, v in options.items() if v is not None})
    return ExperimentConfig.from_dict(data, where="options")


@click.command("reproduce")
@click.option("--seeds", type=click.IntRange(1, 10_000), default=None,
              help="Number of seeds (0 .. N-1); more seeds extend a finished folder.  "
                   "[default: 20]")
@click.option("--out", type=OutPath(folder=True, path=False), default="results/reproduce",
              show_default=True, help="Output folder; rerun the same command to resume.")
@click.option("--workers", type=click.IntRange(1, 4096), default=None,
              help="Parallel workers (processes or Ray CPUs), at most one per run still to do."
                   "  [default: all cores]")
@click.option("--backend", type=click.Choice(["local", "ray"]), default="local",
              show_default=True, help="Local worker processes, or Ray tasks.")
@click.option("--address", default=None,
              help="Ray cluster address (e.g. auto or ray://host:10001); implies --backend ray.")
@click.option("--methods", default=None,
              help=f"Comma-separated methods, of {', '.join(METHODS)}.  "
                   f"[default: {','.join(DEFAULT_METHODS)}]")
@click.option("--rules", default=None, help="The hybrid's rules: paper, table3 or a file.")
@click.option("--domain", type=click.Choice(["rules", "values", "rows"]), default=None,
              help="Where the rules apply.  [default: rules]")
@click.option("--simple-cycles", type=click.IntRange(1, 1_000_000), default=None,
              help="Cycles in the simple world.  [default: 150]")
@click.option("--complex-cycles", type=click.IntRange(1, 1_000_000), default=None,
              help="Cycles in the complex world.  [default: 300]")
@click.option("--walk-cycles", type=click.IntRange(0, 1_000_000), default=None,
              help="Cycles of the random walk under each method's shield (the report's "
                   "exploration baseline); 0: none.  [default: 20]")
@click.option("--config", "config_file", type=click.Path(dir_okay=False), default=None,
              help="YAML overrides of the configuration (docs/experiments.md).")
@click.option("--quiet", is_flag=True, help="No progress bars (nor Ray's start-up line).")
def reproduce_cmd(seeds: int | None, out: str, workers: int | None, backend: str,
                  address: str | None, methods: str | None, rules: str | None,
                  domain: str | None, simple_cycles: int | None, complex_cycles: int | None,
                  walk_cycles: int | None, config_file: str | None, quiet: bool) -> None:
    """Run the paper's protocol (simple world 150 cycles; complex world 300 cycles from scratch
    and continued from the simple-world Q-table; every method; every seed) and write figures,
    summary.json and report.md to OUT."""
    from roughnav.cli import interrupted

    cores = os.cpu_count() or 1
    if workers is not None and workers > cores and address is None:
        click.echo(f"roughnav: warning: --workers {workers} is more than the {cores} cores of "
                   f"this machine; {cores} local workers are started", err=True)
    try:
        summary = _reproduce(seeds, out, workers, backend, address, methods, rules, domain,
                             simple_cycles, complex_cycles, walk_cycles, config_file, quiet)
    except KeyboardInterrupt as err:
        # every finished run is on disk (written atomically the moment it finished)
        interrupted(err, f"finished runs are kept in {out}: run the same command again to "
                    "resume")
    except OutputError as err:
        if err.errno not in _FULL or not (Path(out) / "config.json").is_file():
            raise
        # what finished is on disk, written whole
        raise OutputError(f"{err}; the finished runs are kept in {out}: make room and run the "
                          "same command again to resume", errno=err.errno) from None
    for method, cs in summary["claims"].items():
        for name, c in cs.items():
            verdict = "holds" if c["holds"] else "does not hold"
            detail = "" if c.get("p_value") is None else \
                f" (effect {c['effect']:+.2f}, p = {c['p_value']:.3g})"
            click.echo(f"{method}: claim {name}: {verdict}{detail}")
        for name, g in summary["goals"].get(method, {}).items():
            click.echo(f"{method}: goal {name}: {'holds' if g['holds'] else 'does not hold'}")
    click.echo(f"wrote {out}/summary.json, report.md and figures/")


def _reproduce(seeds: int | None, out: str, workers: int | None, backend: str,
               address: str | None, methods: str | None, rules: str | None, domain: str | None,
               simple_cycles: int | None, complex_cycles: int | None, walk_cycles: int | None,
               config_file: str | None, quiet: bool) -> dict[str, Any]:
    from roughnav.experiments.reproduce import reproduce

    if address is not None:
        backend = "ray"
    method_list = None
    if methods is not None:
        method_list = [m.strip() for m in methods.split(",") if m.strip()]
        if not method_list:
            raise ConfigError("--methods: give at least one method")
    cfg = experiment_config(config_file, seeds=seeds, methods=method_list, rules=rules,
                            shield_domain=domain, simple_cycles=simple_cycles,
                            complex_cycles=complex_cycles, walk_cycles=walk_cycles)
    return reproduce(cfg, out, backend=backend, workers=workers, address=address,
                     progress=not quiet)

"""``roughnav rules``: rough-set rules learned from the robot's own experience."""

from __future__ import annotations

import sys
from pathlib import Path

import click

from roughnav.agents.rule_learning import RuleLearningConfig
from roughnav.cli import OutPath

_DEFAULTS = RuleLearningConfig()


@click.group("rules")
def rules_cmd() -> None:
    """Rules learned from experience: practise, tabulate, reduce with rough sets."""


@rules_cmd.command("learn")
@click.option("--worlds", type=click.IntRange(1, 10_000), default=_DEFAULTS.worlds,
              show_default=True, help="Random training worlds the robot practises in.")
@click.option("--seed", type=click.IntRange(0, 2**63 - 1), default=_DEFAULTS.seed,
              show_default=True, help="Seed of the training worlds and the practice.")
@click.option("--cycles", type=click.IntRange(1, 1_000_000), default=_DEFAULTS.cycles,
              show_default=True, help="Learning cycles of plain Q-learning per training world.")
@click.option("--threshold", type=click.FloatRange(0.0, 1.0, max_open=True),
              default=_DEFAULTS.threshold, show_default=True,
              help="Forbid an action in a state where more than this share of its tries "
                   "collided.")
@click.option("--min-visits", type=click.IntRange(1, 10**9), default=_DEFAULTS.min_visits,
              show_default=True, help="... if it was tried there at least this often.")
@click.option("--method", type=click.Choice(["gd", "pos"]), default=_DEFAULTS.method,
              show_default=True, help="Discernibility matrix of the reduction.")
@click.option("--out", type=OutPath(folder=True), required=True,
              help="Output folder (created; reused only with the same configuration).")
@click.option("--quiet", is_flag=True, help="No progress bar.")
def learn_cmd(worlds: int, seed: int, cycles: int, threshold: float, min_visits: int,
              method: str, out: Path, quiet: bool) -> None:
    """Let plain Q-learning practise in random training worlds, write its experience as a
    decision table in the paper's Table 1 form (OUT/table.csv, with a support count per row),
    reduce it with rough sets (core, reducts) and write the minimal rules (OUT/rules.json,
    usable by `roughnav train --rules FILE` and `roughnav reproduce --rules FILE`).

    \b
    Example:
      roughnav rules learn --worlds 30 --out results/rules
      roughnav reduce results/rules/table.csv -d D --count support --method gd
    """
    from roughnav.agents.rule_learning import describe, learn_rules
    from roughnav.experiments.store import check_folder, folder_lock, prepare_folder

    cfg = RuleLearningConfig(worlds, seed, cycles, threshold=threshold, min_visits=min_visits,
                             method=method)
    record = cfg.to_dict()
    check_folder(out, "rules", record)
    bar = None
    if not quiet:
        bar = click.progressbar(length=worlds, label="training worlds", file=sys.stderr,
                                show_pos=True, show_eta=True)

    def progress(done: int) -> None:
        if bar is not None:
            bar.update(done - bar.pos)

    try:
        learned = learn_rules(cfg, progress=progress)
    except KeyboardInterrupt as err:  # Ctrl-C, SIGTERM, SIGHUP: 130, 143, 129
        from roughnav.cli import interrupted

        interrupted(err, "nothing was written")
    finally:
        if bar is not None:
            bar.render_finish()
    # the learning is done: wait for another run writing into the folder rather than discard
    # it (the same configuration makes the same files; another one is refused, as at the start)
    with folder_lock(out, wait=True):
        prepare_folder(out, "rules", record, [seed])
        names = learned.save(out)
    click.echo(describe(learned))
    click.echo(f"wrote {out}/" + ", ".join(names))
    click.echo(f"read the table back: roughnav reduce {out}/table.csv -d D --count support "
               f"--method {method}")

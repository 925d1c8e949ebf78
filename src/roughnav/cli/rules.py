"""``roughnav rules``: rough-set rules learned from the robot's own experience."""

from __future__ import annotations

import sys
from pathlib import Path

import click

from roughnav.agents.rule_learning import CONDITIONS, RuleLearningConfig
from roughnav.cli import OutPath
from roughnav.sim.config import FALLBACKS
from roughnav.sim.state import SPACINGS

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
              show_default=True, help="Discernibility matrix of the reduction (zones).")
@click.option("--conditions", type=click.Choice(list(CONDITIONS)), default=_DEFAULTS.conditions,
              show_default=True, help="The shield's conditions: the nine individual sonars "
              "(with the goal level and the last move), or the paper's four zone attributes.")
@click.option("--levels", type=click.IntRange(2, 32), default=_DEFAULTS.levels,
              show_default=True, help="Sonar levels K (sonars).")
@click.option("--spacing", type=click.Choice(list(SPACINGS)), default=_DEFAULTS.spacing,
              show_default=True, help="How the K levels cut the sonar range: each level half as "
              "wide as the next (geometric), or equal widths (sonars).")
@click.option("--epsilon", type=click.FloatRange(0.0, 1.0, max_open=True),
              default=_DEFAULTS.epsilon, show_default=True,
              help="ε of each action's greedy ε-reduct (sonars).")
@click.option("--fallback", type=click.Choice(list(FALLBACKS)), default=_DEFAULTS.fallback,
              show_default=True, help="What the shield does where it forbids all five actions.")
@click.option("--online/--no-online", default=_DEFAULTS.online, show_default=True,
              help="Online refinement: a (state, move) that collided is forbidden from then on.")
@click.option("--dead-ends/--no-dead-ends", default=_DEFAULTS.dead_ends, show_default=True,
              help="With online refinement, also a move that led where all five are forbidden.")
@click.option("--loop-breaker/--no-loop-breaker", default=_DEFAULTS.loop_breaker,
              show_default=True, help="With online refinement, also a move that led where all "
              "five are forbidden 30 times in a row.")
@click.option("--rounds", type=click.IntRange(0, 100), default=_DEFAULTS.rounds,
              show_default=True, help="Practice rounds under the shield learned so far "
              "(sonars), each followed by learning the rules anew.")
@click.option("--mirror/--no-mirror", default=_DEFAULTS.mirror, show_default=True,
              help="Learn also from the left-right mirror image of every decision (sonars).")
@click.option("--out", type=OutPath(folder=True), required=True,
              help="Output folder (created; reused only with the same configuration).")
@click.option("--quiet", is_flag=True, help="No progress bar.")
def learn_cmd(worlds: int, seed: int, cycles: int, threshold: float, min_visits: int,
              method: str, conditions: str, levels: int, spacing: str, epsilon: float,
              fallback: str, online: bool, dead_ends: bool, loop_breaker: bool, rounds: int,
              mirror: bool, out: Path,
              quiet: bool) -> None:
    """Let plain Q-learning practise in random training worlds, write its experience as
    decision tables, reduce them with rough sets and write the minimal rules (OUT/rules.json,
    usable by `roughnav train --rules FILE` and `roughnav reproduce --rules FILE`).

    With --conditions sonars (the default) one table per action (OUT/table_A.csv: the nine
    sonar levels, Disgoal, the last move, D = blocked or free, support = tries); each action's
    greedy ε-reduct says which sonars matter for it. With --conditions zones one table in the
    paper's Table 1 form (OUT/table.csv), its core and reducts.

    \b
    Example:
      roughnav rules learn --worlds 30 --out results/rules
      roughnav reduce results/rules/table_0.csv -d D --count support --search greedy
    """
    from roughnav.agents.rule_learning import describe, learn_rules, practice_runs
    from roughnav.experiments.store import check_folder, folder_lock, prepare_folder

    cfg = RuleLearningConfig(worlds, seed, cycles, threshold=threshold, min_visits=min_visits,
                             method=method, conditions=conditions, levels=levels,
                             spacing=spacing,
                             epsilon=epsilon, fallback=fallback, online=online,
                             dead_ends=dead_ends, loop_breaker=loop_breaker, rounds=rounds,
                             mirror=mirror)
    record = cfg.to_dict()
    check_folder(out, "rules", record)
    bar = None
    if not quiet:
        bar = click.progressbar(length=practice_runs(cfg), label="training runs",
                                file=sys.stderr, show_pos=True, show_eta=True)

    def progress() -> None:
        if bar is not None:
            bar.update(1)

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
    if conditions == "zones":
        click.echo(f"read the table back: roughnav reduce {out}/table.csv -d D --count support "
                   f"--method {method}")
    else:
        click.echo(f"read a table back: roughnav reduce {out}/table_0.csv -d D --count support "
                   "--search greedy")

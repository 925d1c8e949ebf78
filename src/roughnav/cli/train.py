"""``roughnav train``: one learning run of Q-learning, the rough-set hybrid, the oracle shield or
the random policy."""

from __future__ import annotations

import sys

import click

from roughnav.agents.methods import METHODS
from roughnav.cli import OutPath
from roughnav.cli.reproduce import experiment_config


@click.command("train")
@click.option("--world", default="simple", show_default=True,
              help="A built-in world (simple, complex) or a world YAML file.")
@click.option("--method", type=click.Choice(METHODS),
              default="hybrid", show_default=True, help="Learner / shield.")
@click.option("--rules", default=None,
              help="The hybrid's rules: paper (induced from the packaged Table 1), table3 (the "
                   "paper's Table 3), a rule JSON or a decision-table CSV.  [default: paper]")
@click.option("--domain", type=click.Choice(["rules", "values", "rows"]), default=None,
              help="Where the rules apply (docs/experiments.md).  [default: rules]")
@click.option("--cycles", type=click.IntRange(1, 1_000_000), default=150, show_default=True,
              help="Learning cycles (start to goal or max_steps).")
@click.option("--seed", type=click.IntRange(0, 2**63 - 1), default=0, show_default=True)
@click.option("--q-init", type=click.Path(dir_okay=False), default=None,
              help="Start from this Q-table (q_table.npz of an earlier run).")
@click.option("--config", "config_file", type=click.Path(dir_okay=False), default=None,
              help="YAML overrides: learner: {...}, sim: {...}, rules, shield_domain.")
@click.option("--out", type=OutPath(folder=True, path=False), required=True,
              help="Output folder (created; reused only with the same configuration).")
@click.option("--engine", type=click.Choice(["compiled", "python"]), default="compiled",
              show_default=True,
              help="The numba learning loop, or the plain-Python reference learner over "
                   "gym.make (slower; the same numbers).")
@click.option("--quiet", is_flag=True, help="No progress bar.")
def train_cmd(world: str, method: str, rules: str | None, domain: str | None, cycles: int,
              seed: int, q_init: str | None, config_file: str | None, out: str, engine: str,
              quiet: bool) -> None:
    """Train one agent and save q_table.npz, metrics.csv, config.json, provenance.json and
    trajectories.png in OUT."""
    bar = None
    try:
        from roughnav.experiments.train import train

        cfg = experiment_config(config_file, rules=rules, shield_domain=domain)
        if not quiet and sys.stderr.isatty():
            bar = click.progressbar(length=cycles, label="cycles", file=sys.stderr,
                                    show_pos=True, show_eta=True)

        def progress(done: int) -> None:
            if bar is not None:
                bar.update(done - bar.pos)

        res = train(world, method, cycles, seed, out, cfg=cfg, q_init=q_init, engine=engine,
                    progress=progress)
        if bar is not None:
            bar.render_finish()
    except KeyboardInterrupt as err:  # Ctrl-C, SIGTERM, SIGHUP
        from roughnav.cli import interrupted

        # a train run is one run: it is saved whole when it finishes, or not at all
        interrupted(err, f"the run was not finished: run the same command again to run it "
                    f"into {out}")
    m = res.metrics
    last = min(20, m.n_cycles)
    if res.resumed:
        click.echo(f"{out}: this run is already finished; nothing to do")
    click.echo(
        f"{method} in {world}, {m.n_cycles} cycles, seed {seed}: {int(m.collisions.sum())} "
        f"collisions; last {last} cycles: {m.steps[-last:].mean():.1f} steps/cycle, success "
        f"{100 * m.reached[-last:].mean():.0f}%; {int(m.interventions.sum())} shield "
        f"interventions")
    click.echo(f"wrote {out}/q_table.npz, metrics.csv, config.json, provenance.json, "
               "trajectories.png")

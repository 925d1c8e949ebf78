"""``roughnav world``: look at worlds and make random ones."""

from __future__ import annotations

from pathlib import Path

import click

from roughnav.cli import OutPath, report_beside_stdout
from roughnav.errors import ConfigError
from roughnav.fileio import is_stdout, output_kind

_IMAGE_SUFFIXES = (".png", ".svg", ".pdf")
_CELL = 0.05  # m, is_solvable's grid


@click.group("world")
def world_cmd() -> None:
    """Navigation worlds: show a built-in world or a YAML file, make random solvable worlds."""


@world_cmd.command("show")
@click.argument("world")
@click.option(
    "--out",
    type=OutPath(path=False),
    default=None,
    help="Write a picture of the world here (.png, .svg or .pdf; -: a PNG to standard output, "
    "the summary then to standard error).",
)
@report_beside_stdout
def show_cmd(world: str, out: str | None) -> None:
    """Summarise WORLD (a built-in name: simple, complex; or a YAML file) and optionally draw it."""
    from roughnav.sim.config import SimConfig
    from roughnav.sim.world import grid, is_solvable, load_world

    if out is not None and not is_stdout(out) and output_kind(out) != "device" \
            and Path(out).suffix.lower() not in _IMAGE_SUFFIXES:  # (a device gets a PNG)
        raise ConfigError(f"must end in {', '.join(_IMAGE_SUFFIXES)} (got {out!r})", where="--out")
    cfg = SimConfig()
    w = load_world(world, robot_radius=cfg.robot_radius)
    solvable = is_solvable(w, cfg.robot_radius, cfg.goal_tolerance, _CELL)
    xs, ys = grid(w, _CELL)
    cell = max(w.width / len(xs), w.height / len(ys))
    answer = "yes" if solvable else "no"
    if not solvable and cell > _CELL * 1.001:  # "no" on a coarse grid may miss a passage
        answer = f"unknown (an arena this large is checked on a {cell:.3g} m grid, too coarse to tell)"
    click.echo(
        f"world {w.name}: arena {w.width:g} x {w.height:g} m, {len(w.circles)} circles, "
        f"{len(w.walls)} walls"
    )
    click.echo(
        f"  start ({w.start[0]:g}, {w.start[1]:g}) heading {w.start[2]:g} deg; goal square "
        f"at ({w.goal[0]:g}, {w.goal[1]:g}) half-size {w.goal[2]:g}"
    )
    click.echo(f"  solvable for robot radius {cfg.robot_radius:g}: {answer}")
    from roughnav.sim.planning import shortest_path

    click.echo(f"  {shortest_path(w, cfg).describe()} over the robot's own moves")
    if out is not None:
        from roughnav.sim.render import save_world_png

        save_world_png(w, out, robot_radius=cfg.robot_radius)
        click.echo(f"wrote {'a PNG to standard output' if is_stdout(out) else out}")


@world_cmd.command("random")
@click.option(
    "--seed",
    type=click.IntRange(min=0),
    required=True,
    help="Seed of the generator, 0 or more (same seed, same world).",
)
@click.option(
    "--circles",
    "n_circles",
    type=click.IntRange(0, 200),
    default=15,
    show_default=True,
    help="Number of circular obstacles drawn (some may be dropped near start and goal).",
)
@click.option(
    "--out",
    type=OutPath(path=False),
    default=None,
    help="Write the world as YAML here (default, and -: print it).",
)
def random_cmd(seed: int, n_circles: int, out: str | None) -> None:
    """Make a random world that is solvable for the default robot radius."""
    import numpy as np

    from roughnav.sim.config import SimConfig
    from roughnav.sim.world import random_world, save_world

    if is_stdout(out):
        out = None
    if out is not None and output_kind(out) != "device" and Path(out).suffix.lower() not in (".yaml", ".yml"):
        raise ConfigError(f"must end in .yaml or .yml (got {out!r})", where="--out")
    cfg = SimConfig()
    w = random_world(
        np.random.default_rng(seed),
        n_circles=n_circles,
        robot_radius=cfg.robot_radius,
        goal_tol=cfg.goal_tolerance,
        name=f"random-{seed}",
    )
    if out is None:
        click.echo(w.to_yaml(), nl=False)
    else:
        save_world(w, out)
        click.echo(f"wrote {out}")

"""``roughnav replay``: cycles of a run re-simulated exactly, as a GIF, an MP4 or the web viewer."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import click

from roughnav.agents.methods import METHODS
from roughnav.cli import OutPath
from roughnav.errors import ConfigError

if TYPE_CHECKING:
    from roughnav.experiments.replay import Setup
    from roughnav.experiments.viewer import Panel

SUFFIXES = (".gif", ".mp4", ".html")


@click.command("replay")
@click.argument("out", type=OutPath(dash=False))
@click.option("--from", "folder", type=click.Path(file_okay=False), default=None,
              help="A roughnav reproduce folder: replay its stored run with its configuration "
                   "and check the replay against it bit for bit.  [default: re-simulate "
                   "reproduce's default configuration]")
@click.option("--world", type=click.Choice(["simple", "complex"]), default="complex",
              show_default=True)
@click.option("--start", type=click.Choice(["scratch", "transfer", "walk"]), default="scratch",
              show_default=True, help="Which run of the world (reproduce's plan).")
@click.option("--method", type=click.Choice(METHODS), default="hybrid-learned",
              show_default=True)
@click.option("--compare", type=click.Choice(METHODS), default=None,
              help="A second method on the same world and seed, side by side.")
@click.option("--seed", type=click.IntRange(0, 10_000), default=0, show_default=True)
@click.option("--cycle", "cycles", default="last", show_default=True,
              help="Cycles to replay, 1-based and comma-separated (e.g. 1,50,300; last).")
@click.option("--fps", type=click.IntRange(1, 60), default=10, show_default=True,
              help="Frames (decisions) per second of a GIF or MP4.")
def replay_cmd(out: str, folder: str | None, world: str, start: str, method: str,
               compare: str | None, seed: int, cycles: str, fps: int) -> None:
    """Replay cycles of a run and write OUT: an animated GIF (.gif), an MP4 (.mp4, needs the
    extra roughnav[video]) or a self-contained web viewer (.html: play, step, scrub, the
    shield's verdict and rule per action, Q-values; opens from disk).

    The run is re-simulated from its seed and configuration; with --from it is checked against
    the stored run bit for bit."""
    suffix = Path(out).suffix.lower()
    if suffix not in SUFFIXES:
        raise ConfigError(f"must end in {', '.join(SUFFIXES)} (got {str(out)!r})", where="OUT")
    from roughnav.experiments import replay as rp
    from roughnav.experiments.viewer import Panel

    methods = [method] + ([compare] if compare and compare != method else [])
    if folder is not None:
        setup = rp.from_folder(folder)
    else:  # only the methods replayed (a run's numbers depend on its own method alone)
        from roughnav.experiments.config import ExperimentConfig

        setup = rp.resimulated(ExperimentConfig(methods=tuple(methods)))
    first = rp.spec_for(setup, world, start, method, seed)
    wanted = rp.parse_cycles(cycles, first.cycles)
    panels = []
    for m in methods:
        spec = rp.spec_for(setup, world, start, m, seed)
        done = rp.replay(setup, spec, wanted)
        click.echo(f"{spec.key}: {done.note}")
        panels.append(Panel(f"{m}, seed {seed}", done, setup.explain.get(m)))
    write_replay(out, panels, setup, world, fps,
                 f"roughnav replay: {world} world ({start}), seed {seed}")
    click.echo(f"wrote {out}")


def write_replay(out: str | Path, panels: list[Panel], setup: Setup, world: str, fps: int,
                 title: str) -> None:
    """OUT by its suffix: the viewer, or the frames of every panel's cycles side by side."""
    import numpy as np

    ctx = setup.ctx
    w, sim = ctx.worlds[world], ctx.sim
    if Path(out).suffix.lower() == ".html":
        from roughnav.experiments.viewer import write_viewer

        write_viewer(out, panels, w, sim, title)
        return
    from roughnav.experiments.replay import frame_states, trace_digest
    from roughnav.sim.render import render_frames, save_gif, save_mp4

    frames: list[np.ndarray] = []
    for c in sorted(panels[0].replay.result.traces):
        per_panel = [render_frames(w, sim, frame_states(p.replay.result.traces[c], c, p.label))
                     for p in panels]
        n = max(len(f) for f in per_panel)
        # a shorter cycle holds its last frame while the other goes on
        frames += [np.hstack([f[min(i, len(f) - 1)] for f in per_panel]) for i in range(n)]
    if Path(out).suffix.lower() == ".mp4":
        save_mp4(frames, out, fps)
    else:  # the GIF says what it shows: a test regenerates the README's and compares
        runs = ", ".join(p.replay.result.spec.key for p in panels)
        save_gif(frames, out, fps, comment=f"roughnav replay of {runs}, cycles "
                 f"{', '.join(str(c + 1) for c in sorted(panels[0].replay.result.traces))}; "
                 f"trace sha256 {trace_digest([p.replay.result for p in panels])}")

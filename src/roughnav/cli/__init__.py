"""The ``roughnav`` command line.

Each subcommand lives in its own module of this package and is listed in ``_SUBCOMMANDS`` with
the first paragraph of its help. A command's module is imported only when that command runs (or
its own ``--help`` is asked for): ``roughnav reduce`` loads no simulator, agents or experiments,
and ``roughnav --help`` lists every command from ``_SUBCOMMANDS`` without importing any (the
tests check that the listed help is the command's own).
Every user-facing failure ends as one line on stderr, ``roughnav: error: ...``, and exit status 2:
the project's own errors, and what the operating system refuses (a full disk, a read-only folder,
a file-size limit, memory). SIGINT, SIGTERM and SIGHUP end a command with one line too, and exit
status 130, 143 and 129.
"""

from __future__ import annotations

import contextlib
import functools
import gc
import importlib
import sys
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any, NoReturn, TypeVar

import click

from roughnav import __version__
from roughnav.errors import RoughnavError, describe_os_error

# command name (= module in roughnav.cli) -> (attribute holding the click command, the first
# paragraph of its help, which `roughnav --help` shortens to one line)
_SUBCOMMANDS: dict[str, tuple[str, str]] = {
    "reduce": ("reduce_cmd", "Reduce a decision table: consistency, core, reducts, reduced table "
               "and minimal rules."),
    "predict": ("predict_cmd", "Classify every row of DATA with the rules of RULES.json."),
    "classify": ("classify_cmd", "Fit the rough-set rule classifier on TRAIN and predict --test."),
    "train": ("train_cmd", "Train one agent and save q_table.npz, metrics.csv, config.json, "
              "provenance.json and trajectories.png in OUT."),
    "reproduce": ("reproduce_cmd", "Run the paper's protocol (simple world 150 cycles; complex "
                  "world 300 cycles from scratch and continued from the simple-world Q-table; "
                  "every method; every seed) and write figures, summary.json and report.md to "
                  "OUT."),
    "world": ("world_cmd", "Navigation worlds: show a built-in world or a YAML file, make random "
              "solvable worlds."),
    "rules": ("rules_cmd", "Rules learned from experience: practise, tabulate, reduce with rough "
              "sets."),
    "replay": ("replay_cmd", "Replay cycles of a run and write OUT: an animated GIF (.gif), an MP4 "
               "(.mp4, needs the extra roughnav[video]) or a self-contained web viewer (.html: "
               "play, step, scrub, the shield's verdict and rule per action, Q-values; opens from "
               "disk)."),
    "discretize": ("discretize_cmd", "Fit cuts on the numeric condition columns of TABLE and "
                   "print them per attribute."),
}


class OutPath(click.Path):
    """An output's ``--out``: a file (``-``: standard output, where the command writes one file)
    or a folder; an empty name is refused here (click would turn it into ``.``, the current
    folder)."""

    def __init__(self, *, folder: bool = False, dash: bool = True, path: bool = True) -> None:
        super().__init__(dir_okay=folder, file_okay=not folder, allow_dash=dash and not folder,
                         path_type=Path if path else None)

    def convert(self, value: Any, param: click.Parameter | None,
                ctx: click.Context | None) -> Any:
        if isinstance(value, str) and value.strip() == "":
            self.fail("the name is empty", param, ctx)
        return super().convert(value, param, ctx)


F = TypeVar("F", bound=Callable[..., Any])


def report_beside_stdout(command: F) -> F:
    """A command's function whose ``out`` may be ``-``: then its report goes to standard error,
    leaving standard output to the one file it writes."""

    @functools.wraps(command)
    def run(*args: Any, **kwargs: Any) -> Any:
        from roughnav.fileio import is_stdout, report_to_stderr

        if not is_stdout(kwargs.get("out")):
            return command(*args, **kwargs)
        with report_to_stderr():
            return command(*args, **kwargs)

    return run  # type: ignore[return-value]  # functools.wraps keeps the command's signature


_STARTED: set[str] = set()


@contextlib.contextmanager
def start_up(what: str) -> Iterator[None]:
    """Run a step of a command's start-up — importing its modules, the first call of the
    compiled kernels (numba then loads its compiler and the cached machine code) — without
    cycle collection, then freeze what it allocated (``gc.freeze``: never scanned again).

    Such a step allocates some 10^5 objects that live as long as the process and next to no
    garbage, and the collector would scan them again and again: about 0.14 s of a 1 s
    ``roughnav reduce``. Each step pauses collection once per process (``what`` names it); a
    kernel compiled on a cold cache leaves its compiler's garbage frozen (about 25 MB, once).
    """
    if what in _STARTED or not gc.isenabled():
        yield
        return
    _STARTED.add(what)
    gc.disable()
    try:
        yield
    finally:
        gc.freeze()
        gc.enable()


class _Stopped(Exception):
    """Carries a KeyboardInterrupt past click, which would turn it into ``Abort`` and print an
    empty line first."""

    def __init__(self, interrupt: BaseException) -> None:
        super().__init__(str(interrupt))
        self.interrupt = interrupt


class _Group(click.Group):
    """The command group, loading each command's module when the command is first looked up
    (click's lazy-group pattern)."""

    def list_commands(self, ctx: click.Context) -> list[str]:
        return sorted({*self.commands, *_SUBCOMMANDS})

    def get_command(self, ctx: click.Context, cmd_name: str) -> click.Command | None:
        if cmd_name not in self.commands and cmd_name in _SUBCOMMANDS:
            with start_up(f"import {cmd_name}"):
                module = importlib.import_module(f"roughnav.cli.{cmd_name}")
            self.add_command(getattr(module, _SUBCOMMANDS[cmd_name][0]), cmd_name)
        return super().get_command(ctx, cmd_name)

    def format_commands(self, ctx: click.Context, formatter: click.HelpFormatter) -> None:
        """The command list of ``--help``, each command shortened by click as usual, from the
        help in ``_SUBCOMMANDS`` for the commands not loaded."""
        stand_ins = {name: click.Command(name, help=text) for name, (_, text) in _SUBCOMMANDS.items()}
        listed = {name: self.commands.get(name) or stand_ins[name] for name in self.list_commands(ctx)}
        names = [name for name, cmd in listed.items() if not cmd.hidden]
        if not names:
            return
        limit = formatter.width - 6 - max(len(name) for name in names)
        with formatter.section("Commands"):
            formatter.write_dl([(name, listed[name].get_short_help_str(limit)) for name in names])

    def invoke(self, ctx: click.Context) -> object:
        try:
            return super().invoke(ctx)
        except KeyboardInterrupt as err:
            raise _Stopped(err) from None


@click.group(cls=_Group,
             context_settings={"help_option_names": ["-h", "--help"], "max_content_width": 100})
@click.version_option(__version__, prog_name="roughnav")
def cli() -> None:
    """roughnav: robot navigation learning with rough-set prior knowledge.

    \b
    Rough-set engine, sonar-robot simulator and Q-learning with a rough-set shield,
    after "A new navigation method based on reinforcement learning and rough sets".
    Run `roughnav COMMAND --help` for the options of a command.
    """


def _register() -> None:
    """Load every subcommand now (for code that reads ``cli.commands``; ``main`` loads only the
    one it runs)."""
    with click.Context(cli) as ctx:
        for name in _SUBCOMMANDS:
            cli.get_command(ctx, name)


def fail(message: str) -> NoReturn:
    """Print the one-line error message and exit with status 2."""
    click.echo(f"roughnav: error: {' '.join(str(message).split())}", err=True)
    sys.exit(2)


def interrupted(err: BaseException, detail: str | None = None) -> NoReturn:
    """The one line for a command stopped by SIGINT, SIGTERM or SIGHUP (``detail``: what was
    kept and how to go on), and exit status 128 + the signal's number."""
    from roughnav.signals import describe, ending, exit_status

    ending()
    click.echo(f"roughnav: {describe(err)}" + (f"; {detail}" if detail else ""), err=True)
    sys.exit(exit_status(err))


def main(argv: list[str] | None = None) -> None:
    from roughnav.signals import install

    install()
    try:  # the command's module is imported in here: even a Ctrl-C while numba loads ends in one line
        rv = cli.main(args=argv, prog_name="roughnav", standalone_mode=False)
    except RoughnavError as err:
        fail(str(err))
    except click.UsageError as err:
        where = f"{err.ctx.command_path}: " if err.ctx is not None else ""
        fail(where + err.format_message())
    except click.ClickException as err:
        fail(err.format_message())
    except _Stopped as err:
        interrupted(err.interrupt)
    except (click.Abort, KeyboardInterrupt) as err:
        interrupted(err.__cause__ if isinstance(err, click.Abort) and err.__cause__ else err)
    except OSError as err:  # what the operating system refused, outside roughnav's own checks
        fail(describe_os_error(err))
    except MemoryError:
        fail("out of memory: the machine cannot hold what this command needs (fewer seeds, "
             "cycles or a smaller input)")
    sys.exit(rv if isinstance(rv, int) else 0)

"""The ``roughnav`` command line.

Each subcommand lives in its own module of this package and is listed in ``_SUBCOMMANDS``.
Every user-facing failure ends as one line on stderr, ``roughnav: error: ...``, and exit status 2:
the project's own errors, and what the operating system refuses (a full disk, a read-only folder,
a file-size limit, memory). SIGINT, SIGTERM and SIGHUP end a command with one line too, and exit
status 130, 143 and 129.
"""

from __future__ import annotations

import importlib
import sys
from typing import NoReturn

import click

from roughnav import __version__
from roughnav.errors import RoughnavError, describe_os_error

# module name in roughnav.cli -> attribute holding the click command
_SUBCOMMANDS: dict[str, str] = {
    "reduce": "reduce_cmd",
    "predict": "predict_cmd",
    "train": "train_cmd",
    "reproduce": "reproduce_cmd",
    "world": "world_cmd",
    "rules": "rules_cmd",
    "discretize": "discretize_cmd",
}


class _Stopped(Exception):
    """Carries a KeyboardInterrupt past click, which would turn it into ``Abort`` and print an
    empty line first."""

    def __init__(self, interrupt: BaseException) -> None:
        super().__init__(str(interrupt))
        self.interrupt = interrupt


class _Group(click.Group):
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
    """Add the subcommands (imported here, inside ``main``'s error handling, so that even a
    Ctrl-C while numba and matplotlib load ends in the one-line message)."""
    for module, attr in _SUBCOMMANDS.items():
        if module not in cli.commands:
            cli.add_command(getattr(importlib.import_module(f"roughnav.cli.{module}"), attr), module)


def fail(message: str) -> NoReturn:
    """Print the one-line error message and exit with status 2."""
    click.echo(f"roughnav: error: {' '.join(str(message).split())}", err=True)
    sys.exit(2)


def interrupted(err: BaseException, detail: str | None = None) -> NoReturn:
    """The one line for a command stopped by SIGINT, SIGTERM or SIGHUP (``detail``: what was
    kept and how to go on), and exit status 128 + the signal's number."""
    from roughnav.signals import describe, exit_status

    click.echo(f"roughnav: {describe(err)}" + (f"; {detail}" if detail else ""), err=True)
    sys.exit(exit_status(err))


def main(argv: list[str] | None = None) -> None:
    from roughnav.signals import install

    install()
    try:
        _register()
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

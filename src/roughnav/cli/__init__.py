"""The ``roughnav`` command line.

Each subcommand lives in its own module of this package and is listed in ``_SUBCOMMANDS``.
Every user-facing failure ends as one line on stderr, ``roughnav: error: ...``, and exit status 2.
"""

from __future__ import annotations

import importlib
import sys

import click

from roughnav import __version__
from roughnav.errors import RoughnavError

# module name in roughnav.cli -> attribute holding the click command
_SUBCOMMANDS: dict[str, str] = {
    "reduce": "reduce_cmd",
    "train": "train_cmd",
    "reproduce": "reproduce_cmd",
    "world": "world_cmd",
}


@click.group(context_settings={"help_option_names": ["-h", "--help"], "max_content_width": 100})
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


def fail(message: str) -> None:
    """Print the one-line error message and exit with status 2."""
    click.echo(f"roughnav: error: {' '.join(str(message).split())}", err=True)
    sys.exit(2)


def main(argv: list[str] | None = None) -> None:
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
    except (click.Abort, KeyboardInterrupt):
        click.echo("roughnav: interrupted", err=True)
        sys.exit(130)
    sys.exit(rv if isinstance(rv, int) else 0)

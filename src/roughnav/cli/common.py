"""What the rough-set commands share: the progress bar, text tables, name lists and the options
that say how to read a table."""

from __future__ import annotations

import sys
import threading
import time
from typing import Any

import click

from roughnav.errors import ConfigError
from roughnav.roughsets.io.read import LABEL_MODES
from roughnav.roughsets.preprocess.discretize import METHODS as CUT_METHODS

#: A progress bar appears once a command has run this long.
PROGRESS_AFTER_S = 1.0
DISCRETIZE_METHODS: dict[str, str] = {"md": "md_global", **{m: m for m in CUT_METHODS}}


class Progress:
    """One bar on stderr over the command's stages, shown only on a terminal and only once the
    command has run past a second (a background thread redraws it while a stage runs)."""

    def __init__(self, stages: int, enabled: bool) -> None:
        self.enabled = enabled and sys.stderr.isatty()
        self.units = 1000
        self.total = stages * self.units
        self.stage, self.label, self.detail, self.frac = -1, "", "", 0.0
        self.t0 = time.monotonic()
        self.bar: Any = None
        self.lock = threading.Lock()
        self.done = threading.Event()
        self.thread: threading.Thread | None = None

    def __enter__(self) -> Progress:
        if self.enabled:
            self.thread = threading.Thread(target=self._tick, daemon=True)
            self.thread.start()
        return self

    def __exit__(self, *exc: Any) -> None:
        self.done.set()
        if self.thread is not None:
            self.thread.join()
        with self.lock:
            if self.bar is not None:
                self.bar.render_finish()
                self.bar = None

    def _tick(self) -> None:
        while not self.done.wait(0.25):
            with self.lock:
                self._draw()

    def _draw(self) -> None:
        if not self.enabled or time.monotonic() - self.t0 < PROGRESS_AFTER_S:
            return
        if self.bar is None:
            self.bar = click.progressbar(
                length=self.total, file=sys.stderr, show_eta=False, show_percent=True,
                item_show_func=lambda _: f"{self.label}{self.detail}",
            )
            self.bar.render_progress()
        target = int(max(self.stage, 0) * self.units + self.frac * self.units)
        if target > self.bar.pos:
            self.bar.update(target - self.bar.pos)
        else:
            self.bar.render_progress()

    def next(self, label: str) -> None:
        with self.lock:
            self.stage, self.label, self.detail, self.frac = self.stage + 1, label, "", 0.0
            self._draw()

    def sub(self, done: int, total: int, what: str) -> None:
        with self.lock:
            self.frac = min(1.0, done / max(1, total))
            self.detail = f" {done:,}/{total:,} {what}"
            self._draw()


def fmt_table(header: list[str], rows: list[list[Any]], indent: str = "  ") -> str:
    cells = [[str(c) for c in header]] + [[str(c) for c in r] for r in rows]
    widths = [max(len(r[i]) for r in cells) for i in range(len(header))]
    lines = [
        indent + "  ".join(c.ljust(w) for c, w in zip(r, widths, strict=True)).rstrip()
        for r in cells
    ]
    lines.insert(1, indent + "  ".join("-" * w for w in widths))
    return "\n".join(lines)


def names_list(text: str | None, option: str) -> list[str] | None:
    if text is None:
        return None
    names = [c.strip() for c in text.split(",")]
    if any(not c for c in names):
        raise ConfigError(f"{option} has an empty name")
    return names


def ctx_source_is_commandline(name: str) -> bool:
    ctx = click.get_current_context()
    return ctx.get_parameter_source(name) == click.core.ParameterSource.COMMANDLINE


def table_options(labels: bool = True) -> Any:
    """The options that say how to read a table (shared by reduce and discretize; ``labels``:
    with --labels, which a command that reads numbers has no use for)."""
    options = [
        click.option("--decision", "-d", metavar="COL",
                     help="Decision column (default: the last column)."),
        click.option("--conditions", "-c", metavar="A,B,...",
                     help="Condition columns (default: all others)."),
        click.option("--na", "na", multiple=True, metavar="TOKEN",
                     help="A cell text that means 'missing' (repeatable; the empty cell always "
                     "does). 'none', 'NA', 'null', '?' are ordinary labels unless listed here."),
        click.option("--labels", type=click.Choice(list(LABEL_MODES)), default="strings",
                     show_default=True,
                     help="strings: labels are the file's text (01, 1 and 1.0 differ; a column of "
                     "canonical integers is read as integers); numbers: read every all-numeric "
                     "column as numbers."),
        click.option("--comment", metavar="PREFIX",
                     help="Lines starting with PREFIX are comments (default: no comment lines)."),
    ]
    if not labels:
        del options[3]

    def add(f: Any) -> Any:
        for opt in reversed(options):
            f = opt(f)
        return f

    return add


def discretize_options(f: Any) -> Any:
    """--bins, --max-cuts and --nominal (shared by reduce --discretize and discretize)."""
    for opt in reversed([
        click.option("--bins", type=click.IntRange(1, 1_000_000), default=4, show_default=True,
                     help="Intervals per attribute for equal_width and quantiles."),
        click.option("--max-cuts", type=click.IntRange(min=1), default=None,
                     help="md/md_global: at most this many cuts in all (default: until the "
                     "table is as consistent as the raw values); md_local: per attribute "
                     "(default 2)."),
        click.option("--nominal", metavar="A,B,...",
                     help="Numeric condition columns to keep as labels (every other condition "
                     "column whose cells are all numbers is discretised)."),
    ]):
        f = opt(f)
    return f

"""Reading and writing user files safely.

Output is atomic: written to a temporary name in the same folder (``.roughnav-tmp-...``, a prefix
no one else uses, so a leftover of a killed write is recognisable), flushed to disk, given the
permissions a new file gets under the umask (an existing file keeps its own), renamed over the
target, and the folder flushed too: a reader never sees a half-written file, and neither a crash
nor a power loss leaves an empty one. An output the operating system refuses (a full disk, a
file-size limit, a read-only folder) is an :class:`~roughnav.errors.OutputError` naming the target.

Input files are read with a size limit (at most limit + 1 bytes are read, whatever the file's
size claims: ``/dev/zero`` is refused at once), and YAML with the safe loader only.
"""

from __future__ import annotations

import contextlib
import json
import os
import re
import stat
import tempfile
from collections.abc import Iterator
from pathlib import Path
from typing import IO, Any

from roughnav import signals
from roughnav.errors import InputError, OutputError, describe_os_error

#: the name prefix of every temporary roughnav writes
TEMP_PREFIX = ".roughnav-tmp-"
_NAME_KEPT = 100  # of the target's name, in a temporary's name (names are limited to 255 bytes)


def is_temporary(name: str) -> bool:
    """Is this file name one of roughnav's temporaries?"""
    return name.startswith(TEMP_PREFIX)


def _refused(err: OSError, target: Path) -> OutputError:
    err.filename, err.filename2 = str(target), None
    return OutputError(describe_os_error(err, "cannot write"), errno=err.errno)


def _umask() -> int:
    try:  # Linux shows it without changing it (os.umask would, for a moment, for every thread)
        with open("/proc/self/status", encoding="ascii") as fh:
            for line in fh:
                if line.startswith("Umask:"):
                    return int(line.split()[1], 8)
    except (OSError, ValueError):
        pass
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def _mode_for(target: Path) -> int:
    """The permissions ``target`` gets: an existing regular file's own; otherwise what any tool
    creating a file gets, 0666 minus the umask (0644 under umask 022)."""
    with contextlib.suppress(OSError):
        st = os.lstat(target)
        if stat.S_ISREG(st.st_mode):
            return stat.S_IMODE(st.st_mode) & 0o777
    return 0o666 & ~_umask()


def _fsync_folder(folder: Path) -> None:
    """Make a rename in ``folder`` durable (some file systems cannot fsync a folder: fine)."""
    try:
        fd = os.open(folder, os.O_RDONLY | getattr(os, "O_DIRECTORY", 0))
    except OSError:
        return
    try:
        with contextlib.suppress(OSError):
            os.fsync(fd)
    finally:
        os.close(fd)


def _new_temporary(target: Path, suffix: str) -> tuple[int, str]:
    """Create the target's folder and an empty temporary in it (O_EXCL, never through a link)."""
    target.parent.mkdir(parents=True, exist_ok=True)
    return tempfile.mkstemp(prefix=f"{TEMP_PREFIX}{target.name[:_NAME_KEPT]}.", suffix=suffix,
                            dir=target.parent)


def _commit(fd: int, tmp: str, target: Path) -> None:
    """Flush the temporary (open as ``fd``) to disk, set its permissions, rename it over the
    target and flush the folder."""
    os.fchmod(fd, _mode_for(target))
    os.fsync(fd)
    os.replace(tmp, target)
    _fsync_folder(target.parent)


def _abandon(err: BaseException, tmp: str, target: Path) -> None:
    """A write of ``target`` failed with ``err``: remove the temporary file, and raise what the
    user should see — an OS refusal as one OutputError; a stop signal (KeyboardInterrupt) as
    itself, even when the writer then failed while unwinding from it (numpy's ``savez`` leaves
    its zip file unclosable: "Can't close the ZIP file while there is an open writing handle").
    Returns when ``err`` itself is to be raised."""
    with contextlib.suppress(OSError):
        os.unlink(tmp)
    cause: BaseException | None = err
    while cause is not None and not isinstance(cause, KeyboardInterrupt):
        cause = cause.__context__
    if cause is not None and cause is not err:
        raise cause from None
    if isinstance(err, OSError) and not isinstance(err, OutputError):
        raise _refused(err, target) from None


@contextlib.contextmanager
def atomic_open(path: str | os.PathLike[str], mode: str = "w", **kwargs: Any) -> Iterator[IO[Any]]:
    """Open a temporary sibling of ``path`` for writing; rename it over ``path`` on success."""
    target = Path(path)
    try:
        fd, tmp = _new_temporary(target, ".tmp")
    except OSError as err:
        raise _refused(err, target) from None
    try:
        with os.fdopen(fd, mode, **kwargs) as fh:
            yield fh
            fh.flush()
            _commit(fh.fileno(), tmp, target)
    except BaseException as err:
        _abandon(err, tmp, target)
        raise


def atomic_write_text(path: str | os.PathLike[str], text: str) -> None:
    with atomic_open(path, "w", encoding="utf-8") as fh:
        fh.write(text)


def atomic_write_json(path: str | os.PathLike[str], obj: Any) -> None:
    atomic_write_text(path, json.dumps(obj, indent=2, sort_keys=False) + "\n")


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike[str]) -> Iterator[Path]:
    """Yield a temporary path for libraries that write by file name (matplotlib, numpy). A stop
    signal waits until the file is complete (:func:`roughnav.signals.held`): those libraries,
    interrupted half-way, leave objects that fail later, out of anyone's ``except``."""
    target = Path(path)
    with signals.held():
        try:
            fd, tmp = _new_temporary(target, target.suffix)
            os.close(fd)
        except OSError as err:
            raise _refused(err, target) from None
        try:
            yield Path(tmp)
            fd = os.open(tmp, os.O_RDONLY | getattr(os, "O_NOFOLLOW", 0))
            try:
                _commit(fd, tmp, target)
            finally:
                os.close(fd)
        except BaseException as err:
            _abandon(err, tmp, target)
            raise


def make_folders(root: str | os.PathLike[str], relative: str | os.PathLike[str]) -> Path:
    """Create ``root/relative`` one folder at a time, refusing any part of it that is a symbolic
    link or not a folder (a link planted in an output folder must not send files elsewhere).
    ``root`` itself is the user's choice and may be a link. Returns the folder."""
    here = Path(root)
    for part in Path(relative).parts:
        here = here / part
        try:
            os.mkdir(here)
        except FileExistsError:
            pass
        except OSError as err:
            err.filename = str(here)
            raise OutputError(describe_os_error(err, "cannot create the folder"),
                              errno=err.errno) from None
        st = os.lstat(here)
        if stat.S_ISLNK(st.st_mode):
            raise OutputError("is a symbolic link; roughnav does not write through links inside "
                              "its output folder: remove it", where=str(here))
        if not stat.S_ISDIR(st.st_mode):
            raise OutputError("is not a folder; remove it", where=str(here))
    return here


def read_text(path: str | os.PathLike[str], limit: int, what: str) -> str:
    """The UTF-8 text of a user's file of at most ``limit`` bytes (``what`` it should be, for
    the messages). Reads at most limit + 1 bytes, so a device or a pipe that never ends is
    refused too. InputError naming the file for anything else."""
    where = str(path)
    try:
        with open(path, "rb") as fh:
            data = fh.read(limit + 1)
    except FileNotFoundError:
        raise InputError("file not found", where=where) from None
    except IsADirectoryError:
        raise InputError(f"is a folder, not a {what}", where=where) from None
    except OSError as err:
        raise InputError(f"cannot read ({err.strerror or err.__class__.__name__})",
                         where=where) from None
    if len(data) > limit:
        size = f"{limit >> 20} MiB" if limit >= 1 << 20 else f"{limit} bytes"
        raise InputError(f"larger than {size}; not a {what}", where=where)
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as err:
        raise InputError(f"cannot read as UTF-8 text (byte {err.start})", where=where) from None


def _yaml_loader() -> type:
    import yaml

    class Loader(yaml.SafeLoader):
        """PyYAML's safe loader, reading floats as YAML 1.2 does: its YAML 1.1 resolver takes
        ``1.0e6`` and ``1e-3`` (no dot, or no sign in the exponent) for strings."""

    Loader.add_implicit_resolver(
        "tag:yaml.org,2002:float",
        re.compile(r"^[-+]?(?:[0-9][0-9_]*(?:\.[0-9_]*)?|\.[0-9_]+)[eE][-+]?[0-9]+$"),
        list("-+0123456789."))
    return Loader


_LOADER: type | None = None


def parse_yaml(text: str, where: str) -> Any:
    """``yaml.load`` with the safe loader (never the full one; floats as in YAML 1.2), with
    every failure as one InputError line."""
    import yaml

    global _LOADER
    if _LOADER is None:
        _LOADER = _yaml_loader()
    try:
        return yaml.load(text, Loader=_LOADER)
    except yaml.YAMLError as err:
        mark = getattr(err, "problem_mark", None)
        at = f" at line {mark.line + 1}" if mark is not None else ""
        raise InputError(f"not valid YAML{at}", where=where) from None
    except RecursionError:  # PyYAML composes nested collections recursively
        raise InputError("YAML nested too deeply", where=where) from None

"""Reading and writing user files safely.

Output is atomic: written to a temporary name in the same folder (``.roughnav-tmp-...``, a prefix
no one else uses, so a leftover of a killed write is recognisable), flushed to disk, given the
permissions a new file gets under the umask (an existing file keeps its own), renamed over the
target, and the folder flushed too: a reader never sees a half-written file, and neither a crash
nor a power loss leaves an empty one. An output the operating system refuses (a full disk, a
file-size limit, a read-only folder) is an :class:`~roughnav.errors.OutputError` naming the target.

An output named ``-`` is standard output; a device or a pipe (``/dev/null``, ``/dev/full``, a
FIFO, ``/dev/stdout``) is written through, never replaced by a file; a symbolic link is refused
(replacing it would cut the user's link, writing through it would write where the link points
without the user naming it): name its target instead.

Input files are read with a size limit (at most limit + 1 bytes are read, whatever the file's
size claims: ``/dev/zero`` is refused at once), and YAML with the safe loader only.
"""

from __future__ import annotations

import contextlib
import io
import json
import os
import re
import shutil
import stat
import sys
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


#: the output name that means standard output
STDOUT = "-"
_FD_LINK = re.compile(r"^/(proc/(self|thread-self|\d+)|dev)/fd/\d+$")


def is_stdout(path: str | os.PathLike[str] | None) -> bool:
    """Does this output name mean standard output (``-``)?"""
    return path is not None and os.fspath(path) == STDOUT


def _through_fd_link(path: str) -> bool:
    """Does ``path`` lead, link by link, through a ``/proc/self/fd/N`` or ``/dev/fd/N`` link
    (``/dev/stdout`` is one): an open file of this process, which the user means to write to?"""
    here = path
    for _ in range(40):  # the kernel's own limit on links in a row
        if _FD_LINK.match(os.path.normpath(here)):
            return True
        try:
            nxt = os.readlink(here)
        except OSError:
            return False
        here = os.path.join(os.path.dirname(here), nxt)
    return False


def output_kind(path: str | os.PathLike[str]) -> str:
    """How an output is written: ``"stdout"`` (``-``), ``"device"`` (a device, a pipe or a
    socket, or a link to an open file of this process such as ``/dev/stdout``: written through),
    or ``"file"`` (a regular file or a new name: a temporary renamed over it). An empty name or a
    symbolic link to anything else is an OutputError (see the module docstring)."""
    name = os.fspath(path)
    if name == "":
        raise OutputError("the output file name is empty")
    if name == STDOUT:
        return "stdout"
    try:
        st = os.lstat(name)
    except OSError:
        return "file"  # a new file (or a refusal that the write itself reports)
    if stat.S_ISLNK(st.st_mode):
        if _through_fd_link(name):
            return "device"
        try:
            real = os.stat(name)
        except OSError:
            real = None
        if real is not None and not stat.S_ISREG(real.st_mode) and not stat.S_ISDIR(real.st_mode):
            return "device"  # a link to a device: written through, the link left as it is
        raise OutputError(f"is a symbolic link (to {os.readlink(name)}); roughnav does not "
                          "replace links: give the file it points to as the output",
                          where=name)
    if stat.S_ISREG(st.st_mode) or stat.S_ISDIR(st.st_mode):
        return "file"  # (a folder: the rename reports it)
    return "device"


_stdout_stream: IO[str] | None = None  # standard output while report_to_stderr() is in force


@contextlib.contextmanager
def report_to_stderr() -> Iterator[None]:
    """For a command whose one output file is standard output (``--out -``): what it prints
    otherwise (its report) goes to standard error, the output alone to standard output."""
    global _stdout_stream
    saved = _stdout_stream
    _stdout_stream = sys.stdout
    try:
        with contextlib.redirect_stdout(sys.stderr):
            yield
    finally:
        _stdout_stream = saved


class _Unclosed(io.TextIOWrapper):
    """Standard output for a writer that closes what it is given: flushed, never closed."""

    def close(self) -> None:
        with contextlib.suppress(ValueError):
            self.flush()
        self.detach()


def _stdout_refused(err: OSError | ValueError | None) -> OutputError:
    reason = (err.strerror if isinstance(err, OSError) and err.strerror else "it is closed")
    if isinstance(err, BrokenPipeError):  # the reader is gone: Python's flush at exit must
        with contextlib.suppress(OSError):  # not report it again ("Exception ignored ...")
            devnull = os.open(os.devnull, os.O_WRONLY)
            os.dup2(devnull, sys.stdout.fileno() if sys.stdout is not None else 1)
            os.close(devnull)
    return OutputError(f"cannot write to standard output: {reason}",
                       errno=getattr(err, "errno", None))


@contextlib.contextmanager
def _stdout_open(mode: str, **kwargs: Any) -> Iterator[IO[Any]]:
    """Standard output as a file of ``mode``; a closed standard output or a broken pipe is one
    OutputError."""
    out = _stdout_stream or sys.stdout
    if out is None:  # Python starts with no sys.stdout when descriptor 1 is closed
        raise _stdout_refused(None)
    try:
        out.flush()
        buffer = out.buffer  # type: ignore[union-attr]  # sys.stdout: a text stream over a buffer
        fh: IO[Any] = buffer if "b" in mode else _Unclosed(
            buffer, encoding=kwargs.get("encoding") or "utf-8", newline=kwargs.get("newline"),
            write_through=True)
        yield fh
        fh.flush()
        if "b" not in mode:
            fh.close()
        buffer.flush()
    except (OSError, ValueError) as err:
        raise _stdout_refused(err) from None


@contextlib.contextmanager
def _device_open(target: Path, mode: str, **kwargs: Any) -> Iterator[IO[Any]]:
    """Write straight into a device or pipe (nothing to rename; no fsync, which devices refuse)."""
    try:
        # append: a link to this process's own open file (/dev/stdout) is not truncated
        fh = open(target, mode.replace("w", "a") if "w" in mode else mode, **kwargs)  # noqa: SIM115
    except OSError as err:
        raise _refused(err, target) from None
    try:
        with fh:
            yield fh
            fh.flush()
    except OSError as err:
        if isinstance(err, OutputError):
            raise
        raise _refused(err, target) from None


@contextlib.contextmanager
def atomic_open(path: str | os.PathLike[str], mode: str = "w", **kwargs: Any) -> Iterator[IO[Any]]:
    """Open a temporary sibling of ``path`` for writing; rename it over ``path`` on success.
    ``-`` is standard output, and a device is written through (see the module docstring)."""
    kind = output_kind(path)
    if kind == "stdout":
        with _stdout_open(mode, **kwargs) as fh:
            yield fh
        return
    target = Path(path)
    if kind == "device":
        with _device_open(target, mode, **kwargs) as fh:
            yield fh
        return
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


def atomic_write_bytes(path: str | os.PathLike[str], data: bytes | memoryview) -> None:
    with atomic_open(path, "wb") as fh:
        fh.write(data)


def atomic_write_json(path: str | os.PathLike[str], obj: Any) -> None:
    atomic_write_text(path, json.dumps(obj, indent=2, sort_keys=False) + "\n")


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike[str], *, hold: bool = True) -> Iterator[Path]:
    """Yield a temporary path for libraries that write by file name (matplotlib, numpy). A stop
    signal waits until the file is complete (:func:`roughnav.signals.held`): those libraries,
    interrupted half-way, leave objects that fail later, out of anyone's ``except``. ``hold=False``
    for a write that may take long (an animation): stopping it then is worth a warning."""
    kind = output_kind(path)
    target = Path(path)
    if kind != "file":  # written in the temporary folder, then copied out
        with tempfile.TemporaryDirectory(prefix=TEMP_PREFIX) as folder:
            tmp = Path(folder) / f"out{target.suffix if kind == 'device' else ''}"
            with signals.held() if hold else contextlib.nullcontext():
                yield tmp
            with open(tmp, "rb") as src, (
                    _stdout_open("wb") if kind == "stdout" else _device_open(target, "wb")) as dst:
                shutil.copyfileobj(src, dst)
        return
    with signals.held() if hold else contextlib.nullcontext():
        try:
            fd, tmp_name = _new_temporary(target, target.suffix)
            os.close(fd)
        except OSError as err:
            raise _refused(err, target) from None
        try:
            yield Path(tmp_name)
            fd = os.open(tmp_name, os.O_RDONLY | getattr(os, "O_NOFOLLOW", 0))
            try:
                _commit(fd, tmp_name, target)
            finally:
                os.close(fd)
        except BaseException as err:
            _abandon(err, tmp_name, target)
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


def read_bytes(path: str | os.PathLike[str], limit: int, what: str) -> bytes:
    """The bytes of a user's file of at most ``limit`` bytes (``what`` it should be, for the
    messages). Reads at most limit + 1 bytes, so a device or a pipe that never ends is refused
    too (a read of unbounded size could neither be stopped nor fit in memory). InputError
    naming the file for anything else."""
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
    return data


def read_text(path: str | os.PathLike[str], limit: int, what: str) -> str:
    """The UTF-8 text of a user's file of at most ``limit`` bytes, as :func:`read_bytes`."""
    where = str(path)
    data = read_bytes(path, limit, what)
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

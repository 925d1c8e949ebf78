"""Output folders: the configuration they belong to, provenance, and refusal to mix results.

Every output folder holds ``config.json`` (the complete configuration that determines the numbers,
plus what kind of output it is) and ``provenance.json`` (package version, git revision, library
versions, seeds, command, one entry per session). A folder whose ``config.json`` differs from the
new configuration is refused, so results of two configurations are never mixed; a folder with the
same configuration is reused, and finished runs found in it are not run again (resume).

Nothing in a folder that is not roughnav's is deleted, followed or trusted: a folder without
``config.json`` is taken only when it is empty (or holds just the lock), leftover temporaries
(``.roughnav-tmp-*``) are deleted only in a folder whose ``config.json`` matches, and the lock,
``config.json`` and ``provenance.json`` are never opened through a symbolic link.
"""

from __future__ import annotations

import contextlib
import errno
import json
import os
import platform
import shlex
import stat
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from roughnav import __version__
from roughnav.errors import ConfigError, OutputError, describe_os_error
from roughnav.fileio import atomic_write_json, is_temporary

CONFIG_FILE = "config.json"
PROVENANCE_FILE = "provenance.json"
LOCK_FILE = ".roughnav.lock"
_NOFOLLOW = getattr(os, "O_NOFOLLOW", 0)
#: a folder's own files (config, provenance) are a few kB; anything much larger is not one
_MAX_RECORD_BYTES = 64 << 20


def _git(args: list[str], cwd: Path) -> str:
    """``git`` in ``cwd`` with no repository but the one found from ``cwd`` (no ``GIT_DIR`` and the
    like from the environment) and without the commands a repository's configuration can make
    ``git status`` run (``core.fsmonitor``)."""
    env = {k: v for k, v in os.environ.items() if not k.startswith("GIT_")}
    env.update(GIT_OPTIONAL_LOCKS="0", GIT_TERMINAL_PROMPT="0")
    return subprocess.run(["git", "-c", "core.fsmonitor=false", "-c", "core.untrackedCache=false",
                           *args], cwd=cwd, env=env, capture_output=True, text=True, timeout=5,
                          check=True, stdin=subprocess.DEVNULL).stdout.strip()


def _git_revision() -> str | None:
    """The commit of roughnav's own source tree (with ``-dirty`` if it has changes), when roughnav
    runs from a git checkout of itself; None when it is installed, even inside someone else's
    work tree."""
    import roughnav

    package = Path(roughnav.__file__).resolve().parent
    try:
        top = Path(_git(["rev-parse", "--show-toplevel"], package))
        if (top / "src" / "roughnav").resolve() != package:
            return None  # the enclosing repository is not roughnav's
        rev = _git(["rev-parse", "HEAD"], top)
        dirty = _git(["status", "--porcelain", "--untracked-files=no"], top)
    except (OSError, subprocess.SubprocessError, ValueError):
        return None
    return f"{rev}-dirty" if dirty else rev or None


def provenance(seeds: list[int]) -> dict[str, Any]:
    import gymnasium
    import numba
    import numpy

    return {
        "roughnav": __version__,
        "git_revision": _git_revision(),
        "python": platform.python_version(),
        "numpy": numpy.__version__,
        "numba": numba.__version__,
        "gymnasium": gymnasium.__version__,
        "platform": platform.platform(),
        "seeds": seeds,
        "command": shlex.join([os.path.basename(sys.argv[0]), *sys.argv[1:]]),
    }


def _diff_keys(a: Any, b: Any, prefix: str = "") -> list[str]:
    if isinstance(a, dict) and isinstance(b, dict):
        out: list[str] = []
        for k in sorted(set(a) | set(b), key=str):
            out += _diff_keys(a.get(k), b.get(k), f"{prefix}{k}.")
        return out
    return [] if a == b else [prefix.rstrip(".")]


def _record(kind: str, config: dict[str, Any]) -> dict[str, Any]:
    # round-trip through JSON so that tuples and lists compare equal
    return json.loads(json.dumps({"kind": kind, "config": config}))


def read_own_json(path: Path) -> Any:
    """A JSON file of an output folder (None if there is none), never through a symbolic link;
    ConfigError saying what is wrong with it otherwise."""
    try:
        fd = os.open(path, os.O_RDONLY | _NOFOLLOW)
    except FileNotFoundError:
        return None
    except OSError as err:
        if err.errno == errno.ELOOP:
            raise ConfigError("is a symbolic link; roughnav does not follow links in its output "
                              "folder: use another --out", where=str(path)) from None
        raise ConfigError(f"cannot be read ({err.strerror}); use another --out",
                          where=str(path)) from None
    try:
        with os.fdopen(fd, "rb") as fh:
            if not stat.S_ISREG(os.fstat(fh.fileno()).st_mode):
                raise ValueError("not a regular file")
            data = fh.read(_MAX_RECORD_BYTES + 1)
        if len(data) > _MAX_RECORD_BYTES:
            raise ValueError("too large")
        return json.loads(data.decode("utf-8"))
    except (OSError, ValueError) as err:  # UnicodeDecodeError, JSONDecodeError are ValueErrors
        why = err.strerror if isinstance(err, OSError) else "not roughnav's JSON"
        raise ConfigError(f"is unreadable ({why}); it was left as it is: repair or remove it, or "
                          "use another --out", where=str(path)) from None


def _nearest_existing(path: Path) -> Path:
    for p in (path, *path.parents):
        if os.path.lexists(p):
            return p
    return Path(".")


def check_folder(out: Path, kind: str, config: dict[str, Any]) -> bool:
    """Can ``out`` take results of ``config``? True if it already holds this configuration
    (resume), False if it is new or empty. ConfigError if it holds another configuration or
    files that are not roughnav output, or if its records are unreadable. Writes nothing."""
    base = _nearest_existing(out)
    if not base.is_dir():
        inside = "" if base == out else f"cannot create the output folder {out}: "
        raise ConfigError(f"{inside}{base} is a file, not a folder; use another --out")
    old = read_own_json(out / CONFIG_FILE)
    if old is not None:
        record = _record(kind, config)
        if old != record:
            diff = _diff_keys(old, record) or ["kind"]
            shown = ", ".join(diff[:4]) + (", ..." if len(diff) > 4 else "")
            raise ConfigError(f"{out} holds results of a different configuration (differs in: "
                              f"{shown}); use another --out or delete the folder")
        sessions = read_own_json(out / PROVENANCE_FILE)
        if sessions is not None and not (isinstance(sessions, dict)
                                         and isinstance(sessions.get("sessions"), list)):
            raise ConfigError("is not roughnav's provenance record; it was left as it is: repair "
                              "or remove it, or use another --out",
                              where=str(out / PROVENANCE_FILE))
        return True
    if out.exists() and any(not _lock_file(p) for p in out.iterdir()):
        raise ConfigError(f"{out} exists and is not a roughnav output folder (no {CONFIG_FILE});"
                          " use another --out")
    return False


def _lock_file(p: Path) -> bool:
    """Only the lock file (a regular file, not a link) may be in a folder before config.json."""
    return p.name == LOCK_FILE and p.is_file() and not p.is_symlink()


@contextlib.contextmanager
def folder_lock(out: Path, *, wait: bool = False) -> Iterator[None]:
    """Hold an exclusive lock on the output folder (``.roughnav.lock``, ``flock``) while writing
    into it: a second roughnav process on the same folder is refused instead of racing the
    first (``wait``: it waits its turn instead, for a short write of work already done). The
    kernel releases the lock when its holder dies, however it dies, so a killed run never leaves
    the folder locked. Creates the folder."""
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise OutputError(describe_os_error(err, "cannot create the output folder"),
                          errno=err.errno) from None
    try:
        import fcntl
    except ImportError:  # not POSIX: no lock
        yield
        return
    path = out / LOCK_FILE
    try:
        fd = os.open(path, os.O_RDWR | os.O_CREAT | _NOFOLLOW | getattr(os, "O_CLOEXEC", 0),
                     0o666)
    except OSError as err:
        if err.errno == errno.ELOOP:
            raise OutputError("is a symbolic link; roughnav does not follow links in its output "
                              "folder: remove it", where=str(path)) from None
        raise OutputError(describe_os_error(err, "cannot create the lock file"),
                          errno=err.errno) from None
    try:
        if not stat.S_ISREG(os.fstat(fd).st_mode):
            raise OutputError("is not a regular file; remove it", where=str(path))
        try:
            # (a stop signal ends the wait: Python runs its handler between retries)
            fcntl.flock(fd, fcntl.LOCK_EX | (0 if wait else fcntl.LOCK_NB))
        except OSError as err:
            if err.errno in (errno.EWOULDBLOCK, errno.EAGAIN, errno.EACCES):
                raise ConfigError(f"{out} is in use by another roughnav process; wait for it to "
                                  "finish or use another --out") from None
            err.filename = str(path)
            raise OutputError(describe_os_error(err, "cannot lock the output folder"),
                              errno=err.errno) from None
        yield
    finally:
        os.close(fd)


def remove_temporaries(out: Path) -> int:
    """Delete what killed writes left behind in the folder and its subfolders (links are not
    followed). Call with the folder locked, and only on a folder whose config.json matches.
    Returns how many were deleted."""
    n = 0
    for folder, _, files in os.walk(out, followlinks=False):
        for name in files:
            p = Path(folder) / name
            if is_temporary(name) and stat.S_ISREG(os.lstat(p).st_mode):
                with contextlib.suppress(FileNotFoundError):
                    p.unlink()
                    n += 1
    return n


def prepare_folder(out: Path, kind: str, config: dict[str, Any], seeds: list[int]) -> bool:
    """:func:`check_folder`, then claim the folder: write config.json (if new), delete the
    temporaries of killed writes (if resuming) and add this session to provenance.json. Call it
    holding :func:`folder_lock`. Returns True when resuming."""
    resumed = check_folder(out, kind, config)
    if resumed:
        remove_temporaries(out)
    else:
        atomic_write_json(out / CONFIG_FILE, _record(kind, config))
    _add_session(out / PROVENANCE_FILE, seeds)
    return resumed


def _add_session(path: Path, seeds: list[int]) -> None:
    """provenance.json lists every session that wrote into the folder (a resumed folder may hold
    runs made by two versions of the code, or seeds added later; this says so)."""
    old = read_own_json(path)
    sessions = list(old["sessions"]) if old is not None else []
    atomic_write_json(path, {"sessions": [*sessions, provenance(seeds)]})

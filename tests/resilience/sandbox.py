"""Helpers for running the real command under conditions the operating system imposes: a full
disk, a read-only folder, a file-size limit.

Root may write anywhere, so a read-only folder or a small disk is made for real in a private
mount namespace (``unshare -m`` as root, ``unshare -r -m`` as another user where user namespaces
are allowed): a read-only bind mount, a tiny tmpfs. Without namespaces, a user who is not root
gets a folder made read-only with chmod, and the full disk is simulated (writes under the folder
fail with ENOSPC when they are flushed, as a full disk's do).
"""

from __future__ import annotations

import contextlib
import functools
import os
import shlex
import subprocess
import sys
import tempfile
from collections.abc import Iterator, Sequence
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
WAIT = 120  # s; only a guard against a hang, never reached by a working program


def command(args: Sequence[str]) -> list[str]:
    return [sys.executable, "-m", "roughnav", *args]


def run(cmd: Sequence[str], **kwargs) -> subprocess.CompletedProcess[str]:  # type: ignore[no-untyped-def]
    return subprocess.run(list(cmd), capture_output=True, text=True, timeout=WAIT, check=False,
                          **kwargs)


def roughnav(args: Sequence[str], **kwargs) -> subprocess.CompletedProcess[str]:  # type: ignore[no-untyped-def]
    return run(command(args), **kwargs)


def assert_one_line(res: subprocess.CompletedProcess[str], *fragments: str, code: int = 2) -> str:
    """Exit status ``code``, and stderr exactly one ``roughnav:`` line holding ``fragments``."""
    err = res.stderr
    assert res.returncode == code, (res.returncode, err[-2000:])
    assert err.count("\n") == 1 and err.startswith("roughnav: "), err[-2000:]
    for f in fragments:
        assert f in err, err
    return err


@functools.cache
def _namespace() -> tuple[str, ...] | None:
    """A prefix running a command in a private mount namespace where it may mount, or None."""
    candidates = [("unshare", "-m")] if os.geteuid() == 0 else []
    candidates.append(("unshare", "-r", "-m"))
    with tempfile.TemporaryDirectory() as d:
        for prefix in candidates:
            try:
                res = subprocess.run([*prefix, "sh", "-c", 'mount -t tmpfs -o size=4k tmpfs "$0"', d],
                                     capture_output=True, timeout=30, check=False)
            except (OSError, subprocess.SubprocessError):
                continue
            if res.returncode == 0:
                return prefix
    return None


def _in_namespace(prefix: tuple[str, ...], setup: list[str], cmd: Sequence[str]) -> list[str]:
    return [*prefix, "sh", "-c", " && ".join(setup) + ' && exec "$@"', "sh", *cmd]


@contextlib.contextmanager
def read_only(folders: Sequence[Path], cmd: Sequence[str]) -> Iterator[list[str]]:
    """``cmd`` made to run with ``folders`` read-only (for real, see the module docstring)."""
    prefix = _namespace()
    if prefix is not None:
        setup = []
        for f in folders:
            q = shlex.quote(str(f))
            setup += [f"mount --bind {q} {q}", f"mount -o remount,bind,ro {q}"]
        yield _in_namespace(prefix, setup, cmd)
        return
    if os.geteuid() == 0:
        pytest.fail("root can write anywhere: a read-only folder needs mount namespaces here")
    modes = {}
    for f in folders:
        for p in [f, *f.rglob("*")]:
            modes[p] = p.stat().st_mode
            p.chmod(modes[p] & ~0o222)
    try:
        yield list(cmd)
    finally:
        for p, mode in modes.items():
            p.chmod(mode)


# the fallback full disk: os.fsync of a file under FOLDER fails with ENOSPC (roughnav flushes
# every output before renaming it into place, as a full disk reports its refusal there)
_SIMULATED_FULL = """
import errno, os, sys
folder = os.path.realpath(sys.argv.pop(1))
real_fsync = os.fsync
def fsync(fd):
    if os.path.realpath(os.readlink(f"/proc/self/fd/{fd}")).startswith(folder + os.sep):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
    real_fsync(fd)
os.fsync = fsync
sys.argv[0] = "roughnav"
from roughnav.cli import main
main()
"""


def full_disk(folder: Path, size_kib: int, args: Sequence[str]) -> list[str]:
    """The command, with ``folder`` a file system of ``size_kib`` KiB (a tmpfs), or else with
    every flush of a file under it failing with ENOSPC."""
    prefix = _namespace()
    if prefix is not None:
        setup = [f"mount -t tmpfs -o size={size_kib}k tmpfs {shlex.quote(str(folder))}"]
        return _in_namespace(prefix, setup, command(args))
    return [sys.executable, "-c", _SIMULATED_FULL, str(folder), *args]

"""Output folders: the configuration they belong to, provenance, and refusal to mix results.

Every output folder holds ``config.json`` (the complete configuration that determines the numbers,
plus what kind of output it is) and ``provenance.json`` (package version, git revision, library
versions, seeds, command). A folder whose ``config.json`` differs from the new configuration is
refused, so results of two configurations are never mixed; a folder with the same configuration
is reused, and finished runs found in it are not run again (resume).
"""

from __future__ import annotations

import contextlib
import json
import os
import platform
import re
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path
from typing import IO, Any

from roughnav import __version__
from roughnav.errors import ConfigError
from roughnav.fileio import atomic_write_json

CONFIG_FILE = "config.json"
PROVENANCE_FILE = "provenance.json"
LOCK_FILE = ".roughnav.lock"
# the temporaries of roughnav.fileio's atomic writes: ".<name>.<8 random chars><suffix>", left
# behind only by a process that was killed (SIGKILL) in the middle of a write
_TEMPORARY = re.compile(r"^\..+\.[a-z0-9_]{8}(\.[A-Za-z0-9]+)?$")


def _git_revision() -> str | None:
    """The source tree's commit (with ``-dirty`` if it has changes), when it is a git checkout."""
    here = Path(__file__).resolve().parent
    try:
        rev = subprocess.run(["git", "rev-parse", "HEAD"], cwd=here, capture_output=True,
                             text=True, timeout=5, check=True).stdout.strip()
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"],
                               cwd=here, capture_output=True, text=True, timeout=5,
                               check=True).stdout.strip()
    except (OSError, subprocess.SubprocessError):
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
        "command": " ".join(os.path.basename(a) if i == 0 else a
                            for i, a in enumerate(sys.argv)),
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


def check_folder(out: Path, kind: str, config: dict[str, Any]) -> bool:
    """Can ``out`` take results of ``config``? True if it already holds this configuration
    (resume), False if it is new or empty. ConfigError if it holds another configuration or
    files that are not roughnav output. Writes nothing."""
    path = out / CONFIG_FILE
    if path.is_file():
        try:
            old = json.loads(path.read_text(encoding="utf-8"))
        except (OSError, UnicodeDecodeError, json.JSONDecodeError):
            raise ConfigError(f"{path} is unreadable; use another --out or delete the folder") \
                from None
        record = _record(kind, config)
        if old != record:
            diff = _diff_keys(old, record) or ["kind"]
            shown = ", ".join(diff[:4]) + (", ..." if len(diff) > 4 else "")
            raise ConfigError(f"{out} holds results of a different configuration (differs in: "
                              f"{shown}); use another --out or delete the folder")
        return True
    if out.exists() and (not out.is_dir() or any(not _ours(p) for p in out.iterdir())):
        raise ConfigError(f"{out} exists and is not a roughnav output folder (no {CONFIG_FILE});"
                          " use another --out")
    return False


def _ours(p: Path) -> bool:
    """The lock file, or a temporary left by a killed write (neither is a result)."""
    return p.name == LOCK_FILE or (p.is_file() and _TEMPORARY.match(p.name) is not None)


@contextlib.contextmanager
def folder_lock(out: Path) -> Iterator[None]:
    """Hold an exclusive lock on the output folder (``.roughnav.lock``, ``flock``) while writing
    into it: a second roughnav process on the same folder is refused instead of racing the
    first. The kernel releases the lock when its holder dies, however it dies, so a killed run
    never leaves the folder locked. Creates the folder."""
    out.mkdir(parents=True, exist_ok=True)
    try:
        import fcntl
    except ImportError:  # not POSIX: no lock
        yield
        return
    fh: IO[str] = open(out / LOCK_FILE, "a", encoding="utf-8")  # noqa: SIM115
    try:
        try:
            fcntl.flock(fh.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            raise ConfigError(f"{out} is in use by another roughnav process; wait for it to "
                              "finish or use another --out") from None
        yield
    finally:
        fh.close()


def remove_temporaries(out: Path) -> int:
    """Delete what killed writes left behind (call with the folder locked). Returns how many."""
    n = 0
    for p in sorted(out.rglob(".*")):
        if p.name != LOCK_FILE and p.is_file() and _TEMPORARY.match(p.name):
            with contextlib.suppress(FileNotFoundError):
                p.unlink()
                n += 1
    return n


def prepare_folder(out: Path, kind: str, config: dict[str, Any], seeds: list[int]) -> bool:
    """:func:`check_folder`, then claim the folder: write config.json (if new), delete the
    temporaries of killed writes and add this session to provenance.json. Call it holding
    :func:`folder_lock`. Returns True when resuming."""
    resumed = check_folder(out, kind, config)
    remove_temporaries(out)
    if not resumed:
        atomic_write_json(out / CONFIG_FILE, _record(kind, config))
    _add_session(out / PROVENANCE_FILE, seeds)
    return resumed


def _add_session(path: Path, seeds: list[int]) -> None:
    """provenance.json lists every session that wrote into the folder (a resumed folder may hold
    runs made by two versions of the code; this says so)."""
    sessions: list[Any] = []
    if path.is_file():
        try:
            sessions = list(json.loads(path.read_text(encoding="utf-8"))["sessions"])
        except (OSError, UnicodeDecodeError, json.JSONDecodeError, KeyError, TypeError):
            sessions = []
    atomic_write_json(path, {"sessions": [*sessions, provenance(seeds)]})

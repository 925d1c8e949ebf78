"""Where numba keeps roughnav's compiled kernels, and matplotlib its font cache, when neither the
install nor the home folder is writable (a read-only image run as another user, ``nobody``, CI).

numba caches each ``cache=True`` kernel next to its source (``__pycache__``) or in the user's
cache folder (``~/.cache/numba``), and fails at import when it can write to neither; matplotlib
makes a new temporary folder at every start and says so on stderr. :func:`configure`, run by
``import roughnav`` before any kernel module loads, points both at a private folder of this user
in the temporary directory instead (created 0700; an existing one is used only if it is a real
folder of this user that no one else can write to), or else at a fresh temporary folder removed
at exit. Settings the user made (``NUMBA_CACHE_DIR``, ``MPLCONFIGDIR``) are left alone, and
nothing changes where the usual places are writable. Where nothing at all is writable (install,
home and every temporary folder read-only, as ``docker run --read-only``), roughnav's kernels are
compiled without a cache (:data:`CACHE_OFF`; slower starts) instead of failing.
"""

from __future__ import annotations

import atexit
import contextlib
import os
import shutil
import stat
import sys
import tempfile
from pathlib import Path

# the subpackages whose modules hold numba kernels compiled with cache=True
_KERNEL_PACKAGES = ("roughsets", "sim", "agents")

#: no folder can hold numba's cache: roughnav._numba then compiles the kernels uncached
CACHE_OFF = False


def _writable(folder: Path) -> bool:
    """Can a file be created in ``folder`` (made if missing)? numba's own test."""
    try:
        folder.mkdir(parents=True, exist_ok=True)
        tempfile.TemporaryFile(dir=folder).close()
    except OSError:
        return False
    return True


def _home_cache(kind: str) -> Path:
    """The per-user place numba (``cache``) or matplotlib (``config``) would use."""
    if sys.platform == "darwin":
        return Path.home() / ("Library/Caches/numba" if kind == "cache" else ".matplotlib")
    if kind == "cache":
        return Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "numba"
    return Path(os.environ.get("XDG_CONFIG_HOME") or Path.home() / ".config") / "matplotlib"


def _private_folder(name: str) -> Path:
    """``<tmp>/roughnav-<uid>/<name>``, this user's alone; or a fresh temporary folder (removed
    at exit) when that one cannot be made or is not safely this user's."""
    base = Path(tempfile.gettempdir()) / f"roughnav-{os.getuid()}"
    try:
        with contextlib.suppress(FileExistsError):
            os.mkdir(base, 0o700)
        st = os.lstat(base)
        if stat.S_ISDIR(st.st_mode) and st.st_uid == os.getuid() and not st.st_mode & 0o022:
            folder = base / name
            folder.mkdir(mode=0o700, exist_ok=True)
            if not folder.is_symlink() and _writable(folder):
                return folder
    except OSError:
        pass
    fresh = Path(tempfile.mkdtemp(prefix=f"roughnav-{name}-"))
    atexit.register(shutil.rmtree, fresh, ignore_errors=True)
    return fresh


def configure() -> None:
    """Set ``NUMBA_CACHE_DIR`` and ``MPLCONFIGDIR`` when (and only when) numba and matplotlib would
    have nowhere to write. Worker processes inherit the settings."""
    if sys.platform == "win32" or not hasattr(os, "getuid"):
        return
    global CACHE_OFF
    here = Path(__file__).resolve().parent
    if "NUMBA_CACHE_DIR" not in os.environ and not all(
            _writable(here / sub / "__pycache__") for sub in _KERNEL_PACKAGES) \
            and not _writable(_home_cache("cache")):
        try:
            folder = str(_private_folder("numba"))
        except OSError:  # no temporary folder is writable either ("No usable temporary ...")
            CACHE_OFF = True
            return
        os.environ["NUMBA_CACHE_DIR"] = folder
        config = sys.modules.get("numba.core.config")
        if config is not None:  # numba was imported first: its setting is read already
            config.CACHE_DIR = folder  # type: ignore[attr-defined]  # numba's untyped config module
    if "MPLCONFIGDIR" not in os.environ and "matplotlib" not in sys.modules \
            and not _writable(_home_cache("config")):
        with contextlib.suppress(OSError):  # nowhere at all: matplotlib manages without
            os.environ["MPLCONFIGDIR"] = str(_private_folder("matplotlib"))

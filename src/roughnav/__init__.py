"""roughnav: robot navigation learning with rough-set prior knowledge."""

from __future__ import annotations

__version__ = "0.1.0"

# before any module with numba kernels loads: a read-only install without a writable home must
# still find a cache folder
from roughnav import cachedirs as _cachedirs

_cachedirs.configure()

# the Nav-*-v0 ids are registered with gymnasium when (and only when) gymnasium is imported
from roughnav.sim import registration as _registration  # noqa: E402

_registration.register_when_gymnasium_loads()

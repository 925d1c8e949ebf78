"""roughnav: robot navigation learning with rough-set prior knowledge."""

from __future__ import annotations

__version__ = "0.1.0"

from roughnav.sim import registration as _registration  # noqa: F401  (registers Nav-*-v0 with gymnasium)

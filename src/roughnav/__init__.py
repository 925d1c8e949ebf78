"""roughnav: robot navigation learning with rough-set prior knowledge."""

from __future__ import annotations

__version__ = "0.1.0"

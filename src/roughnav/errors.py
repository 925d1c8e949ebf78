"""The one hierarchy of user-facing errors.

Every problem a user can cause (a malformed file, a wrong option, data the method cannot take)
raises a subclass of :class:`RoughnavError`. The CLI prints ``roughnav: error: <message>`` on one
line and exits with status 2; library users catch ``RoughnavError``.
"""

from __future__ import annotations


class RoughnavError(Exception):
    """Base of all user-facing errors. ``str(err)`` is a complete one-line message."""

    def __init__(self, message: str, *, where: str | None = None) -> None:
        self.message = message
        self.where = where
        super().__init__(f"{where}: {message}" if where else message)


class InputError(RoughnavError, ValueError):
    """Bad user data: a file or value that cannot be read or does not fit the method."""


class ConfigError(RoughnavError, ValueError):
    """A bad option or configuration value."""


class SearchLimitError(RoughnavError, RuntimeError):
    """An exact search would exceed its guard (too many candidates or too much time)."""

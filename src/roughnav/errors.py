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


def check_keys(cls: type, data: dict, where: str) -> None:
    """Refuse a key of ``data`` that is not a field of the dataclass ``cls`` (a typo in a config
    file must not be silently ignored)."""
    from dataclasses import fields

    known = {f.name for f in fields(cls)}
    for key in data:
        if key not in known:
            raise ConfigError(f"unknown key {key!r} (known: {', '.join(sorted(known))})", where=where)

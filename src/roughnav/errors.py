"""The one hierarchy of user-facing errors.

Every problem a user can cause (a malformed file, a wrong option, data the method cannot take)
raises a subclass of :class:`RoughnavError`, and so does an output the operating system refuses to
take (:class:`OutputError`: a full disk, a read-only folder, a file-size limit). The CLI prints
``roughnav: error: <message>`` on one line and exits with status 2; library users catch
``RoughnavError``.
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


class OutputError(RoughnavError, OSError):
    """The operating system refused an output (``errno`` is its error number), or an output
    place is not roughnav's to write (a symbolic link planted in an output folder)."""

    def __init__(self, message: str, *, where: str | None = None,
                 errno: int | None = None) -> None:
        super().__init__(message, where=where)
        self.errno = errno


# what to do about the refusals a user can fix
_OS_HINTS = {
    "ENOSPC": "the disk is full",
    "EDQUOT": "the disk quota is exhausted",
    "EFBIG": "a file-size limit such as ulimit -f",
    "ELOOP": "a symbolic link where roughnav does not follow links",
}


def describe_os_error(err: OSError, action: str | None = None) -> str:
    """One line for an OSError: ``<file>: [<action>: ]<reason> (<hint>)``."""
    import errno as errno_names

    reason = err.strerror or err.__class__.__name__
    name = errno_names.errorcode.get(err.errno or -1, "")
    hint = _OS_HINTS.get(name)
    if hint and hint.lower() != reason.lower():
        reason += f" ({hint})"
    text = f"{action}: {reason}" if action else reason
    where = err.filename if err.filename is not None else None
    if where is not None and err.filename2 is not None:
        where = f"{where} -> {err.filename2}"
    return f"{where}: {text}" if where is not None else text


def check_keys(cls: type, data: dict, where: str) -> None:
    """Refuse a key of ``data`` that is not a field of the dataclass ``cls`` (a typo in a config
    file must not be silently ignored)."""
    from dataclasses import fields

    known = {f.name for f in fields(cls)}
    for key in data:
        if key not in known:
            raise ConfigError(f"unknown key {key!r} (known: {', '.join(sorted(known))})", where=where)

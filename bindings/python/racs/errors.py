"""Exceptions carrying libracs status codes and their text."""
from __future__ import annotations

from . import _native


class RacsError(Exception):
    """A libracs call failed. ``status`` is the negative C code, ``name`` its symbol."""

    def __init__(self, status: int, context: str = ""):
        self.status = int(status)
        self.name = _native.lib.racs_status_name(self.status).decode()
        text = _native.lib.racs_strerror(self.status).decode()
        msg = f"{text} ({self.name})"
        super().__init__(f"{context}: {msg}" if context else msg)


def check(status: int, context: str = "") -> int:
    """Raise RacsError for a negative status; return it otherwise."""
    if status < 0:
        raise RacsError(status, context)
    return status


def strerror(status: int) -> str:
    return _native.lib.racs_strerror(int(status)).decode()

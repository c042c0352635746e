"""The lifecycle every class that owns a libracs handle shares."""
from __future__ import annotations

from . import _native


class Handle:
    """Owns one C handle in ``self._h``; subclasses name its destroy function.

    ``close()`` frees it (idempotent, like racs_X_destroy(NULL)); so do ``with``
    exit and garbage collection."""

    _destroy: str = ""   # e.g. "racs_peak_destroy"
    _h = None

    def close(self) -> None:
        h = getattr(self, "_h", None)
        if h:
            getattr(_native.lib, self._destroy)(h)
            self._h = None

    def __del__(self):
        self.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

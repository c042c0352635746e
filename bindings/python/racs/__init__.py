"""racs: Python bindings over libracs for lab scripts (ctypes + numpy)."""
from ._version import __version__
from . import _native
from .errors import RacsError, check, strerror
from .peak_fixed import FixedPeak, peakfx_find
from . import link
from .peak import PeakFinder, Peaks, detector_name, synth_frame, synth_profile
from . import peak


def library_version() -> str:
    """The version string of the loaded libracs."""
    return _native.lib.racs_version_string().decode()


__all__ = ["__version__", "library_version", "RacsError", "check", "strerror",
           "FixedPeak", "peakfx_find", "link",
           "PeakFinder", "Peaks", "detector_name", "synth_frame", "synth_profile", "peak"]

"""racs: Python bindings over libracs for lab scripts (ctypes + numpy)."""
from ._version import __version__
from . import _native
from .errors import RacsError, check, strerror
from . import pack
from .pack import (Config as PackConfig, Packer, Placement, PackSimulation, Rng, random_polygon,
                   random_rectangle, random_nugget, crucible_diameter_mm, cylinder_mask)


def library_version() -> str:
    """The version string of the loaded libracs."""
    return _native.lib.racs_version_string().decode()


__all__ = ["__version__", "library_version", "RacsError", "check", "strerror", "pack", "PackConfig", "Packer",
           "Placement", "PackSimulation", "Rng", "random_polygon", "random_rectangle", "random_nugget",
           "crucible_diameter_mm", "cylinder_mask"]

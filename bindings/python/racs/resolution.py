"""Resolution design calculator (racs/resolution.h; thesis eqs. 2-9, 2-10, appendix E).

>>> import racs, math
>>> w = racs.fov_width(254.0, math.radians(21))
>>> round(racs.resolution_z(w, math.radians(70), 500), 2)
1.07
"""
from __future__ import annotations

import ctypes

import numpy as np

from . import _native
from ._arrays import D, I, dp, pD
from .errors import check

_native.declare({
    "racs_resolution_fov_width": (I, [D, D, pD]),
    "racs_resolution_xy": (I, [D, I, pD]),
    "racs_resolution_z": (I, [D, D, I, pD]),
    "racs_resolution_max_alpha": (I, [D, I, D, pD]),
    "racs_resolution_z_perspective": (I, [D, D, D, pD]),
    "racs_resolution_blind_slope": (I, [D, pD]),
    "racs_resolution_sga": (I, [D, D, D, D, D, D, I, pD]),
})
_lib = _native.lib


def _one(fn, *args):
    out = ctypes.c_double()
    check(fn(*args, ctypes.byref(out)), fn.__name__)
    return out.value


def fov_width(distance, half_angle):
    return _one(_lib.racs_resolution_fov_width, distance, half_angle)


def resolution_xy(width, pixels):
    return _one(_lib.racs_resolution_xy, width, int(pixels))


def resolution_z(width, alpha, pixels):
    return _one(_lib.racs_resolution_z, width, alpha, int(pixels))


def max_alpha(width, pixels, dz):
    return _one(_lib.racs_resolution_max_alpha, width, int(pixels), dz)


def resolution_z_perspective(z, f_px, b):
    return _one(_lib.racs_resolution_z_perspective, z, f_px, b)


def blind_slope(alpha):
    return _one(_lib.racs_resolution_blind_slope, alpha)


def sga_design(H, depth_b, W, b, alpha1, alpha2, pixels) -> dict:
    out = np.empty(6)
    check(_lib.racs_resolution_sga(H, depth_b, W, b, alpha1, alpha2, int(pixels), dp(out)),
          "racs_resolution_sga")
    keys = ("xy_a", "xy_b", "z_a", "z_b", "alpha_near_corner", "alpha_far_corner")
    return dict(zip(keys, map(float, out)))

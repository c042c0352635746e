"""Height grids (racs/grid.h): NaN marks unknown cells.

A grid is a 2-D float64 array z[iy, ix] with cell (ix, iy) centred at
(x0 + ix*cell, y0 + iy*cell).

>>> import racs, numpy as np
>>> z, n = racs.grid_from_points([[0.2, 0.1, 5.0]], nx=2, ny=2, x0=0, y0=0, cell=1.0)
>>> float(z[0, 0]), bool(np.isnan(z[1, 1]))
(5.0, True)
"""
from __future__ import annotations

import ctypes

import numpy as np

from . import _native
from ._arrays import D, I, L, SZ, dp, grid, pD, pU8, rows, u8p, vec
from .errors import check

_pSZ = ctypes.POINTER(ctypes.c_size_t)
_pU32 = ctypes.POINTER(ctypes.c_uint32)
_native.declare({
    "racs_grid_from_points": (L, [pD, SZ, SZ, I, I, D, D, D, I, pD, _pU32]),
    "racs_grid_resample": (L, [pD, I, I, D, D, D, pD, I, I, D, D, D]),
    "racs_grid_patch": (L, [pD, I, I, D, D, D, pD, I, I, D, D, D]),
    "racs_grid_merge": (L, [pD, I, I, pD, I, I, I]),
    "racs_grid_fill_blind": (L, [pD, I, I, D, I, I, D, I]),
    "racs_grid_select_plane": (L, [pD, I, I, D, D, D, pD, I]),
    "racs_grid_select_points": (L, [pD, SZ, SZ, pD, I, pU8]),
    "racs_grid_band_points": (I, [pD, I, I, D, D, D, D, D, pD, SZ, SZ, _pSZ]),
    "racs_grid_fit_circle": (I, [pD, SZ, SZ, D, D, I, pD, pD, _pSZ, pU8]),
    "racs_grid_mask_circle": (L, [pD, I, I, D, D, D, D, D, D, I]),
    "racs_grid_count_known": (L, [pD, I, I]),
})
_lib = _native.lib
MODES = {"max": 0, "min": 1, "mean": 2}
BLIND = {"slope": 0, "vertical": 1}


def grid_from_points(xyz, nx, ny, x0, y0, cell=1.0, mode="max"):
    """Returns (z, count) arrays of shape (ny, nx)."""
    p = rows(xyz, 3, "xyz")
    z = np.empty((ny, nx))
    cnt = np.zeros((ny, nx), dtype=np.uint32)
    check(_lib.racs_grid_from_points(dp(p), 3, len(p), int(nx), int(ny), x0, y0, cell, MODES[mode], dp(z),
                                     cnt.ctypes.data_as(_pU32)), "grid_from_points")
    return z, cnt


def grid_resample(src, src_geom, dst_shape, dst_geom):
    """src_geom, dst_geom = (x0, y0, cell); dst_shape = (ny, nx)."""
    s = grid(src, "src")
    d = np.empty(dst_shape)
    check(_lib.racs_grid_resample(dp(s), s.shape[1], s.shape[0], *map(float, src_geom), dp(d),
                                  d.shape[1], d.shape[0], *map(float, dst_geom)), "grid_resample")
    return d


def grid_patch(map_z, map_geom, band, band_geom):
    """Patch band into map_z in place; returns cells updated."""
    if not (isinstance(map_z, np.ndarray) and map_z.dtype == np.float64 and map_z.flags.c_contiguous):
        raise TypeError("map_z must be a C-contiguous float64 array (it is updated in place)")
    b = grid(band, "band")
    return check(_lib.racs_grid_patch(dp(map_z), map_z.shape[1], map_z.shape[0], *map(float, map_geom),
                                      dp(b), b.shape[1], b.shape[0], *map(float, band_geom)), "grid_patch")


def grid_merge(a, b, mode="max"):
    out = grid(a).copy()
    bb = grid(b)
    check(_lib.racs_grid_merge(dp(out), out.shape[1], out.shape[0], dp(bb), bb.shape[1], bb.shape[0],
                               MODES[mode]), "grid_merge")
    return out


def grid_fill_blind(z, cell, alpha, axis=0, mode="slope", max_gap=0):
    """Returns (filled copy, cells filled)."""
    out = grid(z).copy()
    n = check(_lib.racs_grid_fill_blind(dp(out), out.shape[1], out.shape[0], cell, int(axis), BLIND[mode],
                                        alpha, int(max_gap)), "grid_fill_blind")
    return out, n


def grid_select_plane(z, x0, y0, cell, plane, side=-1):
    out = grid(z).copy()
    pl = vec(plane, 4)
    check(_lib.racs_grid_select_plane(dp(out), out.shape[1], out.shape[0], x0, y0, cell, dp(pl), int(side)),
          "grid_select_plane")
    return out


def select_points(xyz, plane, side=-1):
    p = rows(xyz, 3, "xyz")
    pl = vec(plane, 4)
    keep = np.zeros(len(p), dtype=np.uint8)
    check(_lib.racs_grid_select_points(dp(p), 3, len(p), dp(pl), int(side), u8p(keep)), "select_points")
    return keep.astype(bool)


def grid_band_points(z, x0, y0, cell, zlo, zhi):
    g = grid(z)
    n = ctypes.c_size_t()
    rc = _lib.racs_grid_band_points(dp(g), g.shape[1], g.shape[0], x0, y0, cell, zlo, zhi, None, 2, 0,
                                    ctypes.byref(n))
    if rc not in (0, -10):
        check(rc, "grid_band_points")
    xy = np.empty((n.value, 2))
    check(_lib.racs_grid_band_points(dp(g), g.shape[1], g.shape[0], x0, y0, cell, zlo, zhi, dp(xy), 2,
                                     n.value, ctypes.byref(n)), "grid_band_points")
    return xy


def fit_circle(xy, k_sigma=3.0, min_tol=0.0, max_iter=10):
    """Returns (cx, cy, r), rms, inlier mask."""
    p = rows(xy, 2, "xy")
    c = np.empty(3)
    rms = ctypes.c_double()
    m = ctypes.c_size_t()
    mask = np.zeros(len(p), dtype=np.uint8)
    check(_lib.racs_grid_fit_circle(dp(p), 2, len(p), k_sigma, min_tol, int(max_iter), dp(c),
                                    ctypes.byref(rms), ctypes.byref(m), u8p(mask)), "fit_circle")
    return tuple(map(float, c)), rms.value, mask.astype(bool)


def grid_mask_circle(z, x0, y0, cell, cx, cy, r, keep_inside=True):
    out = grid(z).copy()
    check(_lib.racs_grid_mask_circle(dp(out), out.shape[1], out.shape[0], x0, y0, cell, cx, cy, r,
                                     int(bool(keep_inside))), "grid_mask_circle")
    return out


def grid_count_known(z):
    g = grid(z)
    return check(_lib.racs_grid_count_known(dp(g), g.shape[1], g.shape[0]), "grid_count_known")

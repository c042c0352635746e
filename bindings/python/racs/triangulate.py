"""Triangulation (racs/triangulate.h): Models I-III and camera ray x laser plane.

>>> import racs, numpy as np
>>> xyz = np.array([[10.0, 5.0, 250.0]])
>>> uva, ok = racs.model2_project(651.3, 43.18, xyz)
>>> back, ok = racs.model2(651.3, 43.18, uva[0, 2], uva[:, :2])
>>> bool(np.allclose(back, xyz))
True
"""
from __future__ import annotations

import ctypes

import numpy as np

from . import _native
from ._handle import Handle
from ._arrays import D, I, L, P, SZ, dp, flat, opt, pD, pU8, rows, u8p, vec
from .camera import Camera
from .errors import check

_native.declare({
    "racs_triangulate_model1": (L, [D, D, D, D, D, pD, SZ, pD, SZ, SZ, pD, SZ, pD, pU8]),
    "racs_triangulate_model1_project": (L, [D, D, D, D, D, pD, SZ, SZ, pD, SZ, pD, SZ, pU8]),
    "racs_triangulate_model2": (L, [D, D, D, pD, SZ, SZ, pD, SZ, pU8]),
    "racs_triangulate_model2_project": (L, [D, D, pD, SZ, SZ, pD, SZ, pU8]),
    "racs_triangulate_model2_plane": (I, [D, D, pD]),
    "racs_triangulate_model3": (L, [D, D, D, D, pD, SZ, SZ, pD, SZ, pU8]),
    "racs_triangulate_model3_project": (L, [D, D, D, pD, SZ, SZ, pD, SZ, pU8]),
    "racs_triangulate_rayplane": (L, [pD, pD, SZ, SZ, pD, pD, SZ, pU8]),
    "racs_triangulate_galvo_plane": (I, [pD, pD, pD, D, D, D, D, D, pD]),
    "racs_triangulate_motion_offset": (I, [pD, D, D, D, pD]),
    "racs_rayplane_config_default": (None, []),  # returns a struct: C only
    "racs_rayplane_create": (I, [P, P, ctypes.POINTER(P)]),
    "racs_rayplane_create_simple": (I, [P, I, I, ctypes.POINTER(P)]),
    "racs_rayplane_destroy": (None, [P]),
    "racs_rayplane_points": (L, [P, pD, pD, SZ, SZ, pD, pD, SZ, pU8]),
    "racs_rayplane_profile": (L, [P, pD, pD, SZ, SZ, I, D, D, pD, pD, SZ, pU8]),
})
_lib = _native.lib


def _out(n, cols):
    return np.empty((n, cols)), np.zeros(n, dtype=np.uint8)


def model1(f1, f2, theta1, theta2, baseline, uv1, uv2):
    """Two cameras (appendix A): returns (xyz, skew |e|, valid)."""
    a, b = rows(uv1, 2, "uv1"), rows(uv2, 2, "uv2")
    if len(a) != len(b):
        raise ValueError("uv1 and uv2 must have the same length")
    xyz, ok = _out(len(a), 3)
    e = np.empty(len(a))
    check(_lib.racs_triangulate_model1(f1, f2, theta1, theta2, baseline, dp(a), 2, dp(b), 2, len(a),
                                       dp(xyz), 3, dp(e), u8p(ok)), "racs_triangulate_model1")
    return xyz, e, ok.astype(bool)


def model1_project(f1, f2, theta1, theta2, baseline, xyz):
    p = rows(xyz, 3, "xyz")
    uv1, ok = _out(len(p), 2)
    uv2 = np.empty((len(p), 2))
    check(_lib.racs_triangulate_model1_project(f1, f2, theta1, theta2, baseline, dp(p), 3, len(p),
                                               dp(uv1), 2, dp(uv2), 2, u8p(ok)))
    return uv1, uv2, ok.astype(bool)


def model2(f, b, alpha, uv):
    """eq. 2-8 for one laser angle: (u, v) relative to the principal point -> (xyz, valid)."""
    p = rows(uv, 2, "uv")
    xyz, ok = _out(len(p), 3)
    check(_lib.racs_triangulate_model2(f, b, alpha, dp(p), 2, len(p), dp(xyz), 3, u8p(ok)),
          "racs_triangulate_model2")
    return xyz, ok.astype(bool)


def model2_project(f, b, xyz):
    """Points -> (u, v, alpha) rows and valid."""
    p = rows(xyz, 3, "xyz")
    uva, ok = _out(len(p), 3)
    check(_lib.racs_triangulate_model2_project(f, b, dp(p), 3, len(p), dp(uva), 3, u8p(ok)))
    return uva, ok.astype(bool)


def model2_plane(b, alpha):
    pl = np.empty(4)
    check(_lib.racs_triangulate_model2_plane(b, alpha, dp(pl)), "racs_triangulate_model2_plane")
    return pl


def model3(f, d, l, theta, p):
    """eq. 2-11 (Rioux): sensor positions p at scanner angle theta -> (xz, valid)."""
    pp = flat(p)
    xz, ok = _out(len(pp), 2)
    check(_lib.racs_triangulate_model3(f, d, l, theta, dp(pp), 1, len(pp), dp(xz), 2, u8p(ok)),
          "racs_triangulate_model3")
    return xz, ok.astype(bool)


def model3_project(f, d, l, xz):
    p = rows(xz, 2, "xz")
    pt, ok = _out(len(p), 2)
    check(_lib.racs_triangulate_model3_project(f, d, l, dp(p), 2, len(p), dp(pt), 2, u8p(ok)))
    return pt, ok.astype(bool)


def rayplane(plane, xy, offset=None):
    """Normalised rays (x/z, y/z) meet the plane n.X = d (+ offset)."""
    pl = vec(plane, 4, "plane")
    p = rows(xy, 2, "xy")
    off = None if offset is None else vec(offset, 3, "offset")
    xyz, ok = _out(len(p), 3)
    check(_lib.racs_triangulate_rayplane(dp(pl), dp(p), 2, len(p), opt(off), dp(xyz), 3, u8p(ok)),
          "racs_triangulate_rayplane")
    return xyz, ok.astype(bool)


def galvo_plane(axis_point, axis_dir, n_ref, scale, cmd_zero, offset, max_mech, cmd):
    """The laser plane at a galvanometer command (optical = 2 x mechanical angle)."""
    a, w, n = vec(axis_point, 3), vec(axis_dir, 3), vec(n_ref, 3)
    pl = np.empty(4)
    check(_lib.racs_triangulate_galvo_plane(dp(a), dp(w), dp(n), scale, cmd_zero, offset, max_mech,
                                            cmd, dp(pl)), "racs_triangulate_galvo_plane")
    return pl


def motion_offset(direction, speed, t, t0=0.0):
    d = vec(direction, 3)
    out = np.empty(3)
    check(_lib.racs_triangulate_motion_offset(dp(d), speed, t, t0, dp(out)), "racs_triangulate_motion_offset")
    return out


class RayPlane(Handle):
    """Camera-bound ray-plane triangulator (distortion table + Newton refinement).

    lut_step_px=0 gives the exact (slow) path. The camera is copied: it may be
    closed afterwards.
    """
    _destroy = "racs_rayplane_destroy"

    def __init__(self, camera: Camera, lut_step_px: int = 4, refine_iters: int = 1):
        h = P()
        check(_lib.racs_rayplane_create_simple(camera.handle, int(lut_step_px), int(refine_iters),
                                               ctypes.byref(h)), "racs_rayplane_create")
        self._h = h



    def points(self, plane, uv, offset=None):
        pl = vec(plane, 4, "plane")
        p = rows(uv, 2, "uv")
        off = None if offset is None else vec(offset, 3, "offset")
        xyz, ok = _out(len(p), 3)
        check(_lib.racs_rayplane_points(self._h, dp(pl), dp(p), 2, len(p), opt(off), dp(xyz), 3, u8p(ok)),
              "racs_rayplane_points")
        return xyz, ok.astype(bool)

    def profile(self, plane, pos, axis="rows", start=0.0, step=1.0, offset=None):
        """One stripe position per row (axis='rows': u = pos[i], v = start + i*step) or column."""
        pl = vec(plane, 4, "plane")
        p = flat(pos)
        ax = {"rows": 0, "cols": 1}[axis]
        off = None if offset is None else vec(offset, 3, "offset")
        xyz, ok = _out(len(p), 3)
        check(_lib.racs_rayplane_profile(self._h, dp(pl), dp(p), 1, len(p), ax, start, step, opt(off),
                                         dp(xyz), 3, u8p(ok)), "racs_rayplane_profile")
        return xyz, ok.astype(bool)

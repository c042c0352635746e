"""Small numpy <-> ctypes helpers shared by the geometry modules."""
from __future__ import annotations

import ctypes

import numpy as np

P = ctypes.c_void_p
D = ctypes.c_double
I = ctypes.c_int
L = ctypes.c_long
SZ = ctypes.c_size_t
pD = ctypes.POINTER(ctypes.c_double)
pU8 = ctypes.POINTER(ctypes.c_uint8)


def rows(a, cols: int, name: str = "array") -> np.ndarray:
    """A C-contiguous float64 (n, cols) copy/view of a."""
    arr = np.ascontiguousarray(np.asarray(a, dtype=np.float64))
    if arr.ndim == 1 and arr.size == cols:
        arr = arr.reshape(1, cols)
    if arr.ndim != 2 or arr.shape[1] != cols:
        raise ValueError(f"{name} must have shape (n, {cols}), got {arr.shape}")
    return arr


def vec(a, n: int, name: str = "vector") -> np.ndarray:
    arr = np.ascontiguousarray(np.asarray(a, dtype=np.float64).reshape(-1))
    if arr.size != n:
        raise ValueError(f"{name} must have {n} elements")
    return arr


def flat(a) -> np.ndarray:
    return np.ascontiguousarray(np.asarray(a, dtype=np.float64).reshape(-1))


def grid(a, name: str = "grid") -> np.ndarray:
    arr = np.ascontiguousarray(np.asarray(a, dtype=np.float64))
    if arr.ndim != 2:
        raise ValueError(f"{name} must be 2-D (ny, nx)")
    return arr


def dp(a: np.ndarray):
    return a.ctypes.data_as(pD)


def u8p(a: np.ndarray):
    return a.ctypes.data_as(pU8)


def opt(a):
    """Pointer to an optional float64 array (None -> NULL)."""
    return None if a is None else dp(a)

"""Host <-> device vector layout: (x, z) pairs in 2D, (x, y, z, 0) quadruples in 3D."""

from __future__ import annotations

import numpy as np


def vec_width(dim: int) -> int:
    return 2 if dim == 2 else 4


def pack(a3: np.ndarray, dim: int, dtype: type) -> np.ndarray:
    out = np.zeros((a3.shape[0], vec_width(dim)), dtype=dtype)
    if dim == 2:
        out[:, 0], out[:, 1] = a3[:, 0], a3[:, 2]
    else:
        out[:, :3] = a3
    return out


def unpack(v: np.ndarray, dim: int) -> np.ndarray:
    out = np.zeros((v.shape[0], 3), dtype=v.dtype)
    if dim == 2:
        out[:, 0], out[:, 2] = v[:, 0], v[:, 1]
    else:
        out[:] = v[:, :3]
    return out


def pack_mat(m33: np.ndarray, dim: int, dtype: type) -> np.ndarray:
    """3x3 matrices to the device layout: 2D row-major (xx, xz, zx, zz); 3D 9 of 16."""
    if dim == 2:
        return np.ascontiguousarray(m33[:, [0, 0, 2, 2], [0, 2, 0, 2]], dtype=dtype)
    out = np.zeros((m33.shape[0], 16), dtype=dtype)
    out[:, :9] = m33.reshape(-1, 9)
    return out


def unpack_mat(m: np.ndarray, dim: int) -> np.ndarray:
    out = np.zeros((m.shape[0], 3, 3), dtype=np.float64)
    if dim == 2:
        out[:, 0, 0], out[:, 0, 2], out[:, 2, 0], out[:, 2, 2] = m[:, 0], m[:, 1], m[:, 2], m[:, 3]
        out[:, 1, 1] = 1.0
    else:
        out[:] = m[:, :9].reshape(-1, 3, 3)
    return out

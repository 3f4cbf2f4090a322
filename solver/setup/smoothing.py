"""The SPH smoothing kernel on the host, in double precision: the one copy of the formulas
that solver/device/kernels/common.cl evaluates on the device (the kernels get its
normalisation as the build define KERNEL_AD). Wendland C2 and the cubic spline, support 2h."""

from __future__ import annotations

import math

import numpy as np


def normalisation(kind: str, h: float, dim: int) -> float:
    """alpha_D, with W(r) = alpha_D f(r / h)."""
    if kind == "wendland":
        return 7.0 / (4.0 * math.pi * h * h) if dim == 2 else 21.0 / (16.0 * math.pi * h**3)
    return 10.0 / (7.0 * math.pi * h * h) if dim == 2 else 1.0 / (math.pi * h**3)


def w_fk(r: np.ndarray, h: float, dim: int, kind: str) -> tuple[np.ndarray, np.ndarray]:
    """W(r) and Fk(r), with grad W = Fk x."""
    q = r / h
    ad = normalisation(kind, h, dim)
    if kind == "wendland":
        w = np.where(q < 2, ad * (1 - q / 2) ** 4 * (2 * q + 1), 0.0)
        fk = np.where(q < 2, -5 * ad * (1 - q / 2) ** 3 / (h * h), 0.0)
    else:
        w = np.where(
            q < 1,
            ad * (1 - 1.5 * q**2 + 0.75 * q**3),
            np.where(q < 2, ad * 0.25 * (2 - q) ** 3, 0.0),
        )
        with np.errstate(divide="ignore", invalid="ignore"):
            fk = np.where(
                q < 1,
                ad * (-3 + 2.25 * q) / (h * h),
                np.where(q < 2, -0.75 * ad * (2 - q) ** 2 / (h * h * q), 0.0),
            )
    return w, fk

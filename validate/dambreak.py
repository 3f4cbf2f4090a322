"""The 2D dam break against Koshizuka & Oka (1996): the case at a chosen resolution and the
surge front from a results file. Shared by tests/fluid/test_dambreak.py and `make study`.

Reference data: validate/reference/koshizuka_oka_1996_front_exp.csv (T = t sqrt(2g/L),
Z = front / L).
"""

from __future__ import annotations

import math
from pathlib import Path

import h5py
import numpy as np

from schemas.case import Case
from validate.cases import case_variant
from validate.reference import koshizuka_oka_front

ROOT = Path(__file__).resolve().parent.parent
L, G = 0.146, 9.81


def dambreak_case(
    frac: int, t_end_nd: float, output_interval: float = 0.005, precision: str | None = None
) -> Case:
    """cases/dambreak2d.json at dp = L/frac (walls 3 layers, surfaces at x = 0, 4L, z = 0),
    run to T = t_end_nd."""
    d = case_variant("dambreak2d.json")
    dp = L / frac
    d["dp"] = dp
    d["lattice_origin"] = [dp / 2, 0.0, dp / 2]
    d["geometry"][1]["point"] = [-3 * dp, 0.0, -3 * dp]
    d["geometry"][1]["size"] = [4 * L + 6 * dp, 0.0, 0.45 + 3 * dp]
    d["time"] = {"end": t_end_nd / math.sqrt(2 * G / L) + 1e-3, "output_interval": output_interval}
    d["probes"] = []
    if precision:
        d["numerics"]["precision"] = precision
    return Case.model_validate(d)


def front(path: Path) -> tuple[np.ndarray, np.ndarray, list[int]]:
    """(T, Z, fluid count) per output step; the front is max x of the fluid + dp/2."""
    with h5py.File(path, "r") as f:
        r, dp = f["VTKHDF"], float(f.attrs["dp"])
        ts = r["Steps/Values"][:]
        z, nfluid = [], []
        for o, n in zip(r["Steps/PointOffsets"][:], r["NumberOfPoints"][:], strict=True):
            fl = r["PointData/type"][o : o + n] == 0
            z.append((r["Points"][o : o + n, 0][fl].max() + dp / 2) / L)
            nfluid.append(int(fl.sum()))
    return ts * math.sqrt(2 * G / L), np.asarray(z), nfluid


def experiment() -> tuple[np.ndarray, np.ndarray]:
    """Koshizuka & Oka's front: T, Z."""
    return koshizuka_oka_front()


def front_errors(t: np.ndarray, z: np.ndarray, t_max: float) -> np.ndarray:
    """Relative front error at the output times from the experiment's second point to t_max."""
    te, ze = experiment()
    sel = (t <= t_max) & (t >= te[1])
    return z[sel] / np.interp(t[sel], te, ze) - 1

"""Prescribed motions: the table and time series the motion kernels read (host, once)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from schemas.case import (
    Case,
    LinearMotion,
    RotationMotion,
    RotationSeries,
    SinusoidalRotation,
    TranslationSeries,
)
from solver.errors import CaseError

MO_STRIDE = 16  # reals per motion in the table (passed to motion.cl as a define)
MS_STRIDE = 10  # reals per motion's transform at one time (motion.cl's mstate, a define)
KIND = {
    "linear": 1,
    "rotation": 2,
    "rotation_sinusoidal": 3,
    "translation_series": 4,
    "rotation_series": 5,
}


@dataclass(frozen=True)
class MotionTable:
    table: np.ndarray  # (nmotions, MO_STRIDE)
    series: np.ndarray  # concatenated series rows
    motion_of_mk: dict[int, int]

    def per_particle(self, mk: np.ndarray) -> np.ndarray:
        """Motion index of each particle, -1 where its mk is fixed."""
        out = np.full(mk.shape, -1, dtype=np.int64)
        for m, k in self.motion_of_mk.items():
            out[mk == m] = k
        return out


def _load_series(
    mo: TranslationSeries | RotationSeries, k: int, base: Path | None, ncols: int
) -> np.ndarray:
    if mo.file is None:
        t = np.asarray(mo.times, dtype=float)
        v = np.asarray(mo.values, dtype=float).reshape(len(t), -1)
    else:
        path = Path(mo.file)
        if not path.is_absolute():
            path = (base or Path.cwd()) / path
        if not path.is_file():
            raise CaseError(f"motions[{k}].file: '{mo.file}' not found (looked at {path})")
        try:
            data = np.genfromtxt(path, delimiter=",", comments="#", skip_header=0)
            if np.isnan(data[0]).all():
                data = data[1:]  # a header line
        except ValueError as exc:
            raise CaseError(f"motions[{k}].file: '{mo.file}' is not a numeric CSV: {exc}") from exc
        data = np.atleast_2d(data)
        t, v = data[:, 0], data[:, 1:]
        if np.any(np.diff(t) <= 0):
            raise CaseError(f"motions[{k}].file: times in '{mo.file}' must increase strictly")
    if v.shape[1] < ncols:
        raise CaseError(f"motions[{k}]: {ncols} value column(s) needed, found {v.shape[1]}")
    return np.column_stack([t, v[:, :ncols]])


def build_motions(case: Case, base_dir: Path | None = None) -> MotionTable:
    rows, series, index = [], [], {}
    offset = 0
    for k, mo in enumerate(case.motions):
        row = np.zeros(MO_STRIDE)
        row[0] = KIND[mo.kind]
        row[1] = mo.start
        row[2] = mo.end if mo.end is not None else 1e30
        if hasattr(mo, "axis"):
            ax = np.asarray(mo.axis, dtype=float)
            row[3:6] = mo.axis_point
            row[6:9] = ax / np.linalg.norm(ax)
        if isinstance(mo, LinearMotion):
            row[9:12] = mo.velocity
        elif isinstance(mo, RotationMotion):
            row[9] = mo.rate
        elif isinstance(mo, SinusoidalRotation):
            row[9:12] = (mo.amplitude, mo.frequency, mo.phase)
        elif isinstance(mo, TranslationSeries):
            s = _load_series(mo, k, base_dir, len(mo.columns))
            full = np.zeros((len(s), 4))
            full[:, 0] = s[:, 0]
            for c, name in enumerate(mo.columns):
                full[:, 1 + "xyz".index(name)] = s[:, 1 + c]
            row[12:15] = (offset, len(full), 4)
            series.append(full.ravel())
            offset += full.size
        elif isinstance(mo, RotationSeries):
            s = _load_series(mo, k, base_dir, 1)
            if mo.angle_units == "degrees":
                s[:, 1] *= math.pi / 180.0
            row[12:15] = (offset, len(s), 2)
            series.append(s.ravel())
            offset += s.size
        rows.append(row)
        index[mo.mk] = k
    table = np.stack(rows) if rows else np.zeros((1, MO_STRIDE))
    ser = np.concatenate(series) if series else np.zeros(4)
    return MotionTable(table=table, series=ser, motion_of_mk=index)

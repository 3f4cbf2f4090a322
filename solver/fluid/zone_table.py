"""The inlet/outlet zone table the kernels read (fluid/kernels/inout.cl; columns
solver.device.layout.ZONE), built once from the case."""

from __future__ import annotations

import numpy as np

from schemas.case import Case
from schemas.inout import direction_vector, zone_depth
from solver.device.layout import ZONE, ZONE_DENSITY, ZONE_INPUT, ZONE_PROFILE, ZONE_VELOCITY


def zone_table(case: Case, rho0: float) -> tuple[np.ndarray, np.ndarray]:
    """The zone rows (ZONE columns) and the velocity series they point into: (times,
    values) pairs, flat."""
    rows, series = [], []
    for z in case.inout:
        axis, sign = direction_vector(z.direction)
        n = np.zeros(3)
        n[axis] = sign
        lo = np.array([min(a, b) for a, b in zip(z.face.min, z.face.max, strict=True)])
        hi = np.array([max(a, b) for a, b in zip(z.face.min, z.face.max, strict=True)])
        mid, half = 0.5 * (lo + hi), 0.5 * (hi - lo)
        half[axis] = 0.0
        if case.dimension == 2:
            half[1] = 0.0
        lo_b, hi_b = lo - 0.5 * case.dp, hi + 0.5 * case.dp
        lo_b[axis], hi_b[axis] = -1e30, 1e30  # the normal's axis: unbounded
        v, d = z.velocity, z.density
        off = len(series)
        if v.mode == "series":
            for t, u in zip(v.times, v.values, strict=True):
                series += [t, u]
        rows.append(
            ZONE.row(
                face=np.asarray(z.face.min, dtype=float),
                normal=n,
                lo=lo_b,
                hi=hi_b,
                depth=zone_depth(case, z),
                mid=mid,
                half=half,
                vmode=ZONE_VELOCITY[v.mode],
                profile=ZONE_PROFILE[v.profile],
                speed=v.speed,
                ramp=v.ramp,
                ser_off=off // 2,
                ser_len=len(v.times) if v.mode == "series" else 0,
                rmode=ZONE_DENSITY[d.mode],
                rho=d.value if d.value is not None else rho0,
                zsurf=d.free_surface_z if d.free_surface_z is not None else 0.0,
                refill=1.0 if z.refilling == "simple" else 0.0,
                input=ZONE_INPUT[z.input_treatment],
            )
        )
    table = np.stack(rows) if rows else np.zeros((1, ZONE.row_length))
    ser = np.asarray(series if series else [0.0, 0.0], dtype=float)
    return table, ser

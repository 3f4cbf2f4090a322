"""Whether a channel run's fluid keeps its volume (`python -m validate.fluid_volume RUN.h5
[--times T ...]`): per band of x, the fluid particles' number density n times dp^2 (1 for a
fluid that fills its space at rho0) and their mean x-velocity over the inflow's mean speed.

Why: the plain SPH continuity does not see the expansion of a sheared, disordered fluid
(docs/open-boundaries.md, "Fluid volume"). Where that happens the density stays rho0 while
the particles spread, so n dp^2 falls below 1 and, the channel passing the same volume,
the flow runs fast by the same factor. A run's output frames (VTKHDF PolyData, 2D in the
x-z plane) are all this reads; nothing of the run's own bookkeeping."""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

import h5py
import numpy as np

from solver.device.layout import T_FLUID

# FSI2's channel: bands from the inlet past the cylinder and flag to the outlet; the band
# holding them has their area taken off (the cylinder r = 0.05, the flag 0.35 x 0.02)
BANDS = ((0.0, 0.1), (0.1, 0.7), (0.7, 1.0), (1.0, 1.5), (1.5, 2.0), (2.0, 2.4))
HEIGHT = 0.41  # [m]
BODIES = (0.1, 0.7, math.pi * 0.05**2 + 0.35 * 0.02)  # the band (x0, x1) and their area


def frame(f: h5py.File, t: float) -> tuple[float, dict[str, np.ndarray]]:
    """The output frame nearest t: its time and the points, types and velocities."""
    g = f["VTKHDF"]
    times = g["Steps/Values"][:]
    s = int(np.argmin(np.abs(times - t)))
    o, k = int(g["Steps/PointOffsets"][s]), int(g["NumberOfPoints"][s])
    pdo = g["Steps/PointDataOffsets"]

    def col(name: str) -> np.ndarray:
        off = int(pdo[name][s])
        return g[f"PointData/{name}"][off : off + k]

    return float(times[s]), {
        "x": g["Points"][o : o + k],
        "type": col("type"),
        "velocity": col("velocity"),
    }


def bands(
    fr: dict[str, np.ndarray], dp: float, speed: float, bands_x=BANDS, height: float = HEIGHT
) -> list[dict[str, float]]:  # noqa: ANN001
    """Per band (x0, x1): n dp^2 over the channel's area in it (less the bodies' where
    BODIES says) and the fluid's mean x-velocity over `speed`."""
    x, fluid = fr["x"], fr["type"] == T_FLUID
    inside = fluid & (x[:, 2] > 0) & (x[:, 2] < height)
    out = []
    for x0, x1 in bands_x:
        m = inside & (x[:, 0] >= x0) & (x[:, 0] < x1)
        area = (x1 - x0) * height - (BODIES[2] if (x0, x1) == BODIES[:2] else 0.0)
        u = float(fr["velocity"][m, 0].mean()) / speed if m.any() and speed > 0 else math.nan
        out.append({"x0": x0, "x1": x1, "n_dp2": float(m.sum()) * dp * dp / area, "u_over_U": u})
    return out


def inflow_speed(case: dict, t: float) -> float:
    """The inlet's mean speed at t (its ramp 0.5 (1 - cos(pi t / ramp)) until `ramp`)."""
    v = case["inout"][0]["velocity"]
    ramp = float(v.get("ramp") or 0.0)
    s = float(v.get("speed", 0.0))
    return s if ramp <= 0 or t >= ramp else s * 0.5 * (1 - math.cos(math.pi * t / ramp))


def table(path: Path, times: list[float]) -> str:
    """A markdown table of bands() at each time in the run's results file."""
    with h5py.File(path, "r") as f:
        case = json.loads(str(f.attrs["case"]))
        dp = float(case["dp"])
        head = "| t [s] | fluid particles | " + " | ".join(
            f"x {a:g}-{b:g}: n dp^2, u/U" for a, b in BANDS
        )
        rows = [head + " |", "|" + "---|" * (len(BANDS) + 2)]
        for t in times:
            tf, fr = frame(f, t)
            cells = bands(fr, dp, inflow_speed(case, tf))
            n = int((fr["type"] == T_FLUID).sum())
            rows.append(
                f"| {tf:.2f} | {n} | "
                + " | ".join(f"{c['n_dp2']:.3f}, {c['u_over_U']:.3f}" for c in cells)
                + " |"
            )
    return "\n".join(rows)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("h5", type=Path, help="a run's results file (not a live one)")
    ap.add_argument("--times", type=float, nargs="+", default=[1.0, 2.0, 3.0, 4.0])
    a = ap.parse_args()
    print(table(a.h5, a.times))


if __name__ == "__main__":
    main()

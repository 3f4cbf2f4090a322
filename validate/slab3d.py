"""A small dam break against a flexible plate, in 2D and as a 3D slab periodic along y: the
3D coupling (fluid, St Venant-Kirchhoff body, the same DBC coupling as in 2D) checked against
the 2D plane-strain case it must reproduce, at a size CI can run.

The scene (x-z plane): a tank 0.4 m long, its floor and end walls 3 layers of fixed boundary
particles; a water column 0.1 m wide and 0.2 m high released at t = 0 (no gate); a plate
0.016 m thick and 0.1 m tall at x = 0.25 m, drawn 3 layers into the floor, which holds it
(DualSPHysics' way, as in its CaseDambreak2D_FSI). Plate: rho 1161.54 kg/m^3 (the seed's),
E 4e5 Pa, nu 0.3 (a lower Poisson ratio than the seed's 0.49 keeps the structure's sound
speed, and so the step, near the fluid's), hourglass 0.1. Fluid: the seed's numerics
(laminar nu 8.927e-7, Fourtakas diffusion 0.1, symplectic, Wendland), c0 20 m/s.

In 3D the same section is extruded over `layers` particle layers along y with periodicity.y
equal to their width, so the plate is infinitely wide (plane strain in effect), and coefh is
sqrt(2/3) so that h = coefh sqrt(dim) dp is the 2D case's h. `python -m validate.slab3d`
runs both and prints the plate tip's histories and their difference.
"""

from __future__ import annotations

import argparse
import math
import time
from pathlib import Path

import h5py
import numpy as np

from schemas.case import Case
from solver.run.runner import Runner

TANK_L, TANK_H = 0.4, 0.3
PLATE_X, PLATE_T, PLATE_H = 0.25, 0.016, 0.06
WALL_LAYERS = 3


def slab_case(
    dimension: int = 2,
    dp: float = 0.004,
    layers: int = 8,
    end: float = 0.3,
    precision: str = "single",
) -> Case:
    """The scene at dp; in 3D, `layers` particle layers along y, periodic."""
    w = WALL_LAYERS * dp
    width = layers * dp if dimension == 3 else 0.0
    y0, sy = (0.0, width - 0.5 * dp) if dimension == 3 else (-0.01, 0.02)

    def box(mk: int, role: str, x0: float, z0: float, sx: float, sz: float) -> dict:
        return {
            "shape": "box",
            "mk": mk,
            "role": role,
            "point": [x0, y0, z0],
            "size": [sx, sy, sz],
        }

    tip_y = 0.5 * width if dimension == 3 else 0.0
    d = {
        "name": f"slab{dimension}d",
        "dimension": dimension,
        "dp": dp,
        "coefh": 1.0 if dimension == 2 else math.sqrt(2.0 / 3.0),
        "constants": {"gravity": [0.0, 0.0, -9.81], "rho0": 997.0, "c0": 20.0, "gamma": 7.0},
        "geometry": [
            box(240, "fluid", 0.0, 0.0, 0.1, 0.2),
            box(1, "boundary", -w, -w, TANK_L + 2 * w, w - 0.5 * dp),  # floor
            box(3, "boundary", -w, 0.0, w - 0.5 * dp, TANK_H),  # end walls
            box(3, "boundary", TANK_L + 0.5 * dp, 0.0, w - 0.5 * dp, TANK_H),
            # the plate, drawn into the floor it is clamped in
            box(2, "boundary", PLATE_X, -w, PLATE_T, PLATE_H + w),
        ],
        "flexible_bodies": [
            {
                "mk": 2,
                "clamp_mks": [1],
                "density": 1161.54,
                "youngs_modulus": 4e5,
                "poisson_ratio": 0.3,
                "constitutive_model": "plane_strain" if dimension == 2 else "svk",
                "hourglass_factor": 0.1,
            }
        ],
        "numerics": {
            "kernel": "wendland",
            "viscosity": {"kind": "laminar", "nu": 8.927e-07},
            "density_diffusion": {"kind": "fourtakas", "delta": 0.1},
            "integrator": "symplectic",
            "cfl": 0.2,
            "precision": precision,
        },
        "time": {"end": end, "output_interval": end / 3},
        "probes": [
            {
                "kind": "body_point",
                "name": "plate_tip",
                "position": [PLATE_X + 0.5 * PLATE_T, tip_y, PLATE_H],
                "body_mk": 2,
                "interval": 0.002,
            },
            {
                "kind": "body_force",
                "name": "plate_force",
                "mk": 2,
                "moment_point": [PLATE_X + 0.5 * PLATE_T, tip_y, 0.0],
                "interval": 0.002,
            },
        ],
    }
    if dimension == 3:
        d["periodicity"] = {"y": width}
    return Case.model_validate(d)


def run(case: Case, out: Path) -> dict:
    """Run the case; the tip's time and x displacement, the force per unit width, the
    particle count, steps and wall time."""
    t0 = time.perf_counter()
    s = Runner(case, out, progress=False).run()
    wall = time.perf_counter() - t0
    with h5py.File(out, "r") as f:
        g, fg = f["probes/plate_tip"], f["probes/plate_force"]
        t, ux = g["time"][:], g["displacement"][:, 0]
        fx = fg["force"][:, 0]
    if case.dimension == 3:
        fx = fx / case.period(1)  # per unit width, as 2D's force is
    return {"t": t, "ux": ux, "fx": fx, "n": s.n_particles, "steps": s.steps, "wall": wall}


def compare(a: dict, b: dict) -> dict[str, float]:
    """The two tip histories on a's times: RMS and largest difference over the largest |ux|
    of a, and the largest |ux| of each."""
    ub = np.interp(a["t"], b["t"], b["ux"])
    peak = float(np.abs(a["ux"]).max())
    diff = ub - a["ux"]
    return {
        "rms": float(np.sqrt(np.mean(diff**2)) / peak),
        "max": float(np.abs(diff).max() / peak),
        "peak_a": peak,
        "peak_b": float(np.abs(b["ux"]).max()),
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--dp", type=float, default=0.004)
    ap.add_argument("--end", type=float, default=0.3)
    ap.add_argument("--layers", type=int, default=8)
    ap.add_argument("--out", default="results/validate")
    a = ap.parse_args()
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    r2 = run(slab_case(2, a.dp, end=a.end), out / "slab2d.h5")
    r3 = run(slab_case(3, a.dp, a.layers, a.end), out / "slab3d.h5")
    c = compare(r2, r3)
    for k, r in (("2D", r2), ("3D", r3)):
        print(f"{k}: {r['n']} particles, {r['steps']} steps, {r['wall']:.1f} s")
    print(
        f"tip ux: peak 2D {1e3 * c['peak_a']:.3f} mm, 3D {1e3 * c['peak_b']:.3f} mm; "
        f"3D - 2D RMS {100 * c['rms']:.2f}%, largest {100 * c['max']:.2f}% of the 2D peak"
    )
    for t in np.linspace(0, a.end, 7):
        print(
            f"t {t:.3f}: 2D {1e3 * np.interp(t, r2['t'], r2['ux']):+.3f} mm, "
            f"3D {1e3 * np.interp(t, r3['t'], r3['ux']):+.3f} mm"
        )


if __name__ == "__main__":
    main()

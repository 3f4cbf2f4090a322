"""The dam break's impact timing against the fluid's time step alone, with no structure.

CaseDambreak2D_FSI with its flexible plate turned into a fixed boundary (the same particles,
mk 2), run to 0.3 s at the case's CFL and at CFL / k, k = 3 being the dam break FSI's
sub-step count: the fluid's step is then close to that of the sub-cycled run and of the
single-rate run of validate.subcycling (the case's CFL and CFL / k). Reports when the front
reaches x = 0.55 m (a point probe 4 mm above the floor, kernel sum above 0.5), when the
force on the plate first exceeds 5 N/m, its peak, and the lag that best aligns the two force
histories: a lag of the fluid's step's own, with no structure in the scene.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import h5py
import numpy as np

from schemas.case import Case
from solver.run.runner import Runner
from solver.tools import CHECKOUT
from validate.subcycling_measure import best_lag

ROOT = CHECKOUT  # validate/notes/ -> the checkout (one home: solver/tools)
CASE = ROOT / "cases" / "dambreak2d_fsi.json"
WORK = ROOT / "results" / "validate"


def rigid_case(cfl: float, end: float) -> Case:
    d = json.loads(CASE.read_text())
    d.pop("flexible_bodies")
    d["probes"] = [p for p in d["probes"] if p["kind"] != "body_point"]
    d["probes"].append(
        {"kind": "point", "name": "front_055", "position": [0.55, 0.0, 0.004], "interval": 0.0005}
    )
    d["numerics"]["cfl"] = cfl
    d["time"] = {"end": end, "output_interval": 0.1}
    return Case.model_validate(d)


def timing(path: Path) -> dict[str, np.ndarray | float]:
    with h5py.File(path, "r") as f:
        t, fx = f["probes/plate_force/time"][:], f["probes/plate_force/force"][:, 0]
        tf, ks = f["probes/front_055/time"][:], f["probes/front_055/kernel_sum"][:]
        steps = json.loads(f.attrs["timing"])["steps"]
    return {
        "t": t,
        "fx": fx,
        "front": float(tf[np.argmax(ks > 0.5)]),
        "first": float(t[np.argmax(fx > 5.0)]),
        "peak": float(fx.max()),
        "peak_t": float(t[np.argmax(fx)]),
        "steps": steps,
    }


def lag(a: dict, b: dict) -> float:
    """The lag of b behind a (within 15 ms) that best aligns their forces from 0.22 s on."""
    return best_lag(a["t"], a["fx"], b["t"], b["fx"], 0.015, t0=0.22)[1]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--k", type=int, default=3, help="the finer run's CFL is the case's / k")
    ap.add_argument(
        "--also",
        default="",
        help="more CFLs, comma-separated (e.g. 0.19,0.21: how much a small "
        "change of the step moves the impact)",
    )
    ap.add_argument("--end", type=float, default=0.3)
    ap.add_argument(
        "--from-results",
        action="store_true",
        help="report from results/validate/dambreak2d_rigid_cfl*.h5",
    )
    a = ap.parse_args()
    WORK.mkdir(parents=True, exist_ok=True)
    cfl0 = json.loads(CASE.read_text())["numerics"]["cfl"]
    cfls = [cfl0, round(cfl0 / a.k, 4)] + [float(x) for x in a.also.split(",") if x]
    res = {}
    for cfl in cfls:
        out = WORK / f"dambreak2d_rigid_cfl{cfl:g}.h5"
        if not a.from_results:
            Runner(rigid_case(cfl, a.end), out, base_dir=CASE.parent, progress=False).run()
        res[cfl] = r = timing(out)
        print(
            f"cfl {cfl:g}: {r['steps']} steps; front at x = 0.55 m at {r['front']:.4f} s; "
            f"plate force above 5 N/m at {r['first']:.4f} s; peak {r['peak']:.0f} N/m at "
            f"{r['peak_t']:.4f} s",
            flush=True,
        )
    for cfl in cfls[1:]:
        print(
            f"force history of cfl {cfl0:g} behind cfl {cfl:g} by "
            f"{1e3 * lag(res[cfl], res[cfl0]):+.1f} ms (best alignment)"
        )


if __name__ == "__main__":
    main()

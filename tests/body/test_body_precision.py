"""Single precision resolves a slowly moving body far from the origin as double does.

The rolling tank's hanging flap (cases/rolling_tank_hanging.json, x = 0.30 m, dp = 1 mm,
E = 4 MPa, density 1900) hangs alone in air from the part of the lid near it, the lid held
still, released under gravity. Its per-step displacement (dt about 2.7e-6 s) is a few 1e-8 m,
the size of float32's spacing at 0.3 m; with positions rounded as plain floats the rounding fed
the flap's particle-scale modes (median |vx| 0.016 m/s by 0.02 s, 0.033 by 0.1 s; double
1e-4). Two bounds, neither tuned to the code:
- energy: released from rest, the flap's kinetic energy per unit mass can never exceed the
  static strain energy of the hanging bar, rho g^2 L^2 / (6 E) (the load's whole budget);
- the lateral motion: Poisson contraction moves the flap's sides at about
  nu * (rho g L / E) * (thickness / 2) / (quarter axial period), some 2e-4 m/s; single must
  stay within a few times that, as double does.
"""

from __future__ import annotations

import h5py
import numpy as np
import pytest

from schemas.case import Case
from solver.run.runner import Runner

from ..conftest import CASES, load_case_dict

END = 0.03


def _flap_in_air(precision: str) -> Case:
    d = load_case_dict("rolling_tank_hanging.json")
    d["geometry"] = [
        g for g in d["geometry"] if g["mk"] == 2 or (g["mk"] == 1 and g["point"][2] > 0.3)
    ]
    for g in d["geometry"]:
        if g["mk"] == 1:  # only the lid's part within reach of the flap's clamp
            g["point"][0], g["size"][0] = 0.28, 0.05
    d["motions"] = []
    d["numerics"] = {"integrator": "verlet", "cfl": 0.1, "precision": precision}
    d["probes"] = [p for p in d["probes"] if p["kind"] == "body_point"]
    d["time"] = {"end": END, "output_interval": 0.005}
    return Case.model_validate(d)


def _history(tmp_path, precision: str) -> tuple[np.ndarray, np.ndarray]:
    """(kinetic energy per unit mass, median |vx|) of the flap at each output."""
    out = tmp_path / f"flap_{precision}.h5"
    Runner(_flap_in_air(precision), out, base_dir=CASES, progress=False).run()
    ke, vx = [], []
    with h5py.File(out) as f:
        r = f["VTKHDF"]
        n = r["NumberOfPoints"][:]
        off = np.concatenate([[0], np.cumsum(n)])
        for k in range(1, len(n)):
            sl = slice(off[k], off[k + 1])
            v = r["PointData/velocity"][sl][r["PointData/mk"][sl] == 2]
            ke.append(0.5 * (v**2).sum(axis=1).mean())
            vx.append(np.median(np.abs(v[:, 0])))
    return np.asarray(ke), np.asarray(vx)


@pytest.mark.parametrize("precision", ["single", "double"])
def test_hanging_flap_in_air_stays_within_its_energy(tmp_path, precision: str) -> None:
    d = load_case_dict("rolling_tank_hanging.json")
    body = d["flexible_bodies"][0]
    length = 0.3485 - 0.0575  # the flap from the lid's clamp line to its tip
    budget = body["density"] * 9.81**2 * length**2 / (6 * body["youngs_modulus"])
    ke, vx = _history(tmp_path, precision)
    # measured over these 0.03 s: largest 5.83e-4 J/kg in single and in double alike (the
    # swing through equilibrium, just under the budget 6.45e-4); single before positions
    # got a low part: 1.15e-3
    assert ke.max() < budget, (ke, budget)
    # measured: largest 2.8e-4 m/s single, 8.1e-5 double; before the low part about 0.016
    assert vx.max() < 1e-3, vx

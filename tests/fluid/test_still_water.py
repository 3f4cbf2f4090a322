"""Still water: after settling, pressure is hydrostatic and the fluid is at rest.

Reference: p = rho0 g depth (hydrostatics); tolerance 3% at three depths, and the largest
fluid speed below 2% of sqrt(g H), as the foundation issue states. Both continuity
equations (numerics.continuity): the corrected one must keep a free surface's hydrostatics,
where the particles below it have part of a support (and those on it fall back to the plain
sum, fluid.cl).
"""

from __future__ import annotations

import math

import h5py
import numpy as np
import pytest

from schemas.case import Case
from solver.run.runner import Runner

from ..conftest import load_case_dict

H, G, RHO0 = 0.3, 9.81, 1000.0


@pytest.fixture(scope="module", params=["standard", "corrected"])
def still_water(tmp_path_factory, request) -> h5py.File:  # noqa: ANN001
    d = load_case_dict("still_water2d.json")
    d.setdefault("numerics", {})["continuity"] = request.param
    case = Case.model_validate(d)
    out = tmp_path_factory.mktemp("sw") / "still_water.h5"
    Runner(case, out, progress=False).run()
    return h5py.File(out, "r")


@pytest.mark.parametrize(
    "name,z", [("p_depth_075", 0.225), ("p_depth_150", 0.15), ("p_depth_225", 0.075)]
)
def test_hydrostatic_pressure(still_water: h5py.File, name: str, z: float) -> None:
    g = still_water["probes"][name]
    t, p = g["time"][:], g["pressure"][:]
    settled = p[t >= 1.0]
    assert len(settled) > 10
    expected = RHO0 * G * (H - z)
    assert abs(settled.mean() / expected - 1) < 0.03


def test_fluid_at_rest(still_water: h5py.File) -> None:
    r = still_water["VTKHDF"]
    off, n = r["Steps/PointOffsets"][-1], r["NumberOfPoints"][-1]
    assert r["Steps/Values"][-1] >= 1.0
    vel = r["PointData/velocity"][off : off + n]
    fluid = r["PointData/type"][off : off + n] == 0
    assert np.linalg.norm(vel[fluid], axis=1).max() < 0.02 * math.sqrt(G * H)


def test_free_surface_stays(still_water: h5py.File) -> None:
    lvl = still_water["probes"]["level_mid"]["elevation"][:]
    assert abs(lvl[-1] - H) < 0.5 * 0.01  # within half a particle spacing

"""Particle shifting in still water: a shifted tank stays still and its free surface stays.

Reference: hydrostatics, as tests/fluid/test_still_water.py (the same tank, the same
tolerances: pressure within 3% of rho0 g d, speeds below 2% of sqrt(g H)); the level within
half a dp of H. With free-surface detection off, shifting pushes the surface particles
outward (the concentration gradient there points into the fluid), which is why the
threshold exists: that run's surface rises by more than it does with detection on.
"""

from __future__ import annotations

import math

import h5py
import numpy as np
import pytest

from schemas.case import Case
from solver.run.runner import Runner

from ..conftest import load_case_dict

H, G, RHO0, DP = 0.3, 9.81, 1000.0, 0.01


def _run(tmp_path, threshold: float | None) -> h5py.File:
    d = load_case_dict("still_water2d.json")
    d["numerics"]["shifting"] = {
        "mode": "full",
        "coefficient": 2.0,
        "free_surface_threshold": threshold,
    }
    d["time"] = {"end": 1.5, "output_interval": 0.5}
    out = tmp_path / f"shift_{threshold}.h5"
    Runner(Case.model_validate(d), out, progress=False).run()
    return h5py.File(out, "r")


@pytest.fixture(scope="module")
def shifted(tmp_path_factory) -> h5py.File:
    return _run(tmp_path_factory.mktemp("shift"), 1.5)


def _last(f: h5py.File) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    r = f["VTKHDF"]
    o, m = r["Steps/PointOffsets"][-1], r["NumberOfPoints"][-1]
    fl = r["PointData/type"][o : o + m] == 0
    return (
        r["Points"][o : o + m][fl],
        r["PointData/velocity"][o : o + m][fl],
        r["PointData/density"][o : o + m][fl],
        r["PointData/id"][o : o + m][fl],
    )


def test_shifted_tank_stays_still(shifted: h5py.File) -> None:
    _, v, rho, _ = _last(shifted)
    assert np.linalg.norm(v, axis=1).max() < 0.02 * math.sqrt(G * H)
    for name, z in (("p_depth_075", 0.225), ("p_depth_150", 0.15), ("p_depth_225", 0.075)):
        g = shifted["probes"][name]
        p = g["pressure"][:][g["time"][:] >= 1.0]
        assert abs(p.mean() / (RHO0 * G * (H - z)) - 1) < 0.03
        assert p.std() < 0.03 * RHO0 * G * (H - z)  # density noise bounded


def test_shifted_free_surface_stays(shifted: h5py.File) -> None:
    lvl = shifted["probes"]["level_mid"]["elevation"][:]
    assert abs(lvl[-1] - H) < 0.5 * DP
    p, _, _, _ = _last(shifted)
    assert p[:, 2].max() < H + 0.5 * DP


def test_particles_move_under_shifting_only_where_asked(shifted: h5py.File, tmp_path) -> None:
    """Without free-surface detection the surface particles rise further than with it (the
    same particles in both runs: shifting moves particles, never makes or removes them)."""
    free = _run(tmp_path, None)
    p_on, _, _, id_on = _last(shifted)
    p_off, _, _, id_off = _last(free)
    top_on = p_on[:, 2].max()
    top_off = p_off[:, 2].max()
    assert top_off > top_on
    assert np.array_equal(np.sort(id_on), np.sort(id_off))

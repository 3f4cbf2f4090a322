"""validate/fluid_volume.py reads a fluid's number density and speed per band of x.

Reference: a lattice of spacing dp filling the channel has n dp^2 = 1 exactly (the lattice
cell-centred, so each band of whole cells holds (x1 - x0) H / dp^2 points); one particle in
ten removed from a band gives 0.9; a uniform speed over the inflow's gives their ratio."""

from __future__ import annotations

import h5py
import numpy as np
import pytest

from solver.device.layout import T_BOUND, T_FLUID
from validate.fluid_volume import bands, frame, inflow_speed

DP, H = 0.01, 0.41
BANDS = ((0.0, 0.5), (0.5, 1.0))


def _lattice() -> dict[str, np.ndarray]:
    xs = np.arange(DP / 2, 1.0, DP)
    zs = np.arange(DP / 2, H, DP)
    gx, gz = np.meshgrid(xs, zs, indexing="ij")
    x = np.stack([gx.ravel(), np.zeros(gx.size), gz.ravel()], 1)
    # a wall row outside the channel, which is not fluid
    wall = np.stack([xs, np.zeros(xs.size), np.full(xs.size, -DP / 2)], 1)
    pts = np.concatenate([x, wall])
    types = np.concatenate([np.full(len(x), T_FLUID), np.full(len(wall), T_BOUND)])
    vel = np.zeros_like(pts)
    vel[: len(x), 0] = 1.2
    return {"x": pts, "type": types.astype(np.int8), "velocity": vel}


def test_a_full_lattice_fills_its_bands() -> None:
    cells = bands(_lattice(), DP, 1.0, BANDS)
    for c in cells:
        assert c["n_dp2"] == pytest.approx(1.0, abs=1e-12)
        assert c["u_over_U"] == pytest.approx(1.2, rel=1e-12)


def test_a_thinned_band_reads_thin() -> None:
    fr = _lattice()
    fluid_in_second = np.flatnonzero((fr["type"] == T_FLUID) & (fr["x"][:, 0] >= 0.5))
    keep = np.ones(len(fr["x"]), bool)
    keep[fluid_in_second[::10]] = False
    fr = {k: v[keep] for k, v in fr.items()}
    first, second = bands(fr, DP, 1.0, BANDS)
    assert first["n_dp2"] == pytest.approx(1.0, abs=1e-12)
    assert second["n_dp2"] == pytest.approx(0.9, abs=1e-12)


def test_inflow_speed_follows_the_ramp() -> None:
    case = {"inout": [{"velocity": {"speed": 1.0, "ramp": 2.0}}]}
    assert inflow_speed(case, 1.0) == pytest.approx(0.5)
    assert inflow_speed(case, 3.0) == 1.0


def test_frame_reads_the_nearest_step(tmp_path) -> None:  # noqa: ANN001
    """Two steps of different sizes in the VTKHDF layout the runs write (docs/vtkhdf.md)."""
    a, b = _lattice(), {k: v[:100] for k, v in _lattice().items()}
    path = tmp_path / "run.h5"
    with h5py.File(path, "w") as f:
        g = f.create_group("VTKHDF")
        g["NumberOfPoints"] = [len(a["x"]), len(b["x"])]
        g["Points"] = np.concatenate([a["x"], b["x"]]).astype(np.float32)
        s = g.create_group("Steps")
        s["Values"] = [0.0, 0.05]
        s["PointOffsets"] = [0, len(a["x"])]
        pdo = s.create_group("PointDataOffsets")
        for name in ("type", "velocity"):
            g[f"PointData/{name}"] = np.concatenate([a[name], b[name]])
            pdo[name] = [0, len(a["x"])]
    with h5py.File(path, "r") as f:
        t, fr = frame(f, 0.04)
    assert t == 0.05
    np.testing.assert_array_equal(fr["type"], b["type"])
    np.testing.assert_allclose(fr["x"], b["x"].astype(np.float32))

"""Prescribed motion, evaluated on the device from the simulated time.

References: a rotation series is followed exactly at its nodes and linearly in between
(rotation of the reference position by the linearly interpolated angle, Rodrigues' formula);
a clamp translated slowly and rigidly carries its body with it, without stress.
"""

from __future__ import annotations

import math

import numpy as np

from schemas.case import Case
from solver.body.solver import BodySolver
from solver.fluid.solver import FluidSolver
from solver.setup.scene import build_scene

from ..conftest import clamp_block_dict, load_case_dict

TIMES = [0.0, 0.01, 0.02, 0.05]
ANGLES = [0.0, 8.0, 3.0, -5.0]  # degrees


def _rotated(x0: np.ndarray, angle: float, c: np.ndarray) -> np.ndarray:
    """Right-hand rotation about +y through c (x-z plane)."""
    r = x0 - c
    cs, sn = math.cos(angle), math.sin(angle)
    out = x0.copy()
    out[:, 0] = c[0] + r[:, 0] * cs + r[:, 2] * sn
    out[:, 2] = c[2] - r[:, 0] * sn + r[:, 2] * cs
    return out


def test_rotation_series_followed_at_nodes_and_between(ctx_factory) -> None:
    d = load_case_dict("still_water2d.json")
    d["probes"] = []
    c = np.array([0.2, 0.0, 0.0])
    d["motions"] = [
        {
            "kind": "rotation_series",
            "mk": 0,
            "times": TIMES,
            "values": ANGLES,
            "angle_units": "degrees",
            "axis_point": c.tolist(),
        }
    ]
    d["numerics"]["precision"] = "double"
    scene = build_scene(Case.model_validate(d))
    fs = FluidSolver(scene, ctx_factory().devices[0], "double")
    wall = ~scene.particles.fluid
    checked = 0
    st = fs.read_state()
    while st.time < 0.045:
        for _ in range(10):
            fs.step()
        st = fs.read_state()
        s = fs.snapshot()
        ids = s["id"]
        sel = wall[ids]
        ang = math.radians(float(np.interp(st.time, TIMES, ANGLES)))
        expect = _rotated(scene.particles.pos[ids[sel]], ang, c)
        np.testing.assert_allclose(s["pos"][sel], expect, atol=1e-9)
        # velocity: omega x r with omega = dtheta/dt about +y
        k = np.searchsorted(TIMES, st.time) - 1
        om = math.radians((ANGLES[k + 1] - ANGLES[k]) / (TIMES[k + 1] - TIMES[k]))
        r = s["pos"][sel] - c
        np.testing.assert_allclose(s["vel"][sel][:, 0], om * r[:, 2], atol=1e-9)
        np.testing.assert_allclose(s["vel"][sel][:, 2], -om * r[:, 0], atol=1e-9)
        checked += 1
    assert checked >= 5


def test_moving_clamp_carries_its_body_without_stress(ctx_factory) -> None:
    """A short, stiff plate held in a clamp block; the clamp moves 5 mm along x and 3 mm
    along z on a smooth ramp much slower than the plate's first mode (~300 Hz against a
    0.2 s ramp), so the body follows rigidly: displacement equal to the clamp's to 20 um (the
    undamped residual vibration left by the ramp measured 8 um, of a 5 mm move) and
    von Mises stress below 1e-3 E (what the ramp's inertia needs is ~1e-6 E)."""
    ts = np.linspace(0.0, 0.2, 201)
    ramp = 0.5 * (1 - np.cos(np.pi * ts / 0.2))
    d = clamp_block_dict([[0.005 * r, 0.0, 0.003 * r] for r in ramp], ts.tolist())
    scene = build_scene(Case.model_validate(d))
    sol = BodySolver(scene, ctx_factory().devices[0], "double")
    st = sol.read_state()
    while st.time < 0.25:
        for _ in range(500):
            sol.step()
        st = sol.read_state()
    assert not st.nan
    snap = sol.snapshot()
    expect = np.array([0.005, 0.0, 0.003])  # the ramp has ended: the full translation
    body = ~sol.model.clamp
    np.testing.assert_allclose(
        snap["displacement"][body], np.broadcast_to(expect, (int(body.sum()), 3)), atol=2e-5
    )
    assert snap["von_mises"][body].max() < 1e-3 * 1e6

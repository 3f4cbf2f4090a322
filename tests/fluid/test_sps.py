"""Laminar + SPS turbulence (numerics.viscosity kind laminar_sps; Dalrymple & Rogers 2006,
DualSPHysics' ViscoTreatment 2): the stress the kernels make from a known velocity field, the
scene that compiles it, and its checkpointed state."""

from __future__ import annotations

import numpy as np
import pyopencl as cl
import pytest

from schemas.case import Case
from solver.fluid.solver import FluidSolver
from solver.setup.scene import build_scene

GAMMA, DP, RHO0 = 2.0, 0.01, 1000.0


def _shear_box(dimension: int, kind: str = "laminar_sps") -> Case:
    """A fluid box periodic along x (and y in 3D), no gravity, no walls."""
    size = [0.2, 0.2 if dimension == 3 else 0.0, 0.2]
    d = {
        "dimension": dimension,
        "dp": DP,
        "lattice_origin": [DP / 2, DP / 2, DP / 2],
        "constants": {"gravity": [0, 0, 0], "rho0": RHO0, "c0": 10.0},
        "geometry": [{"shape": "box", "mk": 10, "role": "fluid", "point": [0, 0, 0], "size": size}],
        "numerics": {
            "precision": "double",
            "viscosity": {"kind": kind, "nu": 1e-6},
            "density_diffusion": {"kind": "none"},
        },
        "periodicity": {"x": 0.2, **({"y": 0.2} if dimension == 3 else {})},
        "domain": {"min": [0, 0, -0.05], "max": [0.2, 0.2 if dimension == 3 else 0, 0.25]},
        "time": {"end": 1.0, "output_interval": 1.0},
    }
    return Case.model_validate(d)


@pytest.mark.parametrize("dimension", [2, 3])
def test_uniform_shear_gives_the_smagorinsky_stress(ctx_factory, dimension: int) -> None:
    """u = (gamma z, 0, 0), gamma = 2 1/s, on the lattice at rest density, one interaction:
    away from the free top and bottom (2.5 h) the kernels' velocity gradient is gamma M in
    its xz slot (M the kernel gradient's discrete normalisation: measured 0.99224 in 2D and
    0.99746 in 3D at coefh 1, bounds 2%) and 0 elsewhere, and the stress is DualSPHysics':
    tau_xz / rho = (Cs dp)^2 |S| g_xz / rho with |S| = |g_xz| (S:S = g_xz^2 / 2), tau_xx =
    tau_zz (= tau_yy) = -(2/3) CI dp^2 |S|^2 / rho, to round-off against the gradient the
    kernel summed."""
    case = _shear_box(dimension)
    fs = FluidSolver(build_scene(case), ctx_factory().devices[0], "double")
    assert fs.spec.defines["VISCO_SPS"] == "1"
    q, n = fs.queue, fs.n
    snap = fs.snapshot()  # the current set, in its (sorted) order
    vel = np.zeros((n, 3))
    vel[:, 0] = GAMMA * snap["pos"][:, 2]
    cl.enqueue_copy(q, fs.current["vel"], fs._vec(vel))
    fs.sort()
    z = fs.sets[1 - fs.parity]
    fs.interact()
    nc = 3 if dimension == 2 else 6
    g = np.empty(nc * n)
    t = np.empty(nc * n)
    pos = np.empty((n, fs.vw))
    cl.enqueue_copy(q, g, fs.b["sps_grad"])
    cl.enqueue_copy(q, t, z["tau"])
    cl.enqueue_copy(q, pos, z["pos"], is_blocking=True)
    g, t = g.reshape(nc, n), t.reshape(nc, n)
    zpos = pos[:, -1] if dimension == 2 else pos[:, 2]
    h = fs.scene.h
    inner = (zpos > 2.5 * h) & (zpos < 0.2 - 2.5 * h)
    xz = 1 if dimension == 2 else 2  # the xz slot of each layout
    gxz = g[xz, inner]
    assert np.all(np.abs(gxz / GAMMA - 1) < 0.02), (gxz.min(), gxz.max())
    others = np.delete(g[:, inner], xz, axis=0)
    assert np.abs(others).max() < 1e-9 * GAMMA
    cs2, blin = (0.12 * DP) ** 2, 2.0 / 3.0 * 0.0066 * DP**2
    np.testing.assert_allclose(t[xz, inner], cs2 * np.abs(gxz) * gxz / RHO0, rtol=1e-12)
    diag = [0, 2] if dimension == 2 else [0, 3, 5]
    for k in diag:
        np.testing.assert_allclose(t[k, inner], -blin * gxz**2 / RHO0, rtol=1e-12)
    # against the analytic field: within the gradient's 2%, squared (measured 0.9845 and
    # 0.9949 of (Cs dp)^2 gamma^2 / rho)
    assert np.all(np.abs(t[xz, inner] / (cs2 * GAMMA**2 / RHO0) - 1) < 0.04)


def test_a_scene_without_sps_compiles_none_of_it(ctx_factory) -> None:
    fs = FluidSolver(build_scene(_shear_box(2, "laminar")), ctx_factory().devices[0], "double")
    assert "VISCO_SPS" not in fs.spec.defines
    assert "tau" not in fs.sets[0] and "sps_grad" not in fs.b


def test_sps_with_inout_zones_is_refused() -> None:
    from ..conftest import load_case_dict

    d = load_case_dict("channel_inout2d.json")
    d["numerics"]["viscosity"] = {"kind": "laminar_sps", "nu": 1e-6}
    with pytest.raises(ValueError, match="numerics.viscosity: laminar_sps with inlet/outlet"):
        Case.model_validate(d)

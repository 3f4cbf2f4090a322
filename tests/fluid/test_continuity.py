"""The corrected continuity (numerics.continuity "corrected", fluid.cl CONT_CORRECTED) gives
a linear velocity field's divergence exactly on a disordered particle arrangement, where
the plain SPH sum does not.

Reference: for u = A x, u_a - u_b = A (x_a - x_b) for every pair, so G = A M with
G = sum V_b (u_a - u_b) (x) grad W and M = sum V_b (x_a - x_b) (x) grad W, whatever the
arrangement: tr(G M^-1) = tr A, and drho/dt = -rho tr A to round-off. The plain sum, tr G,
equals -tr A only where M = -I: on a lattice, not on one jittered by a quarter dp, where
its largest error is 9.6% (2D) and 17% (3D) of |A| here (measured, PoCL, single precision,
2026-12-24; docs/open-boundaries.md, "Fluid volume"). The corrected one's is 1.4e-6 (2D)
and 3.4e-7 (3D): round-off. Bounds: corrected within 1e-4 |A|, plain off by more than
2e-2 |A| somewhere.
"""

from __future__ import annotations

import numpy as np
import pyopencl as cl
import pytest

from schemas.case import Case
from solver.fluid.solver import FluidSolver
from solver.setup.scene import build_scene

# a velocity gradient with divergence, shear and rotation (2D: x, z; 3D: x, y, z)
A2 = np.array([[0.3, 1.7], [-0.9, -0.1]])
A3 = np.array([[0.3, 1.1, -0.4], [0.5, -0.2, 0.8], [-0.9, 0.6, 0.1]])


def _block(dim: int, continuity: str) -> Case:
    dp = 0.01 if dim == 2 else 0.02
    side = 0.4
    size = [side, 0.0 if dim == 2 else side, side]
    wall = [-3 * dp, 0.0 if dim == 2 else -3 * dp, -3 * dp]
    faces = ["left", "right", "bottom", "top"] + ([] if dim == 2 else ["front", "back"])
    return Case.model_validate(
        {
            "dimension": dim,
            "dp": dp,
            "lattice_origin": [dp / 2, 0.0 if dim == 2 else dp / 2, dp / 2],
            "constants": {"gravity": [0.0, 0.0, 0.0], "rho0": 1000.0, "c0": 20.0},
            "geometry": [
                {"shape": "box", "mk": 10, "role": "fluid", "point": [0, 0, 0], "size": size},
                {
                    "shape": "box",
                    "mk": 0,
                    "role": "boundary",
                    "point": wall,
                    "size": [s + 6 * dp if s else 0.0 for s in size],
                    "fill": {"mode": "shell", "layers": 3, "faces": faces},
                },
            ],
            "numerics": {
                "viscosity": {"kind": "laminar", "nu": 1e-6},
                "density_diffusion": {"kind": "none"},
                "initial_density": "uniform",
                "continuity": continuity,
            },
            "time": {"end": 1.0, "output_interval": 1.0},
        }
    )


def _divergence_error(ctx_factory, dim: int, continuity: str) -> tuple[float, str]:  # noqa: ANN001
    """The largest |drho / rho + tr A| / |A| over fluid particles 3 h inside the block,
    after jittering the fluid by up to a quarter dp and giving it u = A x."""
    case = _block(dim, continuity)
    fs = FluidSolver(build_scene(case), ctx_factory().devices[0], "single")
    a = A2 if dim == 2 else A3
    data = fs.save_state()
    vw, real = fs.vw, fs.real
    pos = np.frombuffer(data["fluid/pos"].tobytes(), real).reshape(-1, vw).copy()
    vel = np.frombuffer(data["fluid/vel"].tobytes(), real).reshape(-1, vw).copy()
    code = np.frombuffer(data["fluid/code"].tobytes(), np.uint32)
    fluid = (code[: pos.shape[0]] & 3) == 0
    rng = np.random.default_rng(7)
    x = pos[:, :dim].astype(np.float64)
    x[fluid] += rng.uniform(-0.25, 0.25, (fluid.sum(), dim)) * case.dp
    pos[:, :dim] = x
    vel[:, :dim] = np.where(fluid[:, None], x @ a.T, 0.0)
    data["fluid/pos"] = np.frombuffer(pos.astype(real).tobytes(), np.uint8)
    data["fluid/vel"] = np.frombuffer(vel.astype(real).tobytes(), np.uint8)
    fs.load_state(data)
    fs.sort()  # as a step begins: the interaction reads the sorted set
    args = fs.interact_args(fs.parity)
    k = cl.Kernel(fs.program, "interact_fluid")
    k.set_args(*args)
    cl.enqueue_nd_range_kernel(fs.queue, k, fs.g_n, (fs.wg,))
    n = fs.read_state().n_active
    drho, rho = np.empty(fs.n, real), np.empty(fs.n, real)
    p, c = np.empty((fs.n, vw), real), np.empty(fs.n, np.uint32)
    for buf, arr in ((fs.b["drho"], drho), (args[3], rho), (args[1], p), (args[5], c)):
        cl.enqueue_copy(fs.queue, arr, buf, is_blocking=True)
    h = case.coefh * np.sqrt(dim) * case.dp
    side = 0.4
    inner = ((c[:n] & 3) == 0) & np.all((p[:n, :dim] > 3 * h) & (p[:n, :dim] < side - 3 * h), 1)
    assert inner.sum() > 50
    err = np.abs(drho[:n][inner] / rho[:n][inner] + np.trace(a)) / np.abs(a).max()
    return float(err.max()), fs.spec.defines.get("CONT_CORRECTED", "0")


@pytest.mark.parametrize("dim", [2, 3])
def test_corrected_continuity_is_exact_for_a_linear_velocity(ctx_factory, dim: int) -> None:
    err, define = _divergence_error(ctx_factory, dim, "corrected")
    assert define == "1"
    assert err < 1e-4, f"corrected: {err:.2e} of |A|"


@pytest.mark.parametrize("dim", [2, 3])
def test_plain_continuity_misses_it_on_a_disordered_arrangement(ctx_factory, dim: int) -> None:
    """What the correction is for: the plain sum is off there (and a scene that does not ask
    for the correction compiles none of it)."""
    err, define = _divergence_error(ctx_factory, dim, "standard")
    assert define == "0"
    assert err > 2e-2, f"plain: {err:.2e} of |A|"

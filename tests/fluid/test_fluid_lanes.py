"""The fluid interaction taken 8 neighbours at a time (SIMD lanes, what CPU devices build)
equals the one taking them one at a time (what GPUs build), on the same state.

Reference: the two builds of solver/fluid/kernels/fluid.cl compute the same sums; only the order in
which each particle adds its neighbours' terms differs (8 partial sums, added at the end).
So they agree to the round-off of that reordering: measured on PoCL at most 2.5e-6 (single,
the 3D scene) and 3.2e-15 (double) of the largest acceleration or density rate over these
scenes; the bounds below are 1e-5 and 5e-14. Lanes that read the wrong component (x and z
velocities swapped, tried) fail it at 0.11 of the largest acceleration. CI has no GPU, so
this test is what keeps the GPUs' build right.

Each build's second-pass kernel (interact_fluid_nodt, a symplectic step's corrector pass)
must give the same accelerations and density rates bit for bit, and leave the time-step
limits as they were: the step's dt was reduced from the first pass.
"""

from __future__ import annotations

import numpy as np
import pyopencl as cl
import pytest

from schemas.case import Case
from solver.body.model import build_bodies
from solver.coupling.solver import CoupledSolver
from solver.device.programs import build_program
from solver.fluid.solver import FluidSolver
from solver.setup.scene import build_scene

from ..conftest import CASES, load_case_dict

TOL = {"single": 1e-5, "double": 5e-14}


def _dambreak(
    gravity: list[float] | None = None, case: dict | None = None, **numerics: object
) -> Case:
    d = load_case_dict("dambreak2d.json")
    d["dp"] = 0.146 / 20
    d["lattice_origin"] = [d["dp"] / 2, 0.0, d["dp"] / 2]
    d["numerics"].update(numerics)
    if gravity is not None:
        d["constants"]["gravity"] = gravity
    d.update(case or {})
    return Case.model_validate(d)


def _dambreak3d() -> Case:
    return Case.model_validate(
        {
            "dimension": 3,
            "dp": 0.01,
            "lattice_origin": [0.005, 0.005, 0.005],
            "constants": {"gravity": [0, 0, -9.81], "rho0": 1000, "coefsound": 20},
            "geometry": [
                {
                    "shape": "box",
                    "mk": 10,
                    "role": "fluid",
                    "point": [0, 0, 0],
                    "size": [0.1, 0.08, 0.16],
                },
                {
                    "shape": "box",
                    "mk": 0,
                    "role": "boundary",
                    "point": [-0.02, -0.02, -0.02],
                    "size": [0.34, 0.12, 0.22],
                    "fill": {
                        "mode": "shell",
                        "layers": 2,
                        "faces": ["left", "right", "bottom", "front", "back"],
                    },
                },
            ],
            "numerics": {
                "viscosity": {"kind": "laminar", "nu": 1e-6},
                "density_diffusion": {"kind": "molteni", "delta": 0.1},
            },
            "time": {"end": 1.0, "output_interval": 1.0},
        }
    )


def _pass(fs: FluidSolver, lanes: int, kernel: str = "interact_fluid") -> dict[str, np.ndarray]:
    """One interaction pass of the `lanes` build on the solver's current state."""
    prog = build_program(fs.ctx, fs.spec.for_device(fs.device, lanes))
    k = cl.Kernel(prog, kernel)
    k.set_args(*fs.interact_args(fs.parity))
    cl.enqueue_nd_range_kernel(fs.queue, k, fs.g_n, (fs.wg,))
    n, out = fs.read_state().n_active, {}
    names = [("ace", (fs.n, fs.vw)), ("drho", (fs.n,)), ("dtlim", (fs.n,))]
    if "shift" in fs.b:  # a shifted scene's concentration gradients (fluid.cl)
        names.append(("shift", (fs.n, fs.vw)))
    for name, shape in names:
        a = np.empty(shape, fs.real)
        cl.enqueue_copy(fs.queue, a, fs.b[name], is_blocking=True)
        out[name] = a[:n].astype(np.float64)
    if "sps_grad" in fs.b:  # SPS: the velocity gradients (component-major, fluid.cl)
        g = np.empty(fs.b["sps_grad"].size // np.dtype(fs.real).itemsize, fs.real)
        cl.enqueue_copy(fs.queue, g, fs.b["sps_grad"], is_blocking=True)
        out["sps_grad"] = g.reshape(-1, fs.n)[:, :n].T.astype(np.float64)
    return out


def _compare(fs: FluidSolver, precision: str) -> None:
    fs.sort()  # the tables and the set the next interaction reads, as a step begins
    one, eight = _pass(fs, 1), _pass(fs, 8)
    for name in one:
        scale = np.abs(one[name]).max()
        assert scale > 0, name
        err = np.abs(eight[name] - one[name]).max() / scale
        assert err < TOL[precision], f"{name}: {err:.2e} of the largest value"
    for lanes, full in ((1, one), (8, eight)):
        cl.enqueue_fill_buffer(
            fs.queue, fs.b["dtlim"], fs.real(-1), 0, fs.n * np.dtype(fs.real).itemsize
        )
        second = _pass(fs, lanes, "interact_fluid_nodt")
        for name in [k for k in full if k != "dtlim"]:
            np.testing.assert_array_equal(second[name], full[name], err_msg=f"{lanes}: {name}")
        assert (second["dtlim"] == -1).all(), f"{lanes}: the second pass wrote dtlim"


@pytest.mark.parametrize(
    ("precision", "numerics"),
    [
        ("single", {}),  # Wendland, artificial viscosity, Fourtakas
        ("double", {}),
        (
            "single",
            {
                "kernel": "cubic",
                "viscosity": {"kind": "laminar", "nu": 1e-6},
                "density_diffusion": {"kind": "molteni", "delta": 0.1},
            },
        ),
        (
            "double",
            {
                "kernel": "cubic",
                "viscosity": {"kind": "laminar", "nu": 1e-6},
                "density_diffusion": {"kind": "molteni", "delta": 0.1},
            },
        ),
        ("single", {"viscosity": {"kind": "laminar_sps", "nu": 1e-6}}),
        ("double", {"viscosity": {"kind": "laminar_sps", "nu": 1e-6}}),
        ("single", {"shifting": {"mode": "full", "free_surface_threshold": 1.5}}),
        ("double", {"shifting": {"mode": "no_boundaries"}}),
        # the corrected continuity, with full shifting's div r taken from its sums
        ("single", {"continuity": "corrected", "shifting": {"mode": "full"}}),
        ("double", {"continuity": "corrected"}),
    ],
)
def test_lanes_equal_one_by_one_2d(ctx_factory, precision: str, numerics: dict) -> None:
    fs = FluidSolver(build_scene(_dambreak(**numerics)), ctx_factory().devices[0], precision)
    for _ in range(200):  # the column falls and spreads: velocities and a free surface
        fs.step()
    _compare(fs, precision)


@pytest.mark.parametrize("slip", ["no_slip", "free_slip"])
def test_lanes_equal_one_by_one_mdbc(ctx_factory, slip: str) -> None:
    """mDBC walls: the neighbours' velocities come from vseen (mdbc.cl)."""
    case = _dambreak(case={"boundary_conditions": [{"mks": [0], "slip": slip}]})
    fs = FluidSolver(build_scene(case), ctx_factory().devices[0], "single")
    assert fs.spec.defines["MDBC"] == "1"
    for _ in range(200):
        fs.step()
    _compare(fs, "single")


def test_lanes_equal_one_by_one_periodic_3d(ctx_factory) -> None:
    """Periodic along x and y with an mDBC floor: a column half the period wide collapses
    both ways and meets itself across the wrap, so that neighbour scans wrap (cells.cl).
    (A uniform layer drifting sideways instead has accelerations far below its pressure
    terms, and their cancellation, not the lanes, sets the difference there: 3e-4.)"""
    d = _dambreak3d().model_dump()
    d["geometry"][1] = {
        **d["geometry"][1],
        "point": [0.0, 0.0, -0.02],
        "size": [0.1, 0.1, 0.22],
        "fill": {"mode": "shell", "layers": 2, "faces": ["bottom"]},
    }
    d["geometry"][0]["size"] = [0.05, 0.1, 0.16]
    d["periodicity"] = {"x": 0.1, "y": 0.1}
    d["boundary_conditions"] = [{"mks": [0]}]
    d["initial_velocities"] = [{"mk": 10, "velocity": [0.3, 0.2, 0.0]}]
    fs = FluidSolver(build_scene(Case.model_validate(d)), ctx_factory().devices[0], "single")
    assert fs.spec.defines["PERIODIC_X"] == fs.spec.defines["PERIODIC_Y"] == "1"
    for _ in range(100):
        fs.step()
    _compare(fs, "single")


def test_lanes_equal_one_by_one_tilted_gravity(ctx_factory) -> None:
    """Gravity with an x component: Fourtakas' hydrostatic term takes its general form
    (GRAVITY_VERTICAL 0)."""
    fs = FluidSolver(
        build_scene(_dambreak(gravity=[2.0, 0.0, -9.6])), ctx_factory().devices[0], "single"
    )
    assert fs.spec.defines["GRAVITY_VERTICAL"] == "0"
    for _ in range(200):
        fs.step()
    _compare(fs, "single")


@pytest.mark.parametrize(
    ("precision", "continuity"),
    [("single", "standard"), ("double", "standard"), ("single", "corrected")],
)
def test_lanes_equal_one_by_one_3d(ctx_factory, precision: str, continuity: str) -> None:
    d = _dambreak3d().model_dump()
    d["numerics"]["continuity"] = continuity
    fs = FluidSolver(build_scene(Case.model_validate(d)), ctx_factory().devices[0], precision)
    for _ in range(100):
        fs.step()
    _compare(fs, precision)


def test_lanes_equal_one_by_one_3d_sps(ctx_factory) -> None:
    """Laminar + SPS in 3D: six stress components read 8 neighbours at a time (TAU_NB)."""
    d = _dambreak3d().model_dump()
    d["numerics"]["viscosity"] = {"kind": "laminar_sps", "nu": 1e-6}
    fs = FluidSolver(build_scene(Case.model_validate(d)), ctx_factory().devices[0], "single")
    assert fs.spec.defines["VISCO_SPS"] == "1"
    for _ in range(100):
        fs.step()
    _compare(fs, "single")


def test_lanes_equal_one_by_one_coupled(ctx_factory) -> None:
    """The dam break FSI: a moving gate, the plate as moving boundary particles that take
    the fluid's force (scaled by m_f / m_s)."""
    scene = build_scene(Case.model_validate(load_case_dict("dambreak2d_fsi.json")), CASES)
    sol = CoupledSolver(scene, ctx_factory().devices[0], "single", build_bodies(scene))
    for _ in range(100):
        sol.step()
    _compare(sol.fluid, "single")

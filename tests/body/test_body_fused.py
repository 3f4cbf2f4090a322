"""The fused structure step (body_fused.cl: whole symplectic steps in one work-group,
many per launch) against the step as separate kernels (body.cl, reduce.cl, motion.cl).
Both run the same per-particle functions and the dt minimum does not depend on the order of
its terms, so the two paths must agree bit for bit: any difference is a missing or misplaced
pass or barrier, not round-off."""

from __future__ import annotations

import copy

import numpy as np
import pytest

from schemas.case import Case
from solver.body.solver import FUSED_MAX_PARTICLES, BodySolver
from solver.setup.scene import build_scene

from ..conftest import clamp_block_dict, load_case_dict


def _csm3_hourglass() -> dict:
    d = load_case_dict("turek_hron_csm3.json")
    d["flexible_bodies"][0]["hourglass_factor"] = 0.1
    return d


def _csm3_quadrature(quadrature: str) -> dict:
    d = load_case_dict("turek_hron_csm3_quadratic.json")
    d["flexible_bodies"][0]["energy_quadrature"] = quadrature
    return d


def _moving_clamp() -> dict:
    """test_motion's clamp block moved faster (clamp motion at the step's middle and end), so
    that the body also bends, under gravity."""
    ts = np.linspace(0.0, 0.01, 11)
    d = clamp_block_dict([[0.02 * t, 0.0, 0.05 * t] for t in ts], ts.tolist())
    d["constants"] = {"gravity": [0, 0, -9.81]}
    return d


SCENES = {
    "csm3_single_hourglass": (_csm3_hourglass, "single"),
    "cantilever3d_periodic_double": (
        lambda: load_case_dict("cantilever3d_svk_periodic.json"),
        "double",
    ),
    "moving_clamp_double": (_moving_clamp, "double"),
    # pair gradients (quadratic correction): the force reads the reverse pair's G_ba too
    "csm3_quadratic_single": (lambda: _csm3_quadrature("point"), "single"),
    # the cell quadrature's two more passes (dF/dX, then the effective stress)
    "csm3_cell_quadrature_single": (lambda: _csm3_quadrature("cell"), "single"),
}


def _run(d: dict, precision: str, fused: bool, device, batches: tuple[int, ...]) -> tuple:
    sol = BodySolver(
        build_scene(Case.model_validate(copy.deepcopy(d))), device, precision, fused=fused
    )
    assert sol.fused is fused
    for n in batches:
        sol.steps(n)
    st = sol.read_state()
    x, v = sol.read_points(np.arange(sol.ns))
    return x, v, st, sol


@pytest.mark.parametrize("name", list(SCENES))
def test_fused_step_equals_separate_kernels(ctx_factory, name: str) -> None:
    make, precision = SCENES[name]
    d = make()
    dev = ctx_factory().devices[0]
    # uneven batches: a launch boundary must not change anything either
    xa, va, sa, sol = _run(d, precision, False, dev, (150, 1, 49))
    xb, vb, sb, _ = _run(d, precision, True, dev, (150, 1, 49))
    assert sa.step == sb.step == 200
    assert (sa.time, sa.dt) == (sb.time, sb.dt)
    assert np.abs(xa - sol.model.x0).max() > 1e-7  # the body moved: the check has content
    np.testing.assert_array_equal(xa, xb)
    np.testing.assert_array_equal(va, vb)


def test_fused_step_raises_the_nan_flag(ctx_factory) -> None:
    scene = build_scene(Case.model_validate(load_case_dict("turek_hron_csm3.json")))
    sol = BodySolver(scene, ctx_factory().devices[0], "single", fused=True)
    v = np.zeros((sol.ns, 3))
    v[~sol.model.clamp] = np.nan
    sol.set_velocities(v)
    sol.steps(3)
    assert sol.read_state().nan


def test_fused_step_chosen_for_small_structure_only_scenes(ctx_factory) -> None:
    dev = ctx_factory().devices[0]
    d = load_case_dict("turek_hron_csm3.json")
    small = BodySolver(build_scene(Case.model_validate(d)), dev, "single")
    assert small.ns <= FUSED_MAX_PARTICLES and small.fused
    d["dp"] = d["dp"] / 4  # 16 across: about 10,000 particles
    big = BodySolver(build_scene(Case.model_validate(d)), dev, "single")
    assert big.ns > FUSED_MAX_PARTICLES and not big.fused

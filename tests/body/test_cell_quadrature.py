"""The cell quadrature of a flexible body's strain energy (energy_quadrature: cell).

References: the energy it defines (body.cl, strain_gradient_at): each particle's strain
energy integrated over its dp-cell with the Green-Lagrange strain varying linearly across it,
sum_a V0 [W(E_a) + (dp^2/24) sum_k dE_a/dX_k : C : dE_a/dX_k], written here again in numpy,
so that the kernel's forces must be its exact derivative; a finite-element solution of CSM3's
beam in the linear regime (validate.beam_fem).
"""

from __future__ import annotations

import numpy as np
import pytest
from pydantic import ValidationError

from schemas.case import Case
from solver.body.solver import BodySolver
from solver.device.programs import build_spec
from solver.setup.scene import build_scene
from validate.reference import featflow_csm3

from ..conftest import load_case_dict, minimum_between, point_a_trace


def _block(dim: int, quadrature: str = "cell", correction: str = "quadratic") -> Case:
    size = [0.03, 0.02, 0.025] if dim == 3 else [0.04, 0.0, 0.025]
    return Case.model_validate(
        {
            "dimension": dim,
            "dp": 0.005,
            "lattice_origin": [0.0025, 0.0025, 0.0025],
            "constants": {"gravity": [0.0, 0.0, -9.81]},
            "geometry": [
                {"shape": "box", "mk": 1, "role": "boundary", "point": [0, 0, 0], "size": size}
            ],
            "flexible_bodies": [
                {
                    "mk": 1,
                    "density": 1000,
                    "youngs_modulus": 1e6,
                    "poisson_ratio": 0.3,
                    "gradient_correction": correction,
                    "energy_quadrature": quadrature,
                    "constitutive_model": "svk" if dim == 3 else "plane_strain",
                }
            ],
            "time": {"end": 1.0, "output_interval": 1.0},
        }
    )


def _energy(x: np.ndarray, sol: BodySolver, dp: float, cell: bool) -> float:
    """The body's strain energy at positions x (ns, 3), from the model's pair gradients."""
    m, dim = sol.model, sol.dim
    axes = [0, 2] if dim == 2 else [0, 1, 2]
    vol = dp**dim
    lam, mu = m.materials[0, 0], m.materials[0, 1]
    a = np.repeat(np.arange(m.ns), np.diff(m.pstart))
    b = m.pj
    g = m.pgw[:, axes]
    xa = x[:, axes]

    def grad(f: np.ndarray) -> np.ndarray:  # V0 sum_b (f_b - f_a) (x) G_ab, per particle
        d = np.einsum("p...,pk->p...k", f[b] - f[a], g)
        out = np.zeros((m.ns,) + d.shape[1:])
        np.add.at(out, a, vol * d)
        return out

    def w(e: np.ndarray) -> np.ndarray:  # e : C : e, C of plane strain and svk
        tr = np.trace(e, axis1=-2, axis2=-1)
        return lam * tr**2 + 2 * mu * np.einsum("...ij,...ij->...", e, e)

    f = grad(xa)  # (ns, d, d)
    e = 0.5 * (np.einsum("pki,pkj->pij", f, f) - np.eye(len(axes)))
    energy = 0.5 * w(e).sum()
    if cell:
        df = grad(f)  # (ns, d, d, k)
        de = np.einsum("pli,pljk->pijk", f, df)
        de = 0.5 * (de + de.transpose(0, 2, 1, 3))
        energy += dp**2 / 24 * w(np.moveaxis(de, 3, 1)).sum()
    return vol * float(energy)


def _deformed(x0: np.ndarray, dim: int) -> np.ndarray:
    """A large, smooth, non-affine deformation: a rotation, a bend and a stretch (strains of
    order 0.1), and particle-scale noise."""
    rng = np.random.default_rng(3)
    axes = [0, 2] if dim == 2 else [0, 1, 2]
    p = x0.copy()
    X, Z = x0[:, 0] / 0.04, x0[:, 2] / 0.025
    p[:, 0] += 0.004 * X * Z + 0.002 * X**2
    p[:, 2] += 0.006 * X**2 - 0.003 * Z * X
    if dim == 3:
        p[:, 1] += 0.002 * x0[:, 1] / 0.02 * X
    th = 0.6
    rot = np.eye(3)
    rot[0, 0], rot[0, 2], rot[2, 0], rot[2, 2] = np.cos(th), -np.sin(th), np.sin(th), np.cos(th)
    p = p @ rot.T
    p[:, axes] += 1e-4 * rng.standard_normal((len(p), len(axes)))
    return p


@pytest.mark.parametrize("dim", [2, 3])
def test_forces_are_the_derivative_of_the_cell_energy(ctx_factory, dim: int) -> None:
    """At a large non-affine deformation every particle's internal force equals minus the
    gradient of the energy above, by central differences of the numpy energy. Measured
    relative error 4.2e-9 (2D) and 3.5e-9 (3D), and 3.5e-9 and 2.6e-9 for the point energy,
    checked the same way so that the test separates the two terms."""
    dev = ctx_factory().devices[0]
    for cell in (False, True):
        case = _block(dim, "cell" if cell else "point")
        sol = BodySolver(build_scene(case), dev, "double", fused=False)
        x = _deformed(sol.model.x0, dim)
        sol.set_positions(x)
        mass = case.flexible_bodies[0].density * case.dp**dim
        force = mass * (sol.accelerations() - np.asarray(case.constants.gravity))
        axes = [0, 2] if dim == 2 else [0, 1, 2]
        eps = 1e-7
        num = np.zeros_like(force)
        for i in range(sol.ns):
            for ax in axes:
                xp, xm = x.copy(), x.copy()
                xp[i, ax] += eps
                xm[i, ax] -= eps
                num[i, ax] = -(
                    _energy(xp, sol, case.dp, cell) - _energy(xm, sol, case.dp, cell)
                ) / (2 * eps)
        err = np.abs(force - num).max() / np.abs(num).max()
        assert err < 1e-6, (cell, err)
        if cell:  # the cell term has content here: measured +1.4% (2D), +3.3% (3D)
            e_point = _energy(x, sol, case.dp, False)
            assert _energy(x, sol, case.dp, True) > e_point * 1.005


@pytest.mark.parametrize("dim", [2, 3])
def test_forces_of_a_bent_body_turn_with_it(ctx_factory, dim: int) -> None:
    """Objectivity of the cell term: the energy depends on F only through E and dE/dX, so a
    bent body turned rigidly by 90 degrees about y feels the same forces turned with it. (A
    rigid motion of the undeformed body says nothing here: dF/dX stays zero.)"""
    dev = ctx_factory().devices[0]
    case = _block(dim)
    sol = BodySolver(build_scene(case), dev, "double", fused=False)
    g = np.asarray(case.constants.gravity)
    x = _deformed(sol.model.x0, dim)
    sol.set_positions(x)
    f = sol.accelerations() - g
    rot = np.zeros((3, 3))
    rot[0, 2], rot[1, 1], rot[2, 0] = -1.0, 1.0, 1.0
    sol.set_positions(x @ rot.T + np.array([0.1, 0.0, -0.2]))
    f_rot = sol.accelerations() - g
    err = np.abs(f_rot - f @ rot.T).max() / np.abs(f).max()
    # measured 2.0e-14 (2D), 4.3e-14 (3D); with T^k taken from sym(dF/dX) instead of
    # sym(F^T dF/dX) in the kernel (tried once) it was 0.11 and 0.19
    assert err < 1e-9, err


def test_cell_quadrature_of_csm3_beam_is_within_half_a_percent_of_finite_elements(
    ctx_factory,
) -> None:
    """The linearised solver kernel (validate.beam_operator) on CSM3's beam at 8 particles
    across (dp 0.0025; cell-centred, rigid root, quadratic correction): static tip deflection
    and first frequency against finite elements (validate.beam_fem, -68.014 mm, 1.0719 Hz).
    Measured: cell quadrature -0.18% and -0.15%; point quadrature +1.65% and -1.05% (the
    midpoint rule's second moment of 8 rows, 1 - 1/64, is -1.6%;
    docs/validation/csm3_operator.md). The second bending mode against the first, f2/f1,
    whose beat against 6 f1 makes CSM3's period means drift (docs/validation/csm3_beat.md):
    measured 6.1528 against the finite elements' 6.1557 (-0.05%)."""
    from validate.beam_fem import beam_fem
    from validate.beam_operator import BEAM_T, beam_response
    from validate.csm3 import case_dict

    dev = ctx_factory().devices[0]
    ref = beam_fem(200, 8)
    d = case_dict("cell", BEAM_T / 8)
    d["numerics"]["precision"] = "double"
    r = beam_response(Case.model_validate(d), dev)
    assert abs(r["tip"] / ref["tip"] - 1) < 0.005, r
    assert abs(r["freq"] / ref["freq"] - 1) < 0.005, r
    assert abs(r["ratio"] / (ref["freq2"] / ref["freq"]) - 1) < 0.001, r


def _minima(t: np.ndarray, y: np.ndarray) -> list[tuple[float, float]]:
    """The first two minima of y: before 1 s, and the next one 0.5 to 1.4 s later."""
    first = minimum_between(t, y, 0.0, 1.0)
    return [first, minimum_between(t, y, first[0] + 0.5, first[0] + 1.4)]


def test_csm3_cell_case_follows_featflow_over_two_periods(tmp_path) -> None:
    """cases/turek_hron_csm3_quadratic.json (4 rows across, cell quadrature) to 1.6 s: point
    A's first two minima against FEATFLOW's history (validate/reference/
    turek_hron_csm3_featflow_l4_dt0p005.csv: -129.64 mm at 0.455 s, -129.73 mm at 1.370 s).
    Measured: -131.18 mm at 0.460 s and -131.17 mm at 1.380 s (+1.2% in value, +1.1% and
    +0.7% in time; the probe samples every 0.005 s, 1.1% of the first time). The same drawing
    with the point quadrature reaches -139.18 mm in its first period (+7.3%, the turning
    points in docs/validation/csm3.md)."""
    d = load_case_dict("turek_hron_csm3_quadratic.json")
    d["time"] = {"end": 1.6, "output_interval": 0.8}
    t, u = point_a_trace(d, tmp_path / "csm3_cell.h5")
    got = _minima(t, u[:, 2])
    ref = featflow_csm3()
    want = _minima(ref[:, 0], ref[:, 2])
    for (ts, ys), (tr, yr) in zip(got, want, strict=True):
        assert abs(ys / yr - 1) < 0.02, (got, want)
        assert abs(ts / tr - 1) < 0.015, (got, want)


def test_build_defines_follow_the_quadrature() -> None:
    cell = build_spec(build_scene(_block(2, "cell")), "double", body_dt=1e-5)
    point = build_spec(build_scene(_block(2, "point")), "double", body_dt=1e-5)
    assert cell.defines["CELL_QUADRATURE"] == "1" and point.defines["CELL_QUADRATURE"] == "0"
    assert "cell_quadrature" in cell.features and "cell_quadrature" not in point.features


def test_cell_quadrature_needs_the_quadratic_correction() -> None:
    with pytest.raises(
        ValidationError, match="energy_quadrature 'cell' needs gradient_correction 'quadratic'"
    ):
        _block(2, "cell", "linear")

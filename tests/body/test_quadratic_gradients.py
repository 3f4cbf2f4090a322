"""The quadratic gradient correction of flexible bodies (gradient_correction: quadratic,
body.model.quadratic_gradients) and the body_point probe between particles.

References: a corrected gradient built to reproduce the monomials up to degree 2 gives the
gradient of any quadratic field exactly (the moment conditions it is solved from), so a
quadratic displacement gives F exactly at every particle, faces and corners included, where
the linear correction (Bonet & Lok 1999) is exact for affine maps only; a finite-element
solution of CSM3's beam in the linear regime (validate.beam_fem). The
linearised operator's symmetry and null space are checked for both corrections in
test_structure.
"""

from __future__ import annotations

import copy

import numpy as np
import pytest

from schemas.case import Case
from solver.body.model import build_bodies
from solver.body.solver import BodySolver
from solver.device.programs import build_spec
from solver.run.probes import ProbeSet
from solver.setup.scene import build_scene

from ..conftest import load_case_dict


def _plate(dim: int, correction: str, size: list[float] | None = None) -> Case:
    size = size or ([0.05, 0.02, 0.03] if dim == 3 else [0.06, 0.0, 0.03])
    return Case.model_validate(
        {
            "dimension": dim,
            "dp": 0.005,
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
                    "constitutive_model": "svk" if dim == 3 else "plane_strain",
                }
            ],
            "time": {"end": 1.0, "output_interval": 1.0},
        }
    )


def _quadratic_map(x0: np.ndarray, dim: int) -> tuple[np.ndarray, np.ndarray]:
    """x = X + u with u quadratic in X (a bend, a taper, a shear that grows), and its exact F."""
    axes = [0, 2] if dim == 2 else [0, 1, 2]
    rng = np.random.default_rng(7)
    c = rng.uniform(-3, 3, size=(3, 3, 3))  # u_i = sum_jk c_ijk X_j X_k (in-plane only)
    mask = np.zeros(3, bool)
    mask[axes] = True
    c[~mask] = 0
    c[:, ~mask] = 0
    c[:, :, ~mask] = 0
    u = np.einsum("ijk,pj,pk->pi", c, x0, x0)
    f = np.eye(3) + np.einsum("ijk,pk->pij", c + c.transpose(0, 2, 1), x0)
    return x0 + u, f


@pytest.mark.parametrize("dim", [2, 3])
def test_quadratic_displacement_gives_exact_F_where_linear_correction_does_not(
    ctx_factory, dim: int
) -> None:
    dev = ctx_factory().devices[0]
    errs = {}
    for corr in ("linear", "quadratic"):
        sol = BodySolver(build_scene(_plate(dim, corr)), dev, "double")
        x, f_exact = _quadratic_map(sol.model.x0, dim)
        sol.set_positions(x)
        errs[corr] = np.abs(sol.deformation() - f_exact).max(axis=(1, 2))
        assert sol.model.linear_fallback == [0]
    assert errs["quadratic"].max() < 1e-5  # every particle, faces and corners included
    # measured 6e-15 (2D) and 2e-14 (3D). The linear correction is exact only where the
    # neighbourhood is symmetric: at the faces its error is of the order of the field's second
    # derivative times h (measured 0.013 in 2D, 0.024 in 3D)
    assert errs["linear"].max() > 5e-3


@pytest.mark.parametrize("dim", [2, 3])
def test_quadratic_correction_equals_linear_in_a_symmetric_interior(dim: int) -> None:
    """Where a particle's neighbourhood is point-symmetric the quadratic moments of grad W
    vanish and G_ab reduces to L_a grad W0_ab, so only the particles near a face change."""
    size = [0.045, 0.045, 0.045] if dim == 3 else None  # with an interior 2h from every face
    lin = build_bodies(build_scene(_plate(dim, "linear", size)))
    quad = build_bodies(build_scene(_plate(dim, "quadratic", size)))
    a = np.repeat(np.arange(lin.ns), np.diff(lin.pstart))
    g_lin = np.einsum("pij,pj->pi", lin.lcorr[a], lin.pgw)
    x0 = lin.x0
    lo, hi = x0.min(axis=0), x0.max(axis=0)
    h = build_scene(_plate(dim, "linear", size)).h
    axes = [0, 2] if dim == 2 else [0, 1, 2]
    deep = np.all((x0[:, axes] - lo[axes] >= 2 * h) & (hi[axes] - x0[:, axes] >= 2 * h), axis=1)
    assert deep.sum() > 0
    sel = deep[a]
    scale = np.abs(g_lin).max()
    assert np.abs(quad.pgw[sel] - g_lin[sel]).max() < 1e-9 * scale
    assert np.abs(quad.pgw[~sel] - g_lin[~sel]).max() > 1e-3 * scale  # the faces differ
    # the reverse pair's gradient is stored: G_ba at the slot of (a, b)
    rev_b = quad.pj
    for p in np.flatnonzero(~sel)[:50]:
        b = rev_b[p]
        q = quad.pstart[b] + np.flatnonzero(quad.pj[quad.pstart[b] : quad.pstart[b + 1]] == a[p])
        np.testing.assert_array_equal(quad.pgr[p], quad.pgw[q[0]])


def test_quadratic_drawing_of_csm3_beam_is_within_2_percent_of_finite_elements(ctx_factory) -> None:
    """The linearised solver kernel (validate.beam_operator) on CSM3's beam at 8 particles
    across (dp 0.0025): the static tip deflection under the case's gravity against a
    finite-element solution of the same beam (validate.beam_fem: plane strain, Q2, fixed
    along the arc it meets the circle; -68.014 mm, mesh error about 0.01%). Measured: the
    convergent drawing (cell-centred, rigid root, quadratic correction) +1.65% (+0.06% at 16
    across); DualSPHysics' drawing with linear correction -3.68%
    (docs/validation/csm3_operator.md)."""
    from validate.beam_fem import beam_fem
    from validate.beam_operator import BEAM_T, beam_response
    from validate.csm3 import case_dict

    dev = ctx_factory().devices[0]
    ref = beam_fem(200, 8)["tip"]
    errs = {}
    for drawing in ("quadratic", "xml"):
        d = case_dict(drawing, BEAM_T / 8)
        d["numerics"]["precision"] = "double"
        errs[drawing] = beam_response(Case.model_validate(d), dev)["tip"] / ref - 1
    assert abs(errs["quadratic"]) < 0.02, errs
    assert abs(errs["xml"]) > 0.03, errs  # the drawing the issue names is visibly stiffer


def test_build_defines_follow_the_correction() -> None:
    quad = build_spec(build_scene(_plate(2, "quadratic")), "double", body_dt=1e-5)
    lin = build_spec(build_scene(_plate(2, "linear")), "double", body_dt=1e-5)
    assert quad.defines["PAIR_GRADIENTS"] == "1" and lin.defines["PAIR_GRADIENTS"] == "0"
    assert "quadratic_gradients" in quad.features
    assert "quadratic_gradients" not in lin.features


class _Affine:
    """A stand-in solver whose body moved by x = A X + c with velocity B X."""

    def __init__(self, x0: np.ndarray, a: np.ndarray, c: np.ndarray, b: np.ndarray) -> None:
        self.x0, self.a, self.c, self.b = x0, a, c, b

    def read_points(self, idx: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        x = self.x0[idx]
        return x @ self.a.T + self.c, x @ self.b.T


@pytest.mark.parametrize("correction", ["linear", "quadratic"])
def test_body_point_between_particles_follows_its_material_point(correction: str) -> None:
    """A probe at a reference point between particles (CSM3's point A on a cell-centred
    beam lies half a dp from four of them) reports the motion of that point, not of the
    nearest particle: exact for an affine motion. On a particle it reads that particle
    alone, as before."""
    d = _plate(2, correction).model_dump()
    d["probes"] = [
        {
            "kind": "body_point",
            "name": "between",
            "position": [0.0325, 0.0, 0.0125],
            "interval": 0.1,
        },
        {"kind": "body_point", "name": "on", "position": [0.03, 0.0, 0.015], "interval": 0.1},
    ]
    case = Case.model_validate(copy.deepcopy(d))
    m = build_bodies(build_scene(case))
    probes = ProbeSet(case, m)
    a = np.array([[0.9, 0.0, -0.3], [0.0, 1.0, 0.0], [0.25, 0.0, 1.1]])
    c = np.array([0.01, 0.0, -0.02])
    b = np.array([[0.0, 0.0, 2.0], [0.0, 0.0, 0.0], [-2.0, 0.0, 0.5]])
    probes.sample_due(_Affine(m.x0, a, c, b), 0.0, 1e-9)
    s = probes.series()
    for name, pos in (("between", [0.0325, 0.0, 0.0125]), ("on", [0.03, 0.0, 0.015])):
        X = np.asarray(pos)
        np.testing.assert_allclose(s[name]["position"][0], a @ X + c, atol=1e-12)
        np.testing.assert_allclose(s[name]["displacement"][0], a @ X + c - X, atol=1e-12)
        np.testing.assert_allclose(s[name]["velocity"][0], b @ X, atol=1e-12)
    assert len(probes.probes[0].near) > 0 and len(probes.probes[1].near) == 0


def test_csm3_quadratic_case_loads_and_draws_a_rigid_root() -> None:
    """cases/turek_hron_csm3_quadratic.json: 4 rows across at dp 0.005, no body particle
    inside the clamp circle."""
    case = Case.model_validate(load_case_dict("turek_hron_csm3_quadratic.json"))
    m = build_bodies(build_scene(case))
    assert m.across == [4]
    body = m.x0[~m.clamp]
    r = np.hypot(body[:, 0] - 0.2, body[:, 2] - 0.2)
    assert r.min() > 0.05

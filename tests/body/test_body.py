"""Flexible structures (Total Lagrangian SPH): patch tests, objectivity, Turek-Hron CSM3,
hourglass control, refusals and what a scene compiles.

References: an affine map x = A X + c has F = A exactly with the kernel-corrected gradient
(linear consistency, Randles & Libersky 1996); a rigid rotation has zero Green-Lagrange strain
and so zero stress; CSM3 history from FEATFLOW (validate/reference/
turek_hron_csm3_featflow_l4_dt0p005.csv, level 4, dt = 0.005 s).
"""

from __future__ import annotations

import copy
import math

import h5py
import numpy as np
import pytest
import scipy.sparse.linalg as sla

from schemas.case import Case
from solver.body.model import build_bodies
from solver.body.solver import BodySolver
from solver.device.programs import build_spec
from solver.errors import CaseError
from solver.run.runner import Runner
from solver.setup.scene import build_scene
from validate.reference import featflow_csm3

from ..conftest import load_case_dict, minimum_between, point_a_trace


def _free_plate(dim: int) -> Case:
    size = [0.05, 0.02, 0.03] if dim == 3 else [0.06, 0.0, 0.03]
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
                    "constitutive_model": "svk" if dim == 3 else "plane_strain",
                }
            ],
            "time": {"end": 1.0, "output_interval": 1.0},
        }
    )


@pytest.mark.parametrize("dim", [2, 3])
def test_affine_patch_gives_exact_F(ctx_factory, dim: int) -> None:
    case = _free_plate(dim)
    sol = BodySolver(build_scene(case), ctx_factory().devices[0], "double")
    x0 = sol.model.x0
    a = np.eye(3)
    axes = [0, 2] if dim == 2 else [0, 1, 2]
    rng = np.random.default_rng(1)
    for i in axes:
        for j in axes:
            a[i, j] += 0.2 * rng.uniform(-1, 1)
    sol.set_positions(x0 @ a.T + np.array([0.3, 0.0, -0.1]))
    f = sol.deformation()
    assert np.abs(f - a).max() < 1e-5  # every particle, edges and corners included


@pytest.mark.parametrize("correction", ["linear", "quadratic", "quadratic+cell"])
def test_linearised_operator_is_symmetric_with_rigid_modes_in_its_null_space(
    ctx_factory, correction: str
) -> None:
    """validate.beam_operator differentiates the force kernel itself. The TLSPH force is the
    gradient of a stored energy (kernel-corrected, symmetric pair form; with the quadratic
    correction P_a G_ab - P_b G_ba), so its linearisation about the reference state is
    symmetric, and rigid translations and infinitesimal rotations cost no force: both to
    finite-difference accuracy (measured 2.2e-10 and 5.0e-10 of the largest entry with the
    linear correction, 1.7e-10 and 1.9e-10 with the quadratic one, 1.6e-10 and 2.0e-10 with
    the cell quadrature added: its energy is a function of the strain gradient, which rigid
    motions leave at zero), and on this plate those three are its only zero modes."""
    from validate.beam_operator import linear_operator

    d = _free_plate(2).model_dump()
    correction, _, quadrature = correction.partition("+")
    d["flexible_bodies"][0]["gradient_correction"] = correction
    d["flexible_bodies"][0]["energy_quadrature"] = quadrature or "point"
    case = Case.model_validate(d)
    scene = build_scene(case)
    sol = BodySolver(scene, ctx_factory().devices[0], "double")
    k = linear_operator(sol, scene.h, case.dp)
    scale = abs(k).max()
    assert abs(k - k.T).max() < 1e-6 * scale
    x = sol.model.x0[:, [0, 2]] - sol.model.x0[:, [0, 2]].mean(axis=0)
    for u in (
        np.tile([1.0, 0.0], len(x)),
        np.tile([0.0, 1.0], len(x)),
        np.stack([-x[:, 1], x[:, 0]], axis=1).ravel() / np.abs(x).max(),
    ):
        assert np.abs(k @ u).max() < 1e-6 * scale
    low = np.sort(sla.eigsh(k.tocsc(), k=4, sigma=-1.0, which="LM")[0]) / scale
    assert low[0] > -1e-6  # no negative stiffness: the reference state is stable
    assert low[3] > 1e-5  # measured 6.9e-4: no fourth zero mode on this plate


def test_second_bending_mode_is_found_past_a_mode_that_moves_no_mass(ctx_factory) -> None:
    """With coefh 1.2 (linear correction, no hourglass control) CSM3's beam operator at 8
    across has a mode at 2.51 f1 that moves no mass vertically (effective mass 0.0000, an
    hourglass-like pattern), so the second eigenvalue is not the second bending mode; the
    one that moves 17% of the mass is at 6.165 f1, against the finite elements' 6.1557
    (validate.beam_fem; docs/validation/csm3_operator.md). Hourglass control 0.1 is what
    removes that mode: the lowest non-bending one is then at 26.4 f1, next to the axial
    mode's c / 4L = 27 f1 (plane strain), and f1 moves by +0.21%. Measured 21 Dec on PoCL."""
    from validate.beam_operator import BEAM_T, beam_response, csm3_case

    dev = ctx_factory().devices[0]
    case = csm3_case(BEAM_T / 8, 1.2)
    r = beam_response(case, dev)
    assert abs(r["ratio"] / 6.1557 - 1) < 0.003, r
    assert 2.4 < r["other"] < 2.6, r
    d = case.model_dump()
    d["flexible_bodies"][0]["hourglass_factor"] = 0.1
    hg = beam_response(Case.model_validate(d), dev)
    assert hg["other"] > 20 and abs(hg["ratio"] / r["ratio"] - 1) < 0.001, hg


def test_affine_patch_across_the_period_gives_exact_F(ctx_factory) -> None:
    """Periodic along y (period fixed in the current configuration too): any affine map that
    keeps y, x = A X + c with A e_y = e_y, is compatible with it; F = A at every particle,
    the ones whose neighbours lie across the period included."""
    d = _free_plate(3).model_dump()
    d["geometry"][0]["size"] = [0.05, 0.035, 0.03]  # 8 nodes across y
    d["periodicity"] = {"y": 0.04}
    sol = BodySolver(build_scene(Case.model_validate(d)), ctx_factory().devices[0], "double")
    assert sol.model.pshift is not None and np.abs(sol.model.pshift).max() == 0.04
    a = np.array([[1.1, 0.0, 0.05], [0.0, 1.0, 0.0], [-0.08, 0.0, 0.93]])
    sol.set_positions(sol.model.x0 @ a.T + np.array([0.3, 0.0, -0.1]))
    f = sol.deformation()
    assert np.abs(f - a).max() < 1e-5


@pytest.mark.parametrize("dim", [2, 3])
def test_rigid_rotation_gives_zero_stress(ctx_factory, dim: int) -> None:
    case = _free_plate(dim)
    sol = BodySolver(build_scene(case), ctx_factory().devices[0], "double")
    r = np.eye(3)
    r[0, 0], r[0, 2], r[2, 0], r[2, 2] = 0.0, -1.0, 1.0, 0.0  # 90 degrees about y
    sol.set_positions(sol.model.x0 @ r.T)
    snap = sol.snapshot()
    e_young = 1e6
    assert np.abs(snap["von_mises"]).max() < 1e-6 * e_young
    np.testing.assert_allclose(snap["det_F"], 1.0, atol=1e-9)


def _first_minimum(t: np.ndarray, y: np.ndarray, t_max: float = 1.0) -> tuple[float, float]:
    return minimum_between(t, y, -np.inf, t_max)


def _csm3(tmp_path, end: float, hg: float = 0.0, **num) -> tuple[np.ndarray, np.ndarray]:
    d = load_case_dict("turek_hron_csm3.json")
    d["flexible_bodies"][0]["hourglass_factor"] = hg
    d["numerics"].update(num)
    d["time"] = {"end": end, "output_interval": 0.1}
    return point_a_trace(d, tmp_path / f"csm3_{hg}.h5")


@pytest.fixture(scope="module")
def csm3_runs(tmp_path_factory) -> dict[float, tuple[np.ndarray, np.ndarray]]:
    tmp = tmp_path_factory.mktemp("csm3")
    return {hg: _csm3(tmp, 1.5, hg) for hg in (0.0, 0.1)}


def test_csm3_first_minimum_matches_featflow(csm3_runs) -> None:
    t, u = csm3_runs[0.0]
    ref = featflow_csm3()
    ts, ys = _first_minimum(t, u[:, 2])
    tr, yr = _first_minimum(ref[:, 0], ref[:, 2])
    assert abs(ys / yr - 1) < 0.05, (ys, yr)
    assert abs(ts / tr - 1) < 0.03, (ts, tr)


def test_3d_svk_periodic_matches_2d_plane_strain(csm3_runs, tmp_path) -> None:
    """The issue's 3D check: the CSM3 beam extruded across y with svk, periodic along y (an
    infinitely wide plate: what plane strain models) at the 2D case's smoothing length
    (cases/cantilever3d_svk_periodic.json). Reference: the 2D plane-strain run of this module;
    point A's first minimum within 5% in value and 3% in time. Measured: -123.2 mm at 0.450 s
    against -124.6 mm at 0.450 s (-1.1%, 0.0%). At coefh 1 (h = sqrt(3) dp) the 3D beam
    reaches -140.7 mm, and the 2D one at that h -142.8 mm: the gap is h/dp, not 3D. Run here
    at CFL 0.2, not the case's 0.1, to halve its cost (42 s against 90 s alone): point A's
    first minimum is the same to 1e-5 (-123.232 against -123.231 mm, both at 0.450 s), as
    CSM3's mean and frequency are from CFL 0.1 to 0.4 (docs/stability.md)."""
    d = load_case_dict("cantilever3d_svk_periodic.json")
    d["numerics"]["cfl"] = 0.2
    t, u = point_a_trace(d, tmp_path / "c3p.h5")
    t3, y3 = _first_minimum(t, u[:, 2])
    t2, y2 = _first_minimum(*_uy(csm3_runs[0.0]))
    assert abs(y3 / y2 - 1) < 0.05, (y3, y2)
    assert abs(t3 / t2 - 1) < 0.03, (t3, t2)


def _period(t: np.ndarray, y: np.ndarray) -> float:
    """Time between the first two minima of y."""
    t1, _ = _first_minimum(t, y, 0.8)
    return minimum_between(t, y, t1 + 0.3, t1 + 1.4)[0] - t1


def test_hourglass_control_barely_moves_the_frequency(csm3_runs) -> None:
    p0 = _period(*_uy(csm3_runs[0.0]))
    p1 = _period(*_uy(csm3_runs[0.1]))
    assert abs(p1 / p0 - 1) < 0.01, (p0, p1)


def _uy(run: tuple[np.ndarray, np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    return run[0], run[1][:, 2]


BAD_BODIES = [
    ({"constitutive_model": "svk"}, "constitutive_model", "for 3D cases"),
    ({"poisson_ratio": 0.5}, "poisson_ratio", "(-1, 0.5)"),
    ({"poisson_ratio": -1.0}, "poisson_ratio", "(-1, 0.5)"),
    # nearly incompressible plane strain locks (docs/stability.md: nu = 0.499 on CSM3)
    ({"poisson_ratio": 0.499}, "poisson_ratio", "use a poisson_ratio <= 0.495"),
    ({"mk": 7}, "flexible_bodies[0] (mk 7).mk", "no geometry entry draws mk 7"),
    ({"clamp_mks": [9]}, "clamp_mks", "no geometry entry draws mk 9"),
]


@pytest.mark.parametrize(("change", "field", "rule"), BAD_BODIES)
def test_bad_bodies_are_refused(change: dict, field: str, rule: str) -> None:
    d = copy.deepcopy(load_case_dict("turek_hron_csm3.json"))
    d["flexible_bodies"][0].update(change)
    with pytest.raises(Exception) as exc:
        Case.model_validate(d)
    assert field in str(exc.value) and rule in str(exc.value)


def test_plane_stress_admits_half() -> None:
    d = load_case_dict("turek_hron_csm3.json")
    d["flexible_bodies"][0].update(poisson_ratio=0.5, constitutive_model="plane_stress")
    Case.model_validate(d)


def test_thin_body_refused_with_count() -> None:
    d = load_case_dict("turek_hron_csm3.json")
    d["geometry"][1]["size"] = [0.4, 0.02, 0.01]  # 3 particles across at dp = 0.005
    with pytest.raises(CaseError, match="3 particle.*at least 4.*allow_thin"):
        build_bodies(build_scene(Case.model_validate(d)))


def test_clamp_that_misses_the_body_refused() -> None:
    d = load_case_dict("turek_hron_csm3.json")
    d["geometry"][0]["center"] = [0.2, 0.0, 0.5]  # the circle far from the beam
    with pytest.raises(CaseError, match=r"clamp_mks: clamp mk 0 has no particle within 2h"):
        build_bodies(build_scene(Case.model_validate(d)))


def test_free_body_is_allowed_and_reported() -> None:
    from solver.run.check import report

    rep = report(build_scene(_free_plate(2)))
    assert rep["flexible_bodies"][0]["clamp_particles"] == 0
    assert "free body" in rep["flexible_bodies"][0]["note"]


def test_structure_only_scene_compiles_no_fluid_code() -> None:
    spec = build_spec(
        build_scene(Case.model_validate(load_case_dict("turek_hron_csm3.json"))), body_dt=1e-5
    )
    assert "body.cl" in spec.sources and "fluid.cl" not in spec.sources
    assert "cells.cl" not in spec.sources and "eos.cl" not in spec.sources
    assert "fluid" not in spec.features and "B_EOS" not in spec.defines
    fluid = build_spec(build_scene(Case.model_validate(load_case_dict("dambreak2d.json"))))
    assert "body.cl" not in fluid.sources and "VOL0" not in fluid.defines
    assert "bodies" not in fluid.features


def test_structure_results_and_probe(tmp_path) -> None:
    d = load_case_dict("turek_hron_csm3.json")
    d["time"] = {"end": 0.04, "output_interval": 0.02}
    out = tmp_path / "csm3.h5"
    Runner(Case.model_validate(d), out, progress=False).run()
    with h5py.File(out, "r") as f:
        pd = f["VTKHDF/PointData"]
        for name in ("displacement", "von_mises", "det_F"):
            assert name in pd
        assert int(f["VTKHDF/Steps"].attrs["NSteps"]) == 3
        g = f["probes/point_A"]
        np.testing.assert_allclose(g["position"][0], [0.6, 0.0, 0.2], atol=1e-6)
        assert g["displacement"][-1][2] < 0  # the tip falls under gravity
        assert math.isclose(g["time"][1], 0.005, rel_tol=0.02)


def test_hourglass_control_damps_zero_energy_modes(ctx_factory) -> None:
    """A checkerboard velocity on a coarse, nearly incompressible (nu = 0.49) free plate: the
    checkerboard is invisible to the kernel-corrected F in the interior (a zero-energy mode),
    so without control its amplitude grows unresisted (about v0 t); with hourglass_factor 0.1
    it is held to a small bounded oscillation. Measured: 2.9e-4 m against 1.5e-5 m after
    0.05 s with v0 = 0.01 m/s."""
    dev = ctx_factory().devices[0]
    v0, t_end = 0.01, 0.05
    amp = {}
    for hg in (0.0, 0.1):
        case = Case.model_validate(
            {
                "dimension": 2,
                "dp": 0.01,
                "geometry": [
                    {
                        "shape": "box",
                        "mk": 1,
                        "role": "boundary",
                        "point": [0, 0, 0],
                        "size": [0.4, 0.0, 0.2],
                    }
                ],
                "flexible_bodies": [
                    {
                        "mk": 1,
                        "density": 1000,
                        "youngs_modulus": 1e6,
                        "poisson_ratio": 0.49,
                        "constitutive_model": "plane_strain",
                        "hourglass_factor": hg,
                    }
                ],
                "constants": {"gravity": [0, 0, 0]},
                "numerics": {"cfl": 0.2},
                "time": {"end": 1.0, "output_interval": 1.0},
            }
        )
        sol = BodySolver(build_scene(case), dev, "double")
        m = sol.model
        idx = np.rint(m.x0 / case.dp).astype(int)
        sign = (-1.0) ** (idx[:, 0] + idx[:, 2])
        v = np.zeros((m.ns, 3))
        v[:, 2] = v0 * sign
        sol.set_velocities(v)
        inner = (
            (m.x0[:, 0] > 0.05) & (m.x0[:, 0] < 0.35) & (m.x0[:, 2] > 0.05) & (m.x0[:, 2] < 0.15)
        )
        series = []
        st = sol.read_state()
        while st.time < t_end:
            for _ in range(100):
                sol.step()
            st = sol.read_state()
            assert not st.nan
            u = sol.snapshot()["displacement"]
            series.append(float((sign * u[:, 2])[inner].mean()))
        amp[hg] = np.asarray(series)
    assert amp[0.0][-1] > 0.3 * v0 * t_end  # the mode grows, unresisted
    assert np.abs(amp[0.1]).max() < 0.1 * amp[0.0][-1]  # controlled


def test_flexible_bodies_always_advance_symplectically(tmp_path) -> None:
    """numerics.integrator is the fluid's: a structure-only scene gives the same history with
    'verlet' as with 'symplectic'. (Verlet structure steps, tried on CSM3 at 4 particles
    across, gave +101% frequency and -81% mean against FEATFLOW, with 14 times the steps.)"""
    out = {}
    for integ in ("symplectic", "verlet"):
        d = load_case_dict("turek_hron_csm3.json")
        d["numerics"]["integrator"] = integ
        d["time"] = {"end": 0.2, "output_interval": 0.1}
        p = tmp_path / f"{integ}.h5"
        Runner(Case.model_validate(d), p, progress=False).run()
        with h5py.File(p, "r") as f:
            out[integ] = f["probes/point_A/displacement"][:]
    np.testing.assert_array_equal(out["verlet"], out["symplectic"])


def test_beam_bent_past_90_degrees_stays_finite(tmp_path) -> None:
    """A stable extreme (docs/stability.md, E/rho = 1e2): the CSM3 beam 14 times softer
    folds down past 90 degrees at its tip within 1.5 s; no NaN, det F stays positive."""
    d = load_case_dict("turek_hron_csm3.json")
    d["flexible_bodies"][0]["youngs_modulus"] = 1e5
    d["time"] = {"end": 1.5, "output_interval": 0.5}
    out = tmp_path / "soft.h5"
    Runner(Case.model_validate(d), out, progress=False).run()
    with h5py.File(out, "r") as f:
        x = f["probes/point_A/position"][:]
        detf = f["VTKHDF/PointData/det_F"][:]
        typ = f["VTKHDF/PointData/type"][:]
    assert np.isfinite(x).all()
    angle = np.degrees(np.arctan2(-(x[:, 2] - 0.2), x[:, 0] - 0.249))
    assert angle.max() > 90, angle.max()
    assert detf[typ == 3].min() > 0.3


def test_stiff_body_in_single_precision_is_refused_up_front() -> None:
    """docs/stability.md: at (E/rho) eps32 / (dp |g|) = 0.36 the CSM3 tip signal in single
    precision is rounding noise (+92% mean); such a case is refused with the figures, and
    runs in double."""
    from solver.run.check import report

    d = load_case_dict("turek_hron_csm3.json")
    d["flexible_bodies"][0]["youngs_modulus"] = 1e8  # E/rho = 1e5: ratio 1.19
    scene = build_scene(Case.model_validate(d))
    with pytest.raises(
        CaseError,
        match=r"numerics.precision: flexible_bodies\[0\].*too stiff "
        r"for single.*ratio 1.19.*use precision 'double'",
    ):
        report(scene, "single")
    assert report(scene, "double")["particles"] == 699

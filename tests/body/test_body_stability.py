"""The structure's stable Courant number, measured on its discrete operator
(solver/body/stability.py), against runs on either side of it.

Reference: the symplectic (drift-kick-drift) scheme is stable for dt omega_max < 2 (e.g.
Hairer, Lubich & Wanner, Geometric Numerical Integration, the Stormer-Verlet method on a
harmonic oscillator). The runs below measure where the cell-quadrature CSM3 beam
(cases/turek_hron_csm3_quadratic.json, cfl_max 0.320 measured) stops being correct.
"""

from __future__ import annotations

import json
import subprocess
import sys

import h5py
import numpy as np
import pytest

from schemas.case import Case
from solver.body.solver import BodySolver
from solver.body.stability import STABLE_FRACTION, measure
from solver.device.opencl import select_device
from solver.errors import CaseError, RunStopped
from solver.run.runner import Runner
from solver.setup.scene import build_scene

from ..conftest import CASES, ROOT, load_case_dict, minimum_between, point_a_trace

T_RUN = 0.1  # s: about 2,600 steps at the limit


def _solver(cfl: float, precision: str = "single") -> BodySolver:
    d = load_case_dict("turek_hron_csm3_quadratic.json")
    d["numerics"]["cfl"] = cfl
    scene = build_scene(Case.model_validate(d), CASES)
    return BodySolver(scene, select_device(None)[0], precision)


def _tip_and_speed_at(s: BodySolver, t_end: float) -> tuple[float, float]:
    """(uy of the particle nearest point A, interpolated to t_end; the largest particle
    speed there), stepping in blocks of 20 steps."""
    tip = int(np.argmin(np.linalg.norm(s.model.x0 - [0.6, 0.0, 0.2], axis=1)))
    t0, y0 = 0.0, 0.0
    while True:
        s.steps(20)
        t = s.read_state().time
        snap = s.snapshot()
        y = float(snap["displacement"][tip, 2])
        if t >= t_end or not np.isfinite(y):
            w = (t_end - t0) / (t - t0)
            return y0 + w * (y - y0), float(np.abs(snap["vel"]).max())
        t0, y0 = t, y


@pytest.fixture(scope="module")
def cfl_max() -> float:
    return measure(_solver(0.1)).cfl_max


def test_cfl_max_is_the_runs_limit(cfl_max) -> None:
    """Below the measured limit the beam moves as at cfl 0.1; above it a mode blows up.
    Measured at 0.1 s: point A at -13.4096 mm at cfl 0.1 and -13.4099 mm at 0.95 cfl_max
    (2e-5 apart), largest speed 0.311 m/s; at 1.1 cfl_max the state is NaN by then (at cfl
    0.34, 1.06 cfl_max, run to 0.3 s, speeds reached 430 m/s without any NaN)."""
    y_ref, v_ref = _tip_and_speed_at(_solver(0.1), T_RUN)
    y_below, _ = _tip_and_speed_at(_solver(0.95 * cfl_max), T_RUN)
    y_above, v_above = _tip_and_speed_at(_solver(1.1 * cfl_max), T_RUN)
    assert abs(y_below / y_ref - 1) < 1e-3, (y_ref, y_below)
    assert not v_above <= 10 * v_ref, (v_ref, v_above)  # a NaN counts as blown up


def test_same_limit_in_both_precisions(cfl_max) -> None:
    """The power iteration differences the device accelerations: single precision must not
    move the limit (measured 0.3197 single, 0.3199 double)."""
    d = measure(_solver(0.1, "double")).cfl_max
    assert abs(cfl_max / d - 1) < 0.01, (cfl_max, d)


def test_quadratic_and_cell_lower_the_limit(cfl_max) -> None:
    """The XML drawing (linear correction) allows about three times the step of the quadratic
    cell-quadrature drawing: cfl_max 0.966 against 0.320 (the kernels' own operators; no
    closed form to compare with, the ratio is the point)."""
    scene = build_scene(Case.model_validate(load_case_dict("turek_hron_csm3.json")), CASES)
    lin = measure(BodySolver(scene, select_device(None)[0], "single")).cfl_max
    assert lin > 2.5 * cfl_max, (lin, cfl_max)


def test_run_refuses_a_cfl_above_the_limit(cfl_max, tmp_path) -> None:
    d = load_case_dict("turek_hron_csm3_quadratic.json")
    d["numerics"]["cfl"] = round(1.02 * STABLE_FRACTION * cfl_max, 3)
    with pytest.raises(CaseError, match=r"numerics\.cfl: .* above the flexible bodies' stable"):
        Runner(Case.model_validate(d), tmp_path / "o.h5", base_dir=CASES, progress=False)
    d["numerics"]["cfl"] = round(0.98 * STABLE_FRACTION * cfl_max, 3)
    r = Runner(Case.model_validate(d), tmp_path / "o.h5", base_dir=CASES, progress=False)
    assert r.stability is not None and abs(r.stability.cfl_max / cfl_max - 1) < 1e-6


def test_check_reports_the_limit_and_refuses_above_it(cfl_max, tmp_case) -> None:
    """`check` measures it as `run` does: reported within the case's limits, exit code 2
    with the field named beyond them."""
    d = load_case_dict("turek_hron_csm3_quadratic.json")
    r = subprocess.run(
        [sys.executable, "-m", "solver", "check", str(CASES / "turek_hron_csm3_quadratic.json")],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert r.returncode == 0, r.stderr
    st = json.loads(r.stdout)["body_stability"]
    assert abs(st["cfl_max"] / cfl_max - 1) < 1e-6 and st["cfl_allowed"] < st["cfl_max"]
    d["numerics"]["cfl"] = 0.5
    r = subprocess.run(
        [sys.executable, "-m", "solver", "check", str(tmp_case(d))],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert r.returncode == 2 and "numerics.cfl: 0.5 is above" in r.stderr, r.stderr


def test_a_run_past_the_limit_stops_when_the_body_folds(cfl_max, tmp_path, monkeypatch) -> None:
    """Should a step outgrow the limit anyway (the refusal off here), the run stops when a
    body particle's det F goes non-positive, rather than finishing on a noisy state: such a
    state need not reach a NaN (cfl 0.34, 1.06 cfl_max, ran to 0.3 s before this check, with
    det F down to -5.7 and speeds of 377 m/s at 0.02 s). What it wrote stays readable."""
    import solver.run.simulation

    monkeypatch.setattr(solver.run.simulation, "refuse_unstable", lambda st, cfl: None)
    d = load_case_dict("turek_hron_csm3_quadratic.json")
    d["numerics"]["cfl"] = round(1.06 * cfl_max, 3)
    d["time"] = {"end": 0.05, "output_interval": 0.01}
    out = tmp_path / "o.h5"
    with pytest.raises(RunStopped, match=r"diverged at .*folded over \(det F <= 0"):
        Runner(Case.model_validate(d), out, base_dir=CASES, progress=False).run()
    with h5py.File(out, "r") as f:
        assert f["VTKHDF/Steps"].attrs["NSteps"] >= 1


@pytest.mark.parametrize(
    "name",
    sorted(p.stem for p in CASES.glob("*.json") if load_case_dict(p.name).get("flexible_bodies")),
)
def test_example_cases_are_within_their_stable_step(name: str, tmp_path) -> None:
    """Every example case with bodies passes the refusal that `run` applies (the schema test
    validates the files; this builds each solver and measures its step limit: a case over
    it raises CaseError here)."""
    r = Runner(
        Case.model_validate(load_case_dict(f"{name}.json")),
        tmp_path / "o.h5",
        base_dir=CASES,
        progress=False,
    )
    assert r.stability is not None


def _periodic_quadratic(clamp_neighbours: str) -> BodySolver:
    d = load_case_dict("cantilever3d_svk_periodic_quadratic.json")
    d["flexible_bodies"][0]["clamp_neighbours"] = clamp_neighbours
    scene = build_scene(Case.model_validate(d), CASES)
    return BodySolver(scene, select_device(None)[0], "double")


def test_complete_clamp_neighbours_lift_the_3d_quadratic_limit() -> None:
    """The periodic 3D beam with quadratic gradients and the cell quadrature is limited by
    its holding clamp particles: their sums reach only the clamp within 2h of the body, and
    the one-sided quadratic fit amplifies their gradients (up to 58 times the body's median
    here). Its highest mode is the first free particle of the top row beside the clamp
    cylinder, moving along x. With the holding particles' own clamp neighbours in the sums
    (clamp_neighbours complete) the limit is that of the point quadrature. Measured (double):
    cfl_max 0.0700 holding, 0.278 complete (0.277 with the point quadrature)."""
    held, whole = _periodic_quadratic("holding"), _periodic_quadratic("complete")
    lo, hi = measure(held).cfl_max, measure(whole).cfl_max
    assert 0.065 < lo < 0.075 and hi > 3.5 * lo, (lo, hi)
    # what complete adds: clamp particles only, every one of them at least 2h from the body
    # (so none holds it), and the holding ones unchanged
    mh, mw = held.model, whole.model
    ids_h, ids_w = set(mh.ids[mh.clamp].tolist()), set(mw.ids[mw.clamp].tolist())
    assert ids_h < ids_w and set(mh.ids[~mh.clamp].tolist()) == set(mw.ids[~mw.clamp].tolist())
    extra = mw.x0[np.isin(mw.ids, sorted(ids_w - ids_h))]
    body = mw.x0[~mw.clamp]
    h = held.scene.h
    nearest = np.min(np.linalg.norm(extra[:, None, [0, 2]] - body[None, :, [0, 2]], axis=2), 1)
    assert nearest.min() >= 2 * h * (1 - 1e-9), nearest.min() / h


def test_complete_clamp_neighbours_follow_featflow_in_2d(tmp_path) -> None:
    """The 2D cell drawing with complete clamp neighbours, first minimum of point A against
    FEATFLOW's history (-129.64 mm at 0.455 s, validate/reference/
    turek_hron_csm3_featflow_l4_dt0p005.csv) within the issue's 5% and 3%. Measured
    -132.86 mm at 0.465 s (+2.5%; holding: -131.18 mm, +1.2%). Both converge at first order
    to the same value: -131.02 / -130.03 mm complete, -129.99 / -129.37 holding at dp
    0.0025 / 0.00125, extrapolated -129.0 and -128.8."""
    d = load_case_dict("turek_hron_csm3_quadratic.json")
    d["flexible_bodies"][0]["clamp_neighbours"] = "complete"
    d["time"] = {"end": 0.7, "output_interval": 0.7}
    t, u = point_a_trace(d, tmp_path / "csm3_complete.h5")
    ts, ys = minimum_between(t, u[:, 2] * 1e3, 0.3, 0.7)
    assert abs(ys / -129.64 - 1) < 0.05 and abs(ts / 0.455 - 1) < 0.03, (ts, ys)

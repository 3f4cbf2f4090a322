"""Both rolling tanks (Idelsohn et al. 2008, as DualSPHysics' CaseRollingTankDeep/Hanging) run
1 s at a coarse resolution (dp = 4 mm, see validate/rolling_tank.py for how the flap is kept 4
particles across) under the measured roll series.

What the coupling issue asks: no particle lost, and the flap tip oscillates. Measured here
(PoCL, 2 cores), the tanks drawn with DualSPHysics' walls (inner layers on x = 0, 0.609 and
z = 0): deep 5,971 particles, 37 s; hanging 4,131 (CFL 0.1, as its DualSPHysics input), 58 s.
The flap's own bending (tip offset from the rigidly rolled flap) peaks at +43.2 mm (deep,
0.75 s) and +24.4 mm (hanging, 0.82 s) as the tank rolls one way, then swings back with the
roll (at 1 s: -1.1 and +15.0 mm); before the Verlet step completed the fluid force's kick
(coupling.cl, complete_fluid_kick) these were +40.4 / +24.0 mm, -0.9 / +16.7 mm.
Reference for the loads: the tank (a moving rigid mk) and the flap together carry the
fluid's weight, n m g, on time average (the fluid's mean acceleration over a second of
sloshing is small); measured -0.54% (deep) and -0.28% (hanging).
"""

from __future__ import annotations

import json

import h5py
import numpy as np
import pytest

from schemas.case import Case
from solver.run.runner import Runner
from solver.setup.geometry import generate
from validate.rolling_tank import ROOT, coarse_rolling_tank, tip_deflection


@pytest.fixture(scope="module", params=["deep", "hanging"])
def tank(request, tmp_path_factory) -> dict:
    name = request.param
    case = coarse_rolling_tank(name)
    out = tmp_path_factory.mktemp("tank") / f"{name}.h5"
    runner = Runner(case, out, base_dir=ROOT / "cases", progress=False)
    summary = runner.run()
    n_fluid = int(runner.scene.n_fluid)
    with h5py.File(out, "r") as f:
        g = f["probes"]["flap_tip"]
        t, pos, disp = g["time"][:], g["position"][:], g["displacement"][:]
        loads = {
            k: (f["probes"][k]["time"][:], f["probes"][k]["force"][:])
            for k in ("tank_load", "flap_load")
        }
    bend = tip_deflection(
        t,
        pos,
        pos[0] - disp[0],
        ROOT / "cases" / "data" / f"dsph_rollingtank_{name}_roll_angle.csv",
    )
    weight = n_fluid * case.constants.rho0 * case.dp**2 * abs(case.constants.gravity[2])
    return {
        "name": name,
        "summary": summary,
        "t": t,
        "bend": bend,
        "loads": loads,
        "weight": weight,
        "out": out,
    }


def test_runs_one_second_without_losing_a_particle(tank) -> None:
    s = tank["summary"]
    assert s.stopped is None
    assert s.sim_time >= 1.0
    assert s.n_excluded == 0


def test_flap_tip_swings_and_comes_back(tank) -> None:
    bend = tank["bend"]
    k = int(np.argmax(np.abs(bend)))
    peak = bend[k]
    assert abs(peak) > 0.010, f"{tank['name']}: flap bends only {peak * 1e3:.2f} mm"
    assert 0.3 < tank["t"][k] < 0.95, "the peak must be a turning point inside the run"
    assert abs(bend[-1]) < 0.75 * abs(peak), "the tip must swing back with the roll"


def test_tank_and_flap_carry_the_fluid_weight(tank) -> None:
    fz = sum(f[:, 2] for _, f in tank["loads"].values())
    t = tank["loads"]["tank_load"][0]
    mean = np.trapezoid(fz, t) / (t[-1] - t[0])
    assert abs(-mean / tank["weight"] - 1) < 0.03, (mean, tank["weight"])


def test_the_validation_record_quotes_the_bending_and_keeps_every_probe_sample(
    tank, tmp_path, monkeypatch
) -> None:
    """validate.fsi's record of a run: the flap bending it quotes is the one computed here
    from the tip probe and the roll series, and its CSV holds every probe sample, so a later
    run can be compared with it."""
    import validate.fsi as fsi

    monkeypatch.setattr(fsi, "OUT", tmp_path)
    fsi.write_record(f"rolling_tank_{tank['name']}", tank["out"], "How it ran.", record="part")
    text = (tmp_path / "part.md").read_text()
    bend, t = tank["bend"], tank["t"]
    assert f"largest {bend.max() * 1e3:+.2f} mm at t = {t[bend.argmax()]:.3f} s" in text, text
    assert f"most negative {bend.min() * 1e3:+.2f} mm" in text, text
    assert "det F" in text and (tmp_path / "part.png").is_file()
    tip = np.loadtxt(tmp_path / "part" / "flap_tip.csv", delimiter=",", skiprows=1)
    np.testing.assert_array_equal(tip[:, 0], t)
    with h5py.File(tank["out"], "r") as f:
        probes = {f"{name}.csv" for name in f["probes"]}
    assert {p.name for p in (tmp_path / "part").iterdir()} == probes


@pytest.mark.parametrize(
    "name, counts",
    [
        # GenCase's inclusive boxes on the 1 mm lattice, as DualSPHysics' CaseRollingTank*_Def.xml
        # draw them (import-dsph gives the same nodes): fluid 608 x 115 (deep) or 608 x 57
        # (hanging) interior nodes less the flap's; tank floor 618 x 9 + lid 618 x 8 + sides
        # 2 x 5 x 344 = 13,946 less the flap's nodes inside floor (4 x 5) or lid (4 x 4); flap
        # 4 x 120 (z -0.004..0.115) or 4 x 291 (z 0.058..0.348).
        ("deep", {1: 13_926, 2: 480, 240: 69_460}),
        ("hanging", {1: 13_930, 2: 1_164, 240: 34_656}),
    ],
)
def test_full_cases_draw_dualsphysics_tanks(name: str, counts: dict[int, int]) -> None:
    case = Case.model_validate(
        json.loads((ROOT / "cases" / f"rolling_tank_{name}.json").read_text())
    )
    ps = generate(case, ROOT / "cases")
    assert ps.counts_per_mk() == counts
    fluid, wall = ps.pos[ps.fluid], ps.pos[ps.mk == 1]
    # the walls' inner layers are one dp from the fluid on every side, as in DualSPHysics
    assert np.isclose(fluid[:, 0].min() - 0.001, 0.0) and np.isclose(fluid[:, 2].min(), 0.001)
    side = wall[np.isclose(wall[:, 2], 0.05)][:, 0]
    assert np.isclose(side[side < 0.3].max(), 0.0) and np.isclose(side[side > 0.3].min(), 0.609)

"""Both rolling tanks (Idelsohn et al. 2008, as DualSPHysics' CaseRollingTankDeep/Hanging) run
1 s at a coarse resolution (dp = 4 mm, see validate/rolling_tank.py for how the flap is kept 4
particles across) under the measured roll series.

What the coupling issue asks: no particle lost, and the flap tip oscillates. Measured here
(PoCL, 2 cores), the tanks drawn with DualSPHysics' walls (inner layers on x = 0, 0.609 and
z = 0): deep 5,971 particles, 37 s; hanging 4,131 (CFL 0.1, as its DualSPHysics input), 58 s.
The flap's own bending (tip offset from the rigidly rolled flap) peaks at +40.4 mm (deep,
0.75 s) and +24.0 mm (hanging, 0.86 s) as the tank rolls one way, then swings back with the
roll (at 1 s: -0.9 and +16.7 mm).
Reference for the loads: the tank (a moving rigid mk) and the flap together carry the
fluid's weight, n m g, on time average (the fluid's mean acceleration over a second of
sloshing is small); measured -0.53% (deep) and -0.28% (hanging).
"""

from __future__ import annotations

import h5py
import numpy as np
import pytest

from solver.run import Runner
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
        loads = {k: (f["probes"][k]["time"][:], f["probes"][k]["force"][:])
                 for k in ("tank_load", "flap_load")}
    bend = tip_deflection(t, pos, pos[0] - disp[0],
                          ROOT / "cases" / "data" / f"dsph_rollingtank_{name}_roll_angle.csv")
    weight = n_fluid * case.constants.rho0 * case.dp**2 * abs(case.constants.gravity[2])
    return {"name": name, "summary": summary, "t": t, "bend": bend, "loads": loads,
            "weight": weight}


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

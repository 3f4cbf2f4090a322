"""A flexible flap standing in a still tank stays still: the coupled time integration must not
pump energy into the structure.

Case: the deep rolling tank's CI twin (validate.rolling_tank, dp = 4 mm, flap 4 across) with
the tank held fixed, 0.3 s. The exact answer is rest. Switching gravity on at t = 0 launches an
elastic wave whose particle speed is at most sigma / (rho c) = g L / c, with L the flap's
height and c = sqrt(E / (rho (1 - nu^2))) its plane-stress wave speed (29 m/s for this twin's
scaled material: 0.043 m/s); water damps it. A coupling that feeds the structure's
particle-scale modes shows up as a median particle speed far above that.

Measured (PoCL, 2 cores): symplectic, single-rate (the structure and fluid integrated together,
the fluid force evaluated twice per step): median 0.0011 m/s, largest 0.011 m/s. Verlet (one
force evaluation per step) with the fluid force F^n simply held over the structure's
symplectic step: median 0.75 m/s, largest 2.7 m/s, det F 0.94..1.05, the flap's particles
rattling at about 700 times the symplectic figure; with complete_fluid_kick (the velocity
takes the trapezoid of F^n and F^(n+1), coupling.cl): median 0.0021 m/s, largest 0.011.
At the slides' dp = 1 mm, 0.05 s, median structure speed: symplectic single-rate
0.016 -> 0.023 m/s; Verlet single-rate 0.026 -> 0.31 held, 0.015 -> 0.023 completed; Verlet
sub-cycled (k = 2..3) 0.15 -> 0.86 held, 0.018 -> 0.032 completed; symplectic sub-cycled (the
mid-step force held over the sub-steps, not yet corrected) 0.08 -> 0.74. The full deep tank's
Verlet sub-cycled run with the held force reached structure speeds of 20-30 m/s and stalled
at t = 1.87 s.

Sub-cycled (body_subcycling auto for symplectic, on for Verlet, which auto keeps
single-rate), on this twin with E x 4 (k = 2), median speed at 0.3 s against the bound
0.021 m/s: single-rate 0.0023 (Verlet; symplectic 0.0028); symplectic with the corrector's
force (fluid at mid-step, structure at the step's start) held over the sub-steps 2.09, the flap
rattling;
symplectic now (coupled.py: a trial of the sub-steps gives the structure's mean state for the
corrector, then the sub-steps run again under the corrector's force) 0.0035;
Verlet 0.014. At the slides' dp, 0.05 s, symplectic sub-cycled now: 0.019 -> 0.030 m/s.
With E x 9 (k = 3) and x 16 (k = 4) sub-cycling is not stable on this light flap (fluid /
structure density 3.3): symplectic 0.024 and 0.21 m/s against 0.0054 and 0.013 single-rate;
with the flap 4 and 16 times denser at k = 4: 0.023 and 0.019 against 0.013 and 0.015
(subcycling.subcycling_warning). Two alternatives measured on the same five runs (k = 2, 3, 4 at
density ratio 3.3; k = 4 at 0.83 and 0.21): the step-start force held with its kick completed
to the trapezoid (momentum not exact) 0.0024, 0.052, 0.083, 0.031, 0.015; one trial under F^n
corrected by dt (F_c - F^n) in velocity and dt^2 / 2 (F_c - F^n) in position, no second pass,
0.0075, 0.011, 0.016, 0.052, 0.056. No scheme is best throughout.

With the compensated structure positions (3f3e025; every figure above predates them), at
0.3 s: E x 4, single-rate Verlet 0.00042 and symplectic 0.00049, symplectic sub-cycled
(k = 2) 0.00077, Verlet sub-cycled (k = 2) 0.0057; E x 9, symplectic single-rate 0.00056
against 0.024 at k = 3; E x 16, 0.00081 against 0.11 at k = 4. The rounding had raised the
single-rate figures 4 to 5 times; the rattling from k = 3 on is the coupling's.
"""

from __future__ import annotations

import numpy as np
import pytest

from solver.run.runner import Runner
from validate.rolling_tank import ROOT, start_up_bound, still_twin


@pytest.mark.parametrize(
    ("integrator", "subcycling", "stiffer"),
    [
        ("symplectic", "off", 1.0),
        ("verlet", "off", 1.0),
        # E x 4 doubles the structure's wave speed, so sub-cycling takes k = 2 sub-steps
        ("symplectic", "auto", 4.0),
        ("verlet", "on", 4.0),
    ],
)
def test_flap_in_a_still_tank_stays_still(
    tmp_path, integrator: str, subcycling: str, stiffer: float
) -> None:
    case = still_twin(integrator, subcycling, stiffer)
    runner = Runner(case, tmp_path / "still.h5", base_dir=ROOT / "cases", progress=False)
    summary = runner.run()
    assert summary.stopped is None
    if subcycling != "off":
        assert runner.solver.k == 2
    bound = start_up_bound(case)
    speed = np.linalg.norm(runner.solver.bodies.snapshot()["vel"], axis=1)
    assert np.median(speed) < bound, (
        f"median structure speed {np.median(speed):.4f} m/s "
        f"against the start-up bound g L / c = {bound:.4f} m/s"
    )

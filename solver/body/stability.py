"""The structure's stable time step, measured on its own discrete operator.

The symplectic scheme (drift, kick, drift) is stable while dt omega_max < 2, where omega_max is
the highest frequency of the linearised structure, sqrt of the largest eigenvalue of
M^-1 K. The step flexsph takes is cfl h / c_s, so the stable limit is a Courant number
cfl_max = 2 c_s / (h omega_max). h / c_s alone does not bound omega_max: the gradient
correction and the quadrature change the operator's shortest modes. Measured here (power
iteration, double precision, dp 0.005) and against runs at 0.3 s:
- CSM3 as the XML draws it (linear correction): cfl_max 0.966;
- cell-centred CSM3 with quadratic gradients: 0.367 (runs at cfl 0.33: correct; at 0.40:
  |v| up to 13 m/s against 0.48, no NaN);
- the same with energy_quadrature cell: 0.320 (0.31: correct; 0.34: |v| 430 m/s, no NaN);
- the periodic 3D beam, quadratic + cell: 0.070 (cfl 0.2 stops with NaN at step 183). Its
  highest mode is one particle, the first free one of the top row beside the clamp
  cylinder, moving along x (0.277 with the point quadrature: the same mode). It is set by
  the holding clamp particles above the beam, whose sums reach only the clamp within 2h of
  the body: the one-sided quadratic fit gives them gradients up to 58 times the body's
  median (5.5 times in 2D). With clamp_neighbours complete (their own clamp neighbours in
  the sums too) the limit is 0.278.
Beyond the limit the run need not produce a NaN: the acceleration bound sqrt(h / |a|) caps
the blow-up at a noisy state, so a run can finish on garbage. Hence the refusal up front.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from solver.body.solver import BodySolver
from solver.errors import CaseError

# Refused above this fraction of cfl_max: measured on CSM3 at 0.90 (quadratic) and 0.97
# (cell) of it, the runs are correct; the power iteration approaches omega_max from below.
STABLE_FRACTION = 0.9
MAX_ITERATIONS = 300
TOLERANCE = 1e-4  # relative change of the Rayleigh quotient over CHECK_EVERY iterations
CHECK_EVERY = 10


@dataclass(frozen=True)
class BodyStability:
    omega_max: float  # rad/s, at the reference configuration
    cfl_max: float  # the Courant number at which dt omega_max = 2
    iterations: int

    def as_dict(self) -> dict[str, float | int]:
        return {
            "omega_max_rad_s": self.omega_max,
            "cfl_max": self.cfl_max,
            "cfl_allowed": STABLE_FRACTION * self.cfl_max,
            "iterations": self.iterations,
        }


def measure(s: BodySolver) -> BodyStability:
    """omega_max by power iteration on central differences of the device's own accelerations
    about the reference positions (free particles only: clamps follow their motion), so
    every option the kernels were built with (correction, quadrature, hourglass, periodicity)
    is in it. Leaves the solver at the reference state with its forces evaluated."""
    m, scene = s.model, s.scene
    free = ~m.clamp
    axes = list(scene.axes())
    x0 = m.x0.astype(np.float64)
    # a strain of 1e-3 (1e-2 in single precision, where positions resolve 1e-7 of the
    # domain's size); central differences cancel the quadratic term
    eps = (1e-3 if s.double else 1e-2) * scene.case.dp
    v = np.zeros((m.ns, 3))
    v[np.ix_(free, axes)] = np.random.default_rng(1).standard_normal((int(free.sum()), len(axes)))
    lam, prev, it = 0.0, -1.0, 0
    for it in range(1, MAX_ITERATIONS + 1):
        v /= np.abs(v).max()
        s.set_positions(x0 + eps * v)
        ap = s.accelerations()
        s.set_positions(x0 - eps * v)
        am = s.accelerations()
        av = (am - ap) / (2 * eps)  # K v / m: minus the acceleration's derivative along v
        av[~free] = 0.0
        lam = float((v * av).sum() / (v * v).sum())
        v = av
        if it % CHECK_EVERY == 0:
            if abs(lam - prev) <= TOLERANCE * abs(lam):
                break
            prev = lam
    s.set_positions(x0)
    s.forces()
    omega = math.sqrt(max(lam, 0.0))
    dt_per_cfl = m.body_dt(scene.h, 1.0)
    cfl_max = 2.0 / (omega * dt_per_cfl) if omega > 0 else math.inf
    return BodyStability(omega, cfl_max, it)


def refuse_unstable(st: BodyStability, cfl: float) -> None:
    if cfl <= STABLE_FRACTION * st.cfl_max:
        return
    raise CaseError(
        f"numerics.cfl: {cfl:g} is above the flexible bodies' stable limit: their discrete "
        f"operator's highest frequency is {st.omega_max:.4g} rad/s (measured at the reference "
        f"state), the symplectic step needs dt omega < 2, so cfl_max = {st.cfl_max:.3g}; use "
        f"cfl <= {STABLE_FRACTION * st.cfl_max:.3g} ({STABLE_FRACTION:g} of it). Quadratic "
        "gradient correction and energy_quadrature 'cell' raise the highest frequency "
        "(solver/body/stability.py)"
    )

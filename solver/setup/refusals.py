"""The rules that judge a scene before anything is built on a device: what single precision
cannot resolve, and the fluid step the measurements call quiet. check and run both apply
them (the measurements are in docs/stability.md)."""

from __future__ import annotations

import math

import numpy as np

from solver.setup.scene import Scene

# Positions must resolve this fraction of dp (one part in a thousand: the kernel sums and
# a slow particle's per-step displacement both live at that scale).
POSITION_RESOLUTION = 1e-3


def _far_from_origin(scene: Scene, precision: str) -> None:
    """Refuse single precision where the domain lies so far from the origin that float32
    positions cannot resolve POSITION_RESOLUTION * dp (DualSPHysics keeps cell-relative
    positions for this; flexsph keeps absolute ones and says so up front)."""
    if precision != "single":
        return
    reach = float(max(np.abs(scene.dom_min).max(), np.abs(scene.dom_max).max()))
    ulp = float(np.spacing(np.float32(reach)))
    dp = scene.case.dp
    if ulp > POSITION_RESOLUTION * dp:
        from solver.errors import CaseError

        safe = POSITION_RESOLUTION * dp / float(np.finfo(np.float32).eps)
        raise CaseError(
            f"numerics.precision: single precision resolves positions only to {ulp:.2g} m "
            f"at {reach:.4g} m from the origin, more than {POSITION_RESOLUTION:g} dp "
            f"({POSITION_RESOLUTION * dp:.2g} m); use precision 'double', or move the "
            f"geometry to within about {safe:.3g} m of the origin"
        )


# Single precision and stiff bodies: float32 rounding in F gives accelerations of about
# (E / rho) * eps / dp. Measured on the CSM3 beam (g = 2 m/s^2, dp = 0.005, make stability):
# at (E / rho) eps / (dp |g|) = 0.12 single equals double (-4.0% mean, +3.3% frequency); at
# 0.36 the tip signal is rounding noise (+92% mean). Refused above this ratio.
STIFF_SINGLE_RATIO = 0.2


def _too_stiff(scene: Scene, precision: str) -> None:
    if precision != "single" or not scene.case.flexible_bodies:
        return
    g = scene.gravity_in_plane()
    if g <= 0:
        return
    eps = float(np.finfo(np.float32).eps)
    for k, b in enumerate(scene.case.flexible_bodies):
        ratio = b.youngs_modulus / b.density * eps / (scene.case.dp * g)
        if ratio > STIFF_SINGLE_RATIO:
            from solver.errors import CaseError

            raise CaseError(
                f"numerics.precision: flexible_bodies[{k}] (mk {b.mk}) is too stiff for single "
                f"precision at this dp: rounding in its deformation gradient makes "
                f"accelerations of about {ratio * g:.2g} m/s^2 against |g| = {g:.3g} m/s^2 "
                f"(ratio {ratio:.2f} > {STIFF_SINGLE_RATIO}); use precision 'double'"
            )


def precision_guard(scene: Scene, precision: str) -> None:
    """What single precision cannot do, refused up front (by check and by run)."""
    _far_from_origin(scene, precision)
    _too_stiff(scene, precision)


def fluid_limit(scene: Scene) -> str:
    """Which fluid bound sets the first dt: the sound speed (h / c0) or the forces
    (sqrt(h / |a|), gravity at t = 0)."""
    g = scene.gravity_in_plane()
    dtf = math.sqrt(scene.h / g) if g > 0 else math.inf
    dtcv = scene.h / scene.c0 if scene.c0 > 0 else math.inf
    return "fluid sound speed (h / c0)" if dtcv <= dtf else "forces (sqrt(h / |g|))"


# The fluid's stable step is not measured per case as the structure's is. On the 2D dam
# break (docs/stability.md, `make stability`, symplectic, c0 = 20 sqrt(g H)) cfl 0.05 to 0.6
# give the same front and keep max |rho/rho0 - 1| at 0.42%; at 0.8 and 1.0 the run goes on
# with 6.66% and 7.39%: density noise, not divergence, so a warning rather than a refusal.
FLUID_CFL_QUIET = 0.6


def fluid_cfl_warning(scene: Scene) -> str | None:
    """A warning when a scene with fluid runs above the largest cfl measured quiet."""
    cfl = scene.case.numerics.cfl
    if scene.n_fluid == 0 or cfl <= FLUID_CFL_QUIET:
        return None
    return (
        f"numerics.cfl: {cfl:g} is above {FLUID_CFL_QUIET}, the largest fluid Courant "
        "number measured free of step noise: on the 2D dam break (docs/stability.md) cfl "
        "0.05 to 0.6 keep max |rho/rho0 - 1| at 0.42% with the same front, cfl 0.8 and "
        "1.0 run on with 6.66% and 7.39%; compare with cfl <= 0.6 before trusting "
        "pressures and loads"
    )

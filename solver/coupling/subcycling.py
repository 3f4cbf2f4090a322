"""When the flexible bodies take sub-steps within a fluid step: a pure function of the
scene (no OpenCL), so that `check` and the coupled solver take one decision. The measurements
behind the limits are in docs/coupling.md."""

from __future__ import annotations

import math

from solver.setup.scene import Scene

MAX_SUBSTEPS = 64


def substeps_for(dt_fluid: float, dt_struct: float, k_max: int = MAX_SUBSTEPS) -> int:
    """Structure sub-steps per fluid step from the two time-step limits: the fewest that keep
    each sub-step within the structure's limit while the fluid takes its own, k =
    ceil(dt_fluid / dt_struct), at most k_max (the cap subcycling_limit sets). The fluid step
    is min(dt_fluid, k dt_struct), as dt_finish_coupled applies it: the fluid's own limit
    unless the cap holds k below the ratio. Rounding the ratio down instead held the fluid to
    k structure steps, which for a ratio between 1 and 2 is the single-rate step (the hanging
    rolling tank at rest: 1.5, a third more fluid steps)."""
    if dt_struct <= 0:
        return 1
    ratio = dt_fluid / dt_struct
    return max(1, min(k_max, math.ceil(ratio * (1 - 1e-9))))


# Sub-cycling with 3 or more sub-steps fed a light flap's particle-scale modes (the deep tank's
# CI twin held still, tests/coupling/test_coupling_stability.py: remeasured with the compensated
# positions, 42 and 140 times the single-rate speeds at k = 3 and 4); 2 did not, nor did 4
# with a flap five times heavier than the fluid. The rule is wider than the evidence: the dam
# break's plate (0.86, k = 4) and the CI hydrostatic plate (1.0, k = 16) stayed smooth under it.
RISKY_SUBSTEPS = 3
RISKY_DENSITY_RATIO = 0.5


def _light_bodies(scene: Scene) -> list[tuple[int, float]]:
    """(mk, rho0 / density) of the bodies in the density range where sub-cycling at
    RISKY_SUBSTEPS or more rattled a structure."""
    rho_f = scene.case.constants.rho0
    return [
        (b.mk, rho_f / b.density)
        for b in scene.case.flexible_bodies
        if rho_f / b.density >= RISKY_DENSITY_RATIO
    ]


def _bodies_text(light: list[tuple[int, float]]) -> str:
    return ", ".join(f"mk {mk} (rho0 / density = {r:.2f})" for mk, r in light)


def subcycling_limit(scene: Scene) -> tuple[int, str]:
    """The most structure sub-steps per fluid step that numerics.body_subcycling allows
    in this scene, and why. 'auto' stays inside what was measured stable: a symplectic fluid;
    at most RISKY_SUBSTEPS - 1 sub-steps when a body is light. A Verlet fluid sub-cycled at
    k = 2 left the still flap's particles 6 times faster than single-rate (median 0.014
    against 0.0023 m/s at 0.3 s; symplectic 0.0035 against 0.0028: 1.3 times;
    tests/coupling/test_coupling_stability.py, E x 4), so 'auto' keeps it single-rate."""
    num = scene.case.numerics
    if not scene.n_fluid or not scene.case.flexible_bodies:
        return 1, "single-rate: the scene is not coupled"
    if num.body_subcycling == "off":
        return 1, "single-rate: body_subcycling off"
    if num.body_subcycling == "on":
        return MAX_SUBSTEPS, f"body_subcycling on: up to {MAX_SUBSTEPS} sub-steps"
    if num.integrator == "verlet":
        return 1, (
            "single-rate: body_subcycling auto does not sub-cycle a Verlet fluid "
            "(measured to feed a flap's particle-scale modes; 'on' forces it)"
        )
    light = _light_bodies(scene)
    if light:
        kmax = RISKY_SUBSTEPS - 1
        return kmax, (
            f"body_subcycling auto: at most {kmax} sub-steps, for the bodies "
            f"less than {1 / RISKY_DENSITY_RATIO:g} times as dense as the fluid "
            f"{_bodies_text(light)} ('on' allows more, with a warning)"
        )
    return MAX_SUBSTEPS, (
        f"body_subcycling auto: up to {MAX_SUBSTEPS} sub-steps (every "
        f"body at least {1 / RISKY_DENSITY_RATIO:g} times as dense as the "
        "fluid)"
    )


def subcycling_warning(scene: Scene, k: int) -> str | None:
    """A warning when k sub-steps run under a body whose fluid/structure density ratio is in
    the range where sub-cycling was measured to rattle the structure ('on' only: 'auto'
    stays out of it); None otherwise."""
    light = _light_bodies(scene)
    if k < RISKY_SUBSTEPS or not light:
        return None
    return (
        f"numerics.body_subcycling: on takes k = {k} structure sub-steps per fluid "
        f"step with the light bodies {_bodies_text(light)}; with k >= {RISKY_SUBSTEPS} and "
        f"rho0 / density >= {RISKY_DENSITY_RATIO} sub-cycling was measured to feed the "
        "structure's particle-scale modes of a flap standing in a still tank (42 times "
        "the single-rate particle speeds at k = 3, 140 times at k = 4, in 0.3 s); with a "
        "symplectic fluid, not "
        "those of the dam break's plate (k = 4) or of a plate under a water column (k = "
        "16), which a Verlet fluid rattles at k = 15; compare with body_subcycling "
        "'auto' or 'off' before trusting the structure's history"
    )

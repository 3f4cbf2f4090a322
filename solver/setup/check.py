"""`check`: what a case will be, without running it."""

from __future__ import annotations

import math

import numpy as np

from solver.body.model import BodyModel
from solver.setup.scene import Scene


def _nbytes(plan: dict[str, np.ndarray | int]) -> int:
    # as the solvers allocate: a byte count of at least 16, or the array uploaded
    return sum(max(v, 16) if isinstance(v, int) else v.nbytes for v in plan.values())


def estimate_memory(scene: Scene, double: bool, model: BodyModel | None = None) -> dict[str, int]:
    """Device bytes by part (fluid, bodies, coupling), summed from the same buffer lists
    the solvers allocate from. A structure's reference pairs (indices, corrected gradients,
    hourglass weights) dominate a 3D body: 1.88 kB per particle in single precision
    (cases/cantilever3d_svk.json), against 0.16 kB per fluid or wall particle
    (cases/dambreak2d.json)."""
    from solver.body.buffers import body_buffers
    from solver.coupling.buffers import coupling_buffer_bytes
    from solver.device.programs import build_spec
    from solver.fluid.buffers import memory_plan as fluid_memory_plan
    from solver.motion.table import build_motions

    real = np.float64 if double else np.float32
    case = scene.case
    out: dict[str, int] = {}
    bodies = bool(case.flexible_bodies)
    coupled = bodies and scene.n_fluid > 0
    if bodies and model is None:
        from solver.body.model import build_bodies

        model = build_bodies(scene)
    defs = build_spec(
        scene,
        "double" if double else "single",
        body_dt=model.body_dt(scene.h, case.numerics.cfl) if model else None,
    ).defines
    if model is not None:
        motions = (
            build_motions(case, scene.base_dir) if defs.get("HAS_CLAMP_MOTION") == "1" else None
        )
        out["bodies"] = _nbytes(
            body_buffers(model, scene, real, defs.get("CELL_QUADRATURE") == "1", motions, coupled)
        )
    if scene.n_fluid:
        motions = (
            build_motions(case, scene.base_dir) if defs.get("HAS_FLUID_MOTION") == "1" else None
        )
        sets, rest = fluid_memory_plan(scene, real, coupled, motions)
        out["fluid"] = sum(_nbytes(st) for st in sets) + _nbytes(rest)
    if coupled:
        out["coupling"] = _nbytes(coupling_buffer_bytes(scene, model, real))
    return out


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


def body_substeps(scene: Scene, dt_fluid: float, dt_struct: float) -> tuple[int, str]:
    """k as CoupledSolver.choose_substeps picks it from the first step's limits (1 when the
    scene is single-rate), and why (solver.coupling.subcycling.subcycling_limit)."""
    from solver.coupling.subcycling import subcycling_limit, substeps_for

    k_max, why = subcycling_limit(scene)
    return substeps_for(dt_fluid, dt_struct, k_max), why


def report(
    scene: Scene,
    precision: str | None = None,
    device_label: str | None = None,
    model: BodyModel | None = None,
) -> dict[str, object]:
    """model: the scene's structure, when the caller has built it already (check's Runner)."""
    case = scene.case
    prec = precision or case.numerics.precision
    precision_guard(scene, prec)
    dt0 = scene.first_dt()
    bodies = []
    limit = fluid_limit(scene) if scene.n_fluid else "none"
    substeps, substeps_why = None, None
    warnings_out = [w for w in (fluid_cfl_warning(scene),) if w]
    if case.flexible_bodies:
        if model is None:
            from solver.body.model import build_bodies

            model = build_bodies(scene)
        dts = model.body_dt(scene.h, case.numerics.cfl)
        substeps, substeps_why = body_substeps(scene, dt0, dts)
        if scene.n_fluid == 0:
            dt0, limit = dts, "structure sound speed"
        elif substeps > 1:
            # as dt_finish_coupled: the fluid step is min(fluid limit, k structure limits)
            if substeps * dts < dt0:
                dt0, limit = substeps * dts, "structure sound speed"
            limit += f" (the structure takes {substeps} sub-steps per fluid step)"
        elif dts < dt0:
            dt0, limit = dts, "structure sound speed"
        from solver.coupling.subcycling import subcycling_warning

        msg = subcycling_warning(scene, substeps)  # substeps is 1 without fluid
        if msg:
            warnings_out.append(msg)
        for k, b in enumerate(case.flexible_bodies):
            row = {
                "mk": b.mk,
                "particles": model.body_counts[k],
                "clamp_particles": model.clamp_counts[k],
                "particles_across": model.across[k],
                "constitutive_model": b.constitutive_model,
                "gradient_correction": b.gradient_correction,
                "energy_quadrature": b.energy_quadrature,
                "clamp_neighbours": b.clamp_neighbours,
            }
            if b.gradient_correction == "quadratic" and model.linear_fallback:
                # particles whose neighbours cannot carry the quadratic moments (a corner)
                row["linear_correction_particles"] = model.linear_fallback[k]
            if not b.clamp_mks:
                row["note"] = "free body: no clamp holds it"
            bodies.append(row)
    steps = int(math.ceil(case.time.end / dt0))
    memory = estimate_memory(scene, prec == "double", model)
    counts = scene.particles.counts_per_mk()
    est_wall, cal_note = None, "no calibration: run `make bench` on this device"
    if device_label:
        from solver.device import calibration

        structure_only = not scene.n_fluid
        key = calibration.STRUCTURE if structure_only else case.numerics.integrator
        r = calibration.rate(device_label, prec, key, scene.n)
        if r and structure_only:
            est_wall = steps * scene.n / r
            cal_note = (
                f"from {r / 1e6:.2f} M particle-steps/s at {scene.n} particles, "
                f"interpolated from `make bench`'s CSM3 runs on {device_label}; "
                "probes and output add to it"
            )
        elif r:
            est_wall = steps * scene.n / r
            cal_note = (
                f"a lower bound, from {r / 1e6:.2f} M particle-steps/s at {scene.n} "
                f"particles, interpolated from `make bench`'s dam breaks on "
                f"{device_label}; the bench times a dam break's first steps, where "
                "wall particles without fluid neighbours cost little: once the water "
                "covers the walls a step costs up to 1.5x more (the default dam break "
                "runs at 0.65x that rate on average), and structure sub-steps, probes "
                "and output add to it"
            )
    roles = {g.mk: g.role for g in case.geometry}
    return {
        "name": case.name,
        "dimension": case.dimension,
        "particles": scene.n,
        "fluid_particles": scene.n_fluid,
        "boundary_particles": scene.n - scene.n_fluid,
        "counts_per_mk": {str(k): {"count": v, "role": roles[k]} for k, v in counts.items()},
        "dp": case.dp,
        "h": scene.h,
        "c0": scene.c0,
        "hswl": scene.hswl,
        "first_dt": dt0,
        "dt_limited_by": limit,
        "flexible_bodies": bodies,
        "estimated_steps": steps,
        "body_substeps_per_step": substeps,
        "body_subcycling": substeps_why,
        "estimated_particle_steps": steps * scene.n,
        "estimated_wall_s": est_wall,
        "estimated_wall_note": cal_note,
        "precision": prec,
        "estimated_device_memory_bytes": sum(memory.values()),
        "estimated_device_memory_by_part": memory,
        "domain": {
            "min": np.round(scene.dom_min, 9).tolist(),
            "max": np.round(scene.dom_max, 9).tolist(),
        },
        "cells": list(scene.ncells),
        "warnings": warnings_out,
    }

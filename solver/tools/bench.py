"""`make bench`: fluid throughput on the 2D dam break at about 25,000 particles.

Prints one JSON line per configuration and a table: particle-steps per second and nanoseconds
per particle-step, single and double precision, for both integrators.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

from schemas.case import Case
from solver.device import calibration
from solver.device.opencl import select_device
from solver.fluid.solver import FluidSolver
from solver.run.runner import MAX_BATCH, Runner
from solver.setup.scene import build_scene
from solver.tools import CHECKOUT

L = 0.146


def dambreak(dp_div: int, integrator: str, walls: str = "dbc") -> Case:
    """The dam break at dp = L / dp_div; walls 'mdbc': its tank mDBC with no slip."""
    d = json.loads((CHECKOUT / "cases" / "dambreak2d.json").read_text())
    dp = L / dp_div
    d["dp"] = dp
    d["lattice_origin"] = [dp / 2, 0.0, dp / 2]
    d["geometry"][1]["point"] = [-3 * dp, 0.0, -3 * dp]
    d["geometry"][1]["size"] = [4 * L + 6 * dp, 0.0, 0.45 + 3 * dp]
    d["numerics"]["integrator"] = integrator
    d["probes"] = []
    if walls == "mdbc":
        d["boundary_conditions"] = [{"mks": [0], "method": "mdbc", "slip": "no_slip"}]
    return Case.model_validate(d)


def dambreak3d(dp: float, integrator: str) -> tuple[Case, Path]:
    """cases/dambreak3d_fsi.json (the seed's 3D dam break with its plate) at a coarser dp,
    for the 3D calibration rows: the plate then thinner than 4 across (allow_thin), no
    probes."""
    path = CHECKOUT / "cases" / "dambreak3d_fsi.json"
    d = json.loads(path.read_text())
    d["dp"] = dp
    d["numerics"]["integrator"] = integrator
    d["flexible_bodies"][0]["allow_thin"] = True
    d["probes"] = []
    return Case.model_validate(d), path.parent


def _time(sol: object, steps: int) -> tuple[float, float]:
    """Best-of-three wall time of `steps` steps after a warm-up, and the simulated time. The
    steps go in batches with a read of the state between, as the run loop sends them."""
    sol.steps(20)  # type: ignore[attr-defined]  # warm-up: first launches, caches, transient
    sol.read_state()  # type: ignore[attr-defined]
    # Best of three: on a shared machine timings vary by tens of per cent between runs.
    wall = float("inf")
    for _ in range(3):
        t0 = time.perf_counter()
        for done in range(0, steps, MAX_BATCH):
            sol.steps(min(MAX_BATCH, steps - done))  # type: ignore[attr-defined]
            st = sol.read_state()  # type: ignore[attr-defined]
        wall = min(wall, time.perf_counter() - t0)
    return wall, st.time


def _row(
    name: str,
    n: int,
    case: Case,
    precision: str,
    steps: int,
    wall: float,
    device: str,
    sim_time: float,
) -> dict[str, object]:
    ps = n * steps / wall
    return {
        "case": name,
        "particles": n,
        "integrator": case.numerics.integrator,
        "precision": precision,
        "steps": steps,
        "best_of": 3,
        "wall_s": round(wall, 3),
        "steps_per_s": round(steps / wall, 1),
        "particle_steps_per_s": round(ps),
        "ns_per_particle_step": round(1e9 / ps, 1),
        "device": device,
        "sim_time": sim_time,
    }


def profile(case: Case, precision: str, device: str | None, steps: int) -> dict[str, object]:
    """Device time per step of each fluid kernel (OpenCL profiling events), after a warm-up:
    where a step's time goes, to measure a change against."""
    from solver.device.engine import Engine
    from solver.device.programs import build_spec

    dev, info = select_device(device)
    scene = build_scene(case)
    sol = FluidSolver(
        scene, dev, precision, engine=Engine.create(dev, build_spec(scene, precision), profile=True)
    )
    sol.steps(20)
    sol.read_state()
    sol.events = []
    t0 = time.perf_counter()
    sol.steps(steps)
    sol.queue.finish()
    wall = time.perf_counter() - t0
    ms: dict[str, float] = {}
    for name, ev in sol.events:
        ms[name] = ms.get(name, 0.0) + (ev.profile.end - ev.profile.start) * 1e-6 / steps
    return {
        "case": "dambreak2d",
        "particles": scene.n,
        "integrator": case.numerics.integrator,
        "precision": precision,
        "steps": steps,
        "wall_ms_per_step": round(1e3 * wall / steps, 3),
        "kernel_ms_per_step": {
            k: round(v, 4) for k, v in sorted(ms.items(), key=lambda kv: -kv[1])
        },
        "device": info.label,
    }


def measure(
    case: Case, precision: str, device: str | None, steps: int, name: str = "dambreak2d"
) -> dict[str, object]:
    dev, info = select_device(device)
    scene = build_scene(case)
    wall, t = _time(FluidSolver(scene, dev, precision), steps)
    return _row(name, scene.n, case, precision, steps, wall, info.label, t)


def measure_runner(
    name: str,
    path: Path,
    precision: str,
    device: str | None,
    steps: int,
    dp_factor: float = 1.0,
    case: Case | None = None,
) -> dict[str, object]:
    """A whole case's step (structure or coupled) through the Runner's solver; dp_factor
    refines the case's dp; case: a variant of the case at path to run instead."""
    if case is None:
        case = Case.model_validate_json(path.read_text())
    if dp_factor != 1.0:
        case = case.model_copy(update={"dp": case.dp * dp_factor})
    r = Runner(
        case,
        Path("/dev/null"),
        base_dir=path if path.is_dir() else path.parent,
        device=device,
        precision=precision,
        progress=False,
    )
    wall, t = _time(r.solver, steps)
    return _row(name, r.scene.n, case, precision, steps, wall, r.dev_info.label, t)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--device")
    ap.add_argument("--steps", type=int, default=200)
    ap.add_argument("--dp-div", type=int, default=105, help="dp = L / this (105: ~25k)")
    ap.add_argument(
        "--calibrate-dp-div",
        type=lambda v: [int(x) for x in v.split(",") if x],
        default=[50, 25],
        help="smaller dam breaks for check's calibration by size "
        "(50: ~6,000 particles, 25: ~1,700)",
    )
    ap.add_argument(
        "--no-structures",
        action="store_true",
        help="skip CSM3 and the dam break with a flexible plate",
    )
    ap.add_argument(
        "--profile",
        action="store_true",
        help="only print each kernel's device time per step (single precision)",
    )
    a = ap.parse_args()
    if a.profile:
        for integrator in ("symplectic", "verlet"):
            r = profile(dambreak(a.dp_div, integrator), "single", a.device, a.steps)
            print(json.dumps(r), flush=True)
            print(f"{integrator}: {r['particles']} particles, {r['wall_ms_per_step']} ms a step")
            for k, v in r["kernel_ms_per_step"].items():  # type: ignore[attr-defined]
                print(f"  {k:<22}{v:>9.3f} ms  {100 * v / r['wall_ms_per_step']:5.1f}%")
        return
    rows = []
    cases = CHECKOUT / "cases"
    for integrator in ("symplectic", "verlet"):
        for prec in ("single", "double"):
            # the calibration by size: the bench's scene, then smaller ones (printed, not
            # tabled); check interpolates between them
            for div in (a.dp_div, *a.calibrate_dp_div):
                r = measure(dambreak(div, integrator), prec, a.device, a.steps)
                print(json.dumps(r), flush=True)
                calibration.record(
                    str(r["device"]),
                    prec,
                    integrator,
                    float(r["particle_steps_per_s"]),  # type: ignore[arg-type]
                    int(r["particles"]),
                )  # type: ignore[arg-type]
                if div == a.dp_div:
                    rows.append(r)
    # mDBC walls beside DBC: the same dam break, symplectic, single (docs/walls.md)
    r = measure(
        dambreak(a.dp_div, "symplectic", "mdbc"), "single", a.device, a.steps, "dambreak2d_mdbc"
    )
    print(json.dumps(r), flush=True)
    rows.append(r)
    if not a.no_structures:
        # CSM3 (699 particles; 1,554 at 8 across for the calibration): per-step overhead
        # decides; structure-only scenes get their own calibration in `check`
        for prec in ("single", "double"):
            for factor in (1.0, 0.5):
                r = measure_runner(
                    "turek_hron_csm3",
                    cases / "turek_hron_csm3.json",
                    prec,
                    a.device,
                    5000 if factor == 1.0 else 2000,
                    factor,
                )
                print(json.dumps(r), flush=True)
                calibration.record(
                    str(r["device"]),
                    prec,
                    calibration.STRUCTURE,
                    float(r["particle_steps_per_s"]),  # type: ignore[arg-type]
                    int(r["particles"]),
                )  # type: ignore[arg-type]
                if factor == 1.0 and prec == "single":
                    rows.append(r)
        # the dam break FSI (27,956 with a flexible plate, sub-cycled): one fluid step and
        # its k structure sub-steps
        r = measure_runner("dambreak2d_fsi", cases / "dambreak2d_fsi.json", "single", a.device, 50)
        print(json.dumps(r), flush=True)
        rows.append(r)
        # the 3D dam break with its plate at 0.11 M and 0.29 M particles, single precision:
        # check's 3D rows (a 3D particle-step costs several 2D ones)
        for integrator in ("verlet", "symplectic"):
            for dp in (0.0055, 0.004):
                c3, base = dambreak3d(dp, integrator)
                r = measure_runner("dambreak3d_fsi", base, "single", a.device, 20, case=c3)
                print(json.dumps(r), flush=True)
                calibration.record(
                    str(r["device"]),
                    "single",
                    calibration.fluid_key(integrator, 3),
                    float(r["particle_steps_per_s"]),  # type: ignore[arg-type]
                    int(r["particles"]),
                )  # type: ignore[arg-type]
                if dp == 0.0055 and integrator == "verlet":
                    rows.append(r)
        # Turek-Hron FSI2 at dp 0.005 (47,127 particles in 50,482 slots): inlet/outlet zones,
        # shifting, a flag sub-cycled in the flow
        r = measure_runner(
            "turek_hron_fsi2", cases / "turek_hron_fsi2.json", "single", a.device, 50
        )
        print(json.dumps(r), flush=True)
        rows.append(r)
    print(
        f"\n{'case':<17}{'integrator':<11}{'precision':<10}{'particles':>10}{'steps/s':>10}"
        f"{'M p-steps/s':>13}{'ns/p-step':>11}"
    )
    for r in rows:
        print(
            f"{r['case']:<17}{r['integrator']:<11}{r['precision']:<10}{r['particles']:>10}"
            f"{r['steps_per_s']:>10}{r['particle_steps_per_s'] / 1e6:>13.2f}"
            f"{r['ns_per_particle_step']:>11}"
        )
    print(f"\ncalibration for `check` written to {calibration.path()}")


if __name__ == "__main__":
    main()

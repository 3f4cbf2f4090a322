"""Build once, then run: a case becomes its scene, its bodies model, the one solver its
physics needs and that body's measured stable step. `run`, `check`, the benches and the
validations all start here, so they refuse the same cases for the same reasons."""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Protocol

import numpy as np
import pyopencl as cl

from schemas.case import Case
from solver.body.model import BodyModel, build_bodies
from solver.body.solver import BodySolver
from solver.body.stability import BodyStability, refuse_unstable
from solver.body.stability import measure as measure_stability
from solver.coupling.solver import CoupledSolver
from solver.device.engine import Engine
from solver.device.opencl import DeviceInfo, select_device
from solver.device.programs import build_spec
from solver.device.state import DeviceState
from solver.fluid.solver import FluidSolver
from solver.setup.refusals import fluid_cfl_warning, precision_guard
from solver.setup.scene import Scene, build_scene


class Solver(Protocol):
    """What the run loop and the outputs ask of a solver (FluidSolver, BodySolver and
    CoupledSolver each provide it; what probes ask is solver.run.probes.Probed)."""

    real: type

    def steps(self, n: int) -> None:
        """Enqueue n steps; returns without waiting."""

    def read_state(self) -> DeviceState:
        """The few scalars read between batches: time, step, dt, counters."""

    def snapshot(self) -> dict[str, np.ndarray]:
        """The particles' current state on the host (positions, velocities ...)."""

    def save_state(self) -> dict[str, np.ndarray]:
        """The device state, bit for bit, for a checkpoint."""

    def load_state(self, data: dict[str, np.ndarray]) -> None:
        """Restore what save_state wrote."""


@dataclass
class Simulation:
    case: Case
    scene: Scene
    device: cl.Device
    device_info: DeviceInfo
    precision: str
    bodies: BodyModel | None
    solver: FluidSolver | BodySolver | CoupledSolver
    stability: BodyStability | None

    @property
    def has_fluid(self) -> bool:
        return self.scene.n_fluid > 0


def build_simulation(
    case: Case,
    base_dir: Path | None = None,
    device: str | None = None,
    precision: str | None = None,
    warn: bool = True,
) -> Simulation:
    """Draw the scene, build the solver on the chosen device and measure a body's stable
    step; raise CaseError where the case cannot run as given (precision, cfl)."""
    scene = build_scene(case, base_dir)
    dev, info = select_device(device)
    precision = precision or case.numerics.precision
    precision_guard(scene, precision)
    if warn and (msg := fluid_cfl_warning(scene)):
        warnings.warn(msg, stacklevel=2)
    bodies = build_bodies(scene) if case.flexible_bodies else None
    # the one program of the scene, specialised and built once for the solvers to share
    body_dt = bodies.body_dt(scene.h, case.numerics.cfl) if bodies else None
    engine = Engine.create(dev, build_spec(scene, precision, body_dt=body_dt))
    sol: FluidSolver | BodySolver | CoupledSolver
    if bodies is not None and scene.n_fluid > 0:
        sol = CoupledSolver(scene, dev, precision, bodies, engine=engine)
    elif bodies is not None:
        sol = BodySolver(scene, dev, precision, bodies, engine=engine)
    else:
        sol = FluidSolver(scene, dev, precision, engine=engine)
    stability = None
    if bodies is not None:
        stability = measure_stability(sol.bodies if isinstance(sol, CoupledSolver) else sol)
        refuse_unstable(stability, case.numerics.cfl)
    return Simulation(case, scene, dev, info, precision, bodies, sol, stability)

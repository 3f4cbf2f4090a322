"""The results' point fields: which arrays a scene's results hold (point_arrays) and one
output step of them from the solver's state (write_fields). Type codes are
solver/device/layout.py's."""

from __future__ import annotations

import numpy as np

from solver.device.layout import (
    F_INOUT,
    OUT_MASK,
    T_BODY,
    T_BOUND,
    T_FLUID,
    TYPE_MASK,
    TYPE_OUTPUT_INOUT,
    ZONE_MASK,
    ZONE_ORIGIN_SHIFT,
)
from solver.run.output import ResultsWriter
from solver.run.simulation import Simulation


def point_arrays(real: type, fluid: bool, bodies: bool = False) -> dict[str, tuple[object, int]]:
    if fluid:
        out = {
            "velocity": (real, 3),
            "density": (real, 1),
            "pressure": (real, 1),
            "mk": (np.int32, 1),
            "id": (np.int64, 1),
            "type": (np.int8, 1),
        }
        if bodies:
            out.update({"displacement": (real, 3), "von_mises": (real, 1), "det_F": (real, 1)})
        return out
    return {
        "velocity": (real, 3),
        "displacement": (real, 3),
        "von_mises": (real, 1),
        "det_F": (real, 1),
        "mk": (np.int32, 1),
        "id": (np.int64, 1),
        "type": (np.int8, 1),
    }


def write_fields(sim: Simulation, writer: ResultsWriter, t: float) -> None:
    """One output step of the results: the fields point_arrays names, for every particle
    still in the run."""
    if not sim.has_fluid:
        _write_body_only_fields(sim, writer, t)
        return
    s = sim.solver.snapshot()
    keep = (s["code"] & OUT_MASK) == 0
    pid = s["id"][keep]
    code = s["code"][keep]
    real = sim.solver.real
    data = {
        "velocity": s["vel"][keep].astype(real),
        "density": s["rho"][keep].astype(real),
        "pressure": sim.solver.pressure(s["rho"][keep]).astype(real),
        "mk": _mk(sim, pid, code),
        "id": pid.astype(np.int64),
        "type": np.where(code & F_INOUT, TYPE_OUTPUT_INOUT, code & TYPE_MASK).astype(np.int8),
    }
    if "bodies" in s:
        # body fields by scene particle id (clamps first so that bodies win)
        m, ss, n = sim.bodies, s["bodies"], sim.scene.n
        pid = np.minimum(pid, n)  # particles a zone made: no body fields (the zero row)
        n += 1
        disp, vm, jd = np.zeros((n, 3)), np.zeros(n), np.ones(n)
        order = np.argsort(~m.clamp, kind="stable")
        ids = m.ids[order]
        disp[ids] = ss["displacement"][order]
        vm[ids], jd[ids] = ss["von_mises"][order], ss["det_F"][order]
        data["displacement"] = disp[pid].astype(real)
        data["von_mises"] = vm[pid].astype(real)
        data["det_F"] = jd[pid].astype(real)
    writer.write_step(t, s["pos"][keep], data)


def _mk(sim: Simulation, pid: np.ndarray, code: np.ndarray) -> np.ndarray:
    """Each particle's mk: the drawn one's, or for a particle an inlet made (id beyond the
    drawn ones) its zone's, from the code word (the zone index + 1 from ZONE_ORIGIN_SHIFT)."""
    ps, n = sim.scene.particles, sim.scene.n
    drawn = pid < n
    mk = np.empty(len(pid), dtype=np.int32)
    mk[drawn] = ps.mk[pid[drawn]]
    if not drawn.all():
        zmk = np.array([z.mk for z in sim.scene.case.inout], dtype=np.int32)
        origin = (code[~drawn] >> ZONE_ORIGIN_SHIFT) & ZONE_MASK
        mk[~drawn] = zmk[origin.astype(np.int64) - 1]
    return mk


def _write_body_only_fields(sim: Simulation, writer: ResultsWriter, t: float) -> None:
    """Every particle: the structure's current state, the other boundaries at rest."""
    m, ps, real = sim.bodies, sim.scene.particles, sim.solver.real
    s = sim.solver.snapshot()
    n = ps.n
    pos = ps.pos.copy()
    vel = np.zeros((n, 3))
    disp = np.zeros((n, 3))
    vm = np.zeros(n)
    jd = np.ones(n)
    typ = np.where(ps.fluid, T_FLUID, T_BOUND).astype(np.int8)
    # Clamp particles first, then bodies, so that a body particle wins where both apply.
    order = np.argsort(~m.clamp, kind="stable")
    ids = m.ids[order]
    pos[ids], vel[ids], disp[ids] = s["pos"][order], s["vel"][order], s["displacement"][order]
    vm[ids], jd[ids] = s["von_mises"][order], s["det_F"][order]
    typ[m.ids[~m.clamp]] = T_BODY
    data = {
        "velocity": vel.astype(real),
        "displacement": disp.astype(real),
        "von_mises": vm.astype(real),
        "det_F": jd.astype(real),
        "mk": ps.mk.astype(np.int32),
        "id": np.arange(n, dtype=np.int64),
        "type": typ,
    }
    writer.write_step(t, pos, data)

"""The buffers coupling adds to the fluid's and the structure's: its memory plan, which
CoupledSolver allocates from and `check` sums."""

from __future__ import annotations

import numpy as np

from solver.body.model import BodyModel
from solver.device.layout import S_LEN
from solver.setup.scene import Scene


def coupling_buffer_bytes(scene: Scene, model: BodyModel, real: type) -> dict[str, int]:
    """The buffers CoupledSolver adds to the fluid's and the structure's (bytes): the
    structure's clock, each particle id's slot in the sorted set, and what a step keeps to
    start again from (Verlet: the last step's fluid force; symplectic: the step-start
    state a sub-cycled trial starts from). check's memory estimate sums it too."""
    rs = np.dtype(real).itemsize
    vs = rs * (2 if scene.dim == 2 else 4) * model.ns
    b = {"sstate": S_LEN * rs, "slot": np.dtype(np.uint32).itemsize * scene.n}
    if scene.case.numerics.integrator == "verlet":
        b["afluid_prev"] = vs
    else:
        b.update(x_save=vs, xlo_save=vs, v_save=vs)
    return b

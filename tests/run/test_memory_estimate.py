"""check's device-memory estimate against what the solvers allocate.

The service refuses cases over its memory budget from this estimate (service/admission.py),
so it must count every buffer. It used to count the fluid's arrays only: 0.11 of the
allocation for cases/cantilever3d_svk.json, whose reference pairs dominate, and 0.62 for
cases/turek_hron_csm3.json. The solvers now allocate from the same buffer lists the estimate
sums (fluid_buffers, body_buffers, coupling_buffer_bytes).
"""

from __future__ import annotations

import pyopencl as cl
import pytest

from schemas.case import Case
from solver.fluid.buffers import SCAN_BLOCKS_CPU, SCAN_BLOCKS_GPU
from solver.run.check import estimate_memory
from solver.run.runner import Runner

from ..conftest import CASES, load_case_dict


def _allocated(obj: object, seen: set[int], out: dict[int, int]) -> dict[int, int]:
    """Every cl.Buffer reachable from a solver object (shared buffers once)."""
    if id(obj) in seen:
        return out
    seen.add(id(obj))
    if isinstance(obj, cl.Buffer):
        out[obj.int_ptr] = obj.size
        return out
    if isinstance(obj, dict):
        items = list(obj.values())
    elif isinstance(obj, list | tuple):
        items = list(obj)
    elif type(obj).__module__.startswith("solver."):
        items = list(vars(obj).values())
    else:
        return out
    for v in items:
        _allocated(v, seen, out)
    return out


def _verlet_still_water() -> dict:
    d = load_case_dict("still_water2d.json")
    d["numerics"]["integrator"] = "verlet"  # two more particle arrays per set
    return d


SCENES = {
    "fluid, verlet": _verlet_still_water,
    "structure, cell quadrature": lambda: load_case_dict("turek_hron_csm3_quadratic.json"),
    "structure 3D": lambda: load_case_dict("cantilever3d_svk.json"),
    "coupled, moving clamps": lambda: load_case_dict("rolling_tank_hanging.json"),
}


@pytest.mark.parametrize("scene", list(SCENES))
def test_estimate_counts_every_buffer(scene: str, tmp_path) -> None:
    case = Case.model_validate(SCENES[scene]())
    r = Runner(case, tmp_path / "out.h5", base_dir=CASES, progress=False)
    actual = sum(_allocated(r.solver, set(), {}).values())
    est = estimate_memory(r.scene, r.precision == "double")
    # the estimate takes a GPU's scan blocks; on a CPU the solver allocates fewer
    slack = 4 * (SCAN_BLOCKS_GPU - SCAN_BLOCKS_CPU) if r.scene.n_fluid else 0
    assert 0 <= sum(est.values()) - actual <= slack, (est, actual)

"""`python -m solver.tools.bench --profile`: each kernel's device time per step adds up to about the
step's wall time (the loop does not wait on the host), and names the kernels a step runs."""

from __future__ import annotations

import pytest

from solver.tools.bench import dambreak, profile


@pytest.mark.parametrize("integrator", ["symplectic", "verlet"])
def test_profile_names_the_step_kernels(integrator: str) -> None:
    r = profile(dambreak(25, integrator), "single", None, 20)
    ms = r["kernel_ms_per_step"]
    sort = {"cell_index", "scan_sums", "scan_write", "scatter_cells", "sort_cells", "gather"}
    step = (
        {"symplectic_predictor", "symplectic_corrector", "interact_fluid_nodt"}
        if integrator == "symplectic"
        else {"verlet_update"}
    )
    assert set(ms) == sort | step | {"interact_fluid", "dt_partial", "dt_finish"}
    # the device time cannot exceed the wall time of the same steps (small scenes spend the
    # rest in launches); a sum over the wrong launches or units would break this
    assert 0 < sum(ms.values()) <= 1.05 * r["wall_ms_per_step"]

"""The host/kernel contract: every layout in solver/device/layout.py reaches the kernels as
build defines and is written nowhere else, and the parameter names the host binds by
(engine.set_arg_named) are the kernels' own."""

from __future__ import annotations

import re

import pyopencl as cl
import pytest

from schemas.case import Case
from solver.body.model import build_bodies
from solver.device import layout as L
from solver.device.engine import kernel_arg_names
from solver.device.opencl import select_device
from solver.device.programs import build_spec
from solver.setup.scene import build_scene

from ..conftest import CASES, ROOT, load_case_dict

SOLVER = ROOT / "solver"
# the arguments the solvers re-set by name in the time loop
SET_BY_NAME = {
    "tl_steps": ("nsteps",),
    "group_load": ("group", "px", "py", "pz"),
    "complete_fluid_kick": ("first",),
    "dt_finish_coupled": ("ksub",),
}


def test_columns_name_every_field_once() -> None:
    assert L.MATERIAL.row_length == 9 and L.MATERIAL.offset("cellq") == 8
    assert L.MOTION.row_length == 16 and L.MOTION.col("p") == slice(9, 12)
    assert L.MOTION_STATE.row_length == 10 and L.MOTION_STATE.offset("started") == 9
    row = L.MOTION.row(kind=4, ser_len=7)
    assert row[L.MOTION.col("kind")] == 4 and row[L.MOTION.col("ser_len")] == 7
    with pytest.raises(KeyError, match="no column"):
        L.MATERIAL.col("youngs")
    d = L.layout_defines()
    assert d["M_PWAVE"] == "7" and d["MO_SER_STRIDE"] == "14" and d["MS_STRIDE"] == "10"
    assert d["MODEL_SVK"] == "2" and d["MO_RSERIES"] == "5" and d["SF_CLAMP"] == "1u"


def test_no_kernel_source_defines_a_layout_name() -> None:
    names = set(L.layout_defines())
    hits = []
    for f in sorted(SOLVER.glob("*/kernels/*.cl")):
        for n, line in enumerate(f.read_text().splitlines(), 1):
            m = re.match(r"\s*#\s*define\s+(\w+)", line)
            if m and m.group(1) in names:
                hits.append(f"{f.name}:{n}: {line.strip()}")
    assert not hits, "layout names defined in kernel sources:\n" + "\n".join(hits)


def test_arg_names_parsed_from_source() -> None:
    src = """
    /* a comment, with a comma */
    __kernel void k(const uint n, __global const real *x /* c, d */, const real s) {}
    __kernel void m(const uint n, __local real *tmp EXTRA_ARGS) {}
    __kernel void p(INTERACT_PARAMS) {}
    """
    got = kernel_arg_names(src)
    assert got == {"k": ("n", "x", "s"), "m": ("n", "tmp"), "p": ()}


@pytest.mark.parametrize("name", ["dambreak2d_fsi.json", "turek_hron_csm3.json"])
def test_parsed_names_are_the_built_kernels_own(name: str) -> None:
    """Built from source with -cl-kernel-arg-info (no binary cache, where a driver need not
    keep the names): every kernel's parsed parameter names are its first real ones."""
    case = Case.model_validate(load_case_dict(name))
    scene = build_scene(case, CASES)
    device, _ = select_device(None)
    dt = build_bodies(scene).body_dt(scene.h, case.numerics.cfl)
    spec = build_spec(scene, body_dt=dt).for_device(device)
    ctx = cl.Context([device])
    prg = cl.Program(ctx, spec.source_text()).build(
        options=[*spec.options(), "-cl-kernel-arg-info"], cache_dir=False
    )
    parsed = kernel_arg_names(spec.source_text())
    checked, bound = 0, 0
    for k in prg.all_kernels():
        real = [k.get_arg_info(i, cl.kernel_arg_info.NAME) for i in range(k.num_args)]
        mine = parsed[k.function_name]
        assert real[: len(mine)] == list(mine), k.function_name
        checked += len(mine)
        if k.function_name in SET_BY_NAME:
            assert set(SET_BY_NAME[k.function_name]) <= set(mine)
            bound += 1
    assert checked > 20 and bound >= 1

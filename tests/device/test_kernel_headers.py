"""Each kernel source starts with a comment naming the build defines it reads and the other
sources it uses (functions, macros, types; some only under a feature's #if), recomputed here
from the source so that it cannot go stale; and every program lists a source after the ones
it uses."""

from __future__ import annotations

import pytest

from schemas.case import Case
from solver.body.model import build_bodies
from solver.device.programs import KERNEL_HOME, build_spec, kernel_contract, stated_contract
from solver.setup.scene import build_scene

from ..conftest import CASES, load_case_dict


@pytest.mark.parametrize("name", sorted(KERNEL_HOME))
def test_header_names_what_the_source_reads_and_uses(name: str) -> None:
    stated = stated_contract(name)
    assert stated is not None, f"{name} has no 'Build defines: ... Uses: ...' header"
    defines, uses = kernel_contract(name)
    assert stated[0] == defines, f"{name}: the header's build defines should be {defines}"
    assert stated[1] == uses, f"{name}: the header's sources should be {uses}"


@pytest.mark.parametrize(
    "case",
    ["dambreak2d.json", "dambreak2d_fsi.json", "turek_hron_csm3.json", "rolling_tank_deep.json"],
)
def test_a_program_lists_each_source_after_those_it_uses(case: str) -> None:
    c = Case.model_validate(load_case_dict(case))
    scene = build_scene(c, CASES)
    dt = build_bodies(scene).body_dt(scene.h, c.numerics.cfl) if c.flexible_bodies else None
    sources = build_spec(scene, body_dt=dt).sources
    for k, name in enumerate(sources):
        # a source the program leaves out is one whose use sits under a feature's #if
        later = [u for u in kernel_contract(name)[1] if u in sources[k + 1 :]]
        assert not later, f"{case}: {name} comes before {later}, which it uses"

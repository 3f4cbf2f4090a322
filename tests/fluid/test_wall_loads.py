"""body_force probes on rigid boundary mks: the still-water tank with its floor and side walls
drawn as three mks.

References (hydrostatics, per unit depth, water H = 0.3 m deep and B = 0.4 m wide):
- the walls together carry the water's weight, rho0 g B H = 1177.2 N/m;
- each side wall takes rho0 g H^2 / 2 = 441.45 N/m, with its moment about the wall's foot
  rho0 g H^3 / 6 = 44.15 N m/m (centre of pressure at H/3);
- the floor's moment about the tank's centre line vanishes by symmetry.
The tank rings in its acoustic mode (the floor load swings by about +-30% with a period of
about 0.1 s at c0 = 10 sqrt(g H)), so the loads are averaged over t = 1.0 to 1.5 s, five
periods. Measured: weight to 0.004%, side-wall force -1.6%, moment +0.05%.
"""

from __future__ import annotations

import copy

import h5py
import numpy as np
import pytest

from schemas.case import Case
from solver.run.runner import Runner

from ..conftest import load_case_dict

H, B, G, RHO0 = 0.3, 0.4, 9.81, 1000.0
WALLS = (("left", 0, 0.0), ("right", 2, B), ("floor", 1, B / 2))


def wall_case() -> Case:
    d = load_case_dict("still_water2d.json")
    shell = d["geometry"][1]
    d["geometry"] = [d["geometry"][0]]
    for name, mk, _ in WALLS:
        g = copy.deepcopy(shell)
        g["mk"] = mk
        g["fill"]["faces"] = ["bottom" if name == "floor" else name]
        d["geometry"].append(g)
    d["probes"] = [
        {
            "kind": "body_force",
            "name": n,
            "mk": mk,
            "moment_point": [x, 0.0, 0.0],
            "interval": 0.005,
        }
        for n, mk, x in WALLS
    ]
    d["time"] = {"end": 1.5, "output_interval": 0.5}
    return Case.model_validate(d)


@pytest.fixture(scope="module")
def loads(tmp_path_factory) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    out = tmp_path_factory.mktemp("walls") / "walls.h5"
    Runner(wall_case(), out, progress=False).run()
    with h5py.File(out, "r") as f:
        res = {}
        for name, _, _ in WALLS:
            g = f["probes"][name]
            settled = g["time"][:] >= 1.0
            assert settled.sum() > 90
            res[name] = (g["force"][:][settled].mean(axis=0), g["moment"][:][settled].mean(axis=0))
        assert f["probes"]["floor"]["force"].attrs["units"].startswith("N")
    return res


def test_walls_carry_the_weight(loads) -> None:
    total = sum(loads[n][0] for n, _, _ in WALLS)
    weight = RHO0 * G * B * H
    assert abs(-total[2] / weight - 1) < 0.01, total
    assert abs(total[0]) < 1e-3 * weight


@pytest.mark.parametrize("name,sign", [("left", -1.0), ("right", 1.0)])
def test_side_wall_hydrostatic_thrust_and_moment(loads, name: str, sign: float) -> None:
    force, moment = loads[name]
    assert abs(sign * force[0] / (0.5 * RHO0 * G * H**2) - 1) < 0.03, force
    # about the wall's foot: m_y = z f_x for a horizontal thrust
    assert abs(sign * moment[1] / (RHO0 * G * H**3 / 6) - 1) < 0.03, moment


def test_floor_moment_vanishes_by_symmetry(loads) -> None:
    force, moment = loads["floor"]
    assert abs(moment[1]) < 1e-3 * abs(force[2]) * B


def test_rigid_force_code_only_where_asked() -> None:
    from solver.device.programs import build_spec
    from solver.setup.scene import build_scene

    assert "bound_force" in build_spec(build_scene(wall_case())).features
    plain = Case.model_validate(load_case_dict("still_water2d.json"))
    assert build_spec(build_scene(plain)).defines["BOUND_FORCE"] == "0"

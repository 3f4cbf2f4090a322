"""The rolling tanks (Idelsohn et al. 2008, as DualSPHysics' CaseRollingTankDeep/Hanging) at
a coarse resolution for CI.

At the slides' dp = 1 mm the 4 mm flap is 5 particles across; at a coarse dp it would be one
or two, below the 4 a Total Lagrangian body needs. The coarse variant therefore draws the flap
4 particles across (3 dp thick, as the kernel-corrected plate behaves as (rows - 1) dp thick)
and scales the material so that the flap keeps its bending stiffness E t^3 / 12 and its mass
per unit length rho (rows dp): a smoke-test twin of the slides' flap, not a validation of it.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from schemas.case import Case
from validate.cases import case_variant

ROOT = Path(__file__).resolve().parent.parent
INTERIOR = (0.609, 0.3445)
FLAP_T, FLAP_ROWS = 0.004, 5  # the slides' flap: 4 mm, 5 rows at dp = 1 mm


def tank_walls(mk: int, side: float, floor: float) -> list[dict]:
    """The tank as DualSPHysics' XML draws it: floor and lid `floor` thick spanning the side
    walls, side walls `side` thick, around the interior (GenCase's boxes include both ends,
    so the wall nodes on x = 0, x = 0.609 and z = 0 are the walls' inner layers)."""
    w, hgt = INTERIOR

    def box(point: tuple[float, float], size: tuple[float, float]) -> dict:
        return {
            "shape": "box",
            "mk": mk,
            "role": "boundary",
            "point": [point[0], 0.0, point[1]],
            "size": [size[0], 0.0, size[1]],
        }

    return [
        box((-side, -floor), (w + 2 * side, floor)),
        box((-side, hgt), (w + 2 * side, floor)),
        box((-side, 0.0), (side, hgt)),
        box((w, 0.0), (side, hgt)),
    ]


def coarse_rolling_tank(
    name: str, dp: float = 0.004, t_end: float = 1.0, probe_interval: float = 0.005
) -> Case:
    """cases/rolling_tank_{deep,hanging}.json at dp: walls 3 dp thick (3 or 4 layers, as the
    interior's sides fall on the lattice or not), flap 4 across."""
    d = case_variant(f"rolling_tank_{name}.json")
    w, hgt = INTERIOR
    body = d["flexible_bodies"][0]
    fluid = next(g for g in d["geometry"] if g["role"] == "fluid")
    flap = next(g for g in d["geometry"] if g["mk"] == body["mk"])
    tank_mk = body["clamp_mks"][0]
    depth = fluid["point"][2] + fluid["size"][2]
    t = 3 * dp
    x0 = round((0.5 * w - 0.5 * t) / dp) * dp  # on the lattice, so 4 nodes across
    if name == "deep":  # standing in the floor: from the floor's bottom layer up to the tip
        flap["point"] = [x0, 0.0, -3 * dp]
        flap["size"] = [t, 0.0, depth + 3 * dp]
    else:  # hanging from the lid: from the lid's top layer down to the tip
        top = hgt + 3 * dp
        tip = flap["point"][2]
        flap["point"] = [x0, 0.0, tip]
        flap["size"] = [t, 0.0, top - tip]
    d["geometry"] = [fluid, *tank_walls(tank_mk, 3 * dp, 3 * dp), flap]
    body["youngs_modulus"] *= (FLAP_T / t) ** 3
    body["density"] *= (FLAP_ROWS * 0.001) / (4 * dp)
    d["dp"] = dp
    d["time"] = {"end": t_end, "output_interval": 0.1}
    for p in d["probes"]:
        p["interval"] = probe_interval
    for pname, mk in (("tank_load", tank_mk), ("flap_load", flap["mk"])):
        d["probes"].append(
            {
                "kind": "body_force",
                "name": pname,
                "mk": mk,
                "moment_point": [0.5 * w, 0.0, 0.0],
                "interval": probe_interval,
            }
        )
    d["name"] = f"rolling_tank_{name}_dp{dp:g}"
    return Case.model_validate(d)


def still_twin(integrator: str, subcycling: str = "off", stiffer: float = 1.0) -> Case:
    """The deep tank's CI twin held still for 0.3 s (no roll, no probes): the exact answer is
    rest (tests/coupling/test_coupling_stability.py, validate/notes/still_tank.py); E times
    `stiffer`."""
    d = coarse_rolling_tank("deep").model_dump(mode="json")
    d["motions"] = []
    d["probes"] = []
    d["time"] = {"end": 0.3, "output_interval": 0.3}
    d["numerics"]["integrator"] = integrator
    d["numerics"]["body_subcycling"] = subcycling
    d["flexible_bodies"][0]["youngs_modulus"] *= stiffer
    return Case.model_validate(d)


def start_up_bound(case: Case) -> float:
    """g L / c, the particle speed of the wave that gravity's start-up sends through a flap of
    height L and plane-stress wave speed c: the still tank's criterion for the median speed."""
    body = case.flexible_bodies[0]
    flap = next(g for g in case.geometry if g.mk == body.mk)
    c = math.sqrt(body.youngs_modulus / (body.density * (1 - body.poisson_ratio**2)))
    return abs(case.constants.gravity[2]) * flap.size[2] / c


def tip_deflection(
    t: np.ndarray,
    pos: np.ndarray,
    ref: np.ndarray,
    series: Path,
    axis: tuple[float, float] = (0.3045, 0.0),
) -> np.ndarray:
    """The tip's x offset from where the undeformed flap, rolled rigidly with the tank by the
    angle series (degrees, right-hand about +y), would put it: the flap's own bending."""
    data = np.loadtxt(series, delimiter=",", comments="#", skiprows=5)
    a = np.radians(np.interp(t, data[:, 0], data[:, 1]))
    rx, rz = ref[0] - axis[0], ref[2] - axis[1]
    return pos[:, 0] - (axis[0] + rx * np.cos(a) + rz * np.sin(a))


def flap_bending(case: Case, t: np.ndarray, pos: np.ndarray, disp: np.ndarray) -> np.ndarray:
    """tip_deflection of a tank case's tip probe (position and displacement samples), under
    the case's own roll series (its first motion, a file beside the cases)."""
    return tip_deflection(t, pos, pos[0] - disp[0], ROOT / "cases" / case.motions[0].file)

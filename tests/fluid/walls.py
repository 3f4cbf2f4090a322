"""Scenes for the wall tests (tests/fluid/test_walls.py): a still tank, and a channel
periodic along x between two walls, driven by a body force (Poiseuille) or by its top wall
moving along itself (Couette)."""

from __future__ import annotations

import math

RHO0, G = 1000.0, 9.81
H, NU, F, PERIOD = 1.0, 0.1, 1.2, 0.5  # channel width, viscosity, body force, period


# the channels' numerics: laminar viscosity, Molteni density diffusion, rho0 everywhere
CHANNEL_NUMERICS = {
    "viscosity": {"kind": "laminar", "nu": NU},
    "density_diffusion": {"kind": "molteni", "delta": 0.1},
    "cfl": 0.2,
    "initial_density": "uniform",
}


def tank_dict(dp: float, method: str, coefsound: float = 20.0, coefh: float = 1.5) -> dict:
    """Water at rest, 0.1 x 0.1 m, in a tank whose walls are as thick as the support (the
    fluid's nodes dp/2 off the walls x = 0, 0.1 and z = 0); point probes at depths 0.25,
    0.5 and 0.75 H on the centre line (p0, p1, p2) and one on the left wall's face at depth
    0.5 H (p_wall; half its support lies in the wall, so it reads where the kernel sum
    is at least 0.2)."""
    depth, width = 0.1, 0.1
    layers = math.ceil(2 * coefh * math.sqrt(2)) + 1
    d = {
        "name": "tank",
        "dimension": 2,
        "dp": dp,
        "coefh": coefh,
        "lattice_origin": [dp / 2, 0.0, dp / 2],
        "constants": {"gravity": [0.0, 0.0, -G], "rho0": RHO0, "coefsound": coefsound},
        "geometry": [
            {
                "shape": "box",
                "mk": 10,
                "role": "fluid",
                "point": [0, 0, 0],
                "size": [width, 0, depth],
            },
            {
                "shape": "box",
                "mk": 0,
                "role": "boundary",
                "point": [-layers * dp, 0, -layers * dp],
                "size": [width + 2 * layers * dp, 0, depth + 2 * layers * dp],
                "fill": {"mode": "shell", "layers": layers, "faces": ["left", "right", "bottom"]},
            },
        ],
        "numerics": {
            "viscosity": {"kind": "artificial", "alpha": 0.05},
            "density_diffusion": {"kind": "fourtakas", "delta": 0.1},
            "cfl": 0.2,
        },
        "time": {"end": 0.4, "output_interval": 0.1},
        "probes": [
            {
                "kind": "point",
                "name": f"p{k}",
                "position": [width / 2, 0, depth * (1 - f)],
                "interval": 0.005,
            }
            for k, f in enumerate((0.25, 0.5, 0.75))
        ]
        + [
            {
                "kind": "point",
                "name": "p_wall",
                "position": [0, 0, depth / 2],
                "interval": 0.005,
                "kernel_sum_min": 0.2,
            }
        ],
    }
    if method != "dbc":
        d["boundary_conditions"] = [{"mks": [0], "slip": method}]
    return d


def channel_dict(dp: float, method: str, end: float, wall_speed: float | None = None) -> dict:
    """Fluid between walls at z = 0 and H (4 layers each, on the lattice dp/2 off them),
    periodic along x with PERIOD; a body force F along x, or (wall_speed) no force and the
    top wall moving along x."""
    layers = 4
    d = {
        "name": "periodic_channel",
        "dimension": 2,
        "dp": dp,
        "lattice_origin": [dp / 2, 0.0, dp / 2],
        "constants": {"gravity": [0.0 if wall_speed else F, 0, 0], "rho0": RHO0, "c0": 15.0},
        "periodicity": {"x": PERIOD},
        "geometry": [
            {"shape": "box", "mk": 10, "role": "fluid", "point": [0, 0, 0], "size": [PERIOD, 0, H]},
            {
                "shape": "box",
                "mk": 0,
                "role": "boundary",
                "point": [0, 0, -layers * dp],
                "size": [PERIOD, 0, layers * dp],
            },
            {
                "shape": "box",
                "mk": 1,
                "role": "boundary",
                "point": [0, 0, H],
                "size": [PERIOD, 0, layers * dp],
            },
        ],
        "numerics": dict(CHANNEL_NUMERICS),
        "time": {"end": end, "output_interval": end / 4},
    }
    if wall_speed:
        d["motions"] = [{"kind": "linear", "mk": 1, "velocity": [wall_speed, 0, 0]}]
    if method != "dbc":
        d["boundary_conditions"] = [{"mks": [0, 1], "slip": method}]
    return d


def poiseuille(z):  # noqa: ANN001, ANN201
    """The steady profile between walls at z = 0 and H under the body force F."""
    return F / (2 * NU) * z * (H - z)


def channel3d_dict(dp: float, end: float) -> dict:
    """The Poiseuille channel in 3D, periodic along x and y (periods 1 m, 5.8h at H/10), mDBC
    no-slip walls at z = 0 and H."""
    layers, period = 4, 1.0
    return {
        "name": "periodic_channel3d",
        "dimension": 3,
        "dp": dp,
        "lattice_origin": [dp / 2, dp / 2, dp / 2],
        "constants": {"gravity": [F, 0, 0], "rho0": RHO0, "c0": 15.0},
        "periodicity": {"x": period, "y": period},
        "geometry": [
            {
                "shape": "box",
                "mk": 10,
                "role": "fluid",
                "point": [0, 0, 0],
                "size": [period, period, H],
            },
            {
                "shape": "box",
                "mk": 0,
                "role": "boundary",
                "point": [0, 0, -layers * dp],
                "size": [period, period, layers * dp],
            },
            {
                "shape": "box",
                "mk": 1,
                "role": "boundary",
                "point": [0, 0, H],
                "size": [period, period, layers * dp],
            },
        ],
        "boundary_conditions": [{"mks": [0, 1], "slip": "no_slip"}],
        "numerics": dict(CHANNEL_NUMERICS),
        "time": {"end": end, "output_interval": end / 4},
    }

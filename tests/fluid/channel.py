"""A 2D channel between two walls, fed by an inlet and drained by an outlet: the set-up of
cases/channel_inout2d.json at any resolution (tests/fluid/test_inout.py)."""

from __future__ import annotations

import math

H, L, U, NU, RHO0 = 1.0, 3.0, 1.0, 0.1, 1000.0  # width, length, mean speed, viscosity


def channel_dict(dp: float, end: float, inlet_profile: str = "uniform") -> dict:
    """Walls 3 layers thick on the lattice dp/2 off the faces z = 0 and H; zones at least
    2h thick (h = sqrt(2) dp)."""
    layers = max(4, math.ceil(2 * math.sqrt(2) - 1e-9))
    wall = 3 * dp
    x0 = -(layers + 2) * dp
    return {
        "name": "channel",
        "dimension": 2,
        "dp": dp,
        "lattice_origin": [dp / 2, 0.0, dp / 2],
        "constants": {"gravity": [0.0, 0.0, 0.0], "rho0": RHO0, "c0": 15.0},
        "geometry": [
            {"shape": "box", "mk": 10, "role": "fluid", "point": [0, 0, 0], "size": [L, 0, H]},
            {
                "shape": "box",
                "mk": 0,
                "role": "boundary",
                "point": [x0, 0, -wall],
                "size": [L - 2 * x0, 0, H + 2 * wall],
                "fill": {"mode": "shell", "layers": 3, "faces": ["bottom", "top"]},
            },
        ],
        "inout": [
            {
                "name": "inlet",
                "mk": 20,
                "face": {"min": [0, 0, 0], "max": [0, 0, H]},
                "direction": "+x",
                "layers": layers,
                "velocity": {"mode": "fixed", "speed": U, "ramp": 0.5, "profile": inlet_profile},
                "density": {"mode": "extrapolated"},
                "refilling": "simple",
                "input_treatment": "remove",
            },
            {
                "name": "outlet",
                "mk": 30,
                "face": {"min": [L, 0, 0], "max": [L, 0, H]},
                "direction": "-x",
                "layers": layers,
                "velocity": {"mode": "extrapolated"},
                "density": {"mode": "fixed"},
                "refilling": "none",
                "input_treatment": "convert",
            },
        ],
        "numerics": {
            "viscosity": {"kind": "laminar", "nu": NU},
            "density_diffusion": {"kind": "molteni", "delta": 0.1},
            "cfl": 0.2,
            "initial_density": "uniform",
        },
        "time": {"end": end, "output_interval": 1.0},
    }


def poiseuille(z):  # noqa: ANN001, ANN201
    """The developed profile of mean speed U between walls at z = 0 and H."""
    return 6.0 * U * (z / H) * (1.0 - z / H)

"""O'Connor & Rogers' elastic plate under a still water column, drawn at any resolution.

The plate (mk 1, h thick, n + 1 node rows so that (rows - 1) dp = h) spans [0, L] between the
faces of two clamp blocks (mk 2) that grip its ends from above, below and the end; water (mk
10) of depth H_f fills exactly [0, L] above it, between walls (mk 3) standing on the clamps.
Particles sit at cell centres (lattice_origin = dp / 2), so the clamp faces lie at x = 0 and
L. Analytic mid-span deflection of a clamped-clamped plate under a uniform load, the issue's
formula: w = q L^4 / (384 D), q = g (rho_f H_f + rho_s h), D = E h^3 / (12 (1 - nu^2)).
"""

from __future__ import annotations

from dataclasses import dataclass

from schemas.case import Case


@dataclass(frozen=True)
class Plate:
    span: float = 1.0
    thickness: float = 0.05
    water_depth: float = 2.0
    density: float = 2700.0
    youngs_modulus: float = 67.5e9
    poisson_ratio: float = 0.3
    rho0: float = 1000.0
    c0: float = 50.0
    g: float = 9.81

    def load(self) -> float:
        return self.g * (self.rho0 * self.water_depth + self.density * self.thickness)

    def rigidity(self) -> float:
        return self.youngs_modulus * self.thickness**3 / (12.0 * (1.0 - self.poisson_ratio**2))

    def deflection(self) -> float:
        """Mid-span deflection [m], negative downward."""
        return -self.load() * self.span**4 / (384.0 * self.rigidity())


def plate_case(
    p: Plate, across: int, t_end: float, precision: str = "double", probe_interval: float = 1e-3
) -> Case:
    dp = p.thickness / across
    L, h, H = p.span, p.thickness, p.water_depth
    top = h + dp + H + 0.2 * H + 4 * dp  # walls rise above the water
    box = lambda mk, role, x0, z0, x1, z1: {  # noqa: E731  node ranges, both ends included
        "shape": "box",
        "mk": mk,
        "role": role,
        "point": [x0, 0.0, z0],
        "size": [x1 - x0, 0.0, z1 - z0],
    }
    half = 0.5 * dp
    geometry = [
        box(2, "boundary", -5 * dp - half, -2 * dp - half, -half, h + 3 * dp + half),
        box(2, "boundary", L + half, -2 * dp - half, L + 5 * dp + half, h + 3 * dp + half),
        box(1, "boundary", -2 * dp - half, half, L + 2 * dp + half, h + half),
    ]
    if H > 0:  # water_depth 0: the plate alone under its own weight (q = g rho_s h)
        geometry += [
            box(3, "boundary", -2 * dp - half, h + 4 * dp + half, -half, top),
            box(3, "boundary", L + half, h + 4 * dp + half, L + 2 * dp + half, top),
            box(10, "fluid", half, h + dp + half, L - half, h + dp + H - half),
        ]
    d = {
        "name": f"hydrostatic_plate_n{across}",
        "description": __doc__.split("\n\n")[0],
        "dimension": 2,
        "dp": dp,
        "lattice_origin": [half, 0.0, half],
        "constants": {"gravity": [0.0, 0.0, -p.g], "rho0": p.rho0, "c0": p.c0},
        "geometry": geometry,
        "flexible_bodies": [
            {
                "mk": 1,
                "clamp_mks": [2],
                "density": p.density,
                "youngs_modulus": p.youngs_modulus,
                "poisson_ratio": p.poisson_ratio,
                "constitutive_model": "plane_strain",
                "hourglass_factor": 0.0,
            }
        ],
        "numerics": {
            "viscosity": {"kind": "artificial", "alpha": 0.1},
            "density_diffusion": {"kind": "fourtakas", "delta": 0.1},
            "cfl": 0.2,
            "precision": precision,
            # the plate's sound speed is ~15x the water's: single-rate would take
            # ~15x the steps. Sub-cycled, the deflection is held to the analytic value
            # (tests/coupling/test_hydrostatic_plate.py). 'on': the CI plate is as dense as
            # the water, where 'auto' stops at 2 sub-steps
            "body_subcycling": "on",
        },
        "time": {"end": t_end, "output_interval": t_end / 4},
        "probes": [
            {
                "kind": "body_point",
                "name": "mid_span",
                "position": [0.5 * L, 0.0, 0.5 * h + half],
                "body_mk": 1,
                "interval": probe_interval,
            }
        ],
    }
    if H > 0:
        d["probes"].append(
            {"kind": "body_force", "name": "plate_load", "mk": 1, "interval": probe_interval}
        )
    return Case.model_validate(d)

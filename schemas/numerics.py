"""How a case is solved: the physical constants (DualSPHysics' constantsdef), the kernel,
viscosity, density diffusion, integrator and precision (its parameters), and the time
control."""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import AliasChoices, Field, field_validator

from schemas.base import Strict, Vec3
from schemas.inout import Shifting


class Constants(Strict):
    gravity: Vec3 = Field(
        (0.0, 0.0, -9.81),
        description="Gravitational acceleration [m/s^2]; in 2D only the x and z components act.",
    )
    rho0: float = Field(1000.0, gt=0, le=1e5, description="Reference fluid density [kg/m^3], > 0.")
    c0: float | None = Field(
        None, gt=0, description="Speed of sound [m/s], > 0. Overrides coefsound when given."
    )
    coefsound: float = Field(
        10.0,
        gt=0,
        le=1000,
        description="c0 = coefsound * sqrt(|g| * hswl) when c0 is not given [-], in (0, 1000].",
    )
    hswl: float | None = Field(
        None,
        gt=0,
        description="Still-water depth for coefsound [m], > 0; default: the height of the fluid.",
    )
    gamma: float = Field(7.0, description="Tait polytropic exponent [-], > 1.")

    @field_validator("gamma")
    @classmethod
    def _gamma(cls, v: float) -> float:
        if not v > 1.0:
            raise ValueError("gamma must be > 1 (Tait equation of state)")
        return v


class ArtificialViscosity(Strict):
    kind: Literal["artificial"] = "artificial"
    alpha: float = Field(0.01, ge=0, le=10, description="Monaghan alpha [-], 0..10.")


class LaminarViscosity(Strict):
    kind: Literal["laminar"] = "laminar"
    nu: float = Field(1e-6, ge=0, le=10, description="Kinematic viscosity [m^2/s], 0..10.")


class LaminarSpsViscosity(Strict):
    """Laminar viscosity plus the sub-particle-scale (SPS) turbulence stress: a Smagorinsky
    eddy viscosity (Cs dp)^2 |S| and Blin's isotropic term (2/3) CI dp^2 |S|^2 (Dalrymple &
    Rogers 2006, Coastal Eng. 53; DualSPHysics' ViscoTreatment 2, its constants)."""

    kind: Literal["laminar_sps"] = "laminar_sps"
    nu: float = Field(1e-6, ge=0, le=10, description="Kinematic viscosity [m^2/s], 0..10.")
    smagorinsky: float = Field(
        0.12, ge=0, le=1, description="Smagorinsky constant Cs [-] (DualSPHysics: 0.12)."
    )
    blin: float = Field(
        0.0066, ge=0, le=1, description="Blin's constant CI [-] (DualSPHysics: 0.0066)."
    )


Viscosity = Annotated[
    ArtificialViscosity | LaminarViscosity | LaminarSpsViscosity, Field(discriminator="kind")
]


class DensityDiffusion(Strict):
    kind: Literal["none", "molteni", "fourtakas"] = Field(
        "fourtakas", description="Delta-SPH term: none, Molteni-Colagrossi or Fourtakas."
    )
    delta: float = Field(0.1, ge=0, le=1, description="Diffusion coefficient [-], 0..1.")


class Numerics(Strict):
    kernel: Literal["wendland", "cubic"] = Field("wendland", description="Smoothing kernel.")
    viscosity: Viscosity = Field(
        default_factory=ArtificialViscosity,
        description="Artificial (alpha), laminar (nu) or laminar + SPS turbulence.",
    )
    density_diffusion: DensityDiffusion = Field(
        default_factory=DensityDiffusion, description="Density diffusion (delta-SPH) term."
    )
    continuity: Literal["standard", "corrected"] = Field(
        "standard",
        description="Fluid continuity equation: 'standard' (sum V_b (u_a - u_b) . grad W, as "
        "DualSPHysics) or 'corrected' (the velocity divergence through the kernel-gradient "
        "correction, exact for a linear velocity on any particle arrangement; "
        "docs/open-boundaries.md: it keeps a sheared, disordered fluid from expanding unseen).",
    )
    integrator: Literal["symplectic", "verlet"] = Field(
        "symplectic",
        description=(
            "Time integrator of the fluid; flexible bodies always advance with the "
            "symplectic scheme. See docs/coupling.md for how a Verlet fluid drives them."
        ),
    )
    verlet_steps: int = Field(
        40, ge=1, le=1000, description="Verlet: one Euler step every N steps [-], 1..1000."
    )
    cfl: float = Field(0.2, description="Courant number [-], in (0, 1].")
    precision: Literal["single", "double"] = Field("single", description="Floating point type.")
    density_band: tuple[float, float] = Field(
        (0.7, 1.3),
        description="Fluid density band as fractions of rho0 [-]; particles outside are "
        "excluded and counted (DualSPHysics' RhopOut).",
    )
    max_excluded_fraction: float = Field(
        0.05,
        gt=0,
        le=1,
        description="Stop the run when more than this fraction of fluid particles is "
        "excluded [-], in (0, 1].",
    )
    body_subcycling: Literal["auto", "on", "off"] = Field(
        "auto",
        # the name before flexible-body particles had one word everywhere
        validation_alias=AliasChoices("body_subcycling", "structure_subcycling"),
        description=(
            "Coupled scenes: whether flexible bodies take k sub-steps per fluid step (k ="
            " ceil(fluid dt limit / structure dt limit), at most 64). 'auto' sub-cycles "
            "only where it was measured stable, 'on' at any k with a warning, 'off' never"
            " (as DualSPHysics); see docs/coupling.md."
        ),
    )
    initial_density: Literal["hydrostatic", "uniform"] = Field(
        "hydrostatic",
        description="Initial fluid density: hydrostatic under gravity, or rho0 everywhere.",
    )
    shifting: Shifting = Field(
        default_factory=Shifting, description="Particle shifting (off unless asked for)."
    )
    particle_capacity: int | None = Field(
        None,
        ge=1,
        le=2_000_000_000,
        description="Scenes with inlet/outlet zones: particle slots on the device (drawn "
        "plus room for created ones). Default: the drawn particles, the zones' buffer "
        "particles once more, 5% of the fluid and 64 (solver/setup/zones.py).",
    )

    @field_validator("cfl")
    @classmethod
    def _cfl(cls, v: float) -> float:
        if not 0 < v <= 1:
            raise ValueError("cfl must be in (0, 1]")
        return v

    @field_validator("density_band")
    @classmethod
    def _band(cls, v: tuple[float, float]) -> tuple[float, float]:
        if not 0 < v[0] < 1 < v[1]:
            raise ValueError("density_band must satisfy 0 < low < 1 < high")
        return v


class TimeControl(Strict):
    end: float = Field(..., gt=0, le=1e6, description="Simulated end time [s], in (0, 1e6].")
    output_interval: float = Field(..., gt=0, description="Time between output steps [s], > 0.")

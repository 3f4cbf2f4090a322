"""The flexsph case: what a user writes, validated before anything runs.

Concepts follow DualSPHysics' GenCase XML (dp, coefh, mk labels, drawing order, constants)
so that its users feel at home; the container is JSON. Every field states its unit and bounds.
Cross-field rules (a probe outside the domain, one mk with two roles, ...) live in the
validators at the bottom and name the offending field.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Annotated, Literal

import numpy as np
from pydantic import (
    AliasChoices,
    Field,
    field_validator,
    model_validator,
)

from schemas.base import Strict, Vec3
from schemas.inout import InoutZone, Shifting, check_zones
from schemas.walls import BoundaryCondition, check_boundary_conditions


# ----------------------------------------------------------------------------- constants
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


# ----------------------------------------------------------------------------- geometry
Role = Literal["fluid", "boundary"]


class Fill(Strict):
    mode: Literal["solid", "shell"] = Field(
        "solid", description="'solid' fills the shape; 'shell' draws only its outer layers."
    )
    layers: int = Field(
        1, ge=1, le=64, description="Number of particle layers of a shell [-], 1..64."
    )
    faces: list[Literal["left", "right", "bottom", "top", "front", "back"]] | None = Field(
        None,
        description="Box shells only: the faces that get walls (x-: left, x+: right, z-: bottom, "
        "z+: top, y-: front, y+: back); default all (front/back ignored in 2D).",
    )


# A box's faces: (name, axis, side) with side 0 the low end of the axis, 1 the high end.
BOX_FACES: tuple[tuple[str, int, int], ...] = (
    ("left", 0, 0),
    ("right", 0, 1),
    ("bottom", 2, 0),
    ("top", 2, 1),
    ("front", 1, 0),
    ("back", 1, 1),
)


class PrimitiveBase(Strict):
    mk: int = Field(..., ge=0, le=65535, description="Label of the drawn particles [-], 0..65535.")
    role: Role = Field(..., description="'fluid' or 'boundary' (walls and structures).")
    fill: Fill = Field(default_factory=Fill, description="Solid or shell of N layers.")


class Box(PrimitiveBase):
    shape: Literal["box"] = "box"
    point: Vec3 = Field(..., description="Lowest corner [m].")
    size: Vec3 = Field(..., description="Edge lengths [m], >= 0 (y ignored in 2D).")

    @field_validator("size")
    @classmethod
    def _size(cls, v: tuple[float, float, float]) -> tuple[float, float, float]:
        if min(v) < 0:
            raise ValueError("box size components must be >= 0")
        return v


class Sphere(PrimitiveBase):
    shape: Literal["sphere"] = "sphere"
    center: Vec3 = Field(..., description="Centre [m]; in 2D the circle in the x-z plane.")
    radius: float = Field(..., gt=0, description="Radius [m], > 0.")


class Cylinder(PrimitiveBase):
    shape: Literal["cylinder"] = "cylinder"
    point1: Vec3 = Field(..., description="Centre of one end [m].")
    point2: Vec3 = Field(..., description="Centre of the other end [m].")
    radius: float = Field(..., gt=0, description="Radius [m], > 0.")

    @model_validator(mode="after")
    def _axis(self) -> Cylinder:
        if math.dist(self.point1, self.point2) <= 0:
            raise ValueError("cylinder point1 and point2 must differ")
        return self


class Particles(PrimitiveBase):
    shape: Literal["particles"] = "particles"
    points: list[Vec3] | None = Field(None, description="Inline particle positions [m].")
    file: str | None = Field(
        None,
        description="CSV (x,y,z per line, '#' comments) or .npy file, relative to the case file.",
    )

    @model_validator(mode="after")
    def _one_source(self) -> Particles:
        if (self.points is None) == (self.file is None):
            raise ValueError("particles need exactly one of 'points' or 'file'")
        return self


Primitive = Annotated[Box | Sphere | Cylinder | Particles, Field(discriminator="shape")]


class InitialVelocity(Strict):
    mk: int = Field(..., ge=0, le=65535, description="Fluid or flexible-body mk [-].")
    velocity: Vec3 = Field(..., description="Initial velocity [m/s] (DualSPHysics initials).")


class Periodicity(Strict):
    x: float | None = Field(
        None,
        gt=0,
        le=1e6,
        description=(
            "Period along x [m] (scenes with fluid, 2D or 3D): the fluid and the walls "
            "repeat with it, over [domain.min.x, domain.min.x + period) or, without a "
            "domain, from half a dp below the lowest particle. At least 5h."
        ),
    )
    y: float | None = Field(
        None,
        gt=0,
        le=1e6,
        description=(
            "Period along y [m] (3D): as x for scenes with fluid; a flexible body (alone or "
            "in its fluid) is then infinitely wide, plane strain in effect. At least 4h (5h "
            "with fluid), and the body's node count across y times dp on a uniform lattice."
        ),
    )


class Domain(Strict):
    min: Vec3 = Field(..., description="Lower corner of the simulation domain [m].")
    max: Vec3 = Field(..., description="Upper corner of the simulation domain [m].")

    @model_validator(mode="after")
    def _order(self) -> Domain:
        for axis, lo, hi in zip("xyz", self.min, self.max, strict=True):
            if not hi >= lo:
                raise ValueError(f"domain.max.{axis} must be >= domain.min.{axis}")
        return self


# ----------------------------------------------------------------------------- numerics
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


# ----------------------------------------------------------------------------- structures
# Above this Poisson ratio plane strain and SVK bodies lock volumetrically (make stability).
NU_MAX_VOLUMETRIC = 0.495


class FlexibleBody(Strict):
    """A Total Lagrangian SPH body (DualSPHysics' flexstrucbody)."""

    mk: int = Field(..., ge=0, le=65535, description="The boundary mk drawn as the body [-].")
    clamp_mks: list[int] = Field(
        default_factory=list,
        description="Boundary mks whose particles within 2h of the body hold it [-]; empty: "
        "a free body.",
    )
    density: float = Field(..., gt=0, le=1e5, description="Mass density [kg/m^3], > 0.")
    youngs_modulus: float = Field(..., gt=0, le=1e13, description="Young's modulus [Pa], > 0.")
    poisson_ratio: float = Field(
        ...,
        description="Poisson ratio [-], in (-1, 0.495] for plane_strain and svk (nearly "
        "incompressible solids lock), in (-1, 0.5] for plane_stress.",
    )
    constitutive_model: Literal["plane_strain", "plane_stress", "svk"] = Field(
        ..., description="plane_strain or plane_stress (2D), svk: St Venant-Kirchhoff (3D)."
    )
    hourglass_factor: float = Field(
        0.0, ge=0, le=100, description="Hourglass control alpha [-], 0..100; 0.1 is typical."
    )
    allow_thin: bool = Field(
        False,
        description="Allow a body fewer than 4 particles across (warned, not refused).",
    )
    gradient_correction: Literal["linear", "quadratic"] = Field(
        "linear",
        description=(
            "Kernel gradient correction: linear (L_a = M_a^-1, as DualSPHysics) or "
            "quadratic (exact for quadratic fields, so a bent body's strain is exact at "
            "its faces). With quadratic, draw the body cell-centred and its clamp after "
            "it; see docs/structures.md."
        ),
    )
    energy_quadrature: Literal["point", "cell"] = Field(
        "point",
        description=(
            "How each particle's strain energy is integrated: point (at the particle, the"
            " SPH sum; too soft in bending at few particles across) or cell (over the "
            "particle's dp-cell with the strain varying linearly). cell needs "
            "gradient_correction quadratic and a cell-centred drawing; see "
            "docs/structures.md."
        ),
    )

    clamp_neighbours: Literal["holding", "complete"] = Field(
        "holding",
        description=(
            "Which clamp particles join the body's reference sums: holding (those within "
            "2h of the body, as DualSPHysics) or complete (also their clamp neighbours "
            "within 4h). complete lifts the stable step of quadratic-corrected 3D bodies;"
            " see docs/structures.md."
        ),
    )

    @model_validator(mode="after")
    def _cell_quadrature(self) -> FlexibleBody:
        if self.energy_quadrature == "cell" and self.gradient_correction != "quadratic":
            raise ValueError(
                "energy_quadrature 'cell' needs gradient_correction 'quadratic' (the strain's "
                "gradient across a cell is exact only with quadratic-corrected gradients), got "
                f"gradient_correction '{self.gradient_correction}'"
            )
        return self

    @model_validator(mode="after")
    def _nu(self) -> FlexibleBody:
        nu = self.poisson_ratio
        top_ok = nu < 0.5 or (nu == 0.5 and self.constitutive_model == "plane_stress")
        if not (nu > -1 and top_ok):
            raise ValueError(
                f"poisson_ratio must lie in (-1, 0.5) (plane_stress also admits 0.5), got {nu}"
            )
        if nu > NU_MAX_VOLUMETRIC and self.constitutive_model != "plane_stress":
            raise ValueError(
                f"poisson_ratio {nu} > {NU_MAX_VOLUMETRIC} with {self.constitutive_model}: "
                "the nearly incompressible solid locks (measured on CSM3 at 0.499: +69% mean "
                "deflection and a spurious 8.5 Hz oscillation, docs/stability.md); use a "
                f"poisson_ratio <= {NU_MAX_VOLUMETRIC} (0.49 is as close to linear beam theory "
                "as 0.45: -7.7% against -8.2%) or plane_stress"
            )
        return self


# ----------------------------------------------------------------------------- motion
class MotionBase(Strict):
    mk: int = Field(..., ge=0, le=65535, description="The boundary mk that moves [-].")
    start: float = Field(0.0, ge=0, description="Motion starts at this time [s], >= 0.")
    end: float | None = Field(
        None, description="Motion stops (holds its last state) at this time [s]; default never."
    )

    @model_validator(mode="after")
    def _window(self) -> MotionBase:
        if self.end is not None and not self.end > self.start:
            raise ValueError("motion end must be > start")
        return self


class AxisMixin(Strict):
    axis_point: Vec3 = Field((0.0, 0.0, 0.0), description="A point on the rotation axis [m].")
    axis: Vec3 = Field(
        (0.0, 1.0, 0.0),
        description="Axis direction [-] (2D: must be y, the out-of-plane axis); positive "
        "angles turn by the right-hand rule about it.",
    )


class LinearMotion(MotionBase):
    kind: Literal["linear"] = "linear"
    velocity: Vec3 = Field(..., description="Constant velocity [m/s] (DualSPHysics mvrect).")


class RotationMotion(MotionBase, AxisMixin):
    kind: Literal["rotation"] = "rotation"
    rate: float = Field(..., description="Angular velocity [rad/s] (mvrot).")


class SinusoidalRotation(MotionBase, AxisMixin):
    kind: Literal["rotation_sinusoidal"] = "rotation_sinusoidal"
    amplitude: float = Field(..., description="Angle amplitude [rad] (mvrotsinu).")
    frequency: float = Field(..., gt=0, description="Frequency [Hz], > 0.")
    phase: float = Field(0.0, description="Phase [rad]: angle = amplitude sin(2 pi f t + phase).")


class SeriesSource(Strict):
    times: list[float] | None = Field(None, description="Inline sample times [s], increasing.")
    values: list[list[float]] | list[float] | None = Field(
        None, description="Inline samples: [dx, dy, dz] displacements [m] or angles."
    )
    file: str | None = Field(
        None,
        description="CSV next to the case: time then value column(s), '#' comments, one "
        "header line allowed (DualSPHysics mvfile / mvrotfile).",
    )


class TranslationSeries(MotionBase, SeriesSource):
    kind: Literal["translation_series"] = "translation_series"
    columns: list[Literal["x", "y", "z"]] = Field(
        ["x", "y", "z"], description="Which displacement components the value columns hold."
    )


class RotationSeries(MotionBase, SeriesSource, AxisMixin):
    kind: Literal["rotation_series"] = "rotation_series"
    angle_units: Literal["degrees", "radians"] = Field("degrees", description="Angle unit.")


Motion = Annotated[
    LinearMotion | RotationMotion | SinusoidalRotation | TranslationSeries | RotationSeries,
    Field(discriminator="kind"),
]


# ----------------------------------------------------------------------------- probes
class ProbeBase(Strict):
    """What every probe has: a unique name and a sampling interval."""

    name: str = Field(..., pattern=r"^[A-Za-z0-9_-]{1,64}$", description="Name [A-Za-z0-9_-].")
    interval: float = Field(..., gt=0, description="Sampling interval [s], > 0.")


class PointProbe(ProbeBase):
    kind: Literal["point"] = "point"
    position: Vec3 = Field(..., description="Where pressure and velocity are sampled [m].")
    kernel_sum_min: float = Field(
        0.5,
        ge=0,
        le=1,
        description="Points whose kernel sum sum(V W) is below this are reported as NaN [-] "
        "(DualSPHysics MeasureTool's kclimit).",
    )


class WaterLevelGauge(ProbeBase):
    kind: Literal["water_level"] = "water_level"
    point0: Vec3 = Field(..., description="Lower end of the vertical line [m].")
    point1: Vec3 = Field(..., description="Upper end of the vertical line [m].")
    kernel_sum_min: float = Field(
        0.5, ge=0, le=1, description="Kernel-sum level that marks the free surface [-]."
    )

    @model_validator(mode="after")
    def _vertical(self) -> WaterLevelGauge:
        p0, p1 = self.point0, self.point1
        if p0[0] != p1[0] or p0[1] != p1[1] or not p1[2] > p0[2]:
            raise ValueError("water_level gauge must be vertical with point1.z > point0.z")
        return self


class BodyPointProbe(ProbeBase):
    kind: Literal["body_point"] = "body_point"
    position: Vec3 = Field(
        ...,
        description="Reference position [m]; the probe follows the material point "
        "there: the nearest body particle, carried to the point by its deformation gradient "
        "(x = x_p + F_p (X - X_p)), so a point between particles is followed too.",
    )
    body_mk: int | None = Field(
        None, description="Restrict the search to this flexible body's mk; default: any body."
    )


class BodyForceProbe(ProbeBase):
    kind: Literal["body_force"] = "body_force"
    mk: int = Field(
        ...,
        description="The flexible body, or the boundary mk (a wall, a gate, a moving "
        "paddle), whose fluid load is summed [-].",
    )
    moment_point: Vec3 = Field(
        (0.0, 0.0, 0.0), description="Point about which the moment is taken [m]."
    )


Probe = Annotated[
    PointProbe | WaterLevelGauge | BodyPointProbe | BodyForceProbe, Field(discriminator="kind")
]


# Outputs and probe samples over time.end, at most: a guard that keeps their counts finite
# integers (an interval of 5e-324 s overflowed them); the service's budgets are far tighter
# (service/admission.py).
MAX_OUTPUTS = MAX_PROBE_SAMPLES = 10**12


# ----------------------------------------------------------------------------- the case
class Case(Strict):
    """A complete flexsph case."""

    name: str = Field(
        "case", max_length=128, description="Short case name, at most 128 characters."
    )
    description: str = Field("", description="Free text.")
    dimension: Literal[2, 3] = Field(..., description="2 (x-z plane, gravity along -z) or 3.")
    dp: float = Field(
        ..., ge=1e-6, le=100, description="Initial particle spacing [m], 1e-6 to 100."
    )
    coefh: float = Field(
        1.0, gt=0, le=4, description="h = coefh * sqrt(dimension) * dp [-], in (0, 4]."
    )
    lattice_origin: Vec3 = Field(
        (0.0, 0.0, 0.0),
        description="Particles are drawn on the nodes lattice_origin + i*dp (GenCase's lattice).",
    )
    domain: Domain | None = Field(
        None,
        description="Simulation domain [m]; particles leaving it are excluded. Default: the "
        "particles' bounding box, widened by 10% and 2h on each side and by its height above.",
    )
    periodicity: Periodicity = Field(
        default_factory=Periodicity, description="Periodic directions (default none)."
    )
    constants: Constants = Field(
        default_factory=Constants, description="Physical constants (DualSPHysics' constantsdef)."
    )
    geometry: list[Primitive] = Field(
        ..., min_length=1, description="Drawn in order; later entries overwrite earlier ones."
    )
    numerics: Numerics = Field(
        default_factory=Numerics, description="Kernel, viscosity, integrator, precision."
    )
    time: TimeControl = Field(..., description="End time and output interval.")
    initial_velocities: list[InitialVelocity] = Field(
        default_factory=list, description="Initial velocities of fluid or body mks (default 0)."
    )
    motions: list[Motion] = Field(
        default_factory=list, description="Prescribed motions of boundary mks (default fixed)."
    )
    flexible_bodies: list[FlexibleBody] = Field(
        default_factory=list, description="Flexible (Total Lagrangian SPH) bodies."
    )
    probes: list[Probe] = Field(default_factory=list, description="Probes and gauges.")
    inout: list[InoutZone] = Field(
        default_factory=list,
        max_length=16,
        description="Inlet/outlet zones: buffer layers of particles that feed or drain the "
        "fluid (schemas/inout.py).",
    )
    boundary_conditions: list[BoundaryCondition] = Field(
        default_factory=list,
        max_length=64,
        description="How the fluid sees walls, by mk: DBC (the default) or mDBC with a slip "
        "mode (schemas/walls.py).",
    )

    @property
    def h(self) -> float:
        return self.coefh * math.sqrt(self.dimension) * self.dp

    # The derived quantities every layer needs, computed here once (the scene derives the
    # rest, solver/setup/scene.py).
    @property
    def axes(self) -> tuple[int, ...]:
        """The coordinates particles move along: x and z in 2D (y is out of the plane)."""
        return (0, 2) if self.dimension == 2 else (0, 1, 2)

    def period(self, axis: int) -> float | None:
        """The period along axis 0 (x) or 1 (y), None where it is not periodic (z never is)."""
        return (self.periodicity.x, self.periodicity.y, None)[axis]

    @property
    def particle_volume(self) -> float:
        """dp^dim, every particle's volume: a fluid particle's mass is rho0 times it."""
        return self.dp**self.dimension

    def probe_outside(self, lo: Sequence[float], hi: Sequence[float]) -> str | None:
        """Why a point or water-level probe lies outside the box [lo, hi] (its in-plane
        axes), or None where every one is inside."""
        for i, p in enumerate(self.probes):
            if p.kind == "body_force":
                continue
            pts = [p.point0, p.point1] if p.kind == "water_level" else [p.position]
            for pt in pts:
                if any(not lo[a] <= pt[a] <= hi[a] for a in self.axes):
                    box = f"{tuple(round(float(x), 6) for x in lo)}.."
                    box += f"{tuple(round(float(x), 6) for x in hi)}"
                    return (
                        f"probes[{i}] ('{p.name}'): position {tuple(pt)} lies outside the "
                        f"domain {box}"
                    )
        return None

    @model_validator(mode="after")
    def _cross_field(self) -> Case:
        """The rules that tie fields together, each a named check below, in this order."""
        roles = _check_roles(self)
        _check_periodicity(self, roles)
        bodies = _check_bodies(self, roles)
        _check_initial_velocities(self, roles, bodies)
        _check_motions(self, roles, bodies)
        _check_probes(self, roles, bodies)
        check_zones(self, roles)
        check_boundary_conditions(self, roles)
        if self.numerics.viscosity.kind == "laminar_sps" and self.inout:
            # a particle an inlet makes would start from a removed one's stress (not reset)
            raise ValueError(
                "numerics.viscosity: laminar_sps with inlet/outlet zones is not supported yet"
            )
        if self.time.output_interval > self.time.end:
            raise ValueError("time.output_interval must be <= time.end")
        if self.time.end / self.time.output_interval > MAX_OUTPUTS:
            raise ValueError(
                f"time.output_interval: {self.time.output_interval:g} s gives more than "
                f"{MAX_OUTPUTS:.0e} outputs over time.end = {self.time.end:g} s"
            )
        for i, p in enumerate(self.probes):
            if self.time.end / p.interval > MAX_PROBE_SAMPLES:
                raise ValueError(
                    f"probes[{i}].interval: {p.interval:g} s gives more than "
                    f"{MAX_PROBE_SAMPLES:.0e} samples over time.end = {self.time.end:g} s"
                )
        if self.domain is not None:
            why = self.probe_outside(self.domain.min, self.domain.max)
            if why:
                raise ValueError(why)
        return self


def _check_roles(case: Case) -> dict[int, str]:
    """One role per mk, and something that moves. Returns each mk's role."""
    roles: dict[int, str] = {}
    for i, g in enumerate(case.geometry):
        prev = roles.setdefault(g.mk, g.role)
        if prev != g.role:
            raise ValueError(
                f"geometry[{i}].mk: mk {g.mk} is drawn as both '{prev}' and '{g.role}'; "
                "one mk has one role"
            )
    if "fluid" not in roles.values() and not case.flexible_bodies:
        raise ValueError(
            "geometry: the scene has nothing to move (no fluid and no flexible body); "
            "draw an entry with role 'fluid' or declare flexible_bodies"
        )
    return roles


def _check_periodicity(case: Case, roles: dict[int, str]) -> None:
    fluid = "fluid" in roles.values()
    for axis in (0, 1):
        period = case.period(axis)
        if period is None:
            continue
        name = f"periodicity.{'xy'[axis]}"
        if axis == 1 and case.dimension != 3:
            raise ValueError(
                f"{name}: needs dimension 3 (2D scenes are the x-z "
                "plane; use plane_strain for an infinitely wide body)"
            )
        if not fluid and axis == 0:
            raise ValueError(
                f"{name}: a structure-only scene is periodic along y only (an "
                "infinitely wide body); x periodicity is for scenes with fluid"
            )
        if fluid and case.flexible_bodies and axis == 0:
            raise ValueError(
                f"{name}: periodic fluid along x with flexible bodies is not supported; "
                "a body may be periodic along y (3D: an infinitely wide plate in its fluid)"
            )
        if fluid and case.inout:
            raise ValueError(
                f"{name}: periodic fluid and inlet/outlet zones together are not supported"
            )
        least = 5 if fluid else 4
        if period < least * case.h:
            raise ValueError(
                f"{name}: the period {period:g} m is below {least}h = "
                f"{least * case.h:.4g} m (a particle would meet two images of "
                "one neighbour)"
            )


def _check_bodies(case: Case, roles: dict[int, str]) -> set[int]:
    """Each body drawn as a boundary mk, once, with a model of its dimension and clamps that
    are other boundary mks. Returns the bodies' mks."""
    seen: set[int] = set()
    for k, b in enumerate(case.flexible_bodies):
        where = f"flexible_bodies[{k}] (mk {b.mk})"
        if b.mk in seen:
            raise ValueError(f"{where}.mk: mk {b.mk} is declared as a body twice")
        seen.add(b.mk)
        if b.mk not in roles:
            raise ValueError(f"{where}.mk: no geometry entry draws mk {b.mk}")
        if roles[b.mk] != "boundary":
            raise ValueError(f"{where}.mk: a body must be drawn with role 'boundary'")
        is3d_model = b.constitutive_model == "svk"
        if is3d_model != (case.dimension == 3):
            raise ValueError(
                f"{where}.constitutive_model: '{b.constitutive_model}' is for "
                f"{'3D' if is3d_model else '2D'} cases; this case has dimension "
                f"{case.dimension} (2D: plane_strain or plane_stress, 3D: svk)"
            )
        for c in b.clamp_mks:
            if c not in roles:
                raise ValueError(f"{where}.clamp_mks: no geometry entry draws mk {c}")
            if c == b.mk or roles[c] != "boundary":
                raise ValueError(f"{where}.clamp_mks: mk {c} must be another boundary mk")
    return seen


def _check_initial_velocities(case: Case, roles: dict[int, str], bodies: set[int]) -> None:
    for k, iv in enumerate(case.initial_velocities):
        if iv.mk not in roles:
            raise ValueError(f"initial_velocities[{k}].mk: no geometry entry draws mk {iv.mk}")
        if roles[iv.mk] != "fluid" and iv.mk not in bodies:
            raise ValueError(
                f"initial_velocities[{k}].mk: mk {iv.mk} is neither fluid nor a flexible body"
            )


def _check_motions(case: Case, roles: dict[int, str], bodies: set[int]) -> None:
    """One motion per drawn boundary mk, never a body's own; 2D axes along y; a series
    given once, inline or by file."""
    moving: set[int] = set()
    for k, mo in enumerate(case.motions):
        if mo.mk in moving:
            raise ValueError(f"motions[{k}].mk: mk {mo.mk} already has a motion")
        moving.add(mo.mk)
        if roles.get(mo.mk) != "boundary":
            raise ValueError(f"motions[{k}].mk: mk {mo.mk} is not a drawn boundary mk")
        if mo.mk in bodies:
            raise ValueError(
                f"motions[{k}].mk: mk {mo.mk} is a flexible body; move its clamp instead"
            )
        if (
            case.dimension == 2
            and hasattr(mo, "axis")
            and (mo.axis[0] != 0 or mo.axis[2] != 0 or mo.axis[1] == 0)
        ):
            raise ValueError(f"motions[{k}].axis: in 2D the axis must be along y")
        if mo.kind in ("translation_series", "rotation_series"):
            _check_series(k, mo)


def _check_series(k: int, mo: TranslationSeries | RotationSeries) -> None:
    inline = mo.times is not None or mo.values is not None
    if inline == (mo.file is not None):
        raise ValueError(f"motions[{k}]: give either times and values, or file")
    if not inline:
        return
    if mo.times is None or mo.values is None or len(mo.times) != len(mo.values):
        raise ValueError(f"motions[{k}]: times and values need the same length >= 2")
    if len(mo.times) < 2:
        raise ValueError(f"motions[{k}]: times and values need the same length >= 2")
    if any(d <= 0 for d in np.diff(mo.times)):
        raise ValueError(f"motions[{k}].times: must increase strictly")


def _check_probes(case: Case, roles: dict[int, str], bodies: set[int]) -> None:
    """Each probe kind has what it samples (fluid, a body, a boundary), and names are
    unique."""
    has_fluid = "fluid" in roles.values()
    for i, p in enumerate(case.probes):
        if p.kind in ("point", "water_level") and not has_fluid:
            raise ValueError(
                f"probes[{i}] ('{p.name}'): a {p.kind} probe samples the fluid, and this "
                "scene has none"
            )
        if p.kind == "body_force":
            if roles.get(p.mk) != "boundary":
                raise ValueError(
                    f"probes[{i}].mk: {p.mk} is not a boundary mk or flexible body drawn "
                    "in geometry (body_force sums the fluid's load on a body)"
                )
            if not has_fluid:
                raise ValueError(f"probes[{i}] ('{p.name}'): body_force needs fluid in the scene")
        if p.kind == "body_point":
            if not case.flexible_bodies:
                raise ValueError(f"probes[{i}] ('{p.name}'): body_point needs a flexible body")
            if p.body_mk is not None and p.body_mk not in bodies:
                raise ValueError(f"probes[{i}].body_mk: {p.body_mk} is not a flexible body's mk")
    names = [p.name for p in case.probes]
    dup = {n for n in names if names.count(n) > 1}
    if dup:
        raise ValueError(f"probes: names must be unique, repeated: {sorted(dup)}")

"""Open boundaries and particle shifting: inlet/outlet zones (buffer layers of particles,
Tafuni et al. 2018, as DualSPHysics' inout zones) and Fickian shifting (Lind et al. 2012,
Skillen et al. 2013, as DualSPHysics' Shifting modes). The solver's side is
solver/setup/zones.py and solver/fluid/kernels/inout.cl; docs/open-boundaries.md says how
they work and what was measured.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Literal

from pydantic import Field, field_validator, model_validator

from schemas.base import Strict, Vec3

if TYPE_CHECKING:
    from schemas.case import Case

Direction = Literal["+x", "-x", "+y", "-y", "+z", "-z"]
AXIS = {"x": 0, "y": 1, "z": 2}


def direction_vector(d: str) -> tuple[int, float]:
    """(axis, sign) of a zone direction such as '+x'."""
    return AXIS[d[1]], 1.0 if d[0] == "+" else -1.0


class ZoneFace(Strict):
    min: Vec3 = Field(..., description="One corner of the zone's inner face [m].")
    max: Vec3 = Field(
        ...,
        description="The opposite corner [m]; along the zone's direction it equals min (the "
        "face is a segment in 2D, a rectangle in 3D, perpendicular to the direction).",
    )


class ZoneVelocity(Strict):
    mode: Literal["fixed", "series", "extrapolated"] = Field(
        "fixed",
        description="'fixed' (speed, optionally ramped), 'series' (speed from times/values) "
        "or 'extrapolated' from ghost nodes mirrored into the fluid (an outlet's). "
        "DualSPHysics imposevelocity modes 0, 1 and 2.",
    )
    profile: Literal["uniform", "parabolic"] = Field(
        "uniform",
        description="Across the face: uniform, or parabolic (zero at the face's edges; the "
        "speed is the mean: the peak is 1.5 times it in 2D, 2.25 in 3D).",
    )
    speed: float = Field(
        0.0,
        ge=-1e4,
        le=1e4,
        description="Mean speed along the zone's direction (into the fluid) [m/s], >= 0.",
    )
    ramp: float = Field(
        0.0,
        ge=0,
        le=1e6,
        description="Ramp time [s]: the speed times 0.5 (1 - cos(pi t / ramp)) until then "
        "(Turek & Hron's inflow); 0 for none.",
    )
    times: list[float] | None = Field(None, description="Series sample times [s], increasing.")
    values: list[float] | None = Field(
        None, description="Series mean speeds [m/s], >= 0, linearly interpolated."
    )


class ZoneDensity(Strict):
    mode: Literal["fixed", "hydrostatic", "extrapolated"] = Field(
        "fixed",
        description="'fixed' (value), 'hydrostatic' below free_surface_z, or 'extrapolated' "
        "from ghost nodes (DualSPHysics imposerhop modes 0, 1, 2).",
    )
    value: float | None = Field(
        None, gt=0, le=1e5, description="Fixed density [kg/m^3]; rho0 if not given."
    )
    free_surface_z: float | None = Field(
        None, ge=-1e6, le=1e6, description="Hydrostatic mode: the free surface's height [m]."
    )


class InoutZone(Strict):
    name: str = Field(..., pattern=r"^[A-Za-z0-9_-]{1,64}$", description="Name [A-Za-z0-9_-].")
    mk: int = Field(
        ...,
        ge=0,
        le=65535,
        description="The fluid mk its buffer particles, and the particles it creates, carry.",
    )
    face: ZoneFace = Field(..., description="The inner face, where the zone meets the fluid.")
    direction: Direction = Field(..., description="Into the fluid: '+x', '-x', ... ")
    layers: int = Field(
        ..., ge=1, le=64, description="Buffer thickness in particle layers [-], 1..64."
    )
    velocity: ZoneVelocity = Field(default_factory=ZoneVelocity, description="Imposed velocity.")
    density: ZoneDensity = Field(default_factory=ZoneDensity, description="Imposed density.")
    refilling: Literal["simple", "none"] = Field(
        "simple",
        description="'simple': a buffer particle that enters the fluid leaves a new one behind "
        "it, layers dp back (DualSPHysics refilling 0); 'none': no new particles (an outlet).",
    )
    input_treatment: Literal["convert", "remove"] = Field(
        "convert",
        description="Fluid that enters the zone becomes buffer ('convert', an outlet's) or is "
        "removed ('remove', an inlet's); DualSPHysics inputtreatment 1 and 2.",
    )

    @model_validator(mode="after")
    def _own(self) -> InoutZone:
        axis, _ = direction_vector(self.direction)
        if self.face.min[axis] != self.face.max[axis]:
            raise ValueError(
                f"face: min and max differ along the direction {self.direction} "
                f"({self.face.min[axis]} and {self.face.max[axis]}); the face is "
                "perpendicular to the direction"
            )
        v = self.velocity
        if v.mode == "fixed" and v.speed < 0:
            raise ValueError(
                f"velocity.speed: {v.speed} points out of the fluid (direction "
                f"{self.direction}); the speed is along the direction, >= 0 (an outlet takes "
                "velocity.mode 'extrapolated')"
            )
        if v.mode == "series":
            if not v.times or not v.values or len(v.times) != len(v.values):
                raise ValueError(
                    "velocity.times/values: a series needs as many times as values (>= 1)"
                )
            if any(b <= a for a, b in zip(v.times, v.times[1:], strict=False)):
                raise ValueError("velocity.times: sample times must increase")
            bad = [x for x in v.values if not (0 <= x <= 1e4)]
            if bad:
                raise ValueError(
                    f"velocity.values: {bad[0]} points out of the fluid (direction "
                    f"{self.direction}); series speeds are along the direction, in [0, 1e4]"
                )
        if self.density.mode == "hydrostatic" and self.density.free_surface_z is None:
            raise ValueError("density.free_surface_z: required by density.mode 'hydrostatic'")
        return self


class Shifting(Strict):
    mode: Literal["off", "no_boundaries", "no_fixed", "full"] = Field(
        "off",
        description="Which neighbours the concentration gradient sums: none (off), fluid "
        "only, fluid and moving or flexible boundaries, or all (DualSPHysics Shifting 0-3).",
    )
    coefficient: float = Field(
        2.0,
        ge=-100,
        le=100,
        description="A in dr = -A h |u| dt grad C [-] (DualSPHysics ShiftCoef = -A).",
    )
    free_surface_threshold: float | None = Field(
        None,
        ge=0,
        le=3,
        description="Particles whose position divergence is below it are at a free surface "
        "and not shifted (DualSPHysics ShiftTFS: 1.5 in 2D, 2.75 in 3D); none: no detection.",
    )

    @field_validator("coefficient")
    @classmethod
    def _positive(cls, a: float) -> float:
        if a < 0:
            raise ValueError(
                f"must be >= 0: A in dr = -A h |u| dt grad C ({a} would gather particles; "
                f"DualSPHysics' ShiftCoef {a} is coefficient {-a} here)"
            )
        return a


def zone_depth(case: Case, z: InoutZone) -> float:
    return z.layers * case.dp


def check_zones(case: Case, roles: dict[int, str]) -> None:
    """Zones: a fluid mk, thick enough for the kernel, in-plane, not overlapping, and inside
    the domain where one is given. Raises ValueError naming the field."""
    support = 2.0 * case.h
    for i, z in enumerate(case.inout):
        where = f"inout[{i}] ('{z.name}')"
        axis, sign = direction_vector(z.direction)
        if case.dimension == 2 and axis == 1:
            raise ValueError(f"{where}.direction: {z.direction} is out of the 2D x-z plane")
        if roles.get(z.mk, "fluid") != "fluid":
            raise ValueError(
                f"{where}.mk: mk {z.mk} is drawn as '{roles[z.mk]}'; a zone's mk is fluid"
            )
        depth = zone_depth(case, z)
        if depth < support * (1 - 1e-9):
            need = math.ceil(support / case.dp - 1e-9)
            raise ValueError(
                f"{where}.layers: {z.layers} layers ({depth:g} m) are thinner than the kernel "
                f"support 2h = {support:g} m, so the fluid at the face would miss neighbours; "
                f"give at least {need}"
            )
        for a in case.axes:
            if a != axis and z.face.max[a] <= z.face.min[a]:
                raise ValueError(
                    f"{where}.face: max must exceed min along {'xyz'[a]} (the face's width)"
                )
        if case.domain is not None:
            lo, hi = zone_box(case, z)
            dlo, dhi = case.domain.min, case.domain.max
            if any(lo[a] < dlo[a] or hi[a] > dhi[a] for a in case.axes):
                raise ValueError(f"{where}: the zone {lo}..{hi} reaches outside the domain")
    boxes = [zone_box(case, z) for z in case.inout]
    for i in range(len(boxes)):
        for j in range(i):
            (alo, ahi), (blo, bhi) = boxes[i], boxes[j]
            if all(alo[a] < bhi[a] and blo[a] < ahi[a] for a in case.axes):
                raise ValueError(
                    f"inout[{i}] ('{case.inout[i].name}'): overlaps inout[{j}] "
                    f"('{case.inout[j].name}'); zones may not overlap"
                )
    _check_shifting(case)


def zone_box(case: Case, z: InoutZone) -> tuple[list[float], list[float]]:
    """The zone's region: the face swept back by its depth, against the direction."""
    axis, sign = direction_vector(z.direction)
    lo = [min(a, b) for a, b in zip(z.face.min, z.face.max, strict=True)]
    hi = [max(a, b) for a, b in zip(z.face.min, z.face.max, strict=True)]
    d = zone_depth(case, z)
    if sign > 0:
        lo[axis] -= d
    else:
        hi[axis] += d
    return lo, hi


def _check_shifting(case: Case) -> None:
    s = case.numerics.shifting
    if s.mode != "off" and s.free_surface_threshold is not None:
        if s.free_surface_threshold >= case.dimension:
            raise ValueError(
                f"numerics.shifting.free_surface_threshold: {s.free_surface_threshold} is at or "
                f"above {case.dimension}, the position divergence inside the fluid in "
                f"{case.dimension}D: every particle would count as free surface"
            )

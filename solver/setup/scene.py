"""From a validated case to the numbers the kernels need: h, c0, B, masses, domain and cells.

This is the one place where derived quantities are computed, so that `check`, `run` and the
tests agree on them.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from schemas.case import Case
from solver.errors import CaseError
from solver.setup.geometry import (
    LARGE_SCENE,
    GeometryError,
    ParticleSet,
    generate,
    refuse_unbounded,
)
from solver.setup.mdbc import ghost_nodes
from solver.setup.smoothing import normalisation
from solver.setup.zones import add_zone_particles, default_capacity


@dataclass(frozen=True)
class Scene:
    case: Case
    particles: ParticleSet
    h: float
    c0: float
    b_eos: float
    hswl: float
    mass_fluid: float
    dom_min: np.ndarray  # (3,)
    dom_max: np.ndarray  # (3,)
    cell_size: float
    ncells: tuple[int, int, int]  # (nx, ny, nz); ny = 1 in 2D
    cells_per_support: int  # cells of size 2h / this; a particle scans +-this many cells
    rho_init: np.ndarray  # (N,) initial densities
    free_surface_z: float
    base_dir: Path | None = None  # where the case file lies (relative data files)
    # per drawn particle, the inlet/outlet zone whose buffer it starts in (-1: none)
    zone_of: np.ndarray | None = None
    # device particle slots: n, or with zones room for created particles (setup/zones.py)
    capacity: int = 0
    # mDBC scenes: per boundary particle (drawn index ghost_first + k), its ghost node and
    # whether it takes one (setup/mdbc.py); None where every wall is DBC
    ghost: np.ndarray | None = None
    ghost_active: np.ndarray | None = None
    ghost_first: int = 0

    @property
    def dim(self) -> int:
        return self.case.dimension

    @property
    def n(self) -> int:
        return self.particles.n

    @property
    def slots(self) -> int:
        """Particle slots on the device (capacity; n without zones)."""
        return max(self.capacity, self.n)

    @property
    def n_buffer(self) -> int:
        """Drawn buffer particles of inlet/outlet zones."""
        return 0 if self.zone_of is None else int((self.zone_of >= 0).sum())

    @property
    def n_fluid(self) -> int:
        return int(self.particles.fluid.sum())

    def kernel_ad(self) -> float:
        """The smoothing kernel's normalisation alpha_D (KERNEL_AD in the kernels)."""
        return normalisation(self.case.numerics.kernel, self.h, self.dim)

    def inv_cell(self, axis: int) -> float:
        """1 / the cell width along an axis: the cell size, or along a periodic axis the
        period over its (whole) number of cells."""
        period = self.case.period(axis)
        return self.ncells[axis] / period if period else 1.0 / self.cell_size

    def gravity(self) -> np.ndarray:
        return np.asarray(self.case.constants.gravity, dtype=float)

    def first_dt(self) -> float:
        """dt at t = 0 from gravity alone and the sound speed (the run's first step)."""
        g = self.gravity_in_plane()
        dtf = math.sqrt(self.h / g) if g > 0 else math.inf
        dtcv = self.h / self.c0 if self.c0 > 0 else math.inf
        return self.case.numerics.cfl * min(dtf, dtcv)

    def initial_velocity(self) -> np.ndarray:
        """(N, 3) initial velocities from case.initial_velocities."""
        v = np.zeros((self.n, 3))
        for iv in self.case.initial_velocities:
            v[self.particles.mk == iv.mk] = iv.velocity
        if self.dim == 2:
            v[:, 1] = 0.0
        return v

    def axes(self) -> tuple[int, ...]:
        return self.case.axes

    def gravity_in_plane(self) -> float:
        """|g| along the axes particles move on (2D: y, out of the plane, is left out)."""
        return float(np.linalg.norm(self.gravity()[list(self.axes())]))


def _derived_domain(case: Case, pos: np.ndarray, h: float) -> tuple[np.ndarray, np.ndarray]:
    lo, hi = pos.min(axis=0), pos.max(axis=0)
    ext = hi - lo
    margin = 0.1 * ext + 2.0 * h
    dmin, dmax = lo - margin, hi + margin
    dmax[2] += ext[2]  # room for splashes above the highest particle
    if case.dimension == 2:
        dmin[1] = dmax[1] = 0.0
    return dmin, dmax


def _periodic_axis(
    case: Case, ps: ParticleSet, a: int, cell: float, cells_per_support: int
) -> tuple[float, float, int]:
    """A periodic axis's interval [lo, lo + period) (lo: domain.min, or half a dp below the
    lowest particle) and its cells, each at least the support's 2h / cells_per_support."""
    period, name = case.period(a), f"periodicity.{'xyz'[a]}"
    lo = case.domain.min[a] if case.domain is not None else ps.pos[:, a].min() - 0.5 * case.dp
    hi = lo + period
    n = int(math.floor(period / cell * (1 + 1e-12)))
    if n < 2 * cells_per_support + 1:
        raise CaseError(
            f"{name}: the period {period:g} m holds {n} cells of {cell:g} m; the neighbour "
            f"search needs at least {2 * cells_per_support + 1} (a period of "
            f"{(2 * cells_per_support + 1) * cell:g} m, 5h)"
        )
    out = (ps.pos[:, a] < lo - 1e-9 * period) | (ps.pos[:, a] >= hi - 1e-9 * period)
    if out.any():
        k = int(np.flatnonzero(out)[0])
        raise CaseError(
            f"{name}: particle at {tuple(ps.pos[k])} (mk {int(ps.mk[k])}) lies outside the "
            f"periodic interval [{lo:g}, {hi:g}) m; the period must exceed the drawing's "
            "extent by the spacing where it wraps"
        )
    return float(lo), float(hi), n


def build_scene(case: Case, base_dir: Path | None = None, cells_per_support: int = 2) -> Scene:
    """Generate particles and derive every constant; raise CaseError on impossible input.

    Cells are 2h / cells_per_support wide; 2 (cells of size h, a 5 x 5 scan in 2D) measured
    as fast as or faster than 1 on PoCL for the 25k-particle dam break (solver/tools/bench.py).
    """
    bound = refuse_unbounded(case)
    if bound > LARGE_SCENE:
        warnings.warn(
            f"geometry: drawing up to {bound:,} particles (a few hundred bytes each on the "
            "host; minutes on one core) before anything else is checked",
            stacklevel=2,
        )
    try:
        ps = generate(case, base_dir)
    except GeometryError as exc:
        raise CaseError(f"geometry: {exc}") from exc
    ps, zone_of = add_zone_particles(case, ps)
    n_buffer = int((zone_of >= 0).sum())
    capacity = ps.n
    if case.inout:
        capacity = case.numerics.particle_capacity or default_capacity(
            ps.n, int(ps.fluid.sum()), n_buffer
        )
        if capacity < ps.n:
            raise CaseError(
                f"numerics.particle_capacity: {capacity} is below the {ps.n} particles drawn "
                "(with the zones' buffers); give more, or leave it out for the default"
            )
    const = case.constants
    h = case.h
    axes = case.axes
    g_vec = np.asarray(const.gravity, dtype=float)
    g = float(np.linalg.norm(g_vec[list(axes)]))
    fz = ps.pos[ps.fluid][:, 2]
    free_surface = float(fz.max() + 0.5 * case.dp) if len(fz) else 0.0
    if const.hswl is not None:
        hswl = const.hswl
    else:
        hswl = float(fz.max() - fz.min() + case.dp) if len(fz) else 0.0
    if const.c0 is not None:
        c0 = const.c0
    elif len(fz) == 0:
        c0 = 0.0  # no fluid: the fluid sound speed plays no part
    else:
        if g <= 0:
            raise CaseError("constants.c0: required when gravity is zero (coefsound needs |g|)")
        c0 = const.coefsound * math.sqrt(g * hswl)
    b_eos = max(c0 * c0 * const.rho0 / const.gamma, 1e-30)
    mass = const.rho0 * case.particle_volume

    if case.domain is not None:
        dmin = np.asarray(case.domain.min, dtype=float)
        dmax = np.asarray(case.domain.max, dtype=float)
        ax = list(axes)
        inside = np.all((ps.pos[:, ax] >= dmin[ax]) & (ps.pos[:, ax] <= dmax[ax]), axis=1)
        if not inside.all():
            k = int(np.flatnonzero(~inside)[0])
            raise CaseError(
                f"domain: particle at {tuple(ps.pos[k])} (mk {int(ps.mk[k])}) lies outside "
                f"the domain; widen domain.min/max"
            )
    else:
        dmin, dmax = _derived_domain(case, ps.pos, h)
    cell = 2.0 * h / cells_per_support
    nc = [1, 1, 1]
    for a in axes:
        nc[a] = max(1, int(math.ceil((dmax[a] - dmin[a]) / cell)))
    for a in (0, 1):
        if case.period(a) and len(fz):
            dmin[a], dmax[a], nc[a] = _periodic_axis(case, ps, a, cell, cells_per_support)
    why = case.probe_outside(dmin, dmax)
    if why:
        raise CaseError(why)
    ghosts = ghost_nodes(case, ps, dmin)
    if nc[0] * nc[1] * nc[2] > 2**31 - 2:
        raise CaseError("domain: too many cells for this dp; give a smaller domain")

    rho0 = const.rho0
    rho = np.full(ps.n, rho0)
    if case.numerics.initial_density == "hydrostatic" and g > 0:
        # Depth below the free surface along gravity; boundaries never below rho0.
        depth = np.clip(free_surface - ps.pos[:, 2], 0.0, None)
        rho = rho0 * (1.0 + rho0 * g * depth / b_eos) ** (1.0 / const.gamma)
    return Scene(
        case=case,
        particles=ps,
        h=h,
        c0=c0,
        b_eos=b_eos,
        hswl=hswl,
        mass_fluid=mass,
        dom_min=dmin,
        dom_max=dmax,
        cell_size=cell,
        ncells=(nc[0], nc[1], nc[2]),
        cells_per_support=cells_per_support,
        rho_init=rho,
        free_surface_z=free_surface,
        base_dir=base_dir,
        zone_of=zone_of,
        capacity=capacity,
        ghost=None if ghosts is None else ghosts[1],
        ghost_active=None if ghosts is None else ghosts[2],
        ghost_first=0 if ghosts is None else ghosts[0],
    )

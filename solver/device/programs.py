"""Kernel specialisation: which sources and build defines a scene needs, and the build itself.

As in PyFR, the kernels are templates specialised from the configuration: every physical
constant and every optional feature becomes a build define, and only the source files a scene
uses are compiled. pyopencl caches the built binaries on disk (keyed by source, options and
device), so a second run of the same case does not compile again.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field, replace
from importlib import resources
from pathlib import Path

import numpy as np
import pyopencl as cl

from schemas.case import Case
from schemas.walls import mdbc_slip
from solver.device.layout import SHIFT_MODE, layout_defines
from solver.setup.scene import Scene
from solver.setup.smoothing import w_fk


def _lit(x: float, double: bool) -> str:
    """A real literal of the build's precision."""
    if math.isinf(x):
        x = 1e30 if double else 3e38
    s = repr(float(x))
    if "e" not in s and "." not in s and "inf" not in s:
        s += ".0"
    return f"({s})" if double else f"({s}f)"


@dataclass(frozen=True)
class BuildSpec:
    defines: dict[str, str]
    sources: tuple[str, ...]
    double: bool
    features: frozenset[str] = field(default_factory=frozenset)
    particles: int = 0

    def for_device(self, device: cl.Device, lanes: int | None = None) -> BuildSpec:
        """The spec as built for one device: on a CPU the fluid interaction takes its
        neighbours 8 at a time as SIMD vectors (fluid.cl; about 2x faster on PoCL, measured
        by solver/tools/bench_ceiling.py), one at a time elsewhere. Lanes read 8 consecutive
        particles, so a scene needs at least 8. `lanes` overrides the choice (tests, bench)."""
        if lanes is None:
            lanes = 8 if device.type & cl.device_type.CPU else 1
        if lanes not in (1, 8):
            raise ValueError(f"lanes must be 1 or 8, not {lanes}")
        if self.particles < 8:
            lanes = 1
        return replace(
            self,
            defines={
                **self.defines,
                "NEIGHBOUR_LANES": str(lanes),
                "N_PARTICLES": f"{self.particles}u",
            },
        )

    def options(self) -> list[str]:
        return [f"-D{k}={v}" for k, v in sorted(self.defines.items())]

    def source_text(self) -> str:
        return "\n".join(kernel_source(name) for name in self.sources)


# Each kernel source beside the host code that drives it: solver/<home>/kernels/<name>.
KERNEL_HOME = {
    "common.cl": "device",
    "reduce.cl": "device",
    "eos.cl": "fluid",
    "cells.cl": "fluid",
    "fluid.cl": "fluid",
    "integrate.cl": "fluid",
    "extrapolate.cl": "fluid",
    "inout.cl": "fluid",
    "mdbc.cl": "fluid",
    "probes.cl": "fluid",
    "motion.cl": "motion",
    "body.cl": "body",
    "body_fused.cl": "body",
    "coupling.cl": "coupling",
}


def kernel_source(name: str) -> str:
    """The text of one kernel source file, by its name."""
    return (resources.files(f"solver.{KERNEL_HOME[name]}") / "kernels" / name).read_text()


def build_spec(
    scene: Scene, precision: str | None = None, body_dt: float | None = None
) -> BuildSpec:
    """The specialisation of the kernels for one scene: fluid code only when it has fluid,
    structure code only when it has flexible bodies."""
    case, num = scene.case, scene.case.numerics
    double = (precision or num.precision) == "double"
    r = lambda x: _lit(x, double)  # noqa: E731
    h = scene.h
    ad = scene.kernel_ad()
    g = scene.gravity()
    has_fluid = scene.n_fluid > 0
    has_bodies = bool(case.flexible_bodies)
    feats: set[str] = {f"kernel_{num.kernel}", f"integrator_{num.integrator}"}
    dts = [
        t
        for t in (
            (0.05 * h / scene.c0 * num.cfl) if has_fluid else None,
            (0.05 * body_dt) if body_dt else None,
        )
        if t
    ]
    d: dict[str, str] = {
        **layout_defines(),
        "DIM": str(case.dimension),
        "USE_DOUBLE": "1" if double else "0",
        "KERNEL_WENDLAND": "1" if num.kernel == "wendland" else "0",
        "KERNEL_CUBIC": "1" if num.kernel == "cubic" else "0",
        "INTEGRATOR_SYMPLECTIC": "1" if num.integrator == "symplectic" else "0",
        "INTEGRATOR_VERLET": "1" if num.integrator == "verlet" else "0",
        "VERLET_STEPS": str(num.verlet_steps),
        "H": r(h),
        "INV_H": r(1.0 / h),
        "SUPPORT2": r(4.0 * h * h),
        "KERNEL_AD": r(ad),
        "KERNEL_FK0": r(-5.0 * ad / (h * h)),
        "GRAV_X": r(g[0]),
        "GRAV_Y": r(g[1]),
        "GRAV_Z": r(g[2]),
        "GRAVITY_VERTICAL": "1" if g[0] == 0 and g[1] == 0 else "0",
        "CFL": r(num.cfl),
        "DT_MIN": r(min(dts)),
        "DT_MAX": r(math.inf),
        "DT_HUGE": r(math.inf),
    }
    sources = ["common.cl"]
    if has_fluid:
        feats.add("fluid")
        d.update(_fluid_defines(scene, r))
        sources += ["eos.cl", "cells.cl", "fluid.cl", "integrate.cl"]
        d.update(_open_boundary_defines(scene, r))
        mdbc = scene.ghost is not None
        d["MDBC"] = "1" if mdbc else "0"
        if mdbc:
            feats.add("mdbc")
            d["MDBC_FIRST"] = f"{scene.ghost_first}u"
        # mDBC on a flexible body: its ghosts follow its deformation (mdbc.cl, body_ghosts)
        slip = mdbc_slip(case)
        mdbc_body = mdbc and any(b.mk in slip for b in case.flexible_bodies)
        d["MDBC_BODY"] = "1" if mdbc_body else "0"
        if mdbc_body:
            feats.add("mdbc_body")
        if case.inout or mdbc:
            sources.append("extrapolate.cl")
        if case.inout:
            feats.add("inout")
            sources.append("inout.cl")
        if num.shifting.mode != "off":
            feats.add(f"shifting_{num.shifting.mode}")
        visc, ddt = num.viscosity, num.density_diffusion
        feats.add(f"visco_{visc.kind}")
        if ddt.kind != "none" and ddt.delta > 0:
            feats.add(f"ddt_{ddt.kind}")
        bound_force = bool(rigid_force_mks(case))
        d["BOUND_FORCE"] = "1" if bound_force else "0"
        if bound_force:
            feats.add("bound_force")
    coupled = has_fluid and has_bodies
    moving = {m.mk for m in case.motions}
    clamp_mks = {c for b in case.flexible_bodies for c in b.clamp_mks}
    fluid_motion = has_fluid and bool(moving)
    clamp_motion = has_bodies and bool(moving & clamp_mks)
    d["HAS_FLUID_MOTION"] = "1" if fluid_motion else "0"
    d["HAS_CLAMP_MOTION"] = "1" if clamp_motion else "0"
    d["COUPLED"] = "1" if coupled else "0"
    if has_bodies:
        feats.add("bodies")
        d["VOL0"] = r(case.particle_volume)
        hg = any(b.hourglass_factor > 0 for b in case.flexible_bodies)
        d["HOURGLASS"] = "1" if hg else "0"
        d["PERIODIC_Y"] = "1" if case.periodicity.y is not None else "0"
        quad = any(b.gradient_correction == "quadratic" for b in case.flexible_bodies)
        d["PAIR_GRADIENTS"] = "1" if quad else "0"
        if quad:
            feats.add("quadratic_gradients")
        cellq = any(b.energy_quadrature == "cell" for b in case.flexible_bodies)
        d["CELL_QUADRATURE"] = "1" if cellq else "0"
        if cellq:
            feats.add("cell_quadrature")
        if case.periodicity.y is not None:
            feats.add("periodic_y")
        if hg:
            feats.add("hourglass")
        sources.append("body.cl")
    if coupled:
        feats.add("coupling")
        sources.append("coupling.cl")
    if fluid_motion or clamp_motion:
        feats.add("motion")
        sources.append("motion.cl")
    if has_fluid and scene.ghost is not None:
        sources.append("mdbc.cl")  # after motion.cl: a moving wall's ghost takes its transform
    sources.append("reduce.cl")
    if has_fluid:
        sources.append("probes.cl")
    if has_bodies and not coupled:
        sources.append("body_fused.cl")
    return BuildSpec(
        defines=d,
        sources=tuple(sources),
        double=double,
        features=frozenset(feats),
        particles=scene.slots,
    )


def _open_boundary_defines(scene: Scene, r) -> dict[str, str]:  # noqa: ANN001
    """Inlet/outlet zones and shifting: HAS_INOUT and SHIFTING are 0 in a scene without
    them, which then compiles none of their code."""
    case, sh = scene.case, scene.case.numerics.shifting
    d = {
        "HAS_INOUT": "1" if case.inout else "0",
        "N_ZONES": f"{len(case.inout)}u",
        "SHIFTING": str(SHIFT_MODE[sh.mode]),
    }
    if sh.mode != "off":
        d["SHIFT_A"] = r(sh.coefficient)
        tfs = sh.free_surface_threshold
        d["SHIFT_TFS"] = r(-1.0 if tfs is None else tfs)
    return d


def rigid_force_mks(case: Case) -> list[int]:
    """The boundary mks (not flexible bodies) that body_force probes sum the load on, in
    order of first appearance: force group g is the g-th of them."""
    flex = {b.mk for b in case.flexible_bodies}
    out: list[int] = []
    for p in case.probes:
        if p.kind == "body_force" and p.mk not in flex and p.mk not in out:
            out.append(p.mk)
    return out


def _fluid_defines(scene: Scene, r) -> dict[str, str]:  # noqa: ANN001
    case, num = scene.case, scene.case.numerics
    h, dp = scene.h, case.dp
    nx, ny, nz = scene.ncells
    rho0, gamma = case.constants.rho0, case.constants.gamma
    d = {
        "NB": str(scene.cells_per_support),
        "NCX": str(nx),
        "NCY": str(ny),
        "NCZ": str(nz),
        "NCELLS": f"{nx * ny * nz}u",
        "DMIN_X": r(scene.dom_min[0]),
        "DMIN_Y": r(scene.dom_min[1]),
        "DMIN_Z": r(scene.dom_min[2]),
        "INV_CELL": r(1.0 / scene.cell_size),
        "INV_CELL_X": r(scene.inv_cell(0)),
        "INV_CELL_Y": r(scene.inv_cell(1)),
        "PERIODIC_X": "1" if case.period(0) else "0",
        "PERIODIC_Y": "1" if case.period(1) else "0",
        "PERIOD_X": r(case.period(0) or 0.0),
        "PERIOD_Y": r(case.period(1) or 0.0),
        "DMAX_X": r(scene.dom_max[0]),
        "DMAX_Y": r(scene.dom_max[1]),
        "DMAX_Z": r(scene.dom_max[2]),
        "MIN_RR2": r(1e-12 * dp * dp),
        "ETA2": r(0.01 * h * h),
        "MASS_F": r(scene.mass_fluid),
        "RHO0": r(rho0),
        "INV_RHO0": r(1.0 / rho0),
        "B_EOS": r(scene.b_eos),
        "INV_B_EOS": r(1.0 / scene.b_eos),
        "INV_GAMMA": r(1.0 / gamma),
        "C0": r(scene.c0),
        "RHO_OUT_MIN": r(num.density_band[0] * rho0),
        "RHO_OUT_MAX": r(num.density_band[1] * rho0),
        "PROBE_STRIDE": str(2 + case.dimension),
        "N_DRAWN": f"{scene.n}u",
    }
    if float(gamma).is_integer():
        d["GAMMA_INT"] = str(int(gamma))
    else:
        d["GAMMA_REAL"] = r(gamma)
    if num.kernel == "cubic":
        wdp = float(w_fk(np.array([dp]), h, case.dimension, "cubic")[0][0])
        d["INV_W_DP"] = r(1.0 / wdp)  # the tensile correction needs W(dp)
    visc = num.viscosity
    if visc.kind == "artificial":
        d["VISCO_ARTIFICIAL"] = "1"
        d["VISC_ALPHA"] = r(visc.alpha)
    else:
        d["VISCO_LAMINAR"] = "1"
        d["VISC_NU"] = r(visc.nu)
    if visc.kind == "laminar_sps":  # fluid.cl: the constants as DualSPHysics folds them
        d["VISCO_SPS"] = "1"
        d["SPS_SMAG"] = r((visc.smagorinsky * dp) ** 2)
        d["SPS_BLIN"] = r(2.0 / 3.0 * visc.blin * dp * dp)
        d["TAU_N"] = f"{sps_components(case.dimension)}u"
    if num.continuity == "corrected":  # fluid.cl: the divergence through grad W's correction
        d["CONT_CORRECTED"] = "1"
    ddt = num.density_diffusion
    coef = 2.0 * ddt.delta * h * scene.c0
    if ddt.kind == "molteni" and ddt.delta > 0:
        d["DDT_MOLTENI"] = "1"
        d["DDT_COEF"] = r(coef)
    elif ddt.kind == "fourtakas" and ddt.delta > 0:
        d["DDT_FOURTAKAS"] = "1"
        d["DDT_COEF"] = r(-coef)
    else:
        d["DDT_COEF"] = r(0.0)
    return d


def build_program(ctx: cl.Context, spec: BuildSpec) -> cl.Program:
    """Compile (or load from pyopencl's binary cache) the specialised program."""
    return cl.Program(ctx, spec.source_text()).build(options=spec.options())


_DEFINE_KEY = re.compile(r'(?:d\["|^\s*")([A-Z][A-Z0-9_]*)"(?:\]|:)', re.M)
_IDENT = re.compile(r"\b[A-Za-z_][A-Za-z0-9_]*\b")
_PROVIDES = re.compile(
    r"^\s*#\s*define\s+(\w+)"  # macros
    r"|^\s*(?:inline\s+)?[\w ]+?\b(\w+)\s*\([^;{]*\)\s*\{"  # functions
    r"|^\s*typedef\s+[\w ]+?\b(\w+)\s*;"  # types
    r"|\binline\s+\w+\s+(\w+)##",  # functions a macro writes (kernel_w##SUFFIX)
    re.M,
)
_HEADER = re.compile(
    r"\A/\* Build defines: (?P<defines>[A-Z0-9_,\s*]*?|none)\.\n \* Uses: (?P<uses>[^*]*?)\. \*/\n"
)


def build_define_names() -> set[str]:
    """Every define build_spec can set (its source here), the layout's and the device's."""
    text = Path(__file__).read_text()
    names = set(_DEFINE_KEY.findall(text)) | set(layout_defines())
    return names | {"NEIGHBOUR_LANES", "N_PARTICLES"}


def _provided(body: str) -> set[str]:
    return {next(g for g in m if g) for m in _PROVIDES.findall(body)}


def kernel_contract(name: str) -> tuple[list[str], list[str]]:
    """The build defines one kernel source reads, and the other sources whose functions or
    macros it uses: what its header comment must say (tests/device/test_kernel_headers.py)."""
    text = _HEADER.sub("", kernel_source(name))
    body = re.sub(r"/\*.*?\*/|//[^\n]*", " ", text, flags=re.S)
    used = set(_IDENT.findall(body))
    own = _provided(body)
    defines = sorted((used & build_define_names()) - own)
    uses = []
    for other in KERNEL_HOME:
        if other == name:
            continue
        ob = re.sub(r"/\*.*?\*/|//[^\n]*", " ", kernel_source(other), flags=re.S)
        theirs = _provided(ob) - {"if", "for", "while", "switch"}
        if (used - own) & theirs:
            uses.append(other)
    return defines, uses


def stated_contract(name: str) -> tuple[list[str], list[str]] | None:
    """The defines and sources a kernel source's header comment names, or None without one.
    Each source starts: /* Build defines: A, B (wrapped). <newline> * Uses: x.cl, y.cl. */"""
    m = _HEADER.match(kernel_source(name))
    if m is None:
        return None
    defines = [d for d in re.split(r"[,\s*]+", m.group("defines")) if d and d != "none"]
    uses = m.group("uses").strip()
    used = [] if uses.startswith("nothing") else [u.strip() for u in uses.split(",")]
    return defines, used


def sps_components(dimension: int) -> int:
    """Components of the symmetric SPS stress (and of the velocity gradient it comes from)
    a particle carries: 2D xx, xz, zz; 3D xx, xy, xz, yy, yz, zz (fluid.cl)."""
    return 3 if dimension == 2 else 6

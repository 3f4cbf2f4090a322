"""CSM3's beam in the linear regime: the structure kernel's own stiffness, to resolutions no
time-domain run reaches here (`make validate`).

The time-domain CSM3 runs (validate.csm3) mix three things: the discrete operator's error,
the large-deflection response and the reading of a period. This study takes the first alone.
It linearises the solver's own OpenCL force kernels (tl_deformation, with the cell quadrature
tl_strain_gradient and tl_cell_stress, and tl_forces; double precision) about the reference
state by coloured central differences: particles of one colour lie more than twice the reach
apart (a moved particle changes forces within 4h of it, 8h with the cell quadrature), so one
perturbation gives the columns of all of them at once. From the stiffness K and the lumped
masses it solves the static tip deflection under the case's gravity and the first bending
frequency, and compares them with finite elements (validate.beam_fem) and Euler-Bernoulli
for the drawn beam's nominal section (0.02 m thick, free length 0.35101 m: from where the
beam's faces meet the circle to x = 0.6).

Writes docs/validation/csm3_operator.md.
"""

from __future__ import annotations

import argparse
import math
import time
from pathlib import Path

import numpy as np
import pyopencl as cl
import scipy.sparse as sp
import scipy.sparse.linalg as sla
from scipy.spatial import cKDTree

from schemas.case import Case
from solver.body.solver import BodySolver
from solver.device.layout import MATERIAL
from solver.device.opencl import select_device
from solver.run.probes import nearest_body_particle
from solver.setup.scene import build_scene
from validate.cases import case_variant

ROOT = Path(__file__).resolve().parent.parent
OUT = ROOT / "docs" / "validation"
BEAM_T = 0.02
BEAM_L = 0.6 - (0.2 + math.sqrt(0.05**2 - 0.01**2))
BETA1 = 1.875104  # first root of cos b cosh b = -1 (clamped-free)


# Drawing, root, gradient correction and energy quadrature of each variant.
VARIANTS = {
    "xml": ("node", "embedded", "linear", "point"),  # DualSPHysics' CaseTurekHronCSM3
    "rigid root": ("node", "rigid", "linear", "point"),
    "cell-centred, rigid root": ("cell", "rigid", "linear", "point"),
    "xml, quadratic": ("node", "embedded", "quadratic", "point"),
    "quadratic": ("cell", "rigid", "quadratic", "point"),
    # cases/turek_hron_csm3_quadratic.json
    "quadratic, cell quadrature": ("cell", "rigid", "quadratic", "cell"),
}


def csm3_case(
    dp: float,
    coefh: float = 1.0,
    extra: float = 0.0,
    lattice: str = "node",
    root: str = "embedded",
    correction: str = "linear",
    quadrature: str = "point",
) -> Case:
    """The CSM3 case at dp and coefh, in double; extra [m] lengthens the beam (and moves
    point A with its tip). The beam drawn on the node lattice (n + 1 rows, faces on the outer
    rows) or cell-centred (n rows, faces half a dp beyond them); its root inside the clamp
    circle left as free body particles (embedded: the circle drawn first, the beam overwrites
    it) or rigid (the circle drawn after the beam); linear or quadratic gradient correction;
    point or cell energy quadrature. The defaults are the case file's."""
    d = case_variant("turek_hron_csm3.json")
    d["dp"], d["coefh"] = dp, coefh
    d["numerics"]["precision"] = "double"
    d["geometry"][1]["size"][0] += extra
    d["probes"][0]["position"][0] += extra
    if lattice == "cell":
        d["lattice_origin"] = cell_centred(d["lattice_origin"], dp)
    if root == "rigid":
        d["geometry"] = d["geometry"][::-1]
    d["flexible_bodies"][0]["gradient_correction"] = correction
    d["flexible_bodies"][0]["energy_quadrature"] = quadrature
    return Case.model_validate(d)


def cell_centred(node_origin: list[float], dp: float) -> list[float]:
    """A 2D case's lattice origin moved half a dp off its node lattice in x and z, so that
    boxes drawn on node coordinates are filled cell-centred."""
    return [node_origin[0] + dp / 2, node_origin[1], node_origin[2] + dp / 2]


def linear_operator(sol: BodySolver, h: float, dp: float, eps_rel: float = 1e-6) -> sp.csr_matrix:
    """K with f = -K u about the reference state, over the in-plane (2D) or all (3D) degrees
    of freedom of every structure particle (clamp columns included: they are zero motion)."""
    m = sol.model
    axes = [0, 2] if sol.dim == 2 else [0, 1, 2]
    nd = len(axes)
    x0 = m.x0.copy()
    mass = lumped_mass(sol, dp)
    # a moved particle changes F within 2h and forces within 4h; with the cell quadrature
    # dF/dX within 4h, the effective stress within 6h and forces within 8h
    reach = (8 if sol.cellq else 4) * h * (1 + 1e-9)
    period = math.ceil(2 * reach / dp) + 1  # so that no particle feels two of one colour
    idx = np.rint((x0[:, axes] - x0[:, axes].min(axis=0)) / dp).astype(int)
    colour = np.ravel_multi_index(tuple((idx % period).T), (period,) * nd)
    eps = eps_rel * dp
    tree = cKDTree(x0[:, axes])
    rows, cols, vals = [], [], []
    for c in np.unique(colour):
        sel = np.flatnonzero((colour == c) & ~m.clamp)
        if len(sel) == 0:
            continue
        near = tree.query_ball_point(x0[sel][:, axes], reach)
        owner = np.repeat(sel, [len(n) for n in near])
        q = np.concatenate([np.asarray(n, dtype=int) for n in near])
        for i, ax in enumerate(axes):
            x = x0.copy()
            x[sel, ax] += eps
            sol.set_positions(x)
            ap = sol.accelerations()
            x[sel, ax] -= 2 * eps
            sol.set_positions(x)
            am = sol.accelerations()
            da = (ap - am) / (2 * eps)
            for j, bx in enumerate(axes):
                rows.append(nd * q + j)
                cols.append(nd * owner + i)
                vals.append(-mass[q] * da[q, bx])
    sol.set_positions(x0)
    n = nd * m.ns
    k = sp.csr_matrix(
        (np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(n, n)
    )
    k.eliminate_zeros()
    return k


def lumped_mass(sol: BodySolver, dp: float) -> np.ndarray:
    """rho0 V0 of every structure particle, as tl_forces takes it."""
    return sol.model.materials[sol.model.body, MATERIAL.col("rho")] * sol.scene.case.particle_volume


def linear_solve(case: Case, device: cl.Device) -> tuple:
    """The case's structure linearised: its model, the static displacement u (free particles,
    in-plane components) under the case's gravity, the symmetrised free stiffness, the K
    asymmetry, the lumped masses of the free degrees of freedom, and the lowest frequencies
    with which of them bend (2D)."""
    scene = build_scene(case)
    sol = BodySolver(scene, device, "double")
    m = sol.model
    k = linear_operator(sol, scene.h, case.dp)
    free = np.repeat(~m.clamp, 2)
    kf = k[free][:, free]
    asym = float(abs(kf - kf.T).max() / abs(kf).max())
    kf = (0.5 * (kf + kf.T)).tocsc()
    mass = np.repeat(lumped_mass(sol, case.dp), 2)[free]
    load = mass * np.tile([0.0, case.constants.gravity[2]], len(mass) // 2)
    u = sla.spsolve(kf, load)
    f, bending = _bending_modes(kf, mass)
    return m, u, asym, f, bending


def beam_response(case: Case, device: cl.Device) -> dict[str, float]:
    """Static tip deflection and first frequency of a 2D beam case from its linearisation."""
    t0 = time.perf_counter()
    m, u, asym, f, bending = linear_solve(case, device)
    body = np.flatnonzero(~m.clamp)
    tip = nearest_body_particle(case, m, case.probes[0])  # the case's point A
    if bending.sum() < 2:
        raise RuntimeError(
            f"fewer than two bending modes among the {len(f)} lowest "
            f"({np.round(f, 3)} Hz): raise k in _bending_modes"
        )
    f1, f2 = f[bending][:2]
    other = f[~bending & (f > f1)]
    tip_uz = float(u[2 * np.searchsorted(body, tip) + 1])  # u runs over the free particles
    return {
        "ns": m.ns,
        "tip": tip_uz,
        "freq": float(f1),
        "ratio": float(f2 / f1),
        "other": float(other[0] / f1) if other.size else math.nan,
        "asym": asym,
        "wall": time.perf_counter() - t0,
    }


# Euler-Bernoulli cantilever: its bending modes move 61.3%, 18.8% and 6.5% of the mass
# (CSM3's beam, 8 across: 55% and 17% of the free particles' mass, the root included)
BENDING_MASS = 0.02


def _bending_modes(
    kf: sp.csc_matrix,
    mass: np.ndarray,
    k: int = 8,
) -> tuple[np.ndarray, np.ndarray]:
    """The k lowest frequencies [Hz] and which of them bend the beam. A bending mode moves
    mass vertically (effective mass (phi' M r)^2 / (phi' M phi r' M r) along z); axial modes
    and patterns that neither bend nor stretch the beam (no hourglass control here) move
    none, and with coefh 1.2 one of the latter falls between f1 and f2, so the second
    eigenvalue is not always the second bending mode."""
    w2, phi = sla.eigsh(kf, k=k, M=sp.diags(mass).tocsc(), sigma=0.0, which="LM")
    order = np.argsort(w2)
    w2, phi = w2[order], phi[:, order]
    rz = np.tile([0.0, 1.0], len(mass) // 2) * mass
    share = (phi.T @ rz) ** 2 / np.einsum("ij,i,ij->j", phi, mass, phi) / rz.sum()
    return np.sqrt(np.abs(w2)) / (2 * math.pi), share > BENDING_MASS


def euler_bernoulli(case: Case, length: float = BEAM_L) -> tuple[float, float]:
    """Static tip deflection and first frequency of the nominal clamped-free beam."""
    b = case.flexible_bodies[0]
    ep = b.youngs_modulus / (1 - b.poisson_ratio**2)  # plane strain
    ei = ep * BEAM_T**3 / 12
    mu = b.density * BEAM_T
    tip = mu * case.constants.gravity[2] * length**4 / (8 * ei)
    freq = BETA1**2 / (2 * math.pi) * math.sqrt(ei / (mu * length**4))
    return tip, freq


def fem_reference(extra: float = 0.0) -> tuple[float, float, float]:
    """Static tip deflection, first frequency and f2/f1 of the beam by Q2 finite elements
    (validate.beam_fem: fixed along the arc it meets the circle; 8 elements across, mesh
    error about 0.01%)."""
    from validate.beam_fem import beam_fem

    r = beam_fem(nx=round(200 * (BEAM_L + extra) / BEAM_L), nz=8, x_tip=0.6 + extra)
    return r["tip"], r["freq"], r["freq2"] / r["freq"]


def _err(x: float, ref: float) -> str:
    return f"{100 * (x / ref - 1):+.2f}%"


def _ratio(r: dict[str, float], fem: tuple[float, float, float]) -> str:
    """f2/f1 and its error against finite elements, then the lowest mode above f1 that
    does not bend the beam, over f1, as cells: the second bending mode against the first
    (validate.csm3_beat: mode 2 beats against 6 f1)."""
    other = "-" if math.isnan(r["other"]) else f"{r['other']:.3f}"
    return f"{r['ratio']:.4f} | {_err(r['ratio'], fem[2])} | {other}"


def _errors(r: dict[str, float], fem: tuple[float, ...], eb: tuple[float, float]) -> str:
    """Tip deflection and f1 errors against finite elements and Euler-Bernoulli, as cells."""
    return (
        f"{_err(r['tip'], fem[0])} | {_err(r['tip'], eb[0])} | "
        f"{_err(r['freq'], fem[1])} | {_err(r['freq'], eb[1])}"
    )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--across", default="4,8,16,32", help="particles across the beam")
    ap.add_argument("--coefh", default="1,1.2")
    ap.add_argument("--device", default=None)
    ap.add_argument(
        "--longer",
        default="0.35,1.05",
        help="lengthen the beam by these [m] for the second table (coefh 1)",
    )
    ap.add_argument("--longer-across", default="4,8,16,32")
    ap.add_argument("--variant-across", default="4,8,16,32")
    # With the cell quadrature K couples particles 8h apart, not 4h: at 32 across (21,542
    # particles) its factorisation for the static and eigen solves did not end in 40 min here.
    ap.add_argument(
        "--cell-across",
        default="4,8,16",
        help="particles across for the variants with the cell quadrature",
    )
    a = ap.parse_args()
    device, info = select_device(a.device)
    extras = [0.0] + [float(s) for s in a.longer.split(",") if s]
    fem = {e: fem_reference(e) for e in extras}
    eb0 = euler_bernoulli(csm3_case(BEAM_T / 4, 1.0))
    lines = [
        "# CSM3's beam in the linear regime: the structure kernel's own stiffness",
        "",
        "Regenerated by `python -m validate.beam_operator` (part of `make validate`) on "
        f"{info.label}. The solver's force kernel, linearised about the reference state by "
        "coloured central differences (double precision), gives the stiffness K; with the "
        "lumped masses it gives the static tip deflection under the case's gravity "
        "(2 m/s^2, solved linearly) and the first bending frequency. References: finite "
        "elements (validate.beam_fem, scikit-fem: plane strain, Q2 elements, the beam "
        "fixed along the arc where it meets the rigid circle, as FEATFLOW models it): "
        f"{1e3 * fem[0.0][0]:.3f} mm and {fem[0.0][1]:.4f} Hz (f2/f1 {fem[0.0][2]:.4f}, "
        "the second bending mode's frequency over the first's, whose beat against 6 f1 "
        "csm3_beat.md measures in the time domain); and Euler-Bernoulli for the "
        f"nominal beam (thickness {BEAM_T} m, free length {BEAM_L:.5f} m from where its "
        "faces meet the circle, plane-strain modulus E/(1 - nu^2)): "
        f"{1e3 * eb0[0]:.3f} mm and {eb0[1]:.4f} Hz. The finite-element beam is "
        f"{_err(fem[0.0][0], eb0[0])} in deflection from Euler-Bernoulli (its root is the "
        "arc, not a flat face; shear alone would add about 0.4%). The first table draws "
        "the beam as the case does (DualSPHysics' node lattice: n + 1 rows for n across, "
        "embedded in the clamp circle), so these rows are the operator the time-domain "
        "runs in csm3.md use, without their large deflection. f2 is the second mode that "
        f"moves more than {100 * BENDING_MASS:g}% of the mass vertically (effective mass; an "
        "Euler-Bernoulli cantilever's first three bending modes move 61%, 19% and 6.5%). "
        "The column after f2/f1 "
        "is the lowest mode above f1 that moves no mass vertically, over f1 ('-': none "
        "among the eight lowest): the first axial mode would be near 27 f1 (c / 4L, "
        "plane strain); lower ones are patterns that neither bend nor stretch the beam "
        "(these beams have no hourglass control), and with coefh 1.2 one falls between "
        "f1 and f2, where it would be taken for f2 by order alone.",
        "",
        "| across | dp [m] | coefh | structure particles | tip deflection [mm] | "
        "f1 [Hz] | tip err vs FEM | vs EB | f1 err vs FEM | vs EB | f2/f1 | vs FEM | "
        "non-bending mode / f1 | K asymmetry | wall [s] |",
        "|" + "---|" * 15,
    ]
    for ch in (float(s) for s in a.coefh.split(",")):
        for n in (int(s) for s in a.across.split(",")):
            case = csm3_case(BEAM_T / n, ch)
            r = beam_response(case, device)
            lines.append(
                f"| {n} | {case.dp:g} | {ch:g} | {r['ns']} | {1e3 * r['tip']:.3f} | "
                f"{r['freq']:.4f} | {_errors(r, fem[0.0], euler_bernoulli(case))} | "
                f"{_ratio(r, fem[0.0])} | {r['asym']:.1e} | {r['wall']:.1f} |"
            )
            print(lines[-1], flush=True)
    lines += [
        "",
        "## The same beam, longer",
        "",
        "The clamp's share of a beam's error shrinks as the beam grows; the section's own "
        "error does not. The same drawing with the beam lengthened (point A at its tip), "
        "coefh 1, against finite elements and Euler-Bernoulli for each free length. Here "
        "the frequency error grows with length: the drawn section is stiffer than the "
        "nominal one in K/M, and at CSM3's length the compliance of the embedded root "
        "offsets part of that. The section's error falls about first order with the "
        "particles across from 16 on.",
        "",
        "| across | free length [m] | L/t | structure particles | tip err vs FEM | "
        "vs EB | f1 err vs FEM | vs EB | wall [s] |",
        "|" + "---|" * 9,
    ]
    for n in (int(s) for s in a.longer_across.split(",")):
        for extra in extras:
            case = csm3_case(BEAM_T / n, 1.0, extra)
            r = beam_response(case, device)
            eb = euler_bernoulli(case, BEAM_L + extra)
            lines.append(
                f"| {n} | {BEAM_L + extra:.5f} | {(BEAM_L + extra) / BEAM_T:.1f} | {r['ns']} | "
                f"{_errors(r, fem[extra], eb)} | {r['wall']:.1f} |"
            )
            print(lines[-1], flush=True)
    lines += [
        "",
        "## Drawing, root and gradient correction",
        "",
        "What the two errors above are made of, coefh 1, CSM3's length. The drawn "
        "root: embedded (the XML: the beam overwrites the clamp circle, so its part "
        "inside the circle is free body particles held by the kernel sums alone) or "
        "rigid (the circle drawn after the beam: as FEATFLOW's cylinder). The lattice: "
        "node (n + 1 rows, the faces on the outer rows) or cell-centred (n rows, the "
        "faces half a dp beyond them). The correction: linear (L_a) or quadratic "
        "(gradients exact for quadratic fields, so a bent section's strain is exact at "
        "its faces). With the rigid root the length no longer matters: the embedded "
        "root's compliance is what offsets the node lattice's stiff section. With "
        "exact bending strain the node lattice behaves as a section a row thicker, and "
        "the cell-centred one converges at second order; what is left at 8 across is "
        "about the midpoint rule's second moment of n rows, I (1 - 1/n^2): +1.6% "
        "deflection. The cell quadrature (energy_quadrature cell: each particle's "
        "strain energy integrated over its cell, the strain varying linearly across "
        "it) removes that term.",
        "",
        "| drawing | lattice | root | correction | energy quadrature | across | "
        "structure particles | tip err vs FEM | vs EB | f1 err vs FEM | vs EB | "
        "f2/f1 | vs FEM | non-bending mode / f1 | wall [s] |",
        "|" + "---|" * 15,
    ]
    for name, (lattice, root, corr, quad) in VARIANTS.items():
        across = a.cell_across if quad == "cell" else a.variant_across
        for n in (int(s) for s in across.split(",")):
            case = csm3_case(
                BEAM_T / n, lattice=lattice, root=root, correction=corr, quadrature=quad
            )
            r = beam_response(case, device)
            lines.append(
                f"| {name} | {lattice} | {root} | {corr} | {quad} | {n} | {r['ns']} | "
                f"{_errors(r, fem[0.0], euler_bernoulli(case))} | {_ratio(r, fem[0.0])} | "
                f"{r['wall']:.1f} |"
            )
            print(lines[-1], flush=True)
    OUT.mkdir(parents=True, exist_ok=True)
    (OUT / "csm3_operator.md").write_text("\n".join(lines) + "\n")
    print(f"wrote {OUT / 'csm3_operator.md'}")


if __name__ == "__main__":
    main()

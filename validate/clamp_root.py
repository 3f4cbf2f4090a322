"""A plate clamped in a straight wall, in the linear regime: where each drawing puts the root.

The plate: CSM3's material (E 1.4e6 Pa, nu 0.4, rho 1000 kg/m^3, plane strain) 0.02 m thick
with a free length of 0.35 m from the wall's face at x = 0, under gravity -2 m/s^2 along z,
held by a rigid wall (mk 0) 8 dp deep and 8 dp above and below it. Two drawings:

- node (DualSPHysics' way, as its dam-break plate is drawn): the node lattice, n + 1 rows
  for n across, the plate drawn after the wall and `EMBED` dp into it, so that its root
  inside the wall is free body particles held by the wall's particles around them;
- cell (the convergent drawing of `cases/turek_hron_csm3_quadratic.json`): cell-centred,
  n rows, quadratic gradient correction and the cell quadrature, the wall's particles
  beside the plate's first column (the face half a dp from both).

The solver's force kernels are linearised about the reference state as in
validate.beam_operator (double precision); the static deflection of the plate's last column
(its particles' mean uz) and the first bending frequency are compared with plane-strain Q2
finite elements of the same plate fixed along x = 0 (validate.beam_fem), at the same x.
`python -m validate.clamp_root` prints the table; docs/accuracy.md quotes it.
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from schemas.case import Case
from solver.device.opencl import select_device
from validate.beam_fem import NU, RHO, E, cantilever_fem
from validate.beam_operator import linear_solve

OUT = Path(__file__).resolve().parent.parent / "docs" / "validation"
THICK, LENGTH, GRAVITY = 0.02, 0.35, -2.0
EMBED = 4  # node drawing: dp of plate inside the wall, as DualSPHysics' dam-break plate
WALL = 8  # the wall's depth and its margin above and below the plate [dp]


@dataclass(frozen=True)
class Drawing:
    lattice: str  # node or cell
    correction: str = "linear"
    quadrature: str = "point"
    clamp_neighbours: str = "holding"
    embed: int = 0  # dp of plate drawn inside the wall (free particles held by it)


DRAWINGS = {
    "node": Drawing("node", embed=EMBED),
    "cell, embedded": Drawing("cell", "quadratic", "cell", embed=EMBED),
    "cell": Drawing("cell", "quadratic", "cell"),
    "cell, complete": Drawing("cell", "quadratic", "cell", "complete"),
}


def plate_case(
    across: int, drawing: Drawing, precision: str = "double", margin: float = WALL
) -> Case:
    """The wall-clamped plate at `across` particles through its thickness; margin: how far
    the wall reaches above and below the plate [dp] (0: the plate's section continued into
    the wall, as CSM3's beam is into its circle)."""
    dp = THICK / across
    cell = drawing.lattice == "cell"
    embed = drawing.embed * dp
    wall = {
        "shape": "box",
        "mk": 0,
        "role": "boundary",
        "point": [-WALL * dp, -0.01, -margin * dp],
        "size": [WALL * dp, 0.02, THICK + 2 * margin * dp],
    }
    plate = {
        "shape": "box",
        "mk": 1,
        "role": "boundary",
        "point": [-embed, -0.01, 0.0],
        "size": [LENGTH + embed, 0.02, THICK],
    }
    d = {
        "name": f"clamp_root_{drawing.lattice}_n{across}",
        "dimension": 2,
        "dp": dp,
        "coefh": 1.0,
        # cell: particles half a dp off the faces, so n rows fill the thickness
        "lattice_origin": [dp / 2, 0.0, dp / 2] if cell else [0.0, 0.0, 0.0],
        "constants": {"gravity": [0.0, 0.0, GRAVITY], "rho0": 1000.0, "c0": 50.0},
        "geometry": [wall, plate],  # node: the plate overwrites the wall it is embedded in
        "flexible_bodies": [
            {
                "mk": 1,
                "clamp_mks": [0],
                "density": RHO,
                "youngs_modulus": E,
                "poisson_ratio": NU,
                "constitutive_model": "plane_strain",
                "hourglass_factor": 0.0,
                "gradient_correction": drawing.correction,
                "energy_quadrature": drawing.quadrature,
                "clamp_neighbours": drawing.clamp_neighbours,
            }
        ],
        "numerics": {"kernel": "wendland", "cfl": 0.1, "precision": precision},
        "time": {"end": 1.0, "output_interval": 0.1},
    }
    return Case.model_validate(d)


def operator_response(case: Case, device) -> dict[str, float]:  # noqa: ANN001
    """Static deflection of the last column (mean uz, and its x) and the first bending
    frequency from the linearised kernels."""
    m, u, _, f, bending = linear_solve(case, device)
    u = u.reshape(-1, 2)
    x = m.x0[~m.clamp]
    last = x[:, 0] > x[:, 0].max() - 1e-3 * case.dp
    return {
        "ns": int(m.ns),
        "x_tip": float(x[last, 0].mean()),
        "tip": float(u[last, 1].mean()),
        "freq": float(f[bending][0]),
    }


def fem_plate(nx: int = 280, nz: int = 8) -> dict:
    """The same plate by Q2 elements, fixed along the wall's face x = 0."""
    return cantilever_fem(
        lambda z: np.zeros_like(z), 0.0, THICK, LENGTH, (E, NU, RHO, GRAVITY), nx=nx, nz=nz
    )


def fem_column_uz(fem: dict, x: float) -> float:
    """Finite elements' uz at x, the mean over the thickness of the node rows'
    interpolated values (Q2 nodes: rows at every half element)."""
    rows = np.unique(np.round(fem["z"], 12))
    vals = []
    for z in rows:
        on = np.isclose(fem["z"], z)
        order = np.argsort(fem["x"][on])
        vals.append(np.interp(x, fem["x"][on][order], fem["uz"][on][order]))
    return float(np.trapezoid(vals, rows) / (rows[-1] - rows[0]))


def euler_bernoulli(x: float) -> float:
    """Euler-Bernoulli uz at x of the plate under its weight, plane-strain modulus, with
    the Timoshenko shear term (shear factor 5/6)."""
    ep = E / (1 - NU**2)
    ei, q = ep * THICK**3 / 12, RHO * THICK * GRAVITY
    bend = q * x**2 * (6 * LENGTH**2 - 4 * LENGTH * x + x**2) / (24 * ei)
    gmod = E / (2 * (1 + NU))
    shear = q * (LENGTH * x - x**2 / 2) / (5 / 6 * gmod * THICK)
    return bend + shear


def study(
    drawings: list[str],
    across: list[int],
    device,  # noqa: ANN001
    margin: float = WALL,
) -> list[dict]:
    fem = fem_plate()
    rows = []
    for name in drawings:
        for n in across:
            r = operator_response(plate_case(n, DRAWINGS[name], margin=margin), device)
            ref = fem_column_uz(fem, r["x_tip"])
            # extra free length that would account for the deflection error: uz ~ L^4
            dl = (r["tip"] / ref) ** 0.25 * LENGTH - LENGTH
            rows.append(
                {
                    "drawing": name,
                    "across": n,
                    **r,
                    "tip_err": r["tip"] / ref - 1,
                    "freq_err": r["freq"] / fem["freq"] - 1,
                    "extra_dp": dl / (THICK / n),
                    "eb": euler_bernoulli(r["x_tip"]),
                }
            )
            print(_row(rows[-1]), flush=True)
    return rows


def _row(r: dict) -> str:
    return (
        f"| {r['drawing']} | {r['across']} | {r['ns']} | {1e3 * r['tip']:.4f} | "
        f"{100 * r['tip_err']:+.2f}% | {100 * (r['tip'] / r['eb'] - 1):+.2f}% | "
        f"{r['freq']:.5f} | {100 * r['freq_err']:+.2f}% | {r['extra_dp']:+.2f} |"
    )


HEADER = (
    "| drawing | across | structure particles | last column uz [mm] | vs FEM | "
    "vs EB + shear | f1 [Hz] | vs FEM | extra free length [dp] |\n" + "|---" * 9 + "|"
)


NOTE = """# A plate clamped in a straight wall: where each drawing puts the root

Regenerated by `python -m validate.clamp_root --write` on {device}. The plate: 0.02 m thick, a
free length of 0.35 m from the wall's face at x = 0, E 1.4e6 Pa, nu 0.4, rho 1000 kg/m^3,
plane strain, gravity -2 m/s^2, held by a rigid wall 8 dp deep reaching 8 dp above and
below it. The solver's force kernels are linearised about the reference state (double
precision, validate.beam_operator); the static deflection is the mean uz of the plate's last
column, compared at that column's x with plane-strain Q2 finite elements of the same plate
fixed along x = 0 (validate.beam_fem: 280 x 8 elements, {fem_tip:.4f} mm at the tip, f1
{fem_f1:.5f} Hz) and with Euler-Bernoulli plus the Timoshenko shear term
({eb_tip:.4f} mm at the tip). The last column is the extra free length (in dp) that would
account for the deflection error (uz ~ L^4).

Drawings:
- node: DualSPHysics' way (as its dam-break plate): node lattice, n + 1 rows for n
  across, the plate drawn after the wall and 4 dp into it, its part inside the wall free
  particles held by the wall's;
- cell: cell-centred, n rows, quadratic gradient correction, cell quadrature
  (`cases/turek_hron_csm3_quadratic.json`'s drawing), the wall's first column half a dp
  inside its face;
- cell, embedded: the same, the plate drawn 4 dp into the wall as the node drawing;
- cell, complete: the cell drawing with clamp_neighbours complete.

TABLE

What it shows:
- The cell drawing converges at first order at a wall clamp: its deflection error halves
  with dp (+2.60%, +1.31%, +0.61% at 4, 8, 16 across) and is one constant extra free length
  of 0.43 to 0.46 dp (0.77 dp at 5 across, an odd count). The plate behaves as if held at
  its wall's first column of particles, half a dp inside the face, rather than at the face:
  the clamp particles' zero displacement is a Dirichlet value placed at their centres, as a
  cell-centred difference scheme that sets the wall's value in its ghost cell instead of
  on the face (first order). On CSM3, whose root is the clamp circle's arc, the same
  drawing stays within 0.5% of finite elements from 4 across (+0.37%, -0.18%, -0.47% at
  4, 8, 16: docs/validation/csm3_operator.md); there the offset is not seen, so CSM3's
  figures do not carry over to a wall clamp.
- The node drawing is stiff at every resolution here (-3.3% to -6.6% in deflection, +1.2%
  to +3.4% in f1) and its error falls slowly (-5.86%, -4.39% at 8 and 16 across): its
  n + 1 rows bend like a thicker section, and its embedded root does not offset that on a
  cantilever as it does on CSM3.
- Embedding the cell drawing in the wall, or joining the clamp's deeper particles to the
  sums (complete), makes the root softer still.
- Tried and not kept (2026-12-24): mirrored clamp displacements (each wall particle given
  minus its mirror image's displacement, a second-order Dirichlet condition on the face
  for linear fields) bring the cell drawing to +1.67%, +0.62%, +0.06% at 4, 8, 16 across
  but make the stiffness 13% asymmetric (no energy is conserved); the same mirror made
  energy-consistent (the wall particles' forces carried back to their mirror images) is
  first order the other way (-2.84%, -1.28%, -0.63%), and a fraction of it (0.25 of the
  mirrored displacement: +0.03%, +1.73%, +0.19%, +0.19%, +0.12% at 4, 5, 8, 10, 16) is a
  tuned constant, not an order; dropping the clamp particles' own strain energy makes the
  root 44 to 60% too soft.
"""


def accuracy_lines(rows: list[dict]) -> list[str]:
    """The section of docs/accuracy.md on which drawing to choose for which clamp."""
    got = {(r["drawing"], r["across"]): r for r in rows}

    def errs(drawing: str) -> str:
        out = []
        for n in sorted(n for d, n in got if d == drawing):
            r = got[(drawing, n)]
            out.append(f"{100 * r['tip_err']:+.1f}% / {100 * r['freq_err']:+.1f}% at {n}")
        return ", ".join(out)

    return [
        "",
        "## Which drawing for which clamp",
        "",
        "A plate clamped in a straight wall (validate.clamp_root, linearised kernels, "
        "against plane-strain finite elements of the same plate fixed along the wall's "
        "face; docs/validation/clamp_root.md), static deflection / first frequency "
        "errors by particles across:",
        "",
        f"- cell drawing (quadratic gradients, cell quadrature): {errs('cell')}. First "
        "order: one extra free length of about 0.45 dp, the root held at the wall's first "
        "particle column instead of its face. The error in deflection is about "
        "4 x 0.45 dp / L (L the free length), in frequency about half that.",
        f"- node drawing (DualSPHysics', 4 dp into the wall): {errs('node')}. Stiff, and "
        "slow to converge (order about 0.4 from 8 to 16 across).",
        "- So for a wall-clamped plate, flap or gate choose the cell drawing and a dp "
        "that puts 1.8 dp / L under the deflection error you accept (0.5% needs "
        "dp < L / 360). For a beam held by a cylinder (CSM3, FSI2) the cell drawing is "
        "within 0.5% from 4 across (docs/validation/csm3_operator.md). Do not embed a "
        "cell-drawn plate in its wall or set clamp_neighbours complete: both make the root "
        "softer (the record's rows).",
    ]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--drawings", default=";".join(DRAWINGS))
    ap.add_argument("--across", default="4,5,8,10,16")
    ap.add_argument("--device", default=None)
    ap.add_argument("--margin", type=float, default=WALL, help="wall above/below [dp]")
    ap.add_argument("--write", action="store_true", help="write docs/validation/clamp_root.md")
    a = ap.parse_args()
    device, info = select_device(a.device)
    fem = fem_plate()
    print(f"FEM: f1 {fem['freq']:.5f} Hz, tip {1e3 * fem_column_uz(fem, LENGTH):.4f} mm")
    print(HEADER)
    across = [int(s) for s in a.across.split(",")]
    rows = study(a.drawings.split(";"), across, device, a.margin)
    if a.write:
        OUT.mkdir(parents=True, exist_ok=True)
        text = NOTE.format(
            device=info.label,
            fem_tip=1e3 * fem_column_uz(fem, LENGTH),
            fem_f1=fem["freq"],
            eb_tip=1e3 * euler_bernoulli(LENGTH),
        )
        table = "\n".join([HEADER, *(_row(r) for r in rows)])
        (OUT / "clamp_root.md").write_text(text.replace("TABLE", table))
        print(f"wrote {OUT / 'clamp_root.md'}")


if __name__ == "__main__":
    main()

"""CSM3's beam in the linear regime by finite elements (scikit-fem): the reference that
validate.beam_operator's Euler-Bernoulli figures leave out (shear, the root's own
deformation, the arc it is fixed along).

The beam of Turek & Hron's CSM tests as FEATFLOW meshes it: x from the clamp circle
(r = 0.05 m about (0.2, 0.2)) to 0.6 m, z from 0.19 to 0.21 m, fixed along the arc where it
meets the rigid circle; plane strain, E = 1.4e6 Pa, nu = 0.4, rho = 1000 kg/m^3, gravity
-2 m/s^2 along z. Biquadratic (Q2) elements on a mesh whose root column follows the arc;
`python -m validate.beam_fem` prints the static tip deflection at point A (0.6, 0.2) and the
first two frequencies at three meshes, so that their agreement shows the mesh error.
"""

from __future__ import annotations

import argparse
import math

import numpy as np
import scipy.sparse.linalg as sla
from skfem import (
    Basis,
    BilinearForm,
    ElementQuad2,
    ElementVector,
    LinearForm,
    MeshQuad,
    asm,
    condense,
    solve,
)
from skfem.helpers import dot
from skfem.models.elasticity import lame_parameters, linear_elasticity

CENTRE, RADIUS, Z0, Z1, X_TIP = (0.2, 0.2), 0.05, 0.19, 0.21, 0.6
E, NU, RHO, G = 1.4e6, 0.4, 1000.0, -2.0


def root_x(z: np.ndarray) -> np.ndarray:
    """Where the beam at height z meets the clamp circle."""
    return CENTRE[0] + np.sqrt(RADIUS**2 - (z - CENTRE[1]) ** 2)


def cantilever_fem(
    root,  # noqa: ANN001  (z -> x of the fixed root at height z)
    z0: float,
    z1: float,
    x_tip: float,
    material: tuple[float, float, float, float] = (E, NU, RHO, G),
    nx: int = 200,
    nz: int = 8,
) -> dict:
    """A plane-strain cantilever between heights z0 and z1, fixed along x = root(z) and free
    at x = x_tip, under its own weight (material: E [Pa], nu, rho [kg/m^3], gravity along z
    [m/s^2]): Q2 elements on an nx by nz mesh whose root column follows the root. Returns
    the mesh nodes, the nodal uz and the first two bending frequencies [Hz]."""
    e, nu, rho, g = material
    m = MeshQuad.init_tensor(np.linspace(0.0, 1.0, nx + 1), np.linspace(z0, z1, nz + 1))
    p = m.p.copy()
    x0 = root(p[1])
    p[0] = x0 + p[0] * (x_tip - x0)
    m = MeshQuad(p, m.t)
    basis = Basis(m, ElementVector(ElementQuad2()), intorder=4)
    k = asm(linear_elasticity(*lame_parameters(e, nu)), basis)  # 2D: plane strain

    @BilinearForm
    def mass(u, v, w):
        return rho * dot(u, v)

    @LinearForm
    def weight(v, w):
        return rho * g * v[1]

    mm = asm(mass, basis)
    f = asm(weight, basis)
    fixed = basis.get_dofs(lambda x: x[0] <= root(x[1]) + 1e-9).all()
    u = solve(*condense(k, f, D=fixed))
    kc, mc, _, _ = condense(k, mm, D=fixed)
    w2 = np.sort(sla.eigsh(kc.tocsc(), k=2, M=mc.tocsc(), sigma=0.0, which="LM")[0])
    f1, f2 = np.sqrt(w2) / (2 * math.pi)
    return {
        "x": m.p[0],
        "z": m.p[1],
        "uz": u[basis.nodal_dofs[1]],
        "freq": float(f1),
        "freq2": float(f2),
        "dofs": int(k.shape[0]),
    }


def beam_fem(nx: int = 200, nz: int = 8, x_tip: float = X_TIP) -> dict[str, float]:
    """Static tip deflection uz at the tip's mid-point (point A at x_tip = 0.6) [m] and the
    first and second bending frequencies [Hz] on an nx by nz mesh of Q2 elements (nz even,
    so that a node lies at z = 0.2); x_tip lengthens the beam as validate.beam_operator
    does."""
    r = cantilever_fem(root_x, Z0, Z1, x_tip, nx=nx, nz=nz)
    tip_node = int(np.argmin(np.hypot(r["x"] - x_tip, r["z"] - 0.2)))
    return {
        "tip": float(r["uz"][tip_node]),
        "freq": r["freq"],
        "freq2": r["freq2"],
        "dofs": r["dofs"],
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--meshes", default="100x4,200x8,400x16")
    a = ap.parse_args()
    for tok in a.meshes.split(","):
        nx, nz = (int(s) for s in tok.split("x"))
        r = beam_fem(nx, nz)
        print(
            f"{nx} x {nz} Q2: tip {1e3 * r['tip']:.4f} mm, f1 {r['freq']:.5f} Hz, "
            f"f2 {r['freq2']:.5f} Hz, f2/f1 {r['freq2'] / r['freq']:.5f} ({r['dofs']} dofs)"
        )


if __name__ == "__main__":
    main()

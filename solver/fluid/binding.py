"""Which buffer goes to which kernel parameter in the fluid's step, for each of the two
particle sets: bound once here, so the time loop only launches (fluid/solver.py)."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import pyopencl as cl

from solver.fluid.buffers import RED_WG, round_up

if TYPE_CHECKING:
    from solver.fluid.solver import FluidSolver


def bind_kernels(self: FluidSolver) -> None:
    """Kernel objects with their arguments, one group per buffer parity (self.kernels), the
    body_force reductions (self._load_kernels) and the launch size (self.g_n)."""
    b, n = self.b, np.uint32(self.n)
    rs = np.dtype(self.real).itemsize
    verlet = "velm1" in self.sets[0]
    shift = [b["shift"]] if "shift" in b else []
    self.kernels = []
    for p in (0, 1):
        a, z = self.sets[p], self.sets[1 - p]
        ks: dict[str, cl.Kernel] = {}
        ks["cell_index"] = self._k(
            "cell_index", n, a["pos"], a["code"], b["cell"], b["count"], b["counters"]
        )
        nblk = np.uint32(self.scan_blocks)
        ks["scan_sums"] = self._k("scan_sums", nblk, b["count"], b["block_sum"])
        ks["scan_write"] = self._k(
            "scan_write", nblk, b["count"], b["block_sum"], b["begin"], b["counters"]
        )
        ks["scatter_cells"] = self._k(
            "scatter_cells", n, b["cell"], b["begin"], b["count"], b["perm"]
        )
        ks["sort_cells"] = self._k(
            "sort_cells", n, b["begin"], b["cell"], a["id"], b["perm"], b["pcell"]
        )
        gargs = [
            n,
            b["perm"],
            a["pos"],
            z["pos"],
            a["vel"],
            z["vel"],
            a["rho"],
            z["rho"],
            a["code"],
            z["code"],
            a["id"],
            z["id"],
        ]
        if verlet:
            gargs += [a["velm1"], z["velm1"], a["rhom1"], z["rhom1"]]
        if "tau" in a:
            gargs += [a["tau"], z["tau"]]
        ks["gather"] = self._k("gather", *gargs, b["press"])
        if "tau" in z:  # after each interaction: the SPS stress from its velocity gradient
            ks["sps_tau"] = self._k(
                "sps_tau", b["counters"], z["code"], z["rho"], b["sps_grad"], z["tau"]
            )
        ks["interact_fluid"] = self._k("interact_fluid", *interact_args(self, p))
        ks["interact_fluid_nodt"] = self._k("interact_fluid_nodt", *interact_args(self, p))
        ks["dt_partial"] = self._k(
            "dt_partial",
            b["counters"],
            b["dtlim"],
            b["partial"],
            np.uint32(0),
            cl.LocalMemory(rs * RED_WG),
        )
        ks["dt_finish"] = self._k(
            "dt_finish",
            np.uint32(self.dt_groups),
            b["partial"],
            b["state"],
            b["counters"],
            cl.LocalMemory(rs * RED_WG),
        )
        if verlet:
            ks["verlet_update"] = self._k(
                "verlet_update",
                b["counters"],
                b["state"],
                z["pos"],
                z["vel"],
                z["rho"],
                z["code"],
                b["ace"],
                b["drho"],
                z["velm1"],
                z["rhom1"],
                *shift,
            )
        else:
            ks["symplectic_predictor"] = self._k(
                "symplectic_predictor",
                b["counters"],
                b["state"],
                z["pos"],
                z["vel"],
                z["rho"],
                z["code"],
                b["ace"],
                b["drho"],
                b["pos_pre"],
                b["vel_pre"],
                b["rho_pre"],
                b["press"],
            )
            ks["symplectic_corrector"] = self._k(
                "symplectic_corrector",
                b["counters"],
                b["state"],
                z["pos"],
                z["vel"],
                z["rho"],
                z["code"],
                b["ace"],
                b["drho"],
                b["pos_pre"],
                b["vel_pre"],
                b["rho_pre"],
                *shift,
            )
        if self.zones:
            _bind_zones(self, ks, z, verlet)
        if "gtab" in b:
            motion = [b["mtab"], b["mstate"]] if self.moving else []
            ks["mdbc_impose"] = self._k(
                "mdbc_impose",
                b["counters"],
                z["code"],
                z["id"],
                z["pos"],
                z["vel"],
                z["rho"],
                b["press"],
                b["begin"],
                b["gtab"],
                b["vseen"],
                *motion,
            )
        if self.moving:
            for which in (1, 2):
                ks[f"motion_eval{which}"] = self._k(
                    "fluid_motion_eval",
                    np.uint32(self.n_motions),
                    b["state"],
                    np.uint32(which),
                    b["mtab"],
                    b["mser"],
                    b["mstate"],
                )
            ks["motion"] = self._k(
                "fluid_motion",
                b["counters"],
                z["code"],
                z["id"],
                b["x0_by_id"],
                b["mtab"],
                b["mstate"],
                z["pos"],
                z["vel"],
            )
        self.kernels.append(ks)
    if self.force_mks:  # bound once per set; group and moment point set per sample
        rs_loc = cl.LocalMemory(6 * RED_WG * rs)
        self._load_kernels = [
            self._k(
                "group_load",
                b["counters"],
                st["id"],
                b["group_by_id"],
                np.uint32(0),
                st["pos"],
                b["ace"],
                self.real(0),
                self.real(0),
                self.real(0),
                b["group_load"],
                rs_loc,
            )
            for st in self.sets
        ]
    self.g_n = (round_up(self.n, self.wg),)


def _bind_zones(self: FluidSolver, ks: dict[str, cl.Kernel], z: dict, verlet: bool) -> None:
    """The inlet/outlet kernels on the set a step advances (inout.cl)."""
    b = self.b
    old = [z["velm1"], z["rhom1"]] if verlet else []
    nblk = np.uint32(self.scan_blocks)
    ks["inout_impose"] = self._k(
        "inout_impose",
        b["counters"],
        b["state"],
        b["ztab"],
        b["zser"],
        z["pos"],
        z["vel"],
        z["rho"],
        b["press"],
        z["code"],
        b["begin"],
        *old,
    )
    ks["inout_classify"] = self._k(
        "inout_classify", b["counters"], b["ztab"], z["pos"], z["code"], b["spawn"]
    )
    ks["inout_sums"] = self._k("inout_sums", nblk, b["counters"], b["spawn"], b["spawn_sum"])
    ks["inout_spawn"] = self._k(
        "inout_spawn",
        nblk,
        b["counters"],
        b["spawn"],
        b["spawn_sum"],
        b["begin"],
        b["ztab"],
        z["pos"],
        z["vel"],
        z["rho"],
        z["code"],
        z["id"],
        *old,
    )
    ks["inout_finish"] = self._k("inout_finish", nblk, b["counters"], b["spawn_sum"], b["begin"])


def interact_args(self: FluidSolver, parity: int) -> list[object]:
    """interact_fluid's arguments for a step of this parity (it reads the set the sort
    wrote)."""
    b, z = self.b, self.sets[1 - parity]
    args = [
        b["counters"],
        z["pos"],
        z["vel"],
        z["rho"],
        b["press"],
        z["code"],
        b["pcell"],
        b["begin"],
        b["ace"],
        b["drho"],
        b["dtlim"],
    ]
    if self.body_of_particle is not None:
        args.append(b["body_ratio"])
    if "shift" in b:
        args.append(b["shift"])
    if "vseen" in b:
        args.append(b["vseen"])
    if "tau" in z:
        args += [z["tau"], b["sps_grad"]]
    return args

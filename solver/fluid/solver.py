"""The fluid solver on the device: buffers, the kernel sequence of one step, and snapshots.

Python only enqueues; nothing here waits on the device inside a step. Two sets of particle
buffers alternate: each step sorts set A by cell into set B and advances B, so kernel
arguments are bound once per set and never re-set in the time loop.
"""

from __future__ import annotations

import numpy as np
import pyopencl as cl

from solver.device.engine import Engine, StepLoop, bound_kernel, set_arg_named, snapshot_bytes
from solver.device.layout import (
    C_LEN,
    C_NACTIVE,
    C_NEXTID,
    CODE_SHIFT,
    F_INOUT,
    F_LOAD,
    MOTION_STATE,
    OUT_GONE,
    S_LEN,
    T_BODY,
    T_BOUND,
    T_FLUID,
    T_MOVING,
)
from solver.device.packing import pack, unpack
from solver.device.programs import BuildSpec, build_spec, rigid_force_mks
from solver.device.state import DeviceState, read_device_state
from solver.fluid.binding import bind_kernels, interact_args
from solver.fluid.buffers import (
    RED_GROUPS,
    RED_WG,
    SCAN_BLOCKS_CPU,
    SCAN_BLOCKS_GPU,
    WG,
    fluid_buffers,
    round_up,
)
from solver.motion.table import MotionTable, build_motions
from solver.setup.scene import Scene


class FluidSolver(StepLoop):
    def __init__(
        self,
        scene: Scene,
        device: cl.Device,
        precision: str | None = None,
        wg: int = WG,
        engine: Engine | None = None,
        body_of_particle: np.ndarray | None = None,
        dt_groups: int = RED_GROUPS,
        motions: MotionTable | None = None,
        scan: tuple[int, int] | None = None,
    ) -> None:
        """body_of_particle: per scene particle, the flexible body it belongs to (-1: none); such
        particles are moving boundaries for the fluid (coupled scenes). scan: the cell scan's
        (blocks, work-group size), chosen from the device type unless given (tests)."""
        self.scene = scene
        eng = engine or Engine.create(device, build_spec(scene, precision))
        self.engine = eng
        self.spec: BuildSpec = eng.spec
        self.double = self.spec.double
        self.real = np.float64 if self.double else np.float32
        self.dim = scene.dim
        self.vw = 2 if self.dim == 2 else 4  # components per stored vector
        self.ctx, self.queue, self.device, self.program = eng.ctx, eng.queue, device, eng.program
        self.body_of_particle = body_of_particle
        self.events: list[tuple[str, cl.Event]] | None = None  # (kernel, event) when profiling
        self.dt_groups = dt_groups  # partial minima reduced by dt_finish (more when coupled)
        self.moving = self.spec.defines.get("HAS_FLUID_MOTION") == "1"
        self.motions = (
            motions
            if motions is not None
            else (build_motions(scene.case, scene.base_dir) if self.moving else None)
        )
        self.wg = min(wg, device.max_work_group_size)
        cpu = bool(device.type & cl.device_type.CPU)
        # on a CPU, one block per work-group, so that PoCL spreads the blocks over the cores
        self.scan_blocks, self.scan_wg = scan or (
            (SCAN_BLOCKS_CPU, 1) if cpu else (SCAN_BLOCKS_GPU, min(64, device.max_work_group_size))
        )
        self.n = scene.slots  # device slots: the drawn particles, and room for zones' new ones
        self.zones = bool(scene.case.inout)
        self.mdbc = scene.ghost is not None
        self.ncells = scene.ncells[0] * scene.ncells[1] * scene.ncells[2]
        self._alloc()
        self._upload_initial()
        self._bind()
        self.parity = 0
        # Sort once so that the cell tables are valid for probes and output at t = 0.
        self.sort()
        self.parity = 1

    # ------------------------------------------------------------------ buffers
    def _buf(self, nbytes: int) -> cl.Buffer:
        return cl.Buffer(self.ctx, cl.mem_flags.READ_WRITE, size=max(int(nbytes), 16))

    def _alloc(self) -> None:
        self.force_mks = rigid_force_mks(self.scene.case)
        sets, rest = fluid_buffers(
            self.scene,
            self.real,
            self.dt_groups,
            self.scan_blocks,
            self.body_of_particle is not None,
            self.motions if self.moving else None,
        )
        self.sets = [{k: self._buf(v) for k, v in st.items()} for st in sets]
        ro = cl.mem_flags.READ_ONLY | cl.mem_flags.COPY_HOST_PTR
        self.b = {
            k: self._buf(v) if isinstance(v, int) else cl.Buffer(self.ctx, ro, hostbuf=v)
            for k, v in rest.items()
        }
        if self.moving:
            self.n_motions = self.motions.table.shape[0]

    def _vec(self, a3: np.ndarray) -> np.ndarray:
        return pack(a3, self.dim, self.real)

    def _unvec(self, v: np.ndarray) -> np.ndarray:
        return unpack(v, self.dim)

    def _pad(self, a: np.ndarray, fill: float | int) -> np.ndarray:
        """A drawn particles' array padded to the device slots (zone scenes)."""
        extra = self.n - a.shape[0]
        if extra == 0:
            return a
        pad = np.full((extra, *a.shape[1:]), fill, dtype=a.dtype)
        return np.concatenate([a, pad])

    def _upload_initial(self) -> None:
        sc, q = self.scene, self.queue
        ps = sc.particles
        code = np.where(ps.fluid, T_FLUID, T_BOUND).astype(np.uint32)
        if sc.zone_of is not None:
            zb = sc.zone_of >= 0
            zc = (sc.zone_of[zb] + 1).astype(np.uint32) << CODE_SHIFT
            code[zb] = (T_FLUID | F_INOUT | zc).astype(np.uint32)
        if self.moving:
            mi = self.motions.per_particle(ps.mk)
            mv = (mi >= 0) & ~ps.fluid
            code[mv] = (T_MOVING | (mi[mv].astype(np.uint32) << CODE_SHIFT)).astype(np.uint32)
        for mk in self.force_mks:  # boundary particles whose fluid load a probe sums
            code[(ps.mk == mk) & ~ps.fluid] |= F_LOAD
        if self.body_of_particle is not None:
            sb = self.body_of_particle >= 0
            body = self.body_of_particle[sb].astype(np.uint32)
            code[sb] = (T_BODY | (body << CODE_SHIFT)).astype(np.uint32)
        s = self.sets[0]
        # spare slots: free (OUT_GONE), at the domain's corner, with an id no particle has
        pos = self._pad(ps.pos, 0.0)
        pos[ps.n :] = sc.dom_min
        cl.enqueue_copy(q, s["pos"], self._vec(pos))
        v0 = self._vec(self._pad(sc.initial_velocity(), 0.0))
        rho0 = self._pad(sc.rho_init.astype(self.real), sc.case.constants.rho0)
        cl.enqueue_copy(q, s["vel"], v0)
        cl.enqueue_copy(q, s["rho"], rho0)
        cl.enqueue_copy(q, s["code"], self._pad(code, OUT_GONE))
        ids = self._pad(np.arange(ps.n, dtype=np.uint32), np.iinfo(np.uint32).max)
        cl.enqueue_copy(q, s["id"], ids)
        if "velm1" in s:
            cl.enqueue_copy(q, s["velm1"], v0)
            cl.enqueue_copy(q, s["rhom1"], rho0)
        cl.enqueue_copy(q, self.b["state"], np.zeros(S_LEN, dtype=self.real))
        # the cell counts start at zero once; each sort's scatter counts them back to zero
        cl.enqueue_fill_buffer(q, self.b["count"], np.uint32(0), 0, (self.ncells + 2) * 4)
        # a load probe sampled at t = 0 reads ace before the first interaction
        cl.enqueue_fill_buffer(
            q, self.b["ace"], self.real(0), 0, self.n * self.vw * np.dtype(self.real).itemsize
        )
        if "tau" in s:  # no SPS stress before the first interaction's velocity gradient
            cl.enqueue_fill_buffer(q, s["tau"], self.real(0), 0, s["tau"].size)
        if self.moving:  # no motion has started before the first step (mdbc.cl reads it)
            nbytes = self.n_motions * MOTION_STATE.row_length * np.dtype(self.real).itemsize
            cl.enqueue_fill_buffer(q, self.b["mstate"], self.real(0), 0, nbytes)
        counters = np.zeros(C_LEN, dtype=np.uint32)
        counters[C_NACTIVE] = ps.n
        counters[C_NEXTID] = ps.n
        cl.enqueue_copy(q, self.b["counters"], counters)
        q.finish()

    # ------------------------------------------------------------------ kernels
    def _k(self, name: str, *args: object) -> cl.Kernel:
        return bound_kernel(self.program, name, *args)

    def _bind(self) -> None:
        bind_kernels(self)

    def interact_args(self, parity: int) -> list[object]:
        """interact_fluid's arguments for a step of this parity (fluid/binding.py)."""
        return interact_args(self, parity)

    def _run(
        self,
        ks: dict[str, cl.Kernel],
        name: str,
        gsize: tuple[int, ...],
        lsize: tuple[int, ...] | None,
    ) -> None:
        ev = cl.enqueue_nd_range_kernel(self.queue, ks[name], gsize, lsize)
        if self.events is not None:
            self.events.append((name, ev))

    def sort(self) -> None:
        """Sort the current set by cell into the other set (and flip the parity)."""
        ks = self.kernels[self.parity]
        self._run(ks, "cell_index", self.g_n, (self.wg,))
        self._run(ks, "scan_sums", (self.scan_blocks,), (self.scan_wg,))
        self._run(ks, "scan_write", (self.scan_blocks,), (self.scan_wg,))
        self._run(ks, "scatter_cells", self.g_n, (self.wg,))
        self._run(ks, "sort_cells", self.g_n, (self.wg,))
        self._run(ks, "gather", self.g_n, (self.wg,))

    def interact(self, with_dt: bool = True) -> None:
        """with_dt=False: a step's second pass, which leaves dtlim as the first one wrote it
        (the step's dt is reduced after the first)."""
        name = "interact_fluid" if with_dt else "interact_fluid_nodt"
        if self.mdbc:  # walls take their state from the fluid as it is now (mdbc.cl)
            self._run(self.kernels[self.parity], "mdbc_impose", self.g_n, (self.wg,))
        self._run(self.kernels[self.parity], name, self.g_n, (self.wg,))
        if "tau" in self.sets[0]:
            self._run(self.kernels[self.parity], "sps_tau", self.g_n, (self.wg,))

    def dt_partial(self) -> None:
        self._run(self.kernels[self.parity], "dt_partial", (RED_GROUPS * RED_WG,), (RED_WG,))

    def dt_finish(self) -> None:
        self._run(self.kernels[self.parity], "dt_finish", (RED_WG,), (RED_WG,))

    def reduce_dt(self) -> None:
        self.dt_partial()
        self.dt_finish()

    @property
    def verlet(self) -> bool:
        return "velm1" in self.sets[0]

    def integrate(self, stage: str) -> None:
        """stage: 'predictor', 'corrector' (symplectic) or 'verlet'."""
        name = {
            "predictor": "symplectic_predictor",
            "corrector": "symplectic_corrector",
            "verlet": "verlet_update",
        }[stage]
        self._run(self.kernels[self.parity], name, self.g_n, (self.wg,))

    def move(self, which: int) -> None:
        """Prescribed motion at the step's middle (1) or end (2); nothing without motion."""
        if self.moving:
            ks = self.kernels[self.parity]
            self._run(ks, f"motion_eval{which}", (self.n_motions,), None)
            self._run(ks, "motion", self.g_n, (self.wg,))

    def inout_impose(self) -> None:
        """After a sort: the zones' buffer particles take their imposed or extrapolated
        velocity and density (inout.cl); nothing without zones."""
        if self.zones:
            self._run(self.kernels[self.parity], "inout_impose", self.g_n, (self.wg,))

    def inout_update(self) -> None:
        """After a step's last position update: particles cross zone faces, new ones are
        created behind the inlets' and old ones removed (inout.cl); nothing without zones."""
        if self.zones:
            ks = self.kernels[self.parity]
            self._run(ks, "inout_classify", self.g_n, (self.wg,))
            self._run(ks, "inout_sums", (self.scan_blocks,), (self.scan_wg,))
            self._run(ks, "inout_spawn", (self.scan_blocks,), (self.scan_wg,))
            self._run(ks, "inout_finish", (1,), (1,))

    def step(self) -> None:
        """Enqueue one full time step; returns without waiting."""
        self.sort()
        self.inout_impose()
        self.interact()
        self.reduce_dt()
        if self.verlet:
            self.integrate("verlet")
        else:
            self.integrate("predictor")
            self.move(1)
            self.interact(with_dt=False)
            self.integrate("corrector")
        self.move(2)
        self.inout_update()
        self.parity = 1 - self.parity

    # ------------------------------------------------------------------ host views
    # Named accessors for the coupled solver, which drives this solver's step from outside.
    def buffer(self, name: str) -> cl.Buffer:
        """One of the buffers every particle set shares (state, counters, ace ...)."""
        return self.b[name]

    def particle_set(self, parity: int) -> dict[str, cl.Buffer]:
        """Particle set 0 or 1 (a step sorts one into the other)."""
        return self.sets[parity]

    def flip_parity(self) -> None:
        """The set just advanced becomes the current one."""
        self.parity = 1 - self.parity

    @property
    def current(self) -> dict[str, cl.Buffer]:
        """The set that holds the latest state (the one the last step advanced)."""
        return self.sets[self.parity]

    def read_state(self) -> DeviceState:
        return read_device_state(self.queue, self.b["state"], self.b["counters"], self.real)

    def snapshot(self) -> dict[str, np.ndarray]:
        """Every particle of the current set, in sorted order, as host arrays (3-vectors)."""
        s, q, n = self.current, self.queue, self.n
        pos = np.empty((n, self.vw), dtype=self.real)
        vel = np.empty((n, self.vw), dtype=self.real)
        rho = np.empty(n, dtype=self.real)
        code = np.empty(n, dtype=np.uint32)
        pid = np.empty(n, dtype=np.uint32)
        for buf, arr in ((s["pos"], pos), (s["vel"], vel), (s["rho"], rho), (s["code"], code)):
            cl.enqueue_copy(q, arr, buf, is_blocking=False)
        cl.enqueue_copy(q, pid, s["id"], is_blocking=True)
        return {
            "pos": self._unvec(pos),
            "vel": self._unvec(vel),
            "rho": rho,
            "code": code,
            "id": pid,
        }

    # ------------------------------------------------------------------ checkpoints
    def _carried(self) -> list[str]:
        extra = (["velm1", "rhom1"] if self.verlet else []) + (
            ["tau"] if "tau" in self.sets[0] else []
        )
        return ["pos", "vel", "rho", "code", "id", *extra]

    def save_state(self) -> dict[str, np.ndarray]:
        """Everything a step carries over, as raw device bytes (bit-exact restarts)."""
        bufs = {name: self.current[name] for name in self._carried()}
        bufs.update(state=self.b["state"], counters=self.b["counters"])
        return snapshot_bytes(self.queue, bufs, "fluid")

    def load_state(self, data: dict[str, np.ndarray]) -> None:
        cur = self.current
        for name in self._carried():
            cl.enqueue_copy(self.queue, cur[name], data[f"fluid/{name}"])
        for name in ("state", "counters"):
            cl.enqueue_copy(self.queue, self.b[name], data[f"fluid/{name}"])
        # Rebuild the cell tables (sorting sorted particles keeps their order).
        self.sort()
        self.parity = 1 - self.parity
        if self.moving:  # the motions' transforms at the restored time, as its last step left them
            self._run(self.kernels[self.parity], "motion_eval2", (self.n_motions,), None)
        self.queue.finish()

    def interpolate(self, points3: np.ndarray) -> np.ndarray:
        """Kernel sums at points: columns [sum VW, sum VW p, sum VW v (dim comps)]."""
        npts = points3.shape[0]
        stride = 2 + self.dim
        pts = self._vec(points3)
        pbuf = cl.Buffer(self.ctx, cl.mem_flags.READ_ONLY | cl.mem_flags.COPY_HOST_PTR, hostbuf=pts)
        obuf = self._buf(npts * stride * np.dtype(self.real).itemsize)
        s = self.current
        k = self._k(
            "interpolate_points",
            np.uint32(npts),
            pbuf,
            self.b["counters"],
            s["pos"],
            s["vel"],
            s["rho"],
            s["code"],
            self.b["begin"],
            obuf,
        )
        cl.enqueue_nd_range_kernel(self.queue, k, (round_up(npts, self.wg),), (self.wg,))
        out = np.empty((npts, stride), dtype=self.real)
        cl.enqueue_copy(self.queue, out, obuf, is_blocking=True)
        return out.astype(np.float64)

    def fluid_load(self, mk: int, point: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Total fluid force on a boundary mk (a body_force probe's) and its moment about a
        point, from the last interaction pass (reduced on the device; per unit depth in 2D)."""
        r = self.real
        k = self._load_kernels[self.parity]
        set_arg_named(self.spec, k, "group", np.uint32(self.force_mks.index(mk)))
        for name, x in zip(("px", "py", "pz"), point[:3], strict=False):
            set_arg_named(self.spec, k, name, r(x))
        cl.enqueue_nd_range_kernel(self.queue, k, (RED_WG,), (RED_WG,))
        out = np.empty(6, dtype=r)
        cl.enqueue_copy(self.queue, out, self.b["group_load"], is_blocking=True)
        return out[:3].astype(np.float64), out[3:].astype(np.float64)

    def pressure(self, rho: np.ndarray) -> np.ndarray:
        c = self.scene.case.constants
        return self.scene.b_eos * ((rho.astype(np.float64) / c.rho0) ** c.gamma - 1.0)

"""The time loop: enqueue batches of steps, read a few scalars between batches, write outputs
and probe samples at their times, stop with a reason when the run cannot go on."""

from __future__ import annotations

import json
import math
import os
import shutil
import sys
import time
import warnings
from collections.abc import Callable
from dataclasses import dataclass
from datetime import datetime, timezone
from pathlib import Path

import h5py
import numpy as np

import solver
from schemas.case import Case
from solver.coupling.solver import CoupledSolver
from solver.device.layout import OUT_MASK, T_BODY, T_BOUND, T_FLUID, TYPE_MASK
from solver.device.opencl import select_device
from solver.errors import CaseError, RunStopped
from solver.fluid.solver import DeviceState, FluidSolver
from solver.run.live import LiveFiles
from solver.run.output import ResultsWriter
from solver.run.probes import ProbeSet, next_multiple
from solver.setup.check import fluid_cfl_warning, precision_guard
from solver.setup.scene import Scene, build_scene
from solver.structure.model import build_structure
from solver.structure.solver import StructureSolver
from solver.structure.stability import StructureStability, refuse_unstable
from solver.structure.stability import measure as measure_stability

MAX_BATCH = 256  # steps enqueued between two reads of the device state


@dataclass
class RunSummary:
    steps: int
    sim_time: float
    wall_time: float
    n_particles: int
    n_excluded: int
    stopped: str | None
    outputs: int

    def as_dict(self) -> dict[str, object]:
        return dict(self.__dict__)


def format_duration(seconds: float) -> str:
    """H:MM:SS with as many hours as it takes (gmtime would wrap at a day)."""
    if not math.isfinite(seconds):
        return "--:--:--"
    m, sec = divmod(int(round(seconds)), 60)
    h, m = divmod(m, 60)
    return f"{h:02d}:{m:02d}:{sec:02d}"


class Progress:
    """A one-line progress bar on stderr: simulated time, per cent, steps/s, ETA."""

    def __init__(self, end: float, enabled: bool) -> None:
        self.end, self.enabled = end, enabled
        self.t0 = time.perf_counter()
        self.last = 0.0
        self.start: tuple[float, int] | None = None  # (time, step) where this run began

    def begin(self, st: DeviceState) -> None:
        """Rates and the ETA count from here: a resumed run starts part-way through."""
        self.t0, self.start = time.perf_counter(), (st.time, st.step)

    def update(self, st: DeviceState, force: bool = False) -> None:
        now = time.perf_counter()
        if not self.enabled or (not force and now - self.last < 0.5):
            return
        self.last = now
        el = now - self.t0
        t_start, step_start = self.start or (0.0, 0)
        frac = min(1.0, st.time / self.end) if self.end > 0 else 1.0
        sps = (st.step - step_start) / el if el > 0 else 0.0
        done = st.time - t_start
        eta = el * max(self.end - st.time, 0.0) / done if done > 0 else math.inf
        eta_s = format_duration(eta)
        bar = "#" * int(30 * frac)
        sys.stderr.write(
            f"\r[{bar:<30}] t={st.time:.4f}/{self.end:g} s {100 * frac:5.1f}% "
            f"{sps:7.0f} steps/s ETA {eta_s} "
        )
        sys.stderr.flush()

    def close(self) -> None:
        if self.enabled:
            sys.stderr.write("\n")


def segments_so_far(meta: dict[str, object]) -> list[dict[str, object]]:
    """The segments a checkpoint's state took to reach it. A checkpoint written before
    segments were kept names only where it stands; that stretch's wall time is unknown."""
    if "segments" in meta:
        return list(meta["segments"])  # type: ignore[arg-type]
    return [
        {
            "device": None,
            "precision": None,
            "started": None,
            "from_time": 0.0,
            "from_step": 0,
            "to_time": meta["time"],
            "to_step": meta["step"],
            "wall_s": None,
        }
    ]


def point_arrays(real: type, fluid: bool, structure: bool = False) -> dict[str, tuple[object, int]]:
    if fluid:
        out = {
            "velocity": (real, 3),
            "density": (real, 1),
            "pressure": (real, 1),
            "mk": (np.int32, 1),
            "id": (np.int64, 1),
            "type": (np.int8, 1),
        }
        if structure:
            out.update({"displacement": (real, 3), "von_mises": (real, 1), "det_F": (real, 1)})
        return out
    return {
        "velocity": (real, 3),
        "displacement": (real, 3),
        "von_mises": (real, 1),
        "det_F": (real, 1),
        "mk": (np.int32, 1),
        "id": (np.int64, 1),
        "type": (np.int8, 1),
    }


class Runner:
    def __init__(
        self,
        case: Case,
        out: Path,
        base_dir: Path | None = None,
        device: str | None = None,
        precision: str | None = None,
        end_time: float | None = None,
        progress: bool = True,
        checkpoint_interval: float | None = None,
        resume: bool = False,
        live_dir: Path | None = None,
    ) -> None:
        self.case = case
        self.live_dir = live_dir
        self.checkpoint_interval = checkpoint_interval
        self.resume = resume
        self.out = Path(out)
        self.scene: Scene = build_scene(case, base_dir)
        self.dev, self.dev_info = select_device(device)
        self.precision = precision or case.numerics.precision
        precision_guard(self.scene, self.precision)
        self.end = end_time if end_time is not None else case.time.end
        self.progress = progress
        has_fluid = self.scene.n_fluid > 0
        self.solver: FluidSolver | StructureSolver | CoupledSolver
        self.has_fluid = has_fluid
        if msg := fluid_cfl_warning(self.scene):
            warnings.warn(msg, stacklevel=2)
        if has_fluid and case.flexible_bodies:
            self.structure = build_structure(self.scene)
            self.solver = CoupledSolver(self.scene, self.dev, self.precision, self.structure)
        elif case.flexible_bodies:
            self.structure = build_structure(self.scene)
            self.solver = StructureSolver(self.scene, self.dev, self.precision, self.structure)
            for i, p in enumerate(case.probes):
                if p.kind in ("point", "water_level"):
                    raise CaseError(
                        f"probes[{i}] ('{p.name}'): a {p.kind} probe samples the "
                        "fluid, and this scene has none"
                    )
        else:
            self.structure = None
            self.solver = FluidSolver(self.scene, self.dev, self.precision)
        self.stability: StructureStability | None = None
        if case.flexible_bodies:
            struct = self.solver.struct if isinstance(self.solver, CoupledSolver) else self.solver
            self.stability = measure_stability(struct)
            refuse_unstable(self.stability, case.numerics.cfl)
        self.probes = ProbeSet(case, self.structure)
        self.mk_of_id = self.scene.particles.mk
        self.fluid_of_id = self.scene.particles.fluid
        self.on_progress: Callable[[DeviceState], None] | None = None

    def _attrs(self) -> dict[str, object]:
        return {
            "flexsph_version": solver.__version__,
            "case": self.case.model_dump_json(),
            "device": self.dev_info.label,
            "precision": self.precision,
            "dimension": self.case.dimension,
            "dp": self.case.dp,
            "h": self.scene.h,
            "c0": self.scene.c0,
            "counts_per_mk": json.dumps(self.scene.particles.counts_per_mk()),
            **(
                {"structure_stability": json.dumps(self.stability.as_dict())}
                if self.stability
                else {}
            ),
        }

    def _write_output(self, writer: ResultsWriter, t: float) -> None:
        if not self.has_fluid:
            self._write_structure_output(writer, t)
            return
        s = self.solver.snapshot()
        keep = (s["code"] & OUT_MASK) == 0
        pid = s["id"][keep]
        real = self.solver.real
        data = {
            "velocity": s["vel"][keep].astype(real),
            "density": s["rho"][keep].astype(real),
            "pressure": self.solver.pressure(s["rho"][keep]).astype(real),
            "mk": self.mk_of_id[pid].astype(np.int32),
            "id": pid.astype(np.int64),
            "type": (s["code"][keep] & TYPE_MASK).astype(np.int8),
        }
        if "structure" in s:
            # structure fields by scene particle id (clamps first so that bodies win)
            m, ss, n = self.structure, s["structure"], self.scene.n
            disp, vm, jd = np.zeros((n, 3)), np.zeros(n), np.ones(n)
            order = np.argsort(~m.clamp, kind="stable")
            ids = m.ids[order]
            disp[ids] = ss["displacement"][order]
            vm[ids], jd[ids] = ss["von_mises"][order], ss["det_F"][order]
            data["displacement"] = disp[pid].astype(real)
            data["von_mises"] = vm[pid].astype(real)
            data["det_F"] = jd[pid].astype(real)
        writer.write_step(t, s["pos"][keep], data)

    def _write_structure_output(self, writer: ResultsWriter, t: float) -> None:
        """Every particle: the structure's current state, the other boundaries at rest."""
        m, ps, real = self.structure, self.scene.particles, self.solver.real
        s = self.solver.snapshot()
        n = ps.n
        pos = ps.pos.copy()
        vel = np.zeros((n, 3))
        disp = np.zeros((n, 3))
        vm = np.zeros(n)
        jd = np.ones(n)
        typ = np.where(ps.fluid, T_FLUID, T_BOUND).astype(np.int8)
        # Clamp particles first, then bodies, so that a body particle wins where both apply.
        order = np.argsort(~m.clamp, kind="stable")
        ids = m.ids[order]
        pos[ids], vel[ids], disp[ids] = s["pos"][order], s["vel"][order], s["displacement"][order]
        vm[ids], jd[ids] = s["von_mises"][order], s["det_F"][order]
        typ[m.ids[~m.clamp]] = T_BODY
        data = {
            "velocity": vel.astype(real),
            "displacement": disp.astype(real),
            "von_mises": vm.astype(real),
            "det_F": jd.astype(real),
            "mk": ps.mk.astype(np.int32),
            "id": np.arange(n, dtype=np.int64),
            "type": typ,
        }
        writer.write_step(t, pos, data)

    @property
    def checkpoint_path(self) -> Path:
        return self.out.with_suffix(".ckpt.npz")

    @property
    def results_snapshot_path(self) -> Path:
        return self.out.with_suffix(".ckpt.h5")

    def _write_checkpoint(self, meta: dict[str, object]) -> None:
        """The full device state and the loop's cursors, written atomically, after a copy of
        the results file: HDF5 is not crash-safe, and a process killed inside an append can
        leave chunks of earlier steps unreadable (measured: 2 kills in 30 mid-write), so a
        resume starts from this copy. The copy goes first: a kill between the two leaves a
        copy newer than the state, which the resume cuts back to the state's step count."""
        _replace_atomically(self.out, self.results_snapshot_path)
        data = self.solver.save_state()
        data["meta"] = np.frombuffer(json.dumps(meta).encode(), dtype=np.uint8)
        tmp = self.checkpoint_path.with_suffix(".tmp.npz")
        np.savez(tmp, **data)
        os.replace(tmp, self.checkpoint_path)

    def _restore_results(self) -> None:
        """Before a resume: the results file as the last checkpoint copied it, where a copy
        exists (checkpoints written before copies were kept resume from the file itself)."""
        if self.results_snapshot_path.is_file():
            _replace_atomically(self.results_snapshot_path, self.out)
        elif not self.out.is_file():
            raise CaseError(f"--resume: no results file at {self.out} to append to")

    def _check_same_run(self) -> None:
        """A resume continues the run that wrote the checkpoint: the same case (as validated)
        and precision, or the appended steps would belong to another run. Checked before
        anything is touched, so a refused resume leaves the run as it was."""
        src = self.results_snapshot_path if self.results_snapshot_path.is_file() else self.out
        if not src.is_file():
            return  # _restore_results says what is missing
        with h5py.File(src, "r") as f:
            case, prec = str(f.attrs.get("case", "")), str(f.attrs.get("precision", ""))
        if case != self.case.model_dump_json():
            raise CaseError(
                f"--resume: {src} was written by a different case (its 'case' "
                "attribute differs from this one): resume with the case that "
                "started the run, or start afresh without --resume"
            )
        if prec != self.precision:
            raise CaseError(
                f"--resume: {src} was written in {prec} precision, not "
                f"{self.precision}: resume with --precision {prec}"
            )

    def _read_checkpoint(self) -> tuple[dict[str, np.ndarray], dict]:
        if not self.checkpoint_path.is_file():
            raise CaseError(f"--resume: no checkpoint at {self.checkpoint_path}")
        with np.load(self.checkpoint_path) as z:
            data = {k: z[k] for k in z.files}
        meta = json.loads(data.pop("meta").tobytes().decode())
        return data, meta

    def run(self) -> RunSummary:
        case, sol = self.case, self.solver
        if self.resume:
            data, meta = self._read_checkpoint()
            self._check_same_run()
            self._restore_results()
        else:  # a fresh run replaces the results, so an older run's checkpoint goes too
            self.checkpoint_path.unlink(missing_ok=True)
            self.results_snapshot_path.unlink(missing_ok=True)
        writer = ResultsWriter(
            self.out,
            point_arrays(sol.real, self.has_fluid, self.structure is not None),
            self._attrs(),
            real=sol.real,
            append=self.resume,
        )
        probe_rows_written = {p.spec.name: 0 for p in self.probes.probes}
        prog = Progress(self.end, self.progress)
        live = LiveFiles(self.live_dir, self.probes.units()) if self.live_dir else None
        live_last = -math.inf
        t0 = time.perf_counter()
        tol = 1e-9 * max(1.0, self.end)
        interval = case.time.output_interval
        ck_iv = self.checkpoint_interval
        if self.resume:
            sol.load_state(data)
            writer.truncate(meta["n_out"], meta["probe_rows"])
            from solver.run.probe_export import read_probes

            self.probes.restore(read_probes(self.out), meta["probe_rows"], meta["cursors"])
            probe_rows_written = dict(meta["probe_rows"])
            n_out, next_out = meta["n_out"], meta["next_out"]
            st = sol.read_state()
            if live:
                live.probes(self.probes.series(), {})
        else:
            st = sol.read_state()
            self._write_output(writer, 0.0)
            self.probes.sample_due(sol, 0.0, tol)
            n_out, next_out = 1, interval
        next_ck = next_multiple(st.time, ck_iv, tol) if ck_iv else math.inf
        n_fluid = self.scene.n_fluid
        dt_est = max(self.scene.first_dt(), 1e-12)
        if self.structure is not None:
            dt_est = self.structure.solid_dt(self.scene.h, case.numerics.cfl)
        if st.step > 0 and st.dt > 0:
            # resumed: the batches go on as they were cut (a sub-cycled scene sets k from the
            # limits it reads between batches, so its trajectory depends on where they end)
            dt_est = st.dt
        stopped: str | None = None
        step0 = st.step
        prog.begin(st)
        # Each process that advances the run is a segment; a resumed run keeps the segments
        # before it, each cut at the checkpoint the next one resumed from, so the record can
        # say what the whole run cost and on which machines.
        earlier = segments_so_far(meta) if self.resume else []
        segment: dict[str, object] = {
            "device": self.dev_info.label,
            "precision": self.precision,
            "started": datetime.now(timezone.utc).isoformat(timespec="seconds"),
            "from_time": st.time,
            "from_step": st.step,
        }

        def segments(wall: float) -> list[dict[str, object]]:
            return [*earlier, {**segment, "to_time": st.time, "to_step": st.step, "wall_s": wall}]

        def flush_probes() -> None:
            ser = self.probes.series()
            writer.write_probes(ser, self.probes.units(), probe_rows_written)
            if live:
                live.probes(ser, probe_rows_written)
            for name, cols in ser.items():
                probe_rows_written[name] = len(cols["time"])

        try:
            while st.time < self.end - tol:
                target = min(next_out, self.probes.next_time(), self.end, next_ck)
                # Stop short of the target rather than past it: every event then falls on the
                # first step at or after its time, however the batches are cut (so a resumed
                # run samples exactly where an uninterrupted one does).
                nsteps = int(min(MAX_BATCH, max(1, math.floor(0.95 * (target - st.time) / dt_est))))
                sol.steps(nsteps)
                st = sol.read_state()
                if st.step > 0 and st.dt > 0:
                    dt_est = st.dt
                excluded = st.out_position + st.out_density
                if st.nan or st.inverted:
                    why = [
                        w
                        for w, on in (
                            ("a flexible body folded over (det F <= 0 at a particle)", st.inverted),
                            ("a particle state became NaN or infinite", st.nan),
                        )
                        if on
                    ]
                    stopped = (
                        f"diverged at t={st.time:.6g} s (step {st.step}): "
                        f"{' and '.join(why)}; try a smaller cfl or dp"
                    )
                    break
                if n_fluid and excluded > case.numerics.max_excluded_fraction * n_fluid:
                    stopped = (
                        f"too many particles excluded at t={st.time:.6g} s: "
                        f"{st.out_position} left the domain, {st.out_density} left the "
                        f"density band (limit numerics.max_excluded_fraction="
                        f"{case.numerics.max_excluded_fraction})"
                    )
                    break
                self.probes.sample_due(sol, st.time, tol)
                if st.time >= next_out - tol or st.time >= self.end - tol:
                    self._write_output(writer, st.time)
                    flush_probes()
                    n_out += 1
                    next_out = next_multiple(st.time, interval, tol)
                if st.time >= next_ck - tol:
                    flush_probes()
                    self._write_checkpoint(
                        {
                            "n_out": n_out,
                            "next_out": next_out,
                            "probe_rows": probe_rows_written,
                            "cursors": self.probes.cursors(),
                            "time": st.time,
                            "step": st.step,
                            "segments": segments(time.perf_counter() - t0),
                        }
                    )
                    next_ck = next_multiple(st.time, ck_iv, tol)
                prog.update(st)
                if live and time.perf_counter() - live_last >= 0.5:
                    live_last = time.perf_counter()
                    live.progress(
                        st.time, self.end, st.step, live_last - t0, steps_run=st.step - step0
                    )
                if self.on_progress:
                    self.on_progress(st)
        except KeyboardInterrupt:
            stopped = f"interrupted at t={st.time:.6g} s"
        finally:
            flush_probes()
            prog.update(st, force=True)
            prog.close()
        wall = time.perf_counter() - t0
        if live:
            live.progress(
                st.time,
                self.end,
                st.step,
                wall,
                steps_run=st.step - step0,
                state="stopped" if stopped else "finished",
                stopped=stopped,
            )
        summary = RunSummary(
            steps=st.step,
            sim_time=st.time,
            wall_time=wall,
            n_particles=self.scene.n,
            n_excluded=st.out_position + st.out_density,
            stopped=stopped,
            outputs=n_out,
        )
        # A resumed run's wall time is this segment's alone, so its rate counts its own steps.
        run_steps = st.step - step0
        segs = segments(wall)
        walls = [sg["wall_s"] for sg in segs]
        writer.set_attrs(
            {
                "timing": {
                    **summary.as_dict(),
                    "steps_this_run": run_steps,
                    "steps_per_s": run_steps / wall if wall > 0 else 0.0,
                    "segments": segs,
                    "wall_time_all_segments": None if None in walls else sum(walls),
                },  # type: ignore[arg-type]
                "stopped": stopped or "",
            }
        )
        if stopped:
            raise RunStopped(stopped)
        # the results file was closed whole: the copy kept for a crash is no longer needed
        self.results_snapshot_path.unlink(missing_ok=True)
        return summary


def _replace_atomically(src: Path, dst: Path) -> None:
    tmp = dst.with_name(dst.name + ".tmp")
    shutil.copyfile(src, tmp)
    os.replace(tmp, dst)


def run_case(path: Path, out: Path, **kw: object) -> RunSummary:
    case = Case.model_validate_json(Path(path).read_text())
    return Runner(case, out, base_dir=Path(path).parent, **kw).run()  # type: ignore[arg-type]

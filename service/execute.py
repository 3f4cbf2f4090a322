"""Running one job: the solver in a child process, watched by its worker thread.

The child is `python -m solver run` at lower priority, with a death signal tied to its worker
(a worker killed outright takes its solver with it, so a re-queued job never runs twice).
Progress flows from the child's live files; a cancel is SIGINT (the solver stops at a step
boundary and keeps what it wrote), then SIGKILL if it does not stop.
"""

from __future__ import annotations

import ctypes
import json
import os
import signal
import subprocess
import sys
import threading
import time
from collections.abc import Callable
from pathlib import Path

from schemas.api import JobState
from service.settings import Settings
from service.store import JobStore

PR_SET_PDEATHSIG = 1


def _child_setup(nice: int) -> None:
    os.setpgrp()  # its own process group: signals reach the solver alone
    if nice:
        os.nice(nice)
    try:
        libc = ctypes.CDLL("libc.so.6", use_errno=True)
        libc.prctl(PR_SET_PDEATHSIG, signal.SIGKILL)
    except OSError:  # not Linux: the heartbeat still catches a lost worker
        pass


def read_progress(live: Path) -> dict | None:
    try:
        return json.loads((live / "progress.json").read_text())
    except (OSError, ValueError):
        return None


class DeviceSlots:
    """This host's job slots, each bound to an OpenCL device (several slots may share one)."""

    def __init__(self, devices: list[tuple[int, str]], slots: int) -> None:
        self.free = [devices[k % len(devices)] for k in range(slots)] if devices else []
        self.kinds = sorted({kind for _, kind in devices})
        self.total = len(self.free)
        self.lock = threading.Lock()

    def take(self, kind: str) -> tuple[int, str] | None:
        with self.lock:
            for k, (_, dk) in enumerate(self.free):
                if kind in ("any", dk):
                    return self.free.pop(k)
        return None

    def give(self, slot: tuple[int, str]) -> None:
        with self.lock:
            self.free.append(slot)


class JobExecutor:
    def __init__(
        self, settings: Settings, store: JobStore, slots: DeviceSlots, worker_id: str
    ) -> None:
        self.settings = settings
        self.store = store
        self.slots = slots
        self.worker_id = worker_id
        self.stopping = threading.Event()
        # puts a job back on the queue (the worker sets it to its queue's enqueue)
        self.requeue: Callable[[str], None] | None = None

    def solver_command(
        self, job_dir: Path, device: int, end_time: float, resume: bool
    ) -> list[str]:
        ck = end_time / self.settings.checkpoints_per_run
        cmd = [
            sys.executable,
            "-m",
            "solver",
            "run",
            str(job_dir / "case.json"),
            "-o",
            str(job_dir / "result.h5"),
            "-q",
            "--device",
            str(device),
            "--live-dir",
            str(job_dir / "live"),
            "--checkpoint-interval",
            f"{ck:.17g}",
        ]
        return cmd + (["--resume"] if resume else [])

    def run(self, job_id: str) -> str:
        """Run a claimed-or-claimable job to an end; returns what happened (for logs)."""
        job = self.store.get(job_id)
        if job is None or job.state != JobState.queued:
            return "skipped (not queued)"
        slot = self.slots.take(job.device_kind)
        if slot is None:
            return "no-slot"
        try:
            if not self.store.claim(job_id, self.worker_id):
                return "skipped (claimed elsewhere)"
            return self._run_claimed(job_id, slot[0], job.end_time)
        finally:
            self.slots.give(slot)

    def _run_claimed(self, job_id: str, device: int, end_time: float) -> str:
        d = self.store.job_dir(job_id)
        resume = (d / "result.ckpt.npz").is_file() and any(
            (d / f).is_file() for f in ("result.h5", "result.ckpt.h5")
        )
        cmd = self.solver_command(d, device, end_time, resume)
        log = (d / "solver.log").open("ab")
        env = dict(os.environ, PYTHONUNBUFFERED="1")
        child = subprocess.Popen(
            cmd,
            stdout=log,
            stderr=log,
            cwd=d,
            env=env,
            preexec_fn=lambda: _child_setup(self.settings.solver_nice),
        )
        log.close()
        last_event = 0.0
        cancelled = lost = False
        while True:
            try:
                rc = child.wait(timeout=self.settings.heartbeat_s)
                break
            except subprocess.TimeoutExpired:
                pass
            prog = read_progress(d / "live")
            held = self.store.beat(job_id, self.worker_id, prog)
            now = time.monotonic()
            if prog and now - last_event >= 1.0:
                self.store.progress_event(
                    job_id,
                    {
                        k: prog.get(k)
                        for k in (
                            "sim_time",
                            "end_time",
                            "fraction",
                            "steps",
                            "steps_per_s",
                            "eta_s",
                        )
                    },
                )
                last_event = now
            if not held:
                lost = True  # re-queued elsewhere after a missed heartbeat: stop ours
            if self.store.cancel_requested(job_id):
                cancelled = True
            if cancelled or lost or self.stopping.is_set():
                rc = self._stop(child, self.settings.shutdown_grace_s / 2)
                break
        prog = read_progress(d / "live")
        if prog:
            self.store.beat(job_id, self.worker_id, prog)
        if lost:
            return "lost"
        if cancelled:
            self.store.finish(job_id, self.worker_id, JobState.cancelled, "cancelled by request")
            return "cancelled"
        if self.stopping.is_set() and rc != 0:
            self.store.release(
                job_id, self.worker_id, "worker shut down; resumes from its latest checkpoint"
            )
            return "released"
        if rc == 0:
            self.store.finish(job_id, self.worker_id, JobState.succeeded, None)
            return "succeeded"
        if rc < 0:  # killed by a signal we did not send (the OOM killer, an operator)
            return self._killed(job_id, -rc)
        reason = (
            (prog or {}).get("stopped")
            or _last_error(d / "solver.log", d)
            or f"solver exited with code {rc}"
        )
        self.store.finish(job_id, self.worker_id, JobState.failed, reason)
        return "failed"

    def _killed(self, job_id: str, signum: int) -> str:
        """A solver killed from outside is retried from its checkpoint, as a lost worker's
        job is, until max_attempts starts."""
        try:
            name = signal.Signals(signum).name
        except ValueError:
            name = f"signal {signum}"
        job = self.store.get(job_id)
        attempts = job.attempts if job else self.settings.max_attempts
        why = f"the solver was killed by {name}"
        if attempts < self.settings.max_attempts and self.requeue is not None:
            if self.store.release(
                job_id, self.worker_id, f"{why}; resumes from its latest checkpoint"
            ):
                self.requeue(job_id)
            return "requeued"
        self.store.finish(
            job_id, self.worker_id, JobState.failed, f"{why}; gave up after {attempts} attempts"
        )
        return "failed"

    @staticmethod
    def _stop(child: subprocess.Popen, grace_s: float) -> int:
        try:
            os.killpg(child.pid, signal.SIGINT)
        except ProcessLookupError:
            pass
        try:
            return child.wait(timeout=grace_s)
        except subprocess.TimeoutExpired:
            os.killpg(child.pid, signal.SIGKILL)
            return child.wait()


def _last_error(log: Path, job_dir: Path) -> str | None:
    """The solver's own reason (its last 'error:' or 'stopped:' line), with the job's folder
    on this server written as 'the job's folder': a client is told what happened, not where
    the server keeps its data. None where the solver gave no reason."""
    try:
        lines = log.read_text(errors="replace").splitlines()
    except OSError:
        return None
    for line in reversed(lines):
        s = line.strip()
        if s.startswith(("error:", "stopped:")):
            return s.replace(str(job_dir.resolve()), "<job>").replace(str(job_dir), "<job>")[:500]
    return None

"""Keeping jobs alive: re-queue what a lost worker held, and supervise the embedded worker."""

from __future__ import annotations

import logging
import os
import signal
import socket
import subprocess
import sys
import threading

from schemas.api import JobState
from service.queue import JobQueue
from service.settings import Settings
from service.store import JobStore

log = logging.getLogger("flexsph.service")


def _pid_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


class Monitor:
    """Every heartbeat period: a running job whose worker is silent past the timeout, or
    whose worker on this host has died, goes back to the queue (bounded attempts). At start:
    every queued job is enqueued again (a claim makes duplicates harmless), so a restart or
    a lost queue message loses nothing."""

    def __init__(self, settings: Settings, store: JobStore, queue: JobQueue) -> None:
        self.settings, self.store, self.queue = settings, store, queue
        self.halt = threading.Event()
        self.thread = threading.Thread(target=self._loop, name="flexsph-monitor", daemon=True)
        self.host = socket.gethostname()

    def start(self) -> None:
        for job_id in self.store.ids_in_state(JobState.queued):
            self.queue.enqueue(job_id)
        self.thread.start()

    def stop(self) -> None:
        self.halt.set()
        self.thread.join(timeout=5)

    def dead_local_workers(self) -> set[str]:
        dead = set()
        for job_id in self.store.ids_in_state(JobState.running):
            job = self.store.get(job_id)
            if job is None or not job.worker:
                continue
            host, _, pid = job.worker.rpartition(":")
            if host == self.host and pid.isdigit() and not _pid_alive(int(pid)):
                dead.add(job.worker)
        return dead

    def sweep(self) -> list[str]:
        ids = self.store.requeue_stale(
            self.settings.heartbeat_timeout_s, self.settings.max_attempts, self.dead_local_workers()
        )
        for job_id in ids:
            log.warning("job %s re-queued: its worker was lost", job_id)
            self.queue.enqueue(job_id)
        return ids

    def _loop(self) -> None:
        while not self.halt.wait(self.settings.heartbeat_s):
            try:
                self.sweep()
            except Exception:  # keep watching whatever one sweep hit
                log.exception("monitor sweep failed")


class WorkerSupervisor:
    """`python -m service` runs one worker process beside the API and restarts it if it
    dies; a worker killed outright leaves its jobs to the monitor."""

    def __init__(self, settings: Settings) -> None:
        self.settings = settings
        self.halt = threading.Event()
        self.proc: subprocess.Popen | None = None
        self.lock = threading.Lock()
        self.thread = threading.Thread(target=self._loop, name="flexsph-worker-sup", daemon=True)

    def env(self) -> dict[str, str]:
        env = dict(os.environ)
        for k, v in self.settings.model_dump().items():
            if v is not None:
                env[f"FLEXSPH_{k.upper()}"] = str(v)
        env.pop("FLEXSPH_SETTINGS", None)  # everything is in the environment now
        return env

    def start(self) -> None:
        self.thread.start()

    def _spawn(self) -> subprocess.Popen:
        def setup() -> None:
            import ctypes

            try:  # the worker goes when the service goes, even if the service is killed
                ctypes.CDLL("libc.so.6").prctl(1, signal.SIGTERM)
            except OSError:
                pass

        return subprocess.Popen(
            [sys.executable, "-m", "service.worker"], env=self.env(), preexec_fn=setup
        )

    def _loop(self) -> None:
        backoff = 0.5
        while not self.halt.is_set():
            with self.lock:
                if self.halt.is_set():
                    return
                self.proc = self._spawn()
            rc = self.proc.wait()
            if self.halt.is_set():
                return
            log.warning("worker exited with %s; restarting", rc)
            self.halt.wait(backoff)
            backoff = min(backoff * 2, 10.0)

    def stop(self, timeout: float | None = None) -> None:
        """SIGTERM to the worker, SIGKILL past timeout (default: 0.7 of the shutdown grace,
        which leaves its solvers their half and the worker time to release their jobs)."""
        if timeout is None:
            timeout = 0.7 * self.settings.shutdown_grace_s
        with self.lock:
            self.halt.set()
            proc = self.proc
        if proc and proc.poll() is None:
            proc.terminate()
            try:
                proc.wait(timeout=timeout)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait()
        self.thread.join(timeout=5)

"""A real flexsph service on loopback for the tests: `python -m service` in a child process,
its own data directory and port, stopped with SIGTERM as an operator would."""

from __future__ import annotations

import json
import os
import signal
import socket
import subprocess
import sys
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import httpx

from ..conftest import ROOT, load_case_dict

# Margins for a slow, loaded machine (CI's 2 cores, or a load average of 9 on them): a
# worker that misses beats for this long is taken as lost, so it must be far above any stall
# a busy machine gives a heartbeat thread (5 s was not: a cancelled job was re-queued).
HEARTBEAT_TIMEOUT_S = 30.0
# How long a job may take to reach a state before the test calls it a fault. The jobs here run
# in seconds on an idle machine; the margin only delays a failure, never causes one.
WAIT_S = 600.0


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


class Server:
    def __init__(self, data_dir: Path, env: dict[str, str]) -> None:
        self.data_dir = data_dir
        self.port = free_port()
        self.url = f"http://127.0.0.1:{self.port}"
        self.env = {
            **os.environ,
            "FLEXSPH_DATA_DIR": str(data_dir),
            "FLEXSPH_PORT": str(self.port),
            "FLEXSPH_HEARTBEAT_S": "0.3",
            "FLEXSPH_HEARTBEAT_TIMEOUT_S": str(HEARTBEAT_TIMEOUT_S),
            **env,
        }
        self.env["PYTHONPATH"] = str(ROOT)
        self.proc: subprocess.Popen | None = None
        self.token = env.get("FLEXSPH_TOKEN")

    @property
    def headers(self) -> dict[str, str]:
        return {"Authorization": f"Bearer {self.token}"} if self.token else {}

    def client(self) -> httpx.Client:
        return httpx.Client(base_url=self.url, headers=self.headers, timeout=WAIT_S)

    def start(self) -> Server:
        log = (self.data_dir.parent / f"service-{self.port}.log").open("ab")
        self.proc = subprocess.Popen(
            [sys.executable, "-m", "service"], env=self.env, cwd=ROOT, stdout=log, stderr=log
        )
        t0 = time.time()
        while time.time() - t0 < WAIT_S:
            if self.proc.poll() is not None:
                raise RuntimeError(f"service exited with {self.proc.returncode}")
            try:
                if httpx.get(f"{self.url}/healthz", timeout=1).status_code == 200:
                    return self
            except httpx.HTTPError:
                pass
            time.sleep(0.2)
        raise RuntimeError("service did not come up")

    def stop(self) -> int:
        assert self.proc is not None
        self.proc.send_signal(signal.SIGTERM)
        try:
            return self.proc.wait(timeout=WAIT_S)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            return self.proc.wait()


@contextmanager
def running(data_dir: Path, **env: str) -> Iterator[Server]:
    s = Server(data_dir, env).start()
    try:
        yield s
    finally:
        if s.proc and s.proc.poll() is None:
            s.stop()


def small_dambreak(
    end: float = 0.3, dp: float = 0.012, precision: str = "single", name: str = "small_dambreak"
) -> dict:
    """cases/dambreak2d.json, coarse: 580 particles, 0.3 s in about 2 s on 2 PoCL cores."""
    d = load_case_dict("dambreak2d.json")
    d.update(name=name, dp=dp, time={"end": end, "output_interval": 0.05})
    d["numerics"]["precision"] = precision
    for p in d["probes"]:
        p["interval"] = 0.01
    return d


def wait_for(
    client: httpx.Client, job_id: str, states: set[str], timeout: float = WAIT_S, cond=None
) -> dict:
    t0 = time.time()
    while time.time() - t0 < timeout:
        j = client.get(f"/v1/jobs/{job_id}").json()
        if j["state"] in states and (cond is None or cond(j)):
            return j
        time.sleep(0.2)
    raise AssertionError(f"job {job_id} not in {states} after {timeout} s: {json.dumps(j)}")


def solver_pids(job_id: str) -> list[int]:
    """Solver children of a job, found by its directory in their command line."""
    out = []
    for p in Path("/proc").iterdir():
        if not p.name.isdigit():
            continue
        try:
            cmd = (p / "cmdline").read_bytes().replace(b"\0", b" ").decode(errors="replace")
        except OSError:
            continue
        if job_id in cmd and "solver" in cmd and " run " in cmd:
            out.append(int(p.name))
    return out

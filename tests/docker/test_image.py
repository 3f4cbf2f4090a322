"""The Docker image runs jobs (`make test-docker`, which docker/engine.sh prepares: an engine
and the base to build on, FLEXSPH_DOCKER_BASE). Builds the image, runs it with a token,
checks its HEALTHCHECK both ways, submits a short case and opens the result it serves, then
stops the container in the middle of a longer job and checks that the job resumes from its
checkpoint in a new container on the same volume. Skipped where no engine was prepared."""

from __future__ import annotations

import io
import json
import os
import socket
import subprocess
import time
import uuid
from collections.abc import Iterator

import h5py
import httpx
import pytest

from ..conftest import ROOT

BASE = os.environ.get("FLEXSPH_DOCKER_BASE")
pytestmark = pytest.mark.skipif(not BASE, reason="make test-docker prepares an engine")
TOKEN = "test-token"
AUTH = {"authorization": f"Bearer {TOKEN}"}


def docker(*args: str, timeout: float = 120, check: bool = True) -> subprocess.CompletedProcess:
    return subprocess.run(
        ["docker", *args], capture_output=True, text=True, timeout=timeout, check=check
    )


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture(scope="module")
def image() -> Iterator[str]:
    tag = f"flexsph-test:{uuid.uuid4().hex[:8]}"
    # the first build installs the dependencies (about a minute here); later ones reuse them
    docker("build", "-q", "--build-arg", f"BASE={BASE}", "-t", tag, str(ROOT), timeout=1800)
    yield tag
    docker("rmi", "-f", tag, check=False)


@pytest.fixture
def volume() -> Iterator[str]:
    name = f"flexsph-test-{uuid.uuid4().hex[:8]}"
    docker("volume", "create", name)
    yield name
    docker("volume", "rm", "-f", name, check=False)


class Container:
    def __init__(self, image: str, volume: str, *env: str, args: tuple[str, ...] = ()) -> None:
        self.port = free_port()
        envs = [a for e in ("FLEXSPH_TOKEN=" + TOKEN, *env) for a in ("-e", e)]
        self.id = docker(
            "run", "-d", *args, *envs, "-p", f"127.0.0.1:{self.port}:8000",
            "-v", f"{volume}:/data", image,
        ).stdout.strip()  # fmt: skip
        self.url = f"http://127.0.0.1:{self.port}"

    def get(self, path: str, **kw) -> httpx.Response:  # noqa: ANN003
        return httpx.get(self.url + path, headers=AUTH, timeout=30, **kw)

    def wait_up(self, slots: bool = True, limit: float = 180) -> dict:
        end = time.monotonic() + limit
        while time.monotonic() < end:
            try:
                h = httpx.get(self.url + "/healthz", timeout=5).json()
                if not slots or sum(h["worker_slots"].values()) > 0:
                    return h
            except (httpx.HTTPError, ValueError, KeyError):
                pass
            time.sleep(0.5)
        raise AssertionError(f"no healthy service in {limit} s:\n{self.logs()}")

    def healthcheck(self) -> int:
        return docker(
            "exec", self.id, "python", "-m", "service.healthcheck", check=False
        ).returncode

    def submit(self, case: dict) -> str:
        r = httpx.post(self.url + "/v1/jobs", headers=AUTH, json=case, timeout=120)
        assert r.status_code == 202, r.text
        return r.json()["id"]

    def job(self, job_id: str) -> dict:
        return self.get(f"/v1/jobs/{job_id}").json()

    def wait_job(self, job_id: str, done, limit: float) -> dict:  # noqa: ANN001
        end = time.monotonic() + limit
        while time.monotonic() < end:
            j = self.job(job_id)
            if done(j):
                return j
            assert j["state"] not in ("failed", "cancelled"), j
            time.sleep(0.5)
        raise AssertionError(f"job {job_id} not done in {limit} s: {j}\n{self.logs()}")

    def logs(self) -> str:
        return docker("logs", "--tail", "40", self.id, check=False).stderr

    def remove(self) -> None:
        docker("rm", "-f", self.id, check=False)


def _case(name: str, end: float, interval: float) -> dict:
    d = json.loads((ROOT / "cases" / name).read_text())
    d["time"] = {"end": end, "output_interval": interval}
    return d


def test_image_runs_a_job_and_serves_its_result(image: str, volume: str) -> None:
    """With a read-only root: everything it writes (jobs, kernel caches) is under /data."""
    c = Container(image, volume, args=("--read-only", "--tmpfs", "/tmp"))
    try:
        c.wait_up()
        assert c.healthcheck() == 0
        job = c.submit(_case("still_water2d.json", 0.05, 0.025))
        j = c.wait_job(job, lambda j: j["state"] == "succeeded", 300)
        assert j["progress"]["fraction"] == 1.0
        r = c.get(f"/v1/jobs/{job}/result")
        assert r.status_code == 200
        with h5py.File(io.BytesIO(r.content), "r") as f:
            assert f["VTKHDF/Steps"].attrs["NSteps"] == 3  # t = 0, 0.025, 0.05
    finally:
        c.remove()


def test_healthcheck_fails_without_a_worker_slot(image: str, volume: str) -> None:
    c = Container(image, volume, "FLEXSPH_WORKERS=0")
    try:
        c.wait_up(slots=False)
        time.sleep(2)  # the worker has reported its (zero) slots
        assert c.healthcheck() == 1
    finally:
        c.remove()


def test_a_stopped_container_s_job_resumes_in_the_next(image: str, volume: str) -> None:
    """docker stop (SIGTERM, SIGKILL after 10 s) in the middle of a job: the service is
    gone before the kill (its grace is 8 s in the image), the solver writes a checkpoint, and
    a new container on the same volume finishes the job from there (attempt 2; the solver's
    log says where it resumed)."""
    a = Container(image, volume)
    try:
        a.wait_up()
        job = a.submit(_case("dambreak2d.json", 0.3, 0.05))
        a.wait_job(job, lambda j: j["progress"]["fraction"] > 0.3, 600)
        t0 = time.monotonic()
        docker("stop", a.id, timeout=60)
        stopped = time.monotonic() - t0
        code = docker("inspect", "-f", "{{.State.ExitCode}}", a.id).stdout.strip()
        assert code != "137", f"killed by docker stop after {stopped:.1f} s:\n{a.logs()}"
    finally:
        a.remove()
    b = Container(image, volume)
    try:
        b.wait_up()
        j = b.wait_job(job, lambda j: j["state"] == "succeeded", 900)
        assert j["attempts"] == 2, j
        log = docker("exec", b.id, "cat", f"/data/jobs/{job}/solver.log").stdout
        assert "resuming at t = " in log, log
        r = b.get(f"/v1/jobs/{job}/result")
        with h5py.File(io.BytesIO(r.content), "r") as f:
            assert f["VTKHDF/Steps"].attrs["NSteps"] == 7  # t = 0, 0.05, ..., 0.3
    finally:
        b.remove()

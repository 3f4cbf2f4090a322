"""Servers the multi-host tests need, each started on a free loopback port for one test:
Redis (Debian's redis-server) and PostgreSQL (Debian's postgresql: initdb and postgres in a
throw-away cluster). Missing: the test is skipped here and fails under CI, where .ci/run
installs both."""

from __future__ import annotations

import glob
import os
import shutil
import subprocess
import tempfile
import time
from collections.abc import Iterator

import pytest

from .service_util import free_port


def _missing(what: str) -> None:
    if os.environ.get("CI"):
        pytest.fail(f"{what} is missing; .ci/run installs it")
    pytest.skip(f"{what} not installed")


@pytest.fixture
def redis_url(tmp_path) -> Iterator[str]:
    exe = shutil.which("redis-server")
    if exe is None:
        _missing("redis-server (apt-get install redis-server)")
    port = free_port()
    proc = subprocess.Popen(
        [exe, "--port", str(port), "--bind", "127.0.0.1", "--save", "", "--appendonly", "no"]
        + ["--dir", str(tmp_path)],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    import redis

    t0 = time.time()
    while time.time() - t0 < 20:
        try:
            redis.Redis(port=port).ping()
            break
        except redis.ConnectionError:
            time.sleep(0.1)
    yield f"redis://127.0.0.1:{port}/0"
    proc.terminate()
    proc.wait()


def _pg_bin(name: str) -> str | None:
    found = shutil.which(name) or sorted(glob.glob(f"/usr/lib/postgresql/*/bin/{name}"))
    return found if isinstance(found, str) else (found[-1] if found else None)


@pytest.fixture
def postgres_url() -> Iterator[str]:
    """A PostgreSQL cluster of its own (trust on loopback), database flexsph. As root it
    runs as the postgres user, which PostgreSQL requires."""
    initdb, postgres = _pg_bin("initdb"), _pg_bin("postgres")
    if not (initdb and postgres):
        _missing("PostgreSQL (apt-get install postgresql)")
    as_user: list[str] = []
    d = tempfile.mkdtemp(prefix="flexsph-pg-")
    if os.geteuid() == 0:
        as_user = ["runuser", "-u", "postgres", "--"]
        shutil.chown(d, "postgres")
    data = os.path.join(d, "data")
    run = {"stdout": subprocess.DEVNULL, "stderr": subprocess.STDOUT}
    subprocess.run(
        [*as_user, initdb, "-D", data, "-U", "postgres", "--auth=trust", "-E", "UTF8"],
        check=True,
        **run,
    )
    port = free_port()
    proc = subprocess.Popen(
        [*as_user, postgres, "-D", data, "-k", d, "-h", "127.0.0.1", "-p", str(port)], **run
    )
    import psycopg

    t0, url = time.time(), f"host=127.0.0.1 port={port} user=postgres dbname=postgres"
    while True:
        try:
            with psycopg.connect(url, autocommit=True) as c:
                c.execute("CREATE DATABASE flexsph")
            break
        except psycopg.OperationalError:
            if time.time() - t0 > 60 or proc.poll() is not None:
                raise
            time.sleep(0.2)
    yield f"postgresql+psycopg://postgres@127.0.0.1:{port}/flexsph"
    proc.terminate()
    proc.wait()
    shutil.rmtree(d, ignore_errors=True)

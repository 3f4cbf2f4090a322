"""Several hosts: the jobs table in PostgreSQL (FLEXSPH_DATABASE_URL), the queue in Redis,
an API that does not compute and two worker processes on one data directory (the shared
filesystem of a multi-host set-up). A worker SIGKILLed mid-job loses nothing: its job
resumes on the other worker from its checkpoint, and every job ends succeeded."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
from pathlib import Path

import sqlalchemy as sa

from ..conftest import ROOT
from .service_util import running, small_dambreak, wait_for


def _worker(env: dict[str, str], log: Path) -> subprocess.Popen:
    return subprocess.Popen(
        [sys.executable, "-m", "service.worker"],
        env=env,
        cwd=ROOT,
        stdout=log.open("ab"),
        stderr=subprocess.STDOUT,
    )


def test_two_workers_on_postgres_and_redis_lose_nothing(
    tmp_path, postgres_url: str, redis_url: str
) -> None:
    data = tmp_path / "data"
    shared = {
        "FLEXSPH_DATABASE_URL": postgres_url,
        "FLEXSPH_QUEUE": "redis",
        "FLEXSPH_REDIS_URL": redis_url,
    }
    with running(data, FLEXSPH_EMBEDDED_WORKER="false", **shared) as s, s.client() as c:
        env = {**s.env, "FLEXSPH_WORKERS": "1"}
        workers = [_worker(env, tmp_path / f"worker{k}.log") for k in range(2)]
        try:
            cases = [small_dambreak(end=0.5, dp=0.006, name=f"host{k}") for k in range(4)]
            ids = [c.post("/v1/jobs", json=d).json()["id"] for d in cases]
            # the first job to run a third of the way past a checkpoint: kill its worker
            ck = {i: data / "jobs" / i / "result.ckpt.npz" for i in ids}
            j = wait_for(
                c,
                ids[0],
                {"running"},
                cond=lambda j: ck[j["id"]].exists() and j["progress"]["fraction"] > 0.3,
            )
            pid = int(j["worker"].rpartition(":")[2])
            victim = next(w for w in workers if w.pid == pid)
            victim.send_signal(signal.SIGKILL)
            victim.wait()
            done = [wait_for(c, i, {"succeeded", "failed", "cancelled"}) for i in ids]
        finally:
            for w in workers:
                if w.poll() is None:
                    w.terminate()
                    w.wait(timeout=60)
    assert [d["state"] for d in done] == ["succeeded"] * 4, done
    killed = done[0]
    assert killed["attempts"] == 2 and killed["worker"] != j["worker"], killed
    log = (data / "jobs" / ids[0] / "solver.log").read_text()
    assert "resuming at t = " in log, log
    # the rows are in PostgreSQL, not in an SQLite file beside the data
    assert not (data / "jobs.db").exists()
    eng = sa.create_engine(postgres_url)
    with eng.connect() as conn:
        rows = conn.execute(sa.text("SELECT id, state FROM jobs")).fetchall()
    eng.dispose()
    assert sorted(rows) == sorted((i, "succeeded") for i in ids)
    assert os.path.isdir(data / "jobs" / ids[0])

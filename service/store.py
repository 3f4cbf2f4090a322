"""The jobs table: the service's source of truth (SQLite in the data directory).

Every state change is one conditional UPDATE, so two processes (the API, several workers) can
race for a job and exactly one wins. Events (state changes, progress) are rows with a global
sequence number, which is what Server-Sent Events resume from (Last-Event-ID).
"""

from __future__ import annotations

import json
import secrets
import shutil
import sqlite3
import time
from collections.abc import Collection, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from schemas.api import TERMINAL, JobState

SCHEMA = """
CREATE TABLE IF NOT EXISTS jobs (
    id TEXT PRIMARY KEY,
    name TEXT NOT NULL,
    state TEXT NOT NULL,
    device_kind TEXT NOT NULL DEFAULT 'any',
    particles INTEGER NOT NULL DEFAULT 0,
    end_time REAL NOT NULL,
    created REAL NOT NULL,
    started REAL,
    finished REAL,
    heartbeat REAL,
    worker TEXT,
    attempts INTEGER NOT NULL DEFAULT 0,
    cancel_requested INTEGER NOT NULL DEFAULT 0,
    error TEXT,
    sim_time REAL NOT NULL DEFAULT 0,
    fraction REAL NOT NULL DEFAULT 0,
    steps INTEGER NOT NULL DEFAULT 0,
    steps_per_s REAL NOT NULL DEFAULT 0,
    eta_s REAL
);
CREATE INDEX IF NOT EXISTS jobs_state ON jobs(state, created);
CREATE TABLE IF NOT EXISTS events (
    seq INTEGER PRIMARY KEY AUTOINCREMENT,
    job_id TEXT NOT NULL,
    type TEXT NOT NULL,
    data TEXT NOT NULL,
    created REAL NOT NULL
);
CREATE INDEX IF NOT EXISTS events_job ON events(job_id, seq);
CREATE TABLE IF NOT EXISTS workers (
    id TEXT PRIMARY KEY,
    kinds TEXT NOT NULL,
    slots INTEGER NOT NULL,
    seen REAL NOT NULL
);
"""

ID_CHARS = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789-_"


def new_job_id() -> str:
    return secrets.token_urlsafe(16)  # 128 random bits


def is_job_id(s: str) -> bool:
    return 16 <= len(s) <= 64 and all(c in ID_CHARS for c in s)


@dataclass(frozen=True)
class JobRow:
    id: str
    name: str
    state: JobState
    device_kind: str
    particles: int
    end_time: float
    created: float
    started: float | None
    finished: float | None
    heartbeat: float | None
    worker: str | None
    attempts: int
    cancel_requested: bool
    error: str | None
    sim_time: float
    fraction: float
    steps: int
    steps_per_s: float
    eta_s: float | None

    @staticmethod
    def of(r: sqlite3.Row) -> JobRow:
        d = dict(r)
        d["state"] = JobState(d["state"])
        d["cancel_requested"] = bool(d["cancel_requested"])
        return JobRow(**d)


class JobStore:
    def __init__(self, data_dir: Path) -> None:
        self.data_dir = Path(data_dir)
        self.jobs_dir = self.data_dir / "jobs"
        self.jobs_dir.mkdir(parents=True, exist_ok=True)
        self.path = self.data_dir / "jobs.db"
        with self._db() as db:
            db.execute("PRAGMA journal_mode=WAL")  # kept in the file: set once
            db.executescript(SCHEMA)
        # One connection held open for the store's life keeps the WAL's -wal and -shm files
        # in place: SQLite removes them when its last connection closes, and a reader that
        # must create them again cannot on a full disk (/healthz and every GET failed there).
        self._keeper = sqlite3.connect(self.path, check_same_thread=False)
        self._keeper.execute("SELECT 1 FROM jobs LIMIT 1").fetchall()

    @contextmanager
    def _db(self) -> Iterator[sqlite3.Connection]:
        # A connection per operation: safe across threads and processes; WAL lets readers
        # (SSE streams, GET) run beside the writers.
        db = sqlite3.connect(self.path, timeout=30, isolation_level=None)
        db.row_factory = sqlite3.Row
        try:
            db.execute("PRAGMA busy_timeout=30000")
            yield db
        finally:
            db.close()

    def job_dir(self, job_id: str) -> Path:
        if not is_job_id(job_id):  # ids come from new_job_id; never build paths from input
            raise ValueError("not a job id")
        return self.jobs_dir / job_id

    # ----------------------------------------------------------------- events
    @staticmethod
    def _event(db: sqlite3.Connection, job_id: str, typ: str, data: dict[str, Any]) -> None:
        db.execute(
            "INSERT INTO events(job_id, type, data, created) VALUES (?, ?, ?, ?)",
            (job_id, typ, json.dumps(data), time.time()),
        )

    def events_after(self, job_id: str, seq: int, limit: int = 500) -> list[tuple[int, str, str]]:
        with self._db() as db:
            rows = db.execute(
                "SELECT seq, type, data FROM events WHERE job_id=? AND seq>? ORDER BY seq LIMIT ?",
                (job_id, seq, limit),
            ).fetchall()
        return [(r["seq"], r["type"], r["data"]) for r in rows]

    def _state_event(self, db: sqlite3.Connection, job_id: str) -> None:
        r = db.execute("SELECT state, error, attempts FROM jobs WHERE id=?", (job_id,)).fetchone()
        if r is not None:
            self._event(
                db,
                job_id,
                "state",
                {"state": r["state"], "error": r["error"], "attempts": r["attempts"]},
            )

    # ----------------------------------------------------------------- jobs
    def create(
        self,
        job_id: str,
        name: str,
        case_json: str,
        end_time: float,
        particles: int,
        device_kind: str,
    ) -> JobRow:
        d = self.job_dir(job_id)
        d.mkdir(parents=True)
        try:
            tmp = d / "case.json.tmp"
            tmp.write_text(case_json)
            tmp.replace(d / "case.json")
            with self._db() as db:
                db.execute(
                    "INSERT INTO jobs(id, name, state, device_kind, particles, end_time, "
                    "created) VALUES (?, ?, 'queued', ?, ?, ?, ?)",
                    (job_id, name, device_kind, particles, end_time, time.time()),
                )
                self._state_event(db, job_id)
        except BaseException:
            shutil.rmtree(d, ignore_errors=True)  # a job that was not created leaves no folder
            raise
        job = self.get(job_id)
        assert job is not None
        return job

    def get(self, job_id: str) -> JobRow | None:
        with self._db() as db:
            r = db.execute("SELECT * FROM jobs WHERE id=?", (job_id,)).fetchone()
        return JobRow.of(r) if r else None

    def list(self, state: JobState | None, limit: int, offset: int) -> tuple[list[JobRow], int]:
        where, args = ("WHERE state=?", [state.value]) if state else ("", [])
        with self._db() as db:
            total = db.execute(f"SELECT COUNT(*) FROM jobs {where}", args).fetchone()[0]
            rows = db.execute(
                f"SELECT * FROM jobs {where} ORDER BY created, id LIMIT ? OFFSET ?",
                [*args, limit, offset],
            ).fetchall()
        return [JobRow.of(r) for r in rows], int(total)

    def counts(self) -> dict[str, int]:
        with self._db() as db:
            rows = db.execute("SELECT state, COUNT(*) AS n FROM jobs GROUP BY state").fetchall()
        return {r["state"]: int(r["n"]) for r in rows}

    def ids_in_state(self, state: JobState) -> list[str]:
        with self._db() as db:
            rows = db.execute(
                "SELECT id FROM jobs WHERE state=? ORDER BY created", (state.value,)
            ).fetchall()
        return [r["id"] for r in rows]

    def claim(self, job_id: str, worker: str) -> bool:
        """queued -> running for this worker; False if someone else has it or it ended."""
        now = time.time()
        with self._db() as db:
            cur = db.execute(
                "UPDATE jobs SET state='running', worker=?, heartbeat=?, attempts=attempts+1, "
                "started=COALESCE(started, ?), error=NULL WHERE id=? AND state='queued' "
                "AND cancel_requested=0",
                (worker, now, now, job_id),
            )
            if cur.rowcount == 1:
                self._state_event(db, job_id)
            return cur.rowcount == 1

    def beat(self, job_id: str, worker: str, progress: dict[str, Any] | None) -> bool:
        """Heartbeat (and progress) from the worker that holds the job. False if it no longer
        holds it (re-queued elsewhere), so that worker stops its child."""
        now = time.time()
        with self._db() as db:
            if progress:
                cur = db.execute(
                    "UPDATE jobs SET heartbeat=?, sim_time=?, fraction=?, steps=?, "
                    "steps_per_s=?, eta_s=? WHERE id=? AND state='running' AND worker=?",
                    (
                        now,
                        progress["sim_time"],
                        progress["fraction"],
                        progress["steps"],
                        progress["steps_per_s"],
                        progress["eta_s"],
                        job_id,
                        worker,
                    ),
                )
            else:
                cur = db.execute(
                    "UPDATE jobs SET heartbeat=? WHERE id=? AND state='running' AND worker=?",
                    (now, job_id, worker),
                )
            return cur.rowcount == 1

    def progress_event(self, job_id: str, progress: dict[str, Any]) -> None:
        with self._db() as db:
            self._event(db, job_id, "progress", progress)

    def cancel_requested(self, job_id: str) -> bool:
        with self._db() as db:
            r = db.execute("SELECT cancel_requested FROM jobs WHERE id=?", (job_id,)).fetchone()
        return bool(r and r[0])

    def finish(self, job_id: str, worker: str, state: JobState, error: str | None) -> bool:
        assert state in TERMINAL
        now = time.time()
        with self._db() as db:
            cur = db.execute(
                "UPDATE jobs SET state=?, error=?, finished=?, eta_s=NULL "
                "WHERE id=? AND state='running' AND worker=?",
                (state.value, error, now, job_id, worker),
            )
            if cur.rowcount == 1:
                if state == JobState.succeeded:
                    db.execute("UPDATE jobs SET fraction=1 WHERE id=?", (job_id,))
                self._state_event(db, job_id)
            return cur.rowcount == 1

    def release(self, job_id: str, worker: str, reason: str) -> bool:
        """running -> queued by its own worker (shutting down): another start resumes it."""
        with self._db() as db:
            cur = db.execute(
                "UPDATE jobs SET state='queued', worker=NULL, error=? WHERE id=? "
                "AND state='running' AND worker=?",
                (reason, job_id, worker),
            )
            if cur.rowcount == 1:
                self._state_event(db, job_id)
            return cur.rowcount == 1

    def request_cancel(self, job_id: str) -> JobRow | None:
        """A queued job is cancelled at once; a running one when its worker has stopped it."""
        now = time.time()
        with self._db() as db:
            cur = db.execute(
                "UPDATE jobs SET state='cancelled', finished=?, cancel_requested=1 "
                "WHERE id=? AND state='queued'",
                (now, job_id),
            )
            if cur.rowcount == 1:
                self._state_event(db, job_id)
            else:
                db.execute(
                    "UPDATE jobs SET cancel_requested=1 WHERE id=? AND state='running'", (job_id,)
                )
        return self.get(job_id)

    def requeue_stale(
        self, timeout_s: float, max_attempts: int, dead_workers: Collection[str] = ()
    ) -> list[str]:
        """Running jobs whose worker went silent (or is known dead): back to the queue, or
        failed after max_attempts starts. Returns the ids to enqueue again."""
        now = time.time()
        out = []
        with self._db() as db:
            rows = db.execute(
                "SELECT id, worker, heartbeat, attempts, cancel_requested "
                "FROM jobs WHERE state='running'"
            ).fetchall()
            for r in rows:
                stale = r["heartbeat"] is None or now - r["heartbeat"] > timeout_s
                if not (stale or r["worker"] in dead_workers):
                    continue
                why = f"worker {r['worker']} lost (no heartbeat for {timeout_s:g} s)"
                if r["cancel_requested"]:
                    new, err = "cancelled", why
                elif r["attempts"] >= max_attempts:
                    new, err = "failed", f"{why}; gave up after {r['attempts']} attempts"
                else:
                    new, err = "queued", why
                cur = db.execute(
                    "UPDATE jobs SET state=?, worker=NULL, error=?, finished=? WHERE id=? AND "
                    "state='running' AND worker IS ?",
                    (new, err, now if new != "queued" else None, r["id"], r["worker"]),
                )
                if cur.rowcount == 1:
                    self._state_event(db, r["id"])
                    if new == "queued":
                        out.append(r["id"])
        return out

    def delete(self, job_id: str) -> bool:
        with self._db() as db:
            cur = db.execute(
                "DELETE FROM jobs WHERE id=? AND state IN ('succeeded', 'failed', 'cancelled')",
                (job_id,),
            )
            if cur.rowcount != 1:
                return False
            db.execute("DELETE FROM events WHERE job_id=?", (job_id,))
        shutil.rmtree(self.job_dir(job_id), ignore_errors=True)
        return True

    # ----------------------------------------------------------------- workers
    def worker_seen(self, worker: str, kinds: list[str], slots: int) -> None:
        with self._db() as db:
            db.execute(
                "INSERT INTO workers(id, kinds, slots, seen) VALUES (?, ?, ?, ?) "
                "ON CONFLICT(id) DO UPDATE SET kinds=excluded.kinds, "
                "slots=excluded.slots, seen=excluded.seen",
                (worker, ",".join(kinds), slots, time.time()),
            )

    def worker_gone(self, worker: str) -> None:
        with self._db() as db:
            db.execute("DELETE FROM workers WHERE id=?", (worker,))

    def live_slots(self, within_s: float) -> dict[str, int]:
        """Slots of the workers seen within the last within_s seconds, per device kind."""
        with self._db() as db:
            rows = db.execute(
                "SELECT kinds, slots FROM workers WHERE seen>? AND slots>0",
                (time.time() - within_s,),
            ).fetchall()
        out: dict[str, int] = {}
        for r in rows:
            for k in r["kinds"].split(","):
                if k:
                    out[k] = out.get(k, 0) + int(r["slots"])
        return out

"""The work queue: huey, with SQLite storage on one machine or Redis across hosts.

The jobs table stays the source of truth: a queue message only says "job X may be runnable";
a worker claims the job in the table before it runs it, so a message delivered twice (after a
restart re-enqueues the queued jobs, say) runs nothing twice.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

from huey import Huey, RedisHuey, SqliteHuey

from service.settings import Settings

QUEUE_NAME = "flexsph-jobs"
RETRY_DELAY_S = 2.0


@dataclass
class JobQueue:
    huey: Huey
    # Set in a worker process: runs one job, returns "no-slot" when no device here suits it.
    runner: Callable[[str], str] | None = None
    _task: object = field(default=None, repr=False)

    def enqueue(self, job_id: str, delay: float | None = None) -> None:
        if delay:
            self._task.schedule(args=(job_id,), delay=delay)  # type: ignore[attr-defined]
        else:
            self._task(job_id)  # type: ignore[operator]


def make_queue(settings: Settings) -> JobQueue:
    if settings.queue == "redis":
        huey: Huey = RedisHuey(QUEUE_NAME, url=settings.redis_url)
    else:
        settings.data_dir.mkdir(parents=True, exist_ok=True)
        huey = SqliteHuey(QUEUE_NAME, filename=str(settings.data_dir / "queue.db"))
    q = JobQueue(huey=huey)

    @huey.task(name="flexsph.run_job")
    def run_job(job_id: str) -> None:
        if q.runner is None:
            raise RuntimeError("run_job executed outside a flexsph worker")
        if q.runner(job_id) == "no-slot":
            # every slot here is busy or of another device kind: let another host (or a
            # later moment) take it
            q.enqueue(job_id, delay=RETRY_DELAY_S)

    q._task = run_job
    return q

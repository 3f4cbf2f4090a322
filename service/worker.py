"""`python -m service.worker`: a worker host. Runs `workers` jobs at once (default one per
OpenCL device) from the queue the settings name, and says it is alive in the jobs table."""

from __future__ import annotations

import logging
import os
import signal
import socket
import sys
import threading

from service.execute import DeviceSlots, JobExecutor
from service.queue import make_queue
from service.settings import Settings
from service.store import JobStore

log = logging.getLogger("flexsph.worker")


def local_devices() -> list[tuple[int, str]]:
    from solver.device.opencl import list_devices

    def kind(k: str) -> str:
        k = k.upper()
        return "gpu" if "GPU" in k else "cpu" if "CPU" in k else "other"

    return [(d.index, kind(d.kind)) for d in list_devices()]


def main() -> int:
    logging.basicConfig(level=logging.INFO, format="%(asctime)s worker %(message)s")
    settings = Settings()
    store = JobStore(settings.data_dir, settings.database_url)
    devices = local_devices()
    n = settings.workers if settings.workers is not None else len(devices)
    worker_id = f"{socket.gethostname()}:{os.getpid()}"
    slots = DeviceSlots(devices, n)
    ex = JobExecutor(settings, store, slots, worker_id)
    q = make_queue(settings)
    q.runner = ex.run
    ex.requeue = q.enqueue
    kinds = slots.kinds
    store.worker_seen(worker_id, kinds, n)
    stop = threading.Event()

    def alive() -> None:
        # a failed beat (a full disk, a locked database) is logged and the next one tried:
        # a liveness thread that died would leave the worker offering no device for good
        while not stop.wait(settings.heartbeat_s):
            try:
                store.worker_seen(worker_id, kinds, n)
            except Exception:  # noqa: BLE001
                log.exception("%s: could not record that it is alive", worker_id)

    threading.Thread(target=alive, daemon=True).start()
    log.info("%s: %d slot(s) on %s, queue %s", worker_id, n, devices, settings.queue)
    if n == 0:
        signal.sigwait({signal.SIGINT, signal.SIGTERM})
        store.worker_gone(worker_id)
        return 0
    consumer = q.huey.create_consumer(
        workers=n,
        worker_type="thread",
        periodic=False,
        initial_delay=0.1,
        max_delay=0.5,
        backoff=1.1,
    )

    def on_term(signum: int, frame: object) -> None:
        # stop our solver children cleanly; their jobs go back to the queue and resume
        ex.stopping.set()
        consumer.stop(graceful=True)
        stop.set()

    consumer.start()
    # after start(), which installs huey's own handlers: ours stop the solver children first
    signal.signal(signal.SIGTERM, on_term)
    signal.signal(signal.SIGINT, on_term)
    while not stop.wait(0.5):
        pass
    store.worker_gone(worker_id)
    log.info("%s: stopped", worker_id)
    return 0


if __name__ == "__main__":
    sys.exit(main())

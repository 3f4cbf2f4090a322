"""`python -m service.healthcheck`: exit 0 while the local service answers /healthz and some
worker offers a device slot, 1 otherwise (the image's HEALTHCHECK). A service whose workers
offer nothing (no OpenCL device, a dead worker) cannot run a job, so it is not healthy."""

from __future__ import annotations

import json
import sys
import urllib.request

from service.settings import Settings


def main() -> int:
    s = Settings()
    host = "127.0.0.1" if s.host in ("0.0.0.0", "::", "") else s.host
    try:
        with urllib.request.urlopen(f"http://{host}:{s.port}/healthz", timeout=4) as r:
            health = json.load(r)
    except (OSError, ValueError) as e:
        print(f"unhealthy: /healthz did not answer ({e})")
        return 1
    slots = sum((health.get("worker_slots") or {}).values())
    if slots <= 0:
        print("unhealthy: no worker offers a device")
        return 1
    print(f"healthy: {slots} worker slot(s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())

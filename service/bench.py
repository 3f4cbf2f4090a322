"""`make bench-service`: how responsive the API stays while the solver keeps the cores busy.

Starts `python -m service` on a free loopback port with its own data directory, then N client
threads each submit a small job and poll GET /v1/jobs/{id} for D seconds. Reports
requests/s and p50/p99 latency, first with the cores idle (jobs held back), then busy.
"""

from __future__ import annotations

import argparse
import json
import os
import signal
import socket
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

import httpx
import numpy as np

ROOT = Path(__file__).resolve().parent.parent


def _port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def _case(end: float) -> dict:
    d = json.loads((ROOT / "cases" / "dambreak2d.json").read_text())
    d.update(name="bench", dp=0.006, time={"end": end, "output_interval": 0.05})
    for p in d["probes"]:
        p["interval"] = 0.01
    return d


def _poll(url: str, ids: list[str], seconds: float, lat: list[float]) -> None:
    with httpx.Client(base_url=url, timeout=30) as c:
        t_end = time.perf_counter() + seconds
        k = 0
        while time.perf_counter() < t_end:
            t0 = time.perf_counter()
            r = c.get(f"/v1/jobs/{ids[k % len(ids)]}")
            lat.append(time.perf_counter() - t0)
            r.raise_for_status()
            k += 1


def _phase(url: str, ids: list[str], clients: int, seconds: float) -> dict[str, float]:
    lats: list[list[float]] = [[] for _ in range(clients)]
    th = [threading.Thread(target=_poll, args=(url, ids, seconds, lats[i])) for i in range(clients)]
    t0 = time.perf_counter()
    for t in th:
        t.start()
    for t in th:
        t.join()
    wall = time.perf_counter() - t0
    all_l = np.concatenate([np.asarray(x) for x in lats])
    return {
        "requests": int(all_l.size),
        "rps": all_l.size / wall,
        "p50_ms": 1e3 * float(np.percentile(all_l, 50)),
        "p99_ms": 1e3 * float(np.percentile(all_l, 99)),
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--clients", type=int, default=16)
    ap.add_argument("--seconds", type=float, default=20.0)
    ap.add_argument("--workers", type=int, default=2, help="jobs running at once")
    a = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        port = _port()
        url = f"http://127.0.0.1:{port}"
        env = {
            **os.environ,
            "FLEXSPH_DATA_DIR": tmp,
            "FLEXSPH_PORT": str(port),
            "FLEXSPH_WORKERS": str(a.workers),
            "PYTHONPATH": str(ROOT),
        }
        proc = subprocess.Popen(
            [sys.executable, "-m", "service"],
            env=env,
            cwd=ROOT,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
        )
        try:
            for _ in range(300):
                try:
                    if httpx.get(f"{url}/healthz", timeout=1).status_code == 200:
                        break
                except httpx.HTTPError:
                    time.sleep(0.2)
            with httpx.Client(base_url=url, timeout=60) as c:
                probe = c.post("/v1/jobs", json=_case(0.05)).json()["id"]
                while c.get(f"/v1/jobs/{probe}").json()["state"] != "succeeded":
                    time.sleep(0.2)
                idle = _phase(url, [probe], a.clients, a.seconds / 2)
                ids = [c.post("/v1/jobs", json=_case(5.0)).json()["id"] for _ in range(a.clients)]
                t0 = time.time()
                while (
                    sum(c.get(f"/v1/jobs/{i}").json()["state"] == "running" for i in ids)
                    < a.workers
                    and time.time() - t0 < 60
                ):
                    time.sleep(0.2)
                load0 = os.getloadavg()[0]
                busy = _phase(url, ids, a.clients, a.seconds)
                running = sum(c.get(f"/v1/jobs/{i}").json()["state"] == "running" for i in ids)
                for i in ids:
                    c.post(f"/v1/jobs/{i}:cancel")
        finally:
            proc.send_signal(signal.SIGTERM)
            proc.wait(timeout=120)
    print(
        f"GET /v1/jobs/{{id}}, {a.clients} clients, {os.cpu_count()} cores, "
        f"{a.workers} solver job(s) at nice 10 while busy (load {load0:.1f}, "
        f"{running} running at the end)"
    )
    print("| phase | requests | req/s | p50 ms | p99 ms |")
    print("|---|---|---|---|---|")
    for name, r in (("idle", idle), ("busy", busy)):
        print(
            f"| {name} | {r['requests']} | {r['rps']:.0f} | {r['p50_ms']:.1f} | {r['p99_ms']:.1f} |"
        )


if __name__ == "__main__":
    main()

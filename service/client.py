"""A Python client of the flexsph service, on its documented routes only (service/openapi.json):
submit, list, follow, read probes, fetch results, cancel. The command line is
service/client_cli.py (`python -m service.client`, or `flexsph-client`).

    from service.client import Client
    c = Client("http://127.0.0.1:8000", token=None)
    ids = [c.submit(case)["id"] for case in variants]          # a sweep
    jobs = [c.wait(i) for i in ids]
    tips = [c.probe(i, "plate_tip") for i in ids]              # {"time": [...], ...}
"""

from __future__ import annotations

import json
import os
import time
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import httpx

TERMINAL = ("succeeded", "failed", "cancelled")
DEFAULT_URL = "http://127.0.0.1:8000"


class ServiceError(Exception):
    """The service refused or failed a request: its problem+json, as the message."""

    def __init__(self, status: int, title: str, detail: str | None, fields: list[str]) -> None:
        self.status, self.title, self.detail, self.fields = status, title, detail, fields
        lines = [f"{title}" + (f": {detail}" if detail else "")]
        lines += [f"  {f}" for f in fields]
        super().__init__("\n".join(lines))

    @property
    def invalid_input(self) -> bool:
        """The case or the request was refused (4xx), not the service failing."""
        return 400 <= self.status < 500


def _raise_for(r: httpx.Response) -> None:
    if r.status_code < 400:
        return
    try:
        p = r.json()
    except ValueError:
        raise ServiceError(r.status_code, f"HTTP {r.status_code}", r.text[:300], []) from None
    fields = [f"{e.get('field')}: {e.get('rule')}" for e in p.get("errors") or []]
    raise ServiceError(
        r.status_code, p.get("title", f"HTTP {r.status_code}"), p.get("detail"), fields
    )


class Client:
    """url and token default to FLEXSPH_URL and FLEXSPH_TOKEN (then loopback, no token)."""

    def __init__(
        self, url: str | None = None, token: str | None = None, timeout: float = 60
    ) -> None:
        self.url = (url or os.environ.get("FLEXSPH_URL") or DEFAULT_URL).rstrip("/")
        token = token if token is not None else os.environ.get("FLEXSPH_TOKEN")
        headers = {"Authorization": f"Bearer {token}"} if token else {}
        self.http = httpx.Client(base_url=self.url, headers=headers, timeout=timeout)

    def close(self) -> None:
        self.http.close()

    def __enter__(self) -> Client:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def _json(self, method: str, path: str, **kw: Any) -> Any:
        r = self.http.request(method, path, **kw)
        _raise_for(r)
        return r.json() if r.content else None

    # ------------------------------------------------------------------ jobs
    def validate(self, case: dict[str, Any]) -> dict[str, Any]:
        """The service's check of a case (counts, estimates), or ServiceError naming fields."""
        return self._json("POST", "/v1/cases:validate", json=case)

    def submit(self, case: dict[str, Any], device_kind: str = "any") -> dict[str, Any]:
        return self._json("POST", "/v1/jobs", json=case, params={"device_kind": device_kind})

    def job(self, job_id: str) -> dict[str, Any]:
        return self._json("GET", f"/v1/jobs/{job_id}")

    def jobs(self, state: str | None = None) -> list[dict[str, Any]]:
        """Every job (all pages), oldest first."""
        out: list[dict[str, Any]] = []
        params: dict[str, Any] = {"limit": 200, "offset": 0}
        if state:
            params["state"] = state
        while True:
            page = self._json("GET", "/v1/jobs", params=params)
            out += page["items"]
            if not page.get("next"):
                return out
            params["offset"] += params["limit"]

    def cancel(self, job_id: str) -> dict[str, Any]:
        return self._json("POST", f"/v1/jobs/{job_id}:cancel")

    def events(self, job_id: str, last_id: int = 0) -> Iterator[tuple[str, dict[str, Any]]]:
        """The job's Server-Sent Events (type, data) until its final state, resumed from
        last_id; the stream ends when the job does."""
        headers = {"Last-Event-ID": str(last_id)} if last_id else {}
        with self.http.stream(
            "GET", f"/v1/jobs/{job_id}/events", headers=headers, timeout=None
        ) as r:
            if r.status_code >= 400:
                r.read()
                _raise_for(r)
            typ, data = "message", []
            for line in r.iter_lines():
                if line == "":
                    if data:
                        yield typ, json.loads("\n".join(data))
                    typ, data = "message", []
                elif line.startswith("event:"):
                    typ = line[6:].strip()
                elif line.startswith("data:"):
                    data.append(line[5:].strip())

    def wait(
        self,
        job_id: str,
        on_event: Callable[[str, dict[str, Any]], None] | None = None,
        poll_s: float = 1.0,
    ) -> dict[str, Any]:
        """Follow a job to its end (its events; polling where the stream breaks or the
        service holds no more streams) and return it as it ended."""
        while True:
            try:
                for typ, data in self.events(job_id):
                    if on_event:
                        on_event(typ, data)
            except (httpx.TransportError, ServiceError) as exc:
                if isinstance(exc, ServiceError) and exc.status != 503:
                    raise
                time.sleep(poll_s)
            job = self.job(job_id)
            if job["state"] in TERMINAL:
                return job
            time.sleep(poll_s)

    # ------------------------------------------------------------------ results
    def probes(self, job_id: str) -> list[dict[str, Any]]:
        return self._json("GET", f"/v1/jobs/{job_id}/probes")["probes"]

    def probe(self, job_id: str, name: str) -> dict[str, list[float | None]]:
        """One probe's columns as written so far, by name without the unit the service's
        headers carry ({"time": [...], "pressure": [...]} for "time [s]", "pressure [Pa]";
        None where a value is not finite)."""
        cols = self._json("GET", f"/v1/jobs/{job_id}/probes/{name}", params={"format": "json"})
        return {h.split(" [", 1)[0]: v for h, v in cols["columns"].items()}

    def probe_csv(self, job_id: str, name: str) -> str:
        r = self.http.get(f"/v1/jobs/{job_id}/probes/{name}", params={"format": "csv"})
        _raise_for(r)
        return r.text

    def fetch(self, job_id: str, out: Path, chunk: int = 1 << 20) -> int:
        """Download the results file to out, resuming a partial download (HTTP Range) where
        out already holds a prefix of it; returns its size."""
        head = self.http.head(f"/v1/jobs/{job_id}/result")
        if head.status_code >= 400:
            _raise_for(self.http.get(f"/v1/jobs/{job_id}/result", headers={"Range": "bytes=0-0"}))
        size = int(head.headers["content-length"])
        have = out.stat().st_size if out.is_file() else 0
        if have > size:
            have = 0  # not a prefix of this file: start again
        if have == size:
            return size
        headers = {"Range": f"bytes={have}-"} if have else {}
        with self.http.stream("GET", f"/v1/jobs/{job_id}/result", headers=headers) as r:
            if r.status_code >= 400:
                r.read()
                _raise_for(r)
            mode = "ab" if have and r.status_code == 206 else "wb"
            with out.open(mode) as f:
                for part in r.iter_bytes(chunk):
                    f.write(part)
        return out.stat().st_size


if __name__ == "__main__":
    import sys

    from service.client_cli import main

    sys.exit(main())

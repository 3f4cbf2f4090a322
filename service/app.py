"""The FastAPI application: /v1 jobs, events, results, probes, case validation, devices.

Thin by design: the jobs table (service/store.py) holds the truth, huey carries the work
(service/queue.py), the solver runs in child processes of the workers (service/execute.py).
"""

from __future__ import annotations

import asyncio
import io
import json
import math
import secrets
import threading
from collections.abc import AsyncIterator
from contextlib import asynccontextmanager
from pathlib import Path
from typing import Annotated, Any

import numpy as np
from fastapi import APIRouter, Depends, FastAPI, Query, Request
from fastapi.exceptions import RequestValidationError
from fastapi.responses import FileResponse, JSONResponse, Response
from fastapi.security import HTTPAuthorizationCredentials, HTTPBearer
from starlette.concurrency import run_in_threadpool
from starlette.exceptions import HTTPException
from starlette.types import ASGIApp, Message, Receive, Scope, Send

import solver
from schemas.api import (
    TERMINAL,
    CheckReport,
    Device,
    DeviceKind,
    Health,
    Job,
    JobList,
    JobState,
    Problem,
    Progress,
    Timings,
)
from schemas.case import Case
from service.admission import Refused, admit
from service.monitor import Monitor, WorkerSupervisor
from service.queue import make_queue
from service.settings import Settings
from service.store import JobRow, JobStore, is_job_id, new_job_id
from solver.errors import field_rule

PROBLEM = "application/problem+json"
BEARER = HTTPBearer(auto_error=False, description="FLEXSPH_TOKEN, when configured.")
EVENT_POLL_S = 0.25


# ----------------------------------------------------------------------------- errors
class ApiError(HTTPException):
    def __init__(
        self,
        status: int,
        title: str,
        detail: str | None = None,
        errors: list[tuple[str, str]] | None = None,
        headers: dict[str, str] | None = None,
    ) -> None:
        super().__init__(status_code=status, detail=detail, headers=headers)
        self.title = title
        self.errors = errors or []


def problem(
    status: int,
    title: str,
    detail: str | None = None,
    errors: list[tuple[str, str]] | None = None,
    headers: dict[str, str] | None = None,
) -> JSONResponse:
    body = Problem(
        title=title,
        status=status,
        detail=detail,
        errors=[{"field": f, "rule": r} for f, r in errors or []],
    )  # type: ignore[misc]
    return JSONResponse(body.model_dump(), status_code=status, media_type=PROBLEM, headers=headers)


class BodyLimit:
    """413 for a request body over the limit, whether announced or streamed."""

    def __init__(self, app: ASGIApp, limit: int) -> None:
        self.app, self.limit = app, limit

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        for k, v in scope.get("headers", []):
            if k == b"content-length" and v.isdigit() and int(v) > self.limit:
                await self._refuse(scope, receive, send)
                return
        seen = 0

        async def limited() -> Message:
            nonlocal seen
            msg = await receive()
            if msg["type"] == "http.request":
                seen += len(msg.get("body", b""))
                if seen > self.limit:
                    raise ApiError(
                        413, "request body too large", f"the limit is {self.limit} bytes"
                    )
            return msg

        await self.app(scope, limited, send)

    async def _refuse(self, scope: Scope, receive: Receive, send: Send) -> None:
        r = problem(413, "request body too large", f"the limit is {self.limit} bytes")
        await r(scope, receive, send)


# ----------------------------------------------------------------------------- the app
def create_app(settings: Settings | None = None) -> FastAPI:
    settings = settings or Settings()
    store = JobStore(settings.data_dir)
    queue = make_queue(settings)
    devices_cache: list[Device] = []
    devices_lock = threading.Lock()

    @asynccontextmanager
    async def lifespan(app: FastAPI) -> AsyncIterator[None]:
        monitor = Monitor(settings, store, queue)
        monitor.start()
        sup = WorkerSupervisor(settings) if settings.embedded_worker else None
        if sup:
            sup.start()
        try:
            yield
        finally:
            if sup:
                await run_in_threadpool(sup.stop)
            monitor.stop()

    app = FastAPI(
        title="flexsph",
        version=solver.__version__,
        lifespan=lifespan,
        description="SPH runs of free-surface flows with flexible structures, "
        "queued, watched and served. Errors are application/problem+json.",
        responses={401: {"model": Problem}, 422: {"model": Problem}},
    )
    app.add_middleware(BodyLimit, limit=settings.max_body_bytes)

    @app.exception_handler(HTTPException)
    async def _http(request: Request, exc: HTTPException) -> JSONResponse:
        if isinstance(exc, ApiError):
            return problem(exc.status_code, exc.title, exc.detail, exc.errors, exc.headers)
        return problem(exc.status_code, str(exc.detail), headers=exc.headers)

    @app.exception_handler(RequestValidationError)
    async def _invalid(request: Request, exc: RequestValidationError) -> JSONResponse:
        errs = [field_rule(tuple(e.get("loc", ())), str(e.get("msg", ""))) for e in exc.errors()]
        return problem(422, "invalid request", f"{len(errs)} field(s) break a rule", errs)

    @app.exception_handler(Refused)
    async def _refused(request: Request, exc: Refused) -> JSONResponse:
        return problem(422, exc.title, None, exc.errors)

    def auth(cred: Annotated[HTTPAuthorizationCredentials | None, Depends(BEARER)]) -> None:
        if not settings.token:
            return
        if cred is None or not secrets.compare_digest(
            cred.credentials.encode(), settings.token.encode()
        ):
            raise ApiError(
                401,
                "unauthorized",
                "a valid bearer token is required",
                headers={"WWW-Authenticate": "Bearer"},
            )

    v1 = APIRouter(prefix="/v1", dependencies=[Depends(auth)])

    def job_or_404(job_id: str) -> JobRow:
        job = store.get(job_id) if is_job_id(job_id) else None
        if job is None:
            raise ApiError(404, "no such job", f"job '{job_id[:64]}' does not exist")
        return job

    def to_api(j: JobRow) -> Job:
        base = f"/v1/jobs/{j.id}"
        wall = j.finished - j.started if j.finished and j.started else None
        return Job(
            id=j.id,
            name=j.name,
            state=j.state,
            attempts=j.attempts,
            device_kind=j.device_kind,
            worker=j.worker,
            particles=j.particles,
            error=j.error,
            progress=Progress(
                sim_time=j.sim_time,
                end_time=j.end_time,
                fraction=min(max(j.fraction, 0.0), 1.0),
                steps=j.steps,
                steps_per_s=j.steps_per_s,
                eta_s=j.eta_s,
            ),
            timings=Timings(created=j.created, started=j.started, finished=j.finished, wall_s=wall),
            links={
                "self": base,
                "events": f"{base}/events",
                "result": f"{base}/result",
                "probes": f"{base}/probes",
                "cancel": f"{base}:cancel",
            },
        )

    # ------------------------------------------------------------------- jobs
    @v1.post(
        "/jobs",
        status_code=202,
        response_model=Job,
        summary="Submit a case; it is validated, budgeted and queued",
    )
    async def submit(case: Case, response: Response, device_kind: DeviceKind = "any") -> Job:
        rep = await run_in_threadpool(admit, case, settings)
        if device_kind != "any":
            kinds = await run_in_threadpool(store.live_slots, settings.heartbeat_timeout_s)
            if device_kind not in kinds:
                raise ApiError(
                    422,
                    "no such device",
                    None,
                    [
                        (
                            "device_kind",
                            f"no live worker offers a '{device_kind}' device "
                            f"(offered: {sorted(kinds) or 'none'})",
                        )
                    ],
                )
        job_id = new_job_id()
        job = await run_in_threadpool(
            store.create,
            job_id,
            case.name,
            case.model_dump_json(),
            case.time.end,
            int(rep["particles"]),
            device_kind,
        )
        await run_in_threadpool(queue.enqueue, job_id)
        response.headers["Location"] = f"/v1/jobs/{job_id}"
        return to_api(job)

    @v1.get("/jobs", response_model=JobList, summary="List jobs, oldest first")
    async def list_jobs(
        request: Request,
        state: JobState | None = None,
        limit: Annotated[int, Query(ge=1, le=200)] = 50,
        offset: Annotated[int, Query(ge=0, le=10**9)] = 0,
    ) -> JobList:
        rows, total = await run_in_threadpool(store.list, state, limit, offset)
        nxt = None
        if offset + len(rows) < total:
            q = f"limit={limit}&offset={offset + limit}" + (
                f"&state={state.value}" if state else ""
            )
            nxt = f"/v1/jobs?{q}"
        return JobList(
            items=[to_api(r) for r in rows], total=total, limit=limit, offset=offset, next=nxt
        )

    @v1.get("/jobs/{job_id}", response_model=Job, summary="A job: state, progress, timings")
    async def get_job(job_id: str) -> Job:
        return to_api(await run_in_threadpool(job_or_404, job_id))

    @v1.post(
        "/jobs/{job_id}:cancel",
        response_model=Job,
        status_code=202,
        summary="Cancel a queued or running job",
    )
    async def cancel(job_id: str) -> Job:
        job = await run_in_threadpool(job_or_404, job_id)
        if job.state in TERMINAL:
            raise ApiError(409, "job already ended", f"job is {job.state.value}")
        out = await run_in_threadpool(store.request_cancel, job_id)
        assert out is not None
        return to_api(out)

    @v1.delete("/jobs/{job_id}", status_code=204, summary="Remove an ended job and its files")
    async def delete(job_id: str) -> Response:
        job = await run_in_threadpool(job_or_404, job_id)
        if job.state not in TERMINAL or not await run_in_threadpool(store.delete, job_id):
            raise ApiError(409, "job has not ended", "cancel it first")
        return Response(status_code=204)

    @v1.get(
        "/jobs/{job_id}/events",
        summary="Server-Sent Events: state and progress",
        response_class=Response,
        responses={200: {"content": {"text/event-stream": {}}}},
    )
    async def events(job_id: str, request: Request) -> Response:
        from sse_starlette.sse import EventSourceResponse

        await run_in_threadpool(job_or_404, job_id)
        raw = request.headers.get("last-event-id", "0").strip()
        last = int(raw) if raw.isdigit() and len(raw) < 19 else 0

        async def stream() -> AsyncIterator[dict[str, Any]]:
            nonlocal last
            while True:
                rows = await run_in_threadpool(store.events_after, job_id, last)
                ended = False
                for seq, typ, data in rows:
                    last = seq
                    yield {"id": str(seq), "event": typ, "data": data}
                    if typ == "state" and JobState(json.loads(data)["state"]) in TERMINAL:
                        ended = True
                if ended:
                    return
                if not rows:
                    job = await run_in_threadpool(store.get, job_id)
                    if job is None:
                        return
                    if await request.is_disconnected():
                        return
                await asyncio.sleep(EVENT_POLL_S)

        return EventSourceResponse(stream(), ping=10)

    @v1.get(
        "/jobs/{job_id}/result",
        summary="The results file (HDF5, VTKHDF layout); HTTP Range supported",
        response_class=FileResponse,
        responses={200: {"content": {"application/x-hdf5": {}}}},
    )
    async def result(job_id: str) -> FileResponse:
        job = await run_in_threadpool(job_or_404, job_id)
        if job.state not in TERMINAL:
            raise ApiError(
                409,
                "job has not ended",
                "the results file is served once the "
                "job has ended; probes are served while it runs",
            )
        path = store.job_dir(job.id) / "result.h5"
        if not path.is_file():
            raise ApiError(404, "no results", f"the job {job.state.value} before writing any")
        return FileResponse(path, media_type="application/x-hdf5", filename=f"{job.name}.h5")

    def probe_files(job: JobRow) -> dict[str, Path]:
        d = store.job_dir(job.id) / "live" / "probes"
        return {p.stem: p for p in sorted(d.glob("*.csv"))} if d.is_dir() else {}

    @v1.get("/jobs/{job_id}/probes", summary="The job's probes and their rows so far")
    async def probes(job_id: str) -> dict[str, Any]:
        job = await run_in_threadpool(job_or_404, job_id)
        out = []
        for name, p in probe_files(job).items():
            header, rows = await run_in_threadpool(_read_csv, p)
            out.append(
                {
                    "name": name,
                    "columns": header,
                    "rows": len(rows),
                    "links": {
                        "json": f"/v1/jobs/{job.id}/probes/{name}?format=json",
                        "csv": f"/v1/jobs/{job.id}/probes/{name}?format=csv",
                    },
                }
            )
        return {"job": job.id, "state": job.state.value, "probes": out}

    @v1.get(
        "/jobs/{job_id}/probes/{name}",
        summary="One probe's time series, as far as written",
        responses={200: {"content": {"text/csv": {}}}},
    )
    async def probe(
        job_id: str, name: str, format: Annotated[str, Query(pattern="^(json|csv)$")] = "json"
    ) -> Response:
        job = await run_in_threadpool(job_or_404, job_id)
        files = probe_files(job)
        if name not in files:
            raise ApiError(404, "no such probe", f"probes of this job: {sorted(files)}")
        header, rows = await run_in_threadpool(_read_csv, files[name])
        if format == "csv":
            buf = io.StringIO()
            buf.write(",".join(header) + "\n")
            if len(rows):
                np.savetxt(buf, rows, delimiter=",", fmt="%.17g")
            return Response(buf.getvalue(), media_type="text/csv")
        cols = {h: [_finite(x) for x in rows[:, k]] for k, h in enumerate(header)}
        return JSONResponse(
            {
                "name": name,
                "job": job.id,
                "state": job.state.value,
                "rows": len(rows),
                "columns": cols,
            }
        )

    # ------------------------------------------------------------------- cases, devices
    @v1.post(
        "/cases:validate",
        response_model=CheckReport,
        summary="The solver's check report, without running",
    )
    async def validate(case: Case) -> CheckReport:
        rep = await run_in_threadpool(admit, case, settings)
        rate = await run_in_threadpool(_host_rate, store)
        est = rep["estimated_particle_steps"] / rate if rate else None
        return CheckReport(report=rep, estimated_wall_s=est)

    @v1.get("/devices", response_model=list[Device], summary="OpenCL devices of the API host")
    async def devices() -> list[Device]:
        def load() -> list[Device]:
            with devices_lock:
                if not devices_cache:
                    from solver.device.opencl import list_devices

                    devices_cache.extend(
                        Device(
                            index=d.index,
                            label=d.label,
                            kind=d.kind,
                            compute_units=d.compute_units,
                            global_mem_bytes=d.global_mem,
                            fp64=d.fp64,
                        )
                        for d in list_devices()
                    )
                return list(devices_cache)

        return await run_in_threadpool(load)

    app.include_router(v1)

    @app.get("/healthz", response_model=Health, summary="Liveness (no token needed)")
    async def healthz() -> Health:
        counts = await run_in_threadpool(store.counts)
        slots = await run_in_threadpool(store.live_slots, settings.heartbeat_timeout_s)
        return Health(
            version=solver.__version__, queue=settings.queue, jobs=counts, worker_slots=slots
        )

    app.state.store = store
    app.state.settings = settings
    return app


def _finite(x: float) -> float | None:
    return float(x) if math.isfinite(x) else None


def _read_csv(path: Path) -> tuple[list[str], np.ndarray]:
    """A live probe file: the header, then every complete line (the writer may be mid-line)."""
    text = path.read_text()
    lines = text.split("\n")
    header = lines[0].split(",") if lines else []
    body = [ln for ln in lines[1:-1] if ln.strip()]  # the last piece is partial or empty
    if not body:
        return header, np.zeros((0, len(header)))
    rows = np.array(
        [[float(v) for v in ln.split(",")] for ln in body if ln.count(",") == len(header) - 1],
        dtype=float,
    )
    return header, rows.reshape(-1, len(header))


def _host_rate(store: JobStore) -> float | None:
    """Particle-steps per second of this service's finished jobs (median), if any."""
    rows, _ = store.list(JobState.succeeded, 50, 0)
    rates = [
        r.particles * r.steps / (r.finished - r.started)
        for r in rows
        if r.finished and r.started and r.finished > r.started and r.steps
    ]
    return float(np.median(rates)) if rates else None

"""The FastAPI application: its error handlers, the bearer token and the routes of
service/routes/ (jobs and events, results and probes, validation, devices, health).

Thin by design: the jobs table (service/store.py) holds the truth, huey carries the work
(service/queue.py), the solver runs in child processes of the workers (service/execute.py).
"""

from __future__ import annotations

import secrets
import sqlite3
from collections.abc import AsyncIterator
from contextlib import asynccontextmanager
from typing import Annotated, Any

import sqlalchemy.exc
from fastapi import APIRouter, Depends, FastAPI, Request
from fastapi.exceptions import RequestValidationError
from fastapi.responses import JSONResponse
from fastapi.security import HTTPAuthorizationCredentials, HTTPBearer
from fastapi_offline import FastAPIOffline
from starlette.concurrency import run_in_threadpool
from starlette.exceptions import HTTPException

import solver
from service.admission import Refused
from service.context import AppContext
from service.errors import (
    ApiError,
    BodyLimit,
    HostCheck,
    disk_full,
    problem,
    problem_media_types,
    problems,
)
from service.monitor import Monitor, WorkerSupervisor
from service.queue import make_queue
from service.routes.jobs import add_job_routes
from service.routes.results import add_result_routes
from service.routes.system import add_health_route, add_system_routes
from service.routes.ui import add_ui_routes
from service.settings import Settings
from service.store import JobStore
from solver.errors import field_rule

BEARER = HTTPBearer(auto_error=False, description="FLEXSPH_TOKEN, when configured.")


def create_app(settings: Settings | None = None) -> FastAPI:
    settings = settings or Settings()
    store = JobStore(settings.data_dir, settings.database_url)
    queue = make_queue(settings)
    ctx = AppContext(settings, store, queue)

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

    # the docs pages serve their own assets: no CDN, so they work offline and in the image
    app = FastAPIOffline(
        title="flexsph",
        version=solver.__version__,
        lifespan=lifespan,
        description="SPH runs of free-surface flows with flexible structures, "
        "queued, watched and served. Errors are application/problem+json.",
        responses=problems(401),
    )
    generate = app.openapi

    def openapi() -> dict[str, Any]:
        return problem_media_types(generate())

    app.openapi = openapi  # type: ignore[method-assign]
    app.add_middleware(BodyLimit, limit=settings.max_body_bytes)
    if not settings.token:
        hosts = {"localhost", "127.0.0.1", "::1", settings.host, *settings.allowed_hosts}
        app.add_middleware(HostCheck, allowed=hosts)

    @app.exception_handler(HTTPException)
    async def _http(request: Request, exc: HTTPException) -> JSONResponse:
        if isinstance(exc, ApiError):
            return problem(exc.status_code, exc.title, exc.detail, exc.errors, exc.headers)
        return problem(exc.status_code, str(exc.detail), headers=exc.headers)

    @app.exception_handler(RequestValidationError)
    async def _invalid(request: Request, exc: RequestValidationError) -> JSONResponse:
        errs = [field_rule(tuple(e.get("loc", ())), str(e.get("msg", ""))) for e in exc.errors()]
        return problem(422, "invalid request", f"{len(errs)} field(s) break a rule", errs)

    @app.exception_handler(OSError)
    @app.exception_handler(sqlite3.OperationalError)
    @app.exception_handler(sqlalchemy.exc.OperationalError)
    async def _storage(request: Request, exc: Exception) -> JSONResponse:
        if disk_full(exc):
            return problem(507, "the data directory is full", "free space on the server")
        raise exc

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

    add_job_routes(v1, ctx)
    add_result_routes(v1, ctx)
    add_system_routes(v1, ctx)
    app.include_router(v1)
    add_health_route(app, ctx)
    add_ui_routes(app)
    app.state.store = store
    app.state.settings = settings
    return app

"""Case validation, the API host's devices, and /healthz."""

from __future__ import annotations

import numpy as np
from fastapi import APIRouter, FastAPI
from starlette.concurrency import run_in_threadpool

import solver
from schemas.api import CheckReport, Device, Health, JobState
from schemas.case import Case
from service.context import AppContext
from service.errors import problems
from service.store import JobStore


def add_system_routes(v1: APIRouter, ctx: AppContext) -> None:
    @v1.post(
        "/cases:validate",
        responses=problems(413, 422, 503),
        response_model=CheckReport,
        summary="The solver's check report, without running",
    )
    async def validate(case: Case) -> CheckReport:
        rep = await ctx.admit(case)
        rate = await run_in_threadpool(_host_rate, ctx.store)
        est = rep["estimated_particle_steps"] / rate if rate else None
        return CheckReport(report=rep, estimated_wall_s=est)

    @v1.get("/devices", response_model=list[Device], summary="OpenCL devices of the API host")
    async def devices() -> list[Device]:
        def load() -> list[Device]:
            with ctx.devices_lock:
                if not ctx.devices_cache:
                    from solver.device.opencl import list_devices

                    ctx.devices_cache.extend(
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
                return list(ctx.devices_cache)

        return await run_in_threadpool(load)


def add_health_route(app: FastAPI, ctx: AppContext) -> None:
    @app.get("/healthz", response_model=Health, summary="Liveness (no token needed)")
    async def healthz() -> Health:
        counts = await run_in_threadpool(ctx.store.counts)
        slots = await run_in_threadpool(ctx.store.live_slots, ctx.settings.heartbeat_timeout_s)
        return Health(
            version=solver.__version__, queue=ctx.settings.queue, jobs=counts, worker_slots=slots
        )


def _host_rate(store: JobStore) -> float | None:
    """Particle-steps per second of this service's finished jobs (median), if any."""
    rows, _ = store.list(JobState.succeeded, 50, 0)
    rates = [
        r.particles * r.steps / (r.finished - r.started)
        for r in rows
        if r.finished and r.started and r.finished > r.started and r.steps
    ]
    return float(np.median(rates)) if rates else None

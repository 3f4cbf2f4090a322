"""The service's API models: what /v1 returns and accepts besides the case itself."""

from __future__ import annotations

from enum import Enum
from typing import Any, Literal

from pydantic import BaseModel, Field


class JobState(str, Enum):
    queued = "queued"
    running = "running"
    succeeded = "succeeded"
    failed = "failed"
    cancelled = "cancelled"


TERMINAL = frozenset({JobState.succeeded, JobState.failed, JobState.cancelled})

DeviceKind = Literal["any", "cpu", "gpu"]


class Progress(BaseModel):
    sim_time: float = Field(0.0, description="Simulated time reached [s].")
    end_time: float = Field(..., description="Simulated end time [s].")
    fraction: float = Field(0.0, ge=0, le=1, description="sim_time / end_time [-].")
    steps: int = Field(0, description="Time steps taken.")
    steps_per_s: float = Field(0.0, description="Steps per wall-clock second, this attempt.")
    eta_s: float | None = Field(None, description="Estimated wall time to finish [s].")


class Timings(BaseModel):
    created: float = Field(..., description="Submission time [Unix s].")
    started: float | None = Field(None, description="First start [Unix s].")
    finished: float | None = Field(None, description="End of the run [Unix s].")
    wall_s: float | None = Field(None, description="finished - started [s].")


class Job(BaseModel):
    id: str = Field(..., description="Unguessable job id.")
    name: str = Field(..., description="The case's name.")
    state: JobState
    progress: Progress
    timings: Timings
    error: str | None = Field(None, description="Why a job failed or stopped.")
    attempts: int = Field(0, description="How many times a worker started it.")
    device_kind: DeviceKind = "any"
    worker: str | None = Field(None, description="host:pid of the worker running it.")
    particles: int = Field(..., description="Particle count from the admission check.")
    links: dict[str, str] = Field(default_factory=dict, description="Related resources.")


class JobList(BaseModel):
    items: list[Job]
    total: int
    limit: int
    offset: int
    next: str | None = Field(None, description="URL of the next page, if any.")


class FieldProblem(BaseModel):
    field: str = Field(..., description="Dotted path of the offending field ('' for the body).")
    rule: str = Field(..., description="The rule it breaks.")


class Problem(BaseModel):
    """RFC 9457 problem details (application/problem+json)."""

    type: str = "about:blank"
    title: str
    status: int
    detail: str | None = None
    errors: list[FieldProblem] = Field(default_factory=list)


class Device(BaseModel):
    index: int
    label: str
    kind: str
    compute_units: int
    global_mem_bytes: int
    fp64: bool


class Health(BaseModel):
    status: Literal["ok"] = "ok"
    version: str
    queue: Literal["sqlite", "redis"]
    jobs: dict[str, int] = Field(default_factory=dict, description="Job counts per state.")
    worker_slots: dict[str, int] = Field(
        default_factory=dict, description="Job slots of live workers, per device kind."
    )


class CheckReport(BaseModel):
    """The solver's `check` report for a case, plus an estimated run time."""

    report: dict[str, Any]
    estimated_wall_s: float | None = Field(
        None, description="From the measured rate of this host's past jobs, when known."
    )

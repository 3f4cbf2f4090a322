"""Service configuration: environment variables FLEXSPH_*, or a TOML file named by
FLEXSPH_SETTINGS (environment wins). Every field is documented in the README."""

from __future__ import annotations

import ipaddress
from pathlib import Path
from typing import Literal

from pydantic import Field
from pydantic_settings import (
    BaseSettings,
    PydanticBaseSettingsSource,
    SettingsConfigDict,
    TomlConfigSettingsSource,
)


class Settings(BaseSettings):
    model_config = SettingsConfigDict(env_prefix="FLEXSPH_", extra="forbid")

    data_dir: Path = Field(Path("service-data"), description="Jobs table, queue and results.")
    host: str = Field("127.0.0.1", description="Bind address of the API.")
    port: int = Field(8000, ge=0, le=65535, description="Port of the API.")
    token: str | None = Field(None, description="Bearer token; required off loopback.")
    database_url: str | None = Field(
        None,
        description="The jobs table's database (SQLAlchemy URL, e.g. "
        "postgresql+psycopg://user:pass@host/db) where several hosts share it; default: "
        "SQLite in data_dir, for one host.",
    )
    queue: Literal["sqlite", "redis"] = Field("sqlite", description="huey storage.")
    redis_url: str = Field("redis://127.0.0.1:6379/0", description="Redis for queue=redis.")
    workers: int | None = Field(
        None,
        ge=0,
        le=256,
        description="Concurrent jobs per worker host; default one per OpenCL device.",
    )
    embedded_worker: bool = Field(True, description="`python -m service` starts a worker.")
    max_body_bytes: int = Field(8 * 2**20, gt=0, description="Largest request body [bytes].")
    max_particles: int = Field(2_000_000, gt=0, description="Particle budget per job.")
    max_device_memory_bytes: int = Field(
        4 * 2**30, gt=0, description="Device-memory budget per job [bytes]."
    )
    admission_timeout_s: float = Field(
        120.0,
        gt=0,
        description="Longest wait for a submitted case's structure stability "
        "measurement (flexible bodies only); past it the case is admitted and its run "
        "measures it [s].",
    )
    heartbeat_s: float = Field(1.0, gt=0, description="Worker heartbeat period [s].")
    heartbeat_timeout_s: float = Field(
        15.0, gt=0, description="A running job whose worker is silent this long is re-queued [s]."
    )
    max_attempts: int = Field(3, ge=1, description="Starts per job before it fails.")
    checkpoints_per_run: int = Field(
        20, ge=1, description="Checkpoints over a run's simulated time (resume points)."
    )
    solver_nice: int = Field(10, ge=0, le=19, description="Niceness of solver children.")
    max_steps: int = Field(
        50_000_000, gt=0, description="Estimated steps per job (time.end over the first dt)."
    )
    max_output_bytes: int = Field(
        64 * 2**30, gt=0, description="Estimated results size per job [bytes]."
    )
    max_probe_samples: int = Field(
        100_000_000, gt=0, description="Probe samples per job, all probes together."
    )
    max_admissions: int = Field(
        4, ge=1, description="Cases drawn and checked at once; past it a submit is a 503."
    )
    max_streams: int = Field(
        100, ge=1, description="Event streams open at once; past it a new one is a 503."
    )
    shutdown_grace_s: float = Field(
        20.0,
        ge=2,
        le=600,
        description="A stopping service is gone within this: a quarter for open requests "
        "and streams, then its solver children get half of it to write a checkpoint (their "
        "jobs resume later) before they are killed. Keep it under the supervisor's stop "
        "timeout (docker stop: 10 s; the image sets 8) [s].",
    )
    allowed_hosts: list[str] = Field(
        default_factory=list,
        description="Host headers accepted without a token besides the loopback names "
        "(DNS rebinding: a page elsewhere must not reach the token-less loopback API).",
    )

    @classmethod
    def settings_customise_sources(
        cls,
        settings_cls: type[BaseSettings],
        init_settings: PydanticBaseSettingsSource,
        env_settings: PydanticBaseSettingsSource,
        dotenv_settings: PydanticBaseSettingsSource,
        file_secret_settings: PydanticBaseSettingsSource,
    ) -> tuple[PydanticBaseSettingsSource, ...]:
        import os

        sources: list[PydanticBaseSettingsSource] = [init_settings, env_settings]
        path = os.environ.get("FLEXSPH_SETTINGS")
        if path:
            sources.append(TomlConfigSettingsSource(settings_cls, toml_file=Path(path)))
        return tuple(sources)

    def check_exposure(self) -> None:
        """Refuse to listen beyond loopback without a token."""
        if self.token:
            return
        try:
            loop = ipaddress.ip_address(self.host).is_loopback
        except ValueError:
            loop = self.host == "localhost"
        if not loop:
            raise SystemExit(
                f"flexsph service: refusing to bind {self.host} without a token; "
                "set FLEXSPH_TOKEN or bind 127.0.0.1"
            )

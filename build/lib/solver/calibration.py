"""Measured throughput per device, written by `make bench`, read by `check` to estimate a
case's wall time. A JSON file: $FLEXSPH_CALIBRATION, else ~/.cache/flexsph/calibration.json."""

from __future__ import annotations

import json
import os
import time
from pathlib import Path


def path() -> Path:
    env = os.environ.get("FLEXSPH_CALIBRATION")
    return Path(env) if env else Path.home() / ".cache" / "flexsph" / "calibration.json"


def _key(device: str, precision: str, integrator: str) -> str:
    return f"{device} | {precision} | {integrator}"


def load() -> dict[str, dict]:
    try:
        return json.loads(path().read_text())
    except (OSError, ValueError):
        return {}


def record(device: str, precision: str, integrator: str, particle_steps_per_s: float,
           particles: int) -> None:
    data = load()
    data[_key(device, precision, integrator)] = {
        "particle_steps_per_s": particle_steps_per_s, "particles": particles,
        "measured": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())}
    p = path()
    p.parent.mkdir(parents=True, exist_ok=True)
    tmp = p.with_suffix(".tmp")
    tmp.write_text(json.dumps(data, indent=2, sort_keys=True))
    tmp.replace(p)


def rate(device: str, precision: str, integrator: str) -> float | None:
    row = load().get(_key(device, precision, integrator))
    return float(row["particle_steps_per_s"]) if row else None

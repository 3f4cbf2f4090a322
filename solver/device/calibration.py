"""Measured throughput per device, written by `make bench`, read by `check` to estimate a
case's wall time. A JSON file: $FLEXSPH_CALIBRATION, else
~/.cache/flexsph/calibration.json.

Throughput depends on the scene's size (docs/benchmark.md), so the bench records it at
several particle counts and a case's rate is interpolated in log(particles) between them,
clamped at the ends. Structure-only scenes have their own rows (integrator STRUCTURE, from
the bench's CSM3): their cost per particle-step is unlike a fluid's, and their small sizes
run as one fused work-group."""

from __future__ import annotations

import bisect
import json
import math
import os
import time
from pathlib import Path

STRUCTURE = "structure-only"


def fluid_key(integrator: str, dimension: int) -> str:
    """The calibration row of a scene with fluid: its integrator, and 3D apart (a 3D
    particle-step costs about four times a 2D one here: docs/benchmark.md)."""
    return integrator if dimension == 2 else f"{integrator} 3D"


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


def record(
    device: str, precision: str, integrator: str, particle_steps_per_s: float, particles: int
) -> None:
    data = load()
    key = _key(device, precision, integrator)
    pts = [q for q in _points(data.get(key)) if q["particles"] != particles]
    pts.append(
        {
            "particles": particles,
            "particle_steps_per_s": particle_steps_per_s,
            "measured": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
        }
    )
    data[key] = {"points": sorted(pts, key=lambda q: q["particles"])}
    p = path()
    p.parent.mkdir(parents=True, exist_ok=True)
    tmp = p.with_suffix(".tmp")
    tmp.write_text(json.dumps(data, indent=2, sort_keys=True))
    tmp.replace(p)


def _points(row: dict | None) -> list[dict]:
    if not row:
        return []
    if "points" in row:
        return list(row["points"])
    return [row]  # a single measurement (files written before the size sweep)


def rate(
    device: str, precision: str, integrator: str, particles: int | None = None
) -> float | None:
    """Particle-steps/s at this many particles (the largest measured scene when None)."""
    pts = _points(load().get(_key(device, precision, integrator)))
    if not pts:
        return None
    ns = [q["particles"] for q in pts]
    rs = [float(q["particle_steps_per_s"]) for q in pts]
    if particles is None or particles >= ns[-1]:
        return rs[-1]
    if particles <= ns[0]:
        return rs[0]
    k = bisect.bisect_right(ns, particles)
    f = (math.log(particles) - math.log(ns[k - 1])) / (math.log(ns[k]) - math.log(ns[k - 1]))
    return rs[k - 1] + f * (rs[k] - rs[k - 1])

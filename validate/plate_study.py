"""The hydrostatic plate in `make study`: the deflection error against the analytic value at
several particle counts across the plate, with the water and without it.

- With water (the coupled case): O'Connor & Rogers' geometry (span 1 m, aluminium density,
  nu 0.3, 5 cm thick) under 0.5 m of water, with a softer plate (E = 5e8 Pa: about 2.8 mm
  of deflection, so that it settles in about 20 of its periods within 2 s) and c0 = 25 m/s
  (11 sqrt(g H)). The deflection is the mean of the mid-span history after 0.5 s.
- Without water (the structure alone): the issue's aluminium plate under its own weight,
  q = g rho_s h; undamped, it swings about its static deflection, so the mean over whole
  periods (between its first and last minima) is that deflection.
Both against w = q L^4 / (384 D) (validate/hydrostatic_plate.py).
"""

from __future__ import annotations

import math
import time
from pathlib import Path

import h5py

from solver.run.runner import Runner
from validate.hydrostatic_plate import Plate, plate_case
from validate.periodic import whole_periods

WATER = Plate(water_depth=0.5, youngs_modulus=5e8, c0=25.0)
ALONE = Plate(water_depth=0.0)
# run length with water: 2 s, and 1.5 s at 20 across (about an hour on 2 CPU cores; after
# 0.5 s it still averages over 11 periods of the plate's 11 Hz swing)
WATER_END = {20: 1.5}


def first_period(p: Plate) -> float:
    """Clamped-clamped first bending period, (4.730 / L)^2 sqrt(D / (rho h)) = omega."""
    om = (4.730 / p.span) ** 2 * math.sqrt(p.rigidity() / (p.density * p.thickness))
    return 2 * math.pi / om


def run_plate(across: int, water: bool, work: Path, cached, store) -> dict:  # noqa: ANN001
    label = f"plate_{'water' if water else 'alone'}_n{across}"
    hit = cached(label)
    if hit:
        return hit
    p = WATER if water else ALONE
    if water:
        t_end, interval = WATER_END.get(across, 2.0), 1e-3
    else:
        per = first_period(p)
        t_end, interval = 10 * per, per / 60
    case = plate_case(p, across, t_end, probe_interval=interval)
    out = work / f"{label}.h5"
    runner = Runner(case, out, progress=False)
    t0 = time.perf_counter()
    s = runner.run()
    wall = time.perf_counter() - t0
    with h5py.File(out, "r") as f:
        g = f["probes/mid_span"]
        t, w = g["time"][:], g["displacement"][:, 2]
    sel = t >= 0.5 if water else whole_periods(t, w)
    defl = float(w[sel].mean())
    row = {
        "label": label,
        "across": across,
        "water": water,
        "particles": s.n_particles,
        "steps": s.steps,
        "wall": wall,
        "t_end": t_end,
        "deflection": defl,
        "analytic": p.deflection(),
        "err": defl / p.deflection() - 1,
        "device": runner.dev_info.label,
    }
    store(label, row)
    return row


def _t_end(row: dict) -> float:
    """Simulated time of a row (rows cached before it was stored: the defaults here)."""
    if "t_end" in row:
        return float(row["t_end"])
    return WATER_END.get(row["across"], 2.0) if row["water"] else 10 * first_period(ALONE)


def _row_note(row: dict) -> str:
    """A row not run by this study but carried over from an earlier one says so (its
    'carried' field: when, on what, and why it was not rerun); its wall time is that run's.
    A row whose run did not have the machine to itself says so too (its 'shared' field)."""
    notes = [row[k] for k in ("carried", "shared") if row.get(k)]
    return f" ({'; '.join(notes)})" if notes else ""


def report(rows: list[dict]) -> list[str]:
    if not rows:
        return []
    lines = [
        "",
        "## Hydrostatic plate: mid-span deflection against w = q L^4 / (384 D)",
        "",
        "With water: span 1 m, 5 cm, density 2700, nu 0.3, E 5e8 Pa, 0.5 m of water, "
        "c0 25 m/s, double precision; mean after 0.5 s. Alone: the "
        "aluminium plate (E 67.5e9) under its own weight, run for 10 of its periods, "
        "mean over the whole periods. Geometry: validate/hydrostatic_plate.py (clamp "
        "faces at x = 0 and L).",
        "",
        "| case | across | particles | simulated [s] | steps | wall [s] | deflection [mm] | "
        "analytic [mm] "
        "| error |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for r in sorted(rows, key=lambda r: (r["water"], r["across"])):
        lines.append(
            f"| {'with water' if r['water'] else 'alone'} | {r['across']} | "
            f"{r['particles']} | {_t_end(r):.3g} | {r['steps']} | "
            f"{r['wall']:.0f} | "
            f"{1e3 * r['deflection']:.5f} | {1e3 * r['analytic']:.5f} | "
            f"{100 * r['err']:+.1f}%{_row_note(r)} |"
        )
    alone = {r["across"]: r for r in rows if not r["water"]}
    if alone:
        ex = ", ".join(
            f"{100 * ((n + 1) / n / (1 + r['err']) - 1):+.1f}% at {n} across"
            for n, r in sorted(alone.items())
        )
        lines += [
            "",
            "Why the two differ at the same resolution: a plate drawn on GenCase's "
            "node lattice has n + 1 rows for n across, so it weighs (n + 1)/n of the "
            "nominal plate. Alone, its deflection is weight / stiffness, so the "
            f"plate's bending stiffness against the nominal D is (n + 1)/n / (1 + "
            f"error): {ex} (as if about 0.3 dp thicker). Under its own weight the "
            "two excesses nearly cancel; the water's load does not grow with the "
            "rows, so with water the stiffness excess is left and the plate deflects "
            "too little. Both shrink with resolution.",
        ]
    return lines

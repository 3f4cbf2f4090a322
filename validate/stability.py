"""Stability at the extremes (`make stability`): docs/stability.md.

Each row changes one setting from a base case and runs it: the Turek-Hron CSM3 beam (n = 4
across, Wendland, symplectic, single; the "cell drawing" rows start from
cases/turek_hron_csm3_quadratic.json) for the structure rows, the 2D dam break at L/20 for
the fluid rows, still water for the precision row. A row is stable (finished, no NaN, det F > 0
everywhere) with its error stated, stopped with the solver's reason, or refused up front by
`check` / `run` with the reason.

Structure references: FEATFLOW's CSM3 history for the CSM3 material; otherwise the linear
Euler-Bernoulli cantilever under its own weight (plane strain E' = E / (1 - nu^2), free
length L = 0.351 m from the clamp circle's edge, thickness t = 0.02 m): static tip
deflection q L^4 / (8 E' I) (the mean of the free oscillation from rest) and first frequency
(1.8751^2 / 2 pi) sqrt(E' I / (rho t L^4)). CSM3 itself is geometrically nonlinear, so linear
theory is a reference only for the stiffer rows.
"""

from __future__ import annotations

import copy
import json
import math
import time
from pathlib import Path
from typing import Any

import h5py
import numpy as np
from pydantic import ValidationError

from schemas.case import Case
from solver.device.opencl import select_device
from solver.errors import CaseError, RunStopped, validation_lines
from solver.run.runner import Runner
from validate.cache import RunCache
from validate.cases import case_variant
from validate.dambreak import dambreak_case, front, front_errors
from validate.periodic import deep_minima, last_period, period_between
from validate.reference import featflow_csm3
from validate.yardstick import yardstick

ROOT = Path(__file__).resolve().parent.parent
WORK = ROOT / "results" / "stability"
L_FREE, T_BEAM, CLAMP_X = 0.351, 0.02, 0.249


# finished rows in results/stability (--fresh reruns them)
CACHE = RunCache(WORK, prefix="row_", sanitise=True)


def _cached(group: str, label: str) -> dict[str, Any] | None:
    return CACHE.get(f"{group}_{label}")


def _store(r: dict[str, Any]) -> None:
    CACHE.put(f"{r['group']}_{r['row']}", {k: v for k, v in r.items() if k != "out"})


def beam_case(**kw: Any) -> dict:
    """CSM3 with one setting changed; drawing "cell": cases/turek_hron_csm3_quadratic.json
    (cell-centred, quadratic gradients, cell quadrature) instead of the XML drawing."""
    name = "turek_hron_csm3_quadratic" if kw.get("drawing") == "cell" else "turek_hron_csm3"
    d = case_variant(f"{name}.json")
    body = d["flexible_bodies"][0]
    for k in ("youngs_modulus", "poisson_ratio", "hourglass_factor", "density", "allow_thin"):
        if k in kw:
            body[k] = kw[k]
    if "across" in kw:
        d["dp"] = T_BEAM / kw["across"]
    if "cfl" in kw:
        d["numerics"]["cfl"] = kw["cfl"]
    if "precision" in kw:
        d["numerics"]["precision"] = kw["precision"]
    return d


def linear_beam(E: float, nu: float, rho: float, g: float = 2.0) -> tuple[float, float]:
    """(static tip deflection [m], first frequency [Hz]) of the plane-strain cantilever."""
    Ep = E / (1 - nu * nu)
    inertia = T_BEAM**3 / 12
    q = rho * g * T_BEAM
    delta = q * L_FREE**4 / (8 * Ep * inertia)
    f1 = 1.8751**2 / (2 * math.pi) * math.sqrt(Ep * inertia / (rho * T_BEAM * L_FREE**4))
    return delta, f1


def _run(d: dict, end: float, name: str) -> dict[str, Any]:
    d = copy.deepcopy(d)
    d["time"] = {"end": end, "output_interval": end / 20}
    out = WORK / f"{name}.h5"
    t0 = time.perf_counter()
    try:
        case = Case.model_validate(d)
        runner = Runner(case, out, progress=False)
        s = runner.run()
    except CaseError as exc:
        return {
            "outcome": "refused",
            "reason": str(exc).splitlines()[0][:300],
            "wall": time.perf_counter() - t0,
        }
    except ValidationError as exc:
        return {
            "outcome": "refused",
            "reason": validation_lines(exc, "").strip().splitlines()[0][:400],
            "wall": time.perf_counter() - t0,
        }
    except RunStopped as exc:
        return {
            "outcome": "stopped",
            "reason": str(exc)[:300],
            "wall": time.perf_counter() - t0,
            "out": out,
        }
    return {
        "outcome": "finished",
        "wall": time.perf_counter() - t0,
        "steps": s.steps,
        "out": out,
        "particles": s.n_particles,
    }


def _structure_metrics(
    res: dict[str, Any], E: float, nu: float, rho: float, featflow: bool
) -> dict[str, Any]:
    with h5py.File(res["out"], "r") as f:
        g = f["probes/point_A"]
        t, u, x = g["time"][:], g["displacement"][:] * 1e3, g["position"][:]
        detf = f["VTKHDF/PointData/det_F"][:]
        typ = f["VTKHDF/PointData/type"][:]
    body = typ == 3
    m: dict[str, Any] = {
        "min_det_F": float(detf[body].min()),
        "nan": bool(not np.isfinite(u).all()),
    }
    ang = np.degrees(np.arctan2(-(x[:, 2] - 0.2), x[:, 0] - CLAMP_X))
    m["max_tip_angle_deg"] = float(ang.max())
    try:
        per = last_period(t, u[:, 2])
        m.update(mean=per["mean"], amplitude=per["amplitude"], freq=per["freq"])
    except ValueError:
        pass
    delta, f1 = linear_beam(E, nu, rho)
    m["linear_mean_mm"], m["linear_freq"] = -delta * 1e3, f1
    if featflow:
        hist = featflow_csm3()
        sel = hist[:, 0] <= t[-1] + 1e-9
        ff = last_period(hist[sel, 0], hist[sel, 2] * 1e3)
        m["ref"] = ("FEATFLOW", ff["mean"], ff["freq"])
    else:
        m["ref"] = ("linear theory", -delta * 1e3, f1)
    if "mean" in m:
        m["mean_err"] = 100 * (m["mean"] / m["ref"][1] - 1)
        m["freq_err"] = 100 * (m["freq"] / m["ref"][2] - 1)
    return m


def structure_rows() -> list[dict[str, Any]]:
    rows = []
    rho, E0, nu0 = 1000.0, 1.4e6, 0.4

    def row(label: str, end: float | None = None, featflow: bool = False, **kw: Any) -> None:
        hit = _cached("structure", label)
        if hit:
            rows.append(hit)
            return
        E, nu = kw.get("youngs_modulus", E0), kw.get("poisson_ratio", nu0)
        _, f1 = linear_beam(E, nu, rho)
        if end is None:
            end = min(2.4 / f1, 3.0)
        d = beam_case(**kw)
        # sample point A at least 200 times per (linear) period: stiff beams ring fast
        d["probes"][0]["interval"] = min(0.005, 1.0 / (200 * f1))
        res = _run(d, end, f"beam_{label}".replace(" ", "_").replace("=", ""))
        r = {"group": "structure", "row": label, "end": end, **res}
        if res["outcome"] == "finished":
            r.update(_structure_metrics(res, E, nu, rho, featflow))
        _store(r)
        rows.append(r)
        print(json.dumps({k: v for k, v in r.items() if k != "out"}, default=str), flush=True)

    row("base (CSM3)", end=2.5, featflow=True)
    for nu in (0.45, 0.49, 0.499):
        row(f"nu={nu}", poisson_ratio=nu)
    for er in (1e2, 1e3, 1e4, 3e4, 1e5, 1e6, 1e7):
        row(f"E/rho={er:g}", youngs_modulus=er * rho)
    for er in (1e6, 1e7):
        row(f"E/rho={er:g}, double", youngs_modulus=er * rho, precision="double")
    row("3 across", across=3)
    row("3 across, allow_thin", across=3, allow_thin=True, end=2.5, featflow=True)
    row("6 across", across=6, end=2.5, featflow=True)
    for hg in (0.1, 1.0):
        row(f"hourglass={hg}", hourglass_factor=hg, end=2.5, featflow=True)
    # the stable step is measured on the operator (solver/body/stability.py): cfl_max
    # 0.966 for this drawing, 0.320 for the cell drawing; refused above 0.9 of it
    for cfl in (0.05, 0.2, 0.4, 0.8, 1.0):
        row(f"cfl={cfl}", cfl=cfl, end=2.5, featflow=True)
    for cfl in (0.1, 0.28, 0.4):
        row(f"cell drawing, cfl={cfl}", drawing="cell", cfl=cfl, end=2.5, featflow=True)
    row("CSM3 to 20 s", end=20.0, featflow=True)
    # amplitude decay over 20 s: first against last full period
    last = rows[-1]
    h5 = WORK / "beam_CSM3_to_20_s.h5"
    if last["outcome"] == "finished" and "amplitude_decay_pct" not in last and h5.is_file():
        with h5py.File(h5, "r") as f:
            g = f["probes/point_A"]
            t, uy = g["time"][:], g["displacement"][:, 2] * 1e3
        mins = deep_minima(t, uy)
        a0 = period_between(t, uy, mins[0], mins[1])["amplitude"]
        a1 = period_between(t, uy, mins[-2], mins[-1])["amplitude"]
        last["amplitude_decay_pct"] = 100 * (1 - a1 / a0)
        last["periods"] = len(mins) - 1
        _store(last)
    return rows


def fluid_rows() -> list[dict[str, Any]]:
    rows = []

    def row(label: str, frac: int = 20, **kw: Any) -> None:
        hit = _cached("fluid", label)
        if hit:
            rows.append(hit)
            return
        case = dambreak_case(frac, 2.5, output_interval=0.005)
        d = case.model_dump()
        if "coefsound" in kw:
            d["constants"]["coefsound"] = kw["coefsound"]
        if "cfl" in kw:
            d["numerics"]["cfl"] = kw["cfl"]
        res = _run_fluid(d, label)
        _store(res)
        rows.append(res)
        print(json.dumps({k: v for k, v in res.items() if k != "out"}, default=str), flush=True)

    for cs in (10, 20, 40):
        row(f"c0 = {cs} sqrt(g H)", coefsound=cs)
    for cfl in (0.05, 0.1, 0.4, 0.6, 0.8, 1.0):
        row(f"cfl={cfl}", cfl=cfl)
    return rows


def _run_fluid(d: dict, label: str) -> dict[str, Any]:
    out = WORK / f"fluid_{label.replace(' ', '_').replace('=', '')}.h5"
    t0 = time.perf_counter()
    r: dict[str, Any] = {"group": "fluid", "row": label}
    try:
        s = Runner(Case.model_validate(d), out, progress=False).run()
    except RunStopped as exc:
        r.update(outcome="stopped", reason=str(exc)[:300], wall=time.perf_counter() - t0)
        return r
    r.update(outcome="finished", wall=time.perf_counter() - t0, steps=s.steps)
    t, z, nf = front(out)
    err = front_errors(t, z, 2.5)
    with h5py.File(out, "r") as f:
        rho = f["VTKHDF/PointData/density"][:]
        typ = f["VTKHDF/PointData/type"][:]
    r["front_max_err_pct"] = float(100 * np.abs(err).max())
    r["max_density_dev_pct"] = float(100 * np.abs(rho[typ == 0] / d["constants"]["rho0"] - 1).max())
    r["lost"] = nf[0] - nf[-1]
    return r


def precision_rows() -> list[dict[str, Any]]:
    rows = []
    base = case_variant("still_water2d.json")
    for prec, off in (("single", 0.0), ("single", 1e3), ("double", 1e3)):
        d = copy.deepcopy(base)
        d["numerics"]["precision"] = prec
        for g in d["geometry"]:
            g["point"] = [g["point"][0] + off, g["point"][1], g["point"][2]]
        lo = d.get("lattice_origin", [0.0, 0.0, 0.0])
        d["lattice_origin"] = [lo[0] + off, lo[1], lo[2]]
        d.pop("domain", None)
        for p in d.get("probes", []):
            for k in ("position", "point0", "point1"):
                if k in p:
                    p[k] = [p[k][0] + off, p[k][1], p[k][2]]
        label = f"still water, {prec}, offset {off:g} m"
        hit = _cached("precision", label)
        if hit:
            rows.append(hit)
            continue
        res = _run(d, d["time"]["end"], label.replace(" ", "_").replace(",", ""))
        r = {"group": "precision", "row": label, **res}
        if res["outcome"] == "finished":
            with h5py.File(res["out"], "r") as f:
                v = f["VTKHDF/PointData/velocity"][:]
                typ = f["VTKHDF/PointData/type"][:]
                n = int(f["VTKHDF/NumberOfPoints"][-1])
            r["max_fluid_speed_last_step"] = float(
                np.linalg.norm(v[-n:][typ[-n:] == 0], axis=1).max()
            )
        _store(r)
        rows.append(r)
        print(json.dumps({k: v for k, v in r.items() if k != "out"}, default=str), flush=True)
    return rows


def _fmt(r: dict[str, Any]) -> str:
    if r["outcome"] != "finished":
        return f"**{r['outcome']}**: {r.get('reason', '')}"
    parts = []
    if r["group"] == "structure":
        if r["max_tip_angle_deg"] > 45:
            parts.append("large deflection (linear theory does not apply)")
        elif "mean" in r:
            parts.append(
                f"uy mean {r['mean']:.2f} mm ({r['mean_err']:+.1f}% vs "
                f"{r['ref'][0]} {r['ref'][1]:.2f}), freq {r['freq']:.3f} Hz "
                f"({r['freq_err']:+.1f}%)"
            )
        else:
            parts.append("no full period in the window")
        parts.append(f"min det F {r['min_det_F']:.3f}")
        parts.append(f"tip angle up to {r['max_tip_angle_deg']:.0f} deg")
        if "amplitude_decay_pct" in r:
            parts.append(
                f"amplitude decay {r['amplitude_decay_pct']:.1f}% over {r['periods']} periods"
            )
    elif r["group"] == "fluid":
        parts.append(
            f"front max err {r['front_max_err_pct']:.1f}%, max |rho/rho0 - 1| "
            f"{r['max_density_dev_pct']:.2f}%, {r['lost']} lost"
        )
    else:
        parts.append(f"max fluid speed at the end {r['max_fluid_speed_last_step']:.2e} m/s")
    return "stable: " + "; ".join(parts)


def main() -> None:
    import argparse

    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--fresh", action="store_true", help="rerun what results/stability holds")
    CACHE.fresh = ap.parse_args().fresh
    WORK.mkdir(parents=True, exist_ok=True)
    rows = structure_rows() + fluid_rows() + precision_rows()
    dev = select_device()[1].label  # the device Runner picks by default, as the rows ran
    lines = [
        "# Stability at the extremes",
        "",
        "Regenerated by `make stability` (validate/stability.py; its docstring gives the "
        "base cases and references). Each row: stable with its error, stopped by the "
        "solver with its reason, or refused up front by `check` and `run`. Wall times "
        f"on {dev}, nothing else running.{yardstick(dev)}",
        "",
        "| group | row | simulated [s] | steps | wall [s] | result |",
        "|---|---|---|---|---|---|",
    ]
    for r in rows:
        end = r.get("end", "")
        lines.append(
            f"| {r['group']} | {r['row']} | {end if end == '' else f'{end:.3g}'} | "
            f"{r.get('steps', '')} | {r['wall']:.1f} | {_fmt(r)} |"
        )
    (ROOT / "docs" / "stability.md").write_text("\n".join(lines) + "\n")
    print("wrote docs/stability.md")


if __name__ == "__main__":
    main()

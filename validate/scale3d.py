"""How the 3D dam break's step scales with its particle count (`python -m validate.scale3d`).

cases/dambreak3d_fsi.json (the seed's 3D dam break with a flexible plate, 2.35 M particles at
dp 0.002) drawn at coarser dp for about 0.1, 0.3 and 1 M particles (the plate then fewer than
4 particles across: allow_thin, for timing only). For each: the device memory check
estimates, the wall time per step (after a warm-up, best of three batches, as `make bench`
times) and per sort (the cell index, scan, scatter, in-cell sort and gather that re-order the
particles by cell), and particle-steps per second. Linear scaling shows as a constant time
per particle-step. Prints a markdown table (docs/validation/dambreak3d_fsi.md quotes it).
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

from schemas.case import Case
from solver.run.check import estimate_memory
from solver.run.runner import Runner

ROOT = Path(__file__).resolve().parent.parent
CASE = ROOT / "cases" / "dambreak3d_fsi.json"


def case_at(dp: float) -> Case:
    d = json.loads(CASE.read_text())
    d["dp"] = dp
    d["flexible_bodies"][0]["allow_thin"] = True
    d["probes"] = []
    return Case.model_validate(d)


def measure(dp: float, steps: int, device: str | None) -> dict[str, float]:
    t0 = time.perf_counter()
    r = Runner(case_at(dp), Path("/dev/null"), base_dir=CASE.parent, device=device, progress=False)
    setup = time.perf_counter() - t0
    sol, n = r.solver, r.scene.n
    mem = sum(estimate_memory(r.scene, r.precision == "double", r.bodies).values())
    sol.steps(2)  # warm-up: first launches
    sol.read_state()
    best = float("inf")
    for _ in range(3):
        t1 = time.perf_counter()
        sol.steps(steps)
        sol.read_state()
        best = min(best, (time.perf_counter() - t1) / steps)
    fl = sol.fluid
    sort = float("inf")
    for _ in range(3):
        t1 = time.perf_counter()
        fl.sort()
        fl.queue.finish()
        sort = min(sort, time.perf_counter() - t1)
    return {
        "dp": dp,
        "n": n,
        "mem": mem,
        "setup": setup,
        "step": best,
        "sort": sort,
        "rate": n / best,
        "label": r.dev_info.label,
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--dps", default="0.0055,0.004,0.0027,0.002")
    ap.add_argument("--steps", type=int, default=3)
    ap.add_argument("--device", default=None)
    a = ap.parse_args()
    print(
        "| dp [m] | particles | device memory [MB] | B/particle | set-up [s] | s/step | "
        "sort [s] | ns per particle-step | M particle-steps/s |"
    )
    print("|" + "---|" * 9)
    for dp in (float(s) for s in a.dps.split(",")):
        m = measure(dp, a.steps, a.device)
        print(
            f"| {dp:g} | {m['n']:,} | {m['mem'] / 1e6:.0f} | {m['mem'] / m['n']:.0f} | "
            f"{m['setup']:.1f} | {m['step']:.3f} | {m['sort']:.3f} | "
            f"{1e9 * m['step'] / m['n']:.0f} | {m['rate'] / 1e6:.2f} |",
            flush=True,
        )
    print(f"device: {m['label']}")


if __name__ == "__main__":
    main()

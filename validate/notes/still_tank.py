"""The deep rolling tank's CI twin held still, 0.3 s: the median and largest speed of the
flap's particles (the exact answer is rest), for the runs named on the command line, each as
INTEGRATOR:SUBCYCLING:E_FACTOR (e.g. symplectic:on:9). The figures behind body_subcycling
'auto' (solver/coupling/subcycling.py, RISKY_SUBSTEPS) and
tests/coupling/test_coupling_stability.py:

    python -m validate.notes.still_tank symplectic:off:9 symplectic:on:9 symplectic:off:16 \
        symplectic:on:16

E x 4 gives k = 2, x 9 k = 3, x 16 k = 4. The bound printed is the start-up wave's particle
speed g L / c (the test's criterion).
"""

from __future__ import annotations

import argparse
import tempfile
import time
import warnings
from pathlib import Path

import numpy as np

from solver.run.runner import Runner
from validate.rolling_tank import ROOT, start_up_bound, still_twin


def measure(integrator: str, subcycling: str, stiffer: float) -> dict[str, float]:
    case = still_twin(integrator, subcycling, stiffer)
    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory() as d, warnings.catch_warnings():
        warnings.simplefilter("ignore")  # 'on' at k >= 3 warns: that is what is measured
        runner = Runner(case, Path(d) / "still.h5", base_dir=ROOT / "cases", progress=False)
        summary = runner.run()
        v = np.linalg.norm(runner.solver.bodies.snapshot()["vel"], axis=1)
    return {
        "k": runner.solver.k,
        "steps": summary.steps,
        "median": float(np.median(v)),
        "max": float(v.max()),
        "bound": start_up_bound(case),
        "wall_s": time.perf_counter() - t0,
    }


def main() -> None:
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("runs", nargs="+", help="INTEGRATOR:SUBCYCLING:E_FACTOR")
    for spec in ap.parse_args().runs:
        integrator, subcycling, stiffer = spec.split(":")
        r = measure(integrator, subcycling, float(stiffer))
        print(
            f"{integrator} {subcycling} E x {stiffer}: k {r['k']}, {r['steps']} steps, "
            f"median {r['median']:.5f} m/s, largest {r['max']:.4f}, bound {r['bound']:.4f}, "
            f"{r['wall_s']:.0f} s",
            flush=True,
        )


if __name__ == "__main__":
    main()

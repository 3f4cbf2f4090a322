"""Structure sub-cycling against the single-rate scheme at the slides' resolution
(`make validate-subcycling`): the same case run twice, `structure_subcycling` off and auto,
from one command. Reports the fluid steps, the sub-steps per fluid step, the wall-time ratio
and the difference between the two flap-tip histories, as a Markdown record and a plot in
docs/validation/.

The CI test (tests/test_fsi.py) makes the same comparison on a coarse dam break FSI; this is
the deep rolling tank at dp = 1 mm, where the flap's sound-speed limit is 2.4 times smaller
than the fluid's (k = 2).
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import h5py
import numpy as np

from schemas.case import Case
from solver.run import Runner
from validate.rolling_tank import tip_deflection

ROOT = Path(__file__).resolve().parent.parent
OUT = ROOT / "docs" / "validation"
TIP = {"rolling_tank_deep": "flap_tip", "rolling_tank_hanging": "flap_tip",
       "dambreak2d_fsi": "plate_tip"}
TOLERANCE = 0.05  # largest history difference, as a fraction of the largest tip bending


def run_mode(name: str, mode: str, end: float, work: Path) -> dict[str, object]:
    path = ROOT / "cases" / f"{name}.json"
    d = json.loads(path.read_text())
    d["numerics"]["structure_subcycling"] = mode
    d["time"]["output_interval"] = max(d["time"]["output_interval"], end / 4)
    case = Case.model_validate(d)
    out = work / f"{name}_{mode}.h5"
    runner = Runner(case, out, base_dir=path.parent, end_time=end, progress=False)
    t0 = time.perf_counter()
    s = runner.run()
    wall = time.perf_counter() - t0
    k = getattr(runner.solver, "k", 1)
    with h5py.File(out, "r") as f:
        g = f["probes"][TIP[name]]
        t, pos, disp = g["time"][:], g["position"][:], g["displacement"][:]
    if name.startswith("rolling_tank"):  # the tank's own roll series
        bend = tip_deflection(t, pos, pos[0] - disp[0], path.parent / case.motions[0].file)
    else:
        bend = disp[:, 0]
    return {"mode": mode, "steps": s.steps, "sim_time": s.sim_time, "wall_s": wall,
            "k_last": int(k), "excluded": s.n_excluded, "stopped": s.stopped,
            "particles": s.n_particles, "t": t, "bend": bend}


def compare(a: dict, b: dict) -> dict[str, float]:
    """b (sub-cycled) against a (single-rate) on a's sample times."""
    ub = np.interp(a["t"], b["t"], b["bend"])
    peak = float(np.abs(a["bend"]).max())
    diff = float(np.abs(ub - a["bend"]).max())
    return {"peak_mm": peak * 1e3, "max_diff_mm": diff * 1e3,
            "max_diff_rel_peak": diff / peak if peak > 0 else float("nan"),
            "wall_ratio": b["wall_s"] / a["wall_s"], "step_ratio": b["steps"] / a["steps"]}


def plot(a: dict, b: dict, name: str) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(8, 3.5))
    ax.plot(a["t"], a["bend"] * 1e3, label=f"single-rate ({a['steps']} steps)")
    ax.plot(b["t"], b["bend"] * 1e3, "--",
            label=f"sub-cycled, k = {b['k_last']} ({b['steps']} steps)")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("tip bending [mm]")
    ax.set_title(f"{name}: structure sub-cycling against single-rate")
    ax.legend()
    fig.tight_layout()
    path = OUT / f"{name}_subcycling.png"
    fig.savefig(path, dpi=110)
    return path


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--case", default="rolling_tank_deep", choices=sorted(TIP))
    ap.add_argument("--end", type=float, default=0.4, help="simulated time [s]")
    ap.add_argument("--no-record", action="store_true", help="print only")
    a = ap.parse_args()
    work = ROOT / "results" / "validate"
    work.mkdir(parents=True, exist_ok=True)
    single = run_mode(a.case, "off", a.end, work)
    sub = run_mode(a.case, "auto", a.end, work)
    c = compare(single, sub)
    for r in (single, sub):
        print(json.dumps({k: v for k, v in r.items() if k not in ("t", "bend")}), flush=True)
    print(json.dumps(c))
    if a.no_record:
        return
    OUT.mkdir(parents=True, exist_ok=True)
    png = plot(single, sub, a.case)
    (OUT / f"{a.case}_subcycling.md").write_text(
        f"# {a.case}: structure sub-cycling against single-rate\n\n"
        f"{single['particles']:,} particles, {a.end:g} s simulated, single precision, PoCL on "
        f"this 2-core machine; `make validate-subcycling` (this record from one such run).\n\n"
        "| scheme | fluid steps | structure sub-steps per fluid step | wall [s] |\n"
        "|---|---|---|---|\n"
        f"| single-rate | {single['steps']:,} | 1 | {single['wall_s']:.0f} |\n"
        f"| sub-cycled | {sub['steps']:,} | {sub['k_last']} | {sub['wall_s']:.0f} |\n\n"
        f"Wall-time ratio {c['wall_ratio']:.2f}, fluid-step ratio {c['step_ratio']:.2f}. "
        f"Tip bending (the tip's offset from the rigidly rolled flap): largest "
        f"{c['peak_mm']:.2f} mm single-rate; the two histories differ by at most "
        f"{c['max_diff_mm']:.3f} mm ({100 * c['max_diff_rel_peak']:.1f}% of that; "
        f"tolerance {100 * TOLERANCE:.0f}%, as tests/test_fsi.py holds the coarse dam break "
        f"FSI to: {'met' if c['max_diff_rel_peak'] < TOLERANCE else 'NOT met'}). "
        f"Excluded particles: {single['excluded']} and {sub['excluded']}.\n\n"
        f"![{a.case}]({png.name})\n")
    print(f"-> {OUT / (a.case + '_subcycling.md')}")


if __name__ == "__main__":
    main()

"""Turek-Hron CSM3 to 5 s at dp = 0.005 and 0.0025 against FEATFLOW (`make validate`).

The case's coefh is 1 (as DualSPHysics' input); a third run at dp = 0.0025 with coefh 1.2
shows what the wider kernel buys (the study, docs/accuracy.md, has the trade at 2.5 s). The
convergent drawing (cases/turek_hron_csm3_quadratic.json: cell-centred beam, rigid root,
quadratic gradient correction, cell quadrature of the strain energy) runs at 0.005 and
0.0025 ("cell"), and with the point quadrature at 0.005, 0.0025 and 0.00125 ("quadratic").
The cell drawing at 0.00125 (about 37 min here) is a line of its own in `make validate`
(`--dps cell:0.00125 --md csm3_cell_fine.md`), so that the main table does not wait on it.
`--end 10` compares the last period before 10 s, where FEATFLOW's table is taken.

Writes docs/validation/csm3.md (table) and docs/validation/csm3_uy.png (uy(t) against the
FEATFLOW history), or the --md file and its _uy.png beside it. References:
validate/reference/turek_hron_csm3_reference_values.csv and
turek_hron_csm3_featflow_l4_dt0p005.csv.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import h5py
import numpy as np

from schemas.case import Case
from solver.run.runner import Runner
from validate.beam_operator import cell_centred
from validate.cases import case_variant
from validate.periodic import deep_minima, last_period, period_at, period_between
from validate.reference import featflow_csm3, featflow_csm3_values

ROOT = Path(__file__).resolve().parent.parent
OUT = ROOT / "docs" / "validation"


# The drawings compared: DualSPHysics' XML as is (node lattice, the beam's root embedded in
# the clamp circle, linear correction) and the convergent one (cell-centred beam, the circle
# drawn after it so that its root is rigid, quadratic correction).
# "cell" is the convergent one with the cell quadrature of the strain energy.
CASES = {
    "xml": "turek_hron_csm3.json",
    "quadratic": "turek_hron_csm3_quadratic.json",
    "cell": "turek_hron_csm3_quadratic.json",
}


def case_dict(drawing: str, dp: float) -> dict:
    """The CSM3 case of a drawing at dp; the cell-centred one keeps its lattice half a dp off
    the beam's faces at any dp."""
    d = case_variant(CASES[drawing])
    if drawing != "xml":  # the file's origin is its node lattice's moved by dp / 2
        nodes = [o - d["dp"] / 2 if k != 1 else o for k, o in enumerate(d["lattice_origin"])]
        d["lattice_origin"] = cell_centred(nodes, dp)
        d["flexible_bodies"][0]["energy_quadrature"] = "cell" if drawing == "cell" else "point"
    d["dp"] = dp
    return d


def run(
    dp: float,
    coefh: float | None,
    end: float,
    precision: str,
    workdir: Path,
    drawing: str = "xml",
    reuse: bool = False,
) -> tuple[dict, float]:
    """One run's point A history and wall time. reuse: read a finished run of the same case
    and precision from workdir instead (its wall time from the file's timing summary)."""
    d = case_dict(drawing, dp)
    d["time"] = {"end": end, "output_interval": 0.1}
    tag = "" if drawing == "xml" else f"_{drawing}"
    if end != 5.0:
        tag += f"_t{end:g}"
    if coefh is not None:
        d["coefh"] = coefh
        tag += f"_coefh{coefh:g}"
    out = workdir / f"csm3_dp{dp}{tag}.h5"
    case = Case.model_validate(d)
    wall = stored_wall(out, case, precision) if reuse else None
    if wall is None:
        t0 = time.perf_counter()
        Runner(case, out, precision=precision, progress=True).run()
        wall = time.perf_counter() - t0
    with h5py.File(out, "r") as f:
        g = f["probes/point_A"]
        steps = json.loads(f.attrs["timing"])["steps"]
        res = {"t": g["time"][:], "u": g["displacement"][:], "steps": steps}
    return res, wall


def turning_points(curves: dict, hist: np.ndarray) -> list[str]:
    """uy's lowest and highest points over the first and the last full period of each run,
    and FEATFLOW's over the same windows: where a mean's error comes from. FEATFLOW's upper
    turning point climbs from -0.07 to +1.55 mm between its first period and the one before
    9.5 s, while its lower one rises from -129.73 to -128.95 mm, so the mean of a period
    depends on when it is taken."""
    out = [
        "",
        "## uy's turning points, first and last full period",
        "",
        "Lowest and highest uy [mm] of each run over its first and its last full period "
        "(minimum to minimum), FEATFLOW's history over the same windows in brackets.",
        "",
        "| drawing | dp | coefh | first period [s] | min | max | last period [s] | min | max |",
        "|" + "---|" * 9,
    ]
    for (drawing, dp, ch), res in curves.items():
        t, y = res["t"], res["u"][:, 2] * 1e3
        mins = deep_minima(t, y)
        cells = []
        for t0, t1 in ((mins[0], mins[1]), (mins[-2], mins[-1])):
            s = period_between(t, y, t0, t1)
            h = period_at(hist[:, 0], hist[:, 2] * 1e3, 0.5 * (t0 + t1))
            cells += [
                f"{t0:.2f}-{t1:.2f}",
                f"{s['min']:.2f} ({h['min']:.2f})",
                f"{s['max']:.2f} ({h['max']:.2f})",
            ]
        out.append(f"| {drawing} | {dp} | {ch:g} | " + " | ".join(cells) + " |")
    return out


def stored_wall(out: Path, case: Case, precision: str) -> float | None:
    """The wall time of a finished run of this very case and precision stored at out."""
    if not out.exists():
        return None
    try:
        with h5py.File(out, "r") as f:
            # name and description do not change a run
            stored = Case.model_validate_json(f.attrs["case"]).model_copy(
                update={"name": case.name, "description": case.description}
            )
            same = stored == case and f.attrs["precision"] == precision
            timing = json.loads(f.attrs["timing"])
    except (OSError, KeyError, ValueError):
        return None
    done = same and not timing.get("stopped") and timing["sim_time"] >= case.time.end * (1 - 1e-6)
    return float(timing["wall_time"]) if done else None


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument(
        "--dps",
        default="0.005,0.0025,0.0025@1.2,quadratic:0.005,quadratic:0.0025,"
        "quadratic:0.00125,cell:0.005,cell:0.0025",
        help="runs, each [drawing:]dp[@coefh]; drawing xml (default), quadratic "
        "or cell, coefh by default the case's",
    )
    ap.add_argument("--md", default="csm3.md", help="table file under docs/validation")
    ap.add_argument(
        "--reuse",
        action="store_true",
        help="take finished runs of the same cases from results/validate",
    )
    ap.add_argument("--end", type=float, default=5.0)
    ap.add_argument("--precision", default="single")
    a = ap.parse_args()
    OUT.mkdir(parents=True, exist_ok=True)
    work = ROOT / "results" / "validate"
    work.mkdir(parents=True, exist_ok=True)
    ref = featflow_csm3_values()
    hist = featflow_csm3()
    lines = [
        "# Turek-Hron CSM3: flexsph against FEATFLOW",
        "",
        f"Regenerated by `make validate` ({a.precision} precision, to {a.end} s). Point A "
        "displacement in mm over the last full period (between the last two minima of "
        "each signal); FEATFLOW values from the benchmark table (level 4, dt = 0.005 s, "
        "taken at 10 s) and, in brackets, measured the same way from its history file "
        "over the same window (its period around the middle of flexsph's last one); "
        "errors against the table and, in brackets, against that window. The "
        "discrete operator's own error at each resolution, without the large "
        "deflection, is in csm3_operator.md (validate.beam_operator); why a period's "
        "mean depends on when it is taken (mode 2 beating against 6 f1) is in "
        "csm3_beat.md (validate.csm3_beat).",
        "",
        "Drawings: xml is DualSPHysics' CaseTurekHronCSM3 as its XML draws it "
        "(cases/turek_hron_csm3.json: node lattice, n + 1 rows for n across, the beam's "
        "root embedded in the clamp circle as free body particles, linear kernel "
        "correction); cell is cases/turek_hron_csm3_quadratic.json (cell-centred "
        "beam, n rows, the circle drawn after it so that the root inside it is rigid as "
        "FEATFLOW's cylinder is, quadratic gradient correction, the strain energy "
        "integrated over each particle's cell: energy_quadrature cell); quadratic is "
        "the same with the point quadrature (energy_quadrature point).",
        "",
        "| drawing | dp | coefh | quantity | flexsph mean | FEATFLOW mean | err | "
        "flexsph amplitude | FEATFLOW amplitude | err | flexsph freq [Hz] | "
        "FEATFLOW freq | err | wall [s] | steps/s |",
        "|" + "---|" * 15,
    ]
    curves = {}
    for tok in a.dps.split(","):
        drawing, _, tok = tok.rpartition(":")
        drawing = drawing or "xml"
        dp_s, _, ch_s = tok.partition("@")
        dp, coefh = float(dp_s), (float(ch_s) if ch_s else None)
        res, wall = run(dp, coefh, a.end, a.precision, work, drawing, a.reuse)
        ch = coefh if coefh is not None else case_dict(drawing, dp)["coefh"]
        curves[(drawing, dp, ch)] = res
        for q, col in (("ux", 0), ("uy", 2)):
            s = last_period(res["t"], res["u"][:, col] * 1e3)
            r = ref[f"{q}_A_mm"]
            # the history (10 s) over the same window: its period around the middle of
            # flexsph's last one (FEATFLOW's table is taken at 10 s, where its signal has
            # drifted: the upper turning point climbs from 0 to +1.6 mm over the 10 s)
            h = period_at(
                hist[:, 0], hist[:, {"ux": 1, "uy": 2}[q]] * 1e3, 0.5 * (s["t0"] + s["t1"])
            )

            def err(x: float, y: float) -> str:
                return f"{100 * (x / y - 1):+.2f}%"

            cells = []
            for k, fmt in (("mean", ".3f"), ("amplitude", ".3f"), ("freq", ".4f")):
                cells += [
                    f"{s[k]:{fmt}}",
                    f"{r[k]:{fmt}} ({h[k]:{fmt}})",
                    f"{err(s[k], r[k])} ({err(s[k], h[k])})",
                ]
            lines.append(
                f"| {drawing} | {dp} | {ch:g} | {q} | "
                + " | ".join(cells)
                + f" | {wall:.1f} | {res['steps'] / wall:.0f} |"
            )
        print(lines[-2], lines[-1], sep="\n", flush=True)
    # How far FEATFLOW's own history, over a window where a 5 s run ends, is from its table:
    # the floor under any comparison of a 5 s run with the table.
    floor = []
    for q, col in (("ux", 1), ("uy", 2)):
        h = period_at(hist[:, 0], hist[:, col] * 1e3, 0.9 * a.end)
        r = ref[f"{q}_A_mm"]
        floor.append(
            f"{q} mean {h['mean']:.3f} mm ({100 * (h['mean'] / r['mean'] - 1):+.2f}%), "
            f"amplitude {h['amplitude']:.3f} mm "
            f"({100 * (h['amplitude'] / r['amplitude'] - 1):+.2f}%), frequency "
            f"{h['freq']:.4f} Hz ({100 * (h['freq'] / r['freq'] - 1):+.2f}%)"
        )
    lines += [
        "",
        f"FEATFLOW's history itself, over its period around t = {0.9 * a.end:g} s, "
        "against its table: " + "; ".join(floor) + ". A converged run to "
        f"{a.end:g} s is that far from the table.",
    ]
    lines += turning_points(curves, hist)
    (OUT / a.md).write_text("\n".join(lines) + "\n")
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, ax = plt.subplots(figsize=(9, 4))
        ax.plot(hist[:, 0], hist[:, 2] * 1e3, "k-", lw=1.5, label="FEATFLOW (level 4)")
        for (drawing, dp, ch), res in curves.items():
            ax.plot(
                res["t"],
                res["u"][:, 2] * 1e3,
                lw=1,
                label=f"flexsph {drawing}, dp = {dp}, coefh {ch:g}",
            )
        ax.set_xlabel("t [s]")
        ax.set_ylabel("uy at point A [mm]")
        ax.set_title("Turek-Hron CSM3")
        ax.legend()
        fig.tight_layout()
        fig.savefig(OUT / Path(a.md).with_name(Path(a.md).stem + "_uy.png").name, dpi=120)
    except ImportError:
        print("matplotlib missing: no plot")
    print(f"wrote {OUT / a.md}")


if __name__ == "__main__":
    main()

"""Turek-Hron FSI2 against FEATFLOW (`python -m validate.fsi2`): the record of point A's
ux and uy and the drag and lift on cylinder and flag together, measured as the benchmark
defines them (validate/fsi2_measure.py), each run's swings and growth, its still-flag drag
against CFD2, and the runs' drags window by window with the observed order between
resolutions.

Reads a run of `python -m validate.fsi --cases turek_hron_fsi2` (results/validate/
turek_hron_fsi2.h5, or any run of the case given with --h5 label=path); `--dp D --end T
[--walls mdbc]` first runs the case at another resolution (walls drawn as the XML's
expressions draw them at that dp; checkpointed, and resumed when run again) and adds it.
Writes docs/validation/turek_hron_fsi2_featflow.md and .png. Reference: FEATFLOW's FSI2
table (validate.reference.featflow_fsi2_values: the paper's table, and CFD2's steady drag
for the rigid flag)."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import h5py
import numpy as np

from schemas.case import Case
from solver.errors import RunStopped
from solver.run.runner import Runner, stop_on_signals
from validate.cases import case_variant
from validate.convergence import observed_order
from validate.fsi2_measure import (
    FC,
    QUANTITIES,
    RAMP,
    STILL,
    WINDOW,
    compare,
    series,
    still_windows,
)
from validate.reference import featflow_cfd2_values, featflow_fsi2_values, sphinxsys_fsi2_values

ROOT = Path(__file__).resolve().parent.parent
OUT = ROOT / "docs" / "validation"
# walls "mdbc": CaseTurekHronFSI2_mDBC_Def.xml's Boundary 2, SlipMode 2, on the channel (mk
# 0), the cylinder (1) and the flag (2), which it draws normals for (docs/import-dsph.md),
# as import-dsph carries it: the fluid beside the cylinder is in tension (docs/
# open-boundaries.md), which the walls take as DualSPHysics' mDBC does (dry_ghost)
MDBC_WALLS = [{"mks": [0, 1, 2], "method": "mdbc", "slip": "no_slip", "density_floor": "dry_ghost"}]
NOMINAL = "_nominal"  # a nominally drawn run's case name and file name end so (_kind reads it)
STARTED = "_started"  # a run started from another's checkpoint (--start-from): its file's end


def case_at(dp: float, end: float, walls: str = "dbc", drawing: str = "xml") -> Case:
    """cases/turek_hron_fsi2.json at dp: the channel's walls 5 layers deep from z = 0 and
    0.41 outwards, reaching (inout layers + 4) dp past the channel's ends, as the XML's
    `tank_min_x = fluid_min_x - (inout_layers + 4) Dp`; the fluid from one dp inside the
    walls' inner layers (the XML draws it over 0..0.41 and the walls over its first and last
    rows), so its first row is one dp from the wall at every dp; cylinder, flag and zones
    keep their coordinates. walls: "dbc" (the _DBC_Def.xml) or "mdbc" (MDBC_WALLS).
    drawing: "xml" as above, or "nominal" (_nominal: every wet surface where the benchmark
    puts it)."""
    d = case_variant("turek_hron_fsi2.json", dp=dp, time__end=end)
    fluid = next(g for g in d["geometry"] if g["role"] == "fluid")
    fluid["point"][2] = round(dp, 12)
    fluid["size"][2] = round(0.41 - 2 * dp, 12)
    if walls == "mdbc":
        d["boundary_conditions"] = MDBC_WALLS
    wall = next(g for g in d["geometry"] if g["role"] == "boundary" and g["mk"] == 0)
    reach = (d["inout"][0]["layers"] + 4) * dp
    depth = (wall["fill"]["layers"] - 1) * dp
    wall["point"] = [round(-reach, 12), 0.0, round(-depth, 12)]
    wall["size"] = [round(2.5 + 2 * reach, 12), 0.0, round(0.41 + 2 * depth, 12)]
    if drawing == "nominal":
        _nominal(d, dp)
    return Case.model_validate(d)


def _nominal(d: dict, dp: float) -> None:
    """The XML's drawing puts every wall's outer particle row on the benchmark's surface,
    so the surface the fluid meets (half a dp beyond that row, as DBC keeps the fluid and
    as mDBC mirrors) lies half a dp outside it: at dp 0.005 the channel is 0.405 m high,
    the cylinder's radius 0.0525 m, and the flag 0.025 m thick with 5 rows of particles:
    its mass 25% high and, as CSM3's first frequency (within 1.2% with that mass) says, its
    bending stiffness about 28% high (docs/validation/csm3.md).
    Here the lattice is cell-centred across the channel (z nodes at (k + 1/2) dp), so that
    those surfaces lie where the benchmark puts them: the walls' inner rows at -dp/2 and
    0.41 + dp/2, the cylinder's particles within 0.05 - dp/2, the flag 4 rows across at
    dp 0.005 (its mass exact) with the structure as the CSM3 record's cell drawing
    (quadratic gradient correction, cell quadrature), and the cylinder drawn after the
    flag, so that the root inside it is rigid, as FEATFLOW's. Along x the lattice stays
    on the zones' faces: the tip's surface stays at 0.6 + dp/2, as the XML's."""
    d["name"] = "turek_hron_fsi2" + NOMINAL
    d["lattice_origin"] = [0.0, 0.0, round(dp / 2, 12)]
    fluid = next(g for g in d["geometry"] if g["role"] == "fluid")
    fluid["point"][2], fluid["size"][2] = round(dp / 2, 12), round(0.41 - dp, 12)
    wall = next(g for g in d["geometry"] if g["role"] == "boundary" and g["mk"] == 0)
    depth = (wall["fill"]["layers"] - 1) * dp
    wall["point"][2] = round(-dp / 2 - depth, 12)
    wall["size"][2] = round(0.41 + dp + 2 * depth, 12)
    cylinder = next(g for g in d["geometry"] if g["mk"] == 1)
    cylinder["radius"] = round(cylinder["radius"] - dp / 2, 12)
    flag = next(g for g in d["geometry"] if g["mk"] == 2)
    flag["point"][2] = round(flag["point"][2] + dp / 2, 12)
    flag["size"][2] = round(flag["size"][2] - dp, 12)
    d["geometry"].remove(cylinder)
    d["geometry"].append(cylinder)
    body = next(b for b in d["flexible_bodies"] if b["mk"] == 2)
    body["gradient_correction"], body["energy_quadrature"] = "quadratic", "cell"


def run_at(
    dp: float, end: float, walls: str = "dbc", drawing: str = "xml", start_from: Path | None = None
) -> Path:
    """The case at dp to `end`, checkpointed every 0.05 s; run again, it resumes. With
    start_from (another run of this scene, e.g. one whose forces were sampled every 0.005 s)
    it starts from that run's last checkpoint with today's probes, into a file of its own
    (name + STARTED)."""
    name = f"turek_hron_fsi2_dp{dp:g}" + ("_mdbc" if walls == "mdbc" else "")
    name += NOMINAL if drawing == "nominal" else ""
    name += STARTED if start_from is not None else ""
    out = ROOT / "results" / "validate" / f"{name}.h5"
    out.parent.mkdir(parents=True, exist_ok=True)
    resume = out.with_suffix(".ckpt.npz").is_file()
    runner = Runner(
        case_at(dp, end, walls, drawing),
        out,
        checkpoint_interval=0.05,
        resume=resume,
        start_from=None if resume else start_from,
    )
    try:
        with stop_on_signals(runner):  # a stop is checkpointed where it comes
            runner.run()
    except RunStopped as exc:
        raise SystemExit(f"turek_hron_fsi2 at dp {dp:g}: stopped: {exc}") from None
    return out


def still_drag(res: dict[str, dict[str, object]], t: np.ndarray, drag: np.ndarray) -> str:
    """The drag's mean while the flag is nearly still (uy(A)'s swings under STILL) against
    CFD2's, the same channel with the flag rigid: what the walls and the resolution do to
    the flow before the flag moves."""
    still = [p for p in res["uy_A_mm"]["periods"] if p["amplitude"] < STILL]
    if not still:
        return ""
    sel = (t >= still[0]["t0"]) & (t <= still[-1]["t1"])
    mean, ref = float(drag[sel].mean()), featflow_cfd2_values()["drag_Nm"]
    return (
        f"While the flag is nearly still ({still[0]['t0']:.2f}-{still[-1]['t1']:.2f} s, "
        f"uy(A)'s swings under {STILL:g} mm) the drag's mean is {mean:.1f} N/m against "
        f"CFD2's {ref:.1f} N/m for the rigid flag ({_err(mean, ref)})."
    )


def convergence(files: dict[str, h5py.File]) -> list[str]:
    """The runs' still-flag drags compared: one table per kind of walls over its
    resolutions (with the observed order), and one per resolution over its kinds of walls
    (DBC against mDBC, the XML's drawing against the nominal one)."""
    kinds = {label: _kind(f) for label, f in files.items()}
    dps = {label: float(f.attrs["dp"]) for label, f in files.items()}
    out: list[str] = []
    for kind in sorted(set(kinds.values())):
        group = {k: f for k, f in files.items() if kinds[k] == kind}
        if len({dps[k] for k in group}) > 1:
            out += drag_table(group, dps, order=True)
    for dp in sorted(set(dps.values()), reverse=True):
        group = {k: f for k, f in files.items() if dps[k] == dp}
        if len({kinds[k] for k in group}) > 1:
            out += drag_table(dict(sorted(group.items(), key=lambda kv: kinds[kv[0]])), dps)
    return out


def drag_table(
    files: dict[str, h5py.File], dps: dict[str, float], order: bool = False
) -> list[str]:
    """still_windows as a table, the runs in the given order (with order: coarsest first);
    past the ramp each drag against CFD2's steady one, and with order the observed order
    between the coarsest and the finest run."""
    labels = sorted(files, key=lambda k: -dps[k]) if order else list(files)
    windows = still_windows([series(files[k]) for k in labels])
    if not windows:
        return []
    ref = featflow_cfd2_values()["drag_Nm"]
    first, last = labels[0], labels[-1]
    rows = []
    for a, means in windows:
        cells = [f"{a:.1f}-{a + WINDOW:.1f}", *(f"{m:.1f}" for m in means)]
        cells.append(_err(means[-1], means[0]))
        past = a >= RAMP
        errs = [m / ref - 1 for m in means]
        cells += [f"{100 * e:+.1f}%" if past else "-" for e in errs]
        if order:
            p = observed_order(errs[0], errs[-1], dps[first] / dps[last]) if past else None
            cells.append("-" if p is None else f"{p:.2f}")
        rows.append("| " + " | ".join(cells) + " |")
    head = [
        "window [s]",
        *(f"drag {k} [N/m]" for k in labels),
        f"{last} against {first}",
        *(f"{k} against CFD2" for k in labels),
        *(["observed order"] if order else []),
    ]
    text = (
        f"The drag, window by window while every flag is still (uy(A) within {STILL:g} mm): "
        f"means over {WINDOW:g} s, low-passed at {FC:g} Hz; past the {RAMP:g} s ramp each "
        f"against CFD2's steady drag for the rigid flag ({ref:.1f} N/m)"
    )
    if order:
        text += (
            ", and the observed order ln(e_coarse / e_fine) / ln(dp_coarse / dp_fine) "
            f"between {first} and {last}"
        )
    return ["", text + ".", "", "| " + " | ".join(head) + " |", "|" + "---|" * len(head), *rows]


def _kind(f: h5py.File) -> str:
    """The run's walls, "dbc" or "mdbc" (mDBC where its case, the results' case attribute,
    has mDBC walls), and " nominal" after them where it is drawn so (_nominal)."""
    case = json.loads(str(f.attrs.get("case", "{}")))
    bcs = case.get("boundary_conditions") or []
    kind = "mdbc" if any(bc.get("method") == "mdbc" for bc in bcs) else "dbc"
    return kind + (" nominal" if str(case.get("name", "")).endswith(NOMINAL) else "")


def targets(res: dict[str, dict[str, object]]) -> str:
    """Issue #38's goal, read off the last period: uy(A)'s amplitude and both frequencies
    within 5% of FEATFLOW, ux(A)'s mean within 10%."""
    got = []
    for key, what, field, tol in (
        ("uy_A_mm", "uy(A) amplitude", "amplitude", 0.05),
        ("uy_A_mm", "uy(A) frequency", "freq", 0.05),
        ("ux_A_mm", "ux(A) frequency", "freq", 0.05),
        ("ux_A_mm", "ux(A) mean", "mean", 0.10),
    ):
        last, ref = res[key]["last"], res[key]["ref"]
        if last is None:
            got.append(f"{what}: no full period")
            continue
        err = last[field] / ref[field] - 1
        verdict = "within" if abs(err) <= tol else "outside"
        got.append(f"{what} {100 * err:+.1f}% ({verdict} {tol:.0%})")
    return "Goal (issue #38): " + "; ".join(got) + "."


def sphinxsys(results: dict[str, dict[str, dict[str, object]]]) -> list[str]:
    """SPHinXsys' own FSI2 (validate/reference/sphinxsys_fsi2_regression.csv) against
    FEATFLOW, and each run's last period against it: a published SPH result on the same
    benchmark, so where flexsph differs from FEATFLOW, whether SPH itself does."""
    sph, ref = sphinxsys_fsi2_values(), featflow_fsi2_values()
    cells = [
        f"{key[:2]}(A) {v['mean']:.2f} ± {v['amplitude']:.2f} mm (amplitude "
        f"{_err(v['amplitude'], ref[key]['amplitude'])} against FEATFLOW)"
        for key, v in sph.items()
    ]
    runs = []
    for label, res in results.items():
        last = res["uy_A_mm"]["last"]
        if last is not None:
            a = sph["uy_A_mm"]["amplitude"]
            runs.append(f"{label} {last['amplitude']:.1f} mm ({_err(last['amplitude'], a)})")
    text = (
        "A published SPH result: SPHinXsys' own FSI2, its test_2d_fsi2 regression run "
        "(fluid D/10, the flag 4 particles across, every body drawn cell-centred inside its "
        "outline; the file's header says the rest), over its last full period: "
        + "; ".join(cells)
        + ". Its snapshots carry no times, so it gives no frequency."
    )
    if runs:
        text += " uy(A)'s amplitude against it: " + ", ".join(runs) + "."
    return ["", text]


def _err(value: float, ref: float) -> str:
    return f"{100 * (value / ref - 1):+.0f}%" if ref else "-"


def table(label: str, res: dict[str, dict[str, object]]) -> list[str]:
    rows = []
    for key in QUANTITIES:
        r, ref = res[key], res[key]["ref"]
        last = r["last"]
        if last is None:
            rows.append(f"| {label} | {key} | no full period after {RAMP:g} s | | | | | | |")
            continue
        g = r["growth"]
        rows.append(
            f"| {label} | {key} | {last['mean']:.2f} | {ref['mean']:.2f} | "
            f"{last['amplitude']:.2f} | {ref['amplitude']:.2f} | "
            f"{_err(last['amplitude'], ref['amplitude'])} | {last['freq']:.2f} | "
            f"{ref['freq']:.2f} | {'-' if g is None else f'{g:+.3f}'} | "
            f"{last['t0']:.2f}-{last['t1']:.2f} |"
        )
    return rows


def plot(runs: dict[str, h5py.File], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ref = featflow_fsi2_values()
    fig, axes = plt.subplots(4, 1, figsize=(9, 10), sharex=True)
    for label, f in runs.items():
        for ax, (t, y) in zip(axes, series(f).values(), strict=True):
            ax.plot(t, y, lw=0.8, label=f"flexsph {label}")
    for ax, key in zip(axes, QUANTITIES, strict=True):
        r = ref[key]
        for v in (r["mean"] - r["amplitude"], r["mean"] + r["amplitude"]):
            ax.axhline(v, color="k", ls="--", lw=0.8)
        ax.set_ylabel(key.replace("_", " "))
    axes[0].legend(fontsize="small")
    axes[-1].set_xlabel("t [s]")
    fig.suptitle(f"Turek-Hron FSI2: flexsph (low-passed at {FC:g} Hz) and FEATFLOW's mean ± amp")
    fig.tight_layout()
    fig.savefig(path, dpi=100)


def report(runs: dict[str, Path]) -> str:
    files = {label: h5py.File(p, "r") for label, p in runs.items()}
    try:
        lines = [
            "# Turek-Hron FSI2: flexsph against FEATFLOW",
            "",
            "Generated by `python -m validate.fsi2` from the runs of "
            "`python -m validate.fsi --cases turek_hron_fsi2` (validate/fsi2.py says how). "
            "Each figure is over the last full period (minimum to minimum) of the "
            f"quantity low-passed at {FC:g} Hz: mean = (max + min) / 2, amplitude = "
            "(max - min) / 2, as FEATFLOW's table. FEATFLOW: Turek & Hron (2006), taken "
            "in the periodic state. Growth: d ln(amplitude) / dt over the last four "
            "swings; about 0 once the state is periodic.",
            "",
            "| run | quantity | mean | FEATFLOW mean | amplitude | FEATFLOW amplitude | "
            "err | freq [Hz] | FEATFLOW freq | growth [1/s] | last period [s] |",
            "|---|---|---|---|---|---|---|---|---|---|---|",
        ]
        results = {label: compare(f) for label, f in files.items()}
        for label, f in files.items():
            end = float(f["probes/point_A/time"][-1])
            lines += table(f"{label} (to {end:.2f} s)", results[label])
        for label, f in files.items():
            res = results[label]
            uy = res["uy_A_mm"]["periods"]
            lines += [
                "",
                f"{label}: uy(A)'s swings after the ramp (end of swing, amplitude): "
                + (
                    ", ".join(f"{p['t1']:.2f} s {p['amplitude']:.1f} mm" for p in uy[-12:])
                    + (" (the last 12)" if len(uy) > 12 else "")
                    if uy
                    else "none yet"
                )
                + ". "
                + still_drag(res, *series(f)["drag_Nm"])
                + " "
                + targets(res),
            ]
        lines += sphinxsys(results)
        lines += convergence(files)
        png = OUT / "turek_hron_fsi2_featflow.png"
        plot(files, png)
        lines += ["", f"![FSI2 against FEATFLOW]({png.name})", ""]
    finally:
        for f in files.values():
            f.close()
    return "\n".join(lines)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument(
        "--h5",
        action="append",
        help="label=path of a run of the case (repeatable); default: "
        "dp0.005=results/validate/turek_hron_fsi2.h5",
    )
    ap.add_argument("--dp", type=float, help="also run (or resume) the case at this dp")
    ap.add_argument("--end", type=float, default=15.0, help="the --dp run's end [s]")
    ap.add_argument(
        "--walls",
        choices=("dbc", "mdbc"),
        default="dbc",
        help="the --dp run's walls: the _DBC_Def.xml's, or the _mDBC_Def.xml's mDBC no-slip "
        "on channel, cylinder and flag",
    )
    ap.add_argument(
        "--drawing",
        choices=("xml", "nominal"),
        default="xml",
        help="the --dp run's drawing: the XML's, or every wet surface where the benchmark "
        "puts it (validate.fsi2._nominal)",
    )
    ap.add_argument(
        "--start-from",
        type=Path,
        metavar="RUN.h5",
        help="start the --dp run from that run's last checkpoint (the same scene), with "
        "today's probes; written beside it with the suffix _started",
    )
    a = ap.parse_args()
    pairs = a.h5 or [f"dp0.005={ROOT / 'results' / 'validate' / 'turek_hron_fsi2.h5'}"]
    runs = {s.split("=", 1)[0]: Path(s.split("=", 1)[1]) for s in pairs}
    if a.dp:
        label = f"dp{a.dp:g}" + (" mdbc" if a.walls == "mdbc" else "")
        label += " nominal" if a.drawing == "nominal" else ""
        label += " started" if a.start_from else ""
        runs[label] = run_at(a.dp, a.end, a.walls, a.drawing, a.start_from)
    md = OUT / "turek_hron_fsi2_featflow.md"
    md.write_text(report(runs))
    print(md.read_text())


if __name__ == "__main__":
    main()

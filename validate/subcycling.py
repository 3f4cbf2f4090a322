"""Structure sub-cycling against the single-rate scheme at the slides' resolution
(`make validate-subcycling`): the same case run twice, `body_subcycling` off and on (or,
with --mode auto, the default's own choice of k), from one command. Reports the fluid steps,
the sub-steps per fluid step, the wall-time ratio and the difference between the two flap-tip
histories, as a Markdown record and a plot in docs/validation/.

The CI test (tests/coupling/test_fsi.py) makes the same comparison on a coarse dam break FSI;
this is the deep rolling tank at dp = 1 mm, where the flap's sound-speed limit is 2.4 times smaller
than the fluid's at rest (k = 3).

Two things differ between the schemes: the structure's coupling (the fluid force held over k
sub-steps, the structure seen by the fluid once per fluid step) and the fluid's step (k times
larger). --control tells them apart with a third run: the sub-cycled coupling with the fluid
held at the single-rate step (k sub-steps of a k-th of it). Control against single-rate is
the coupling's own error; sub-cycled against control is the fluid's larger step.

--floor adds the single-rate scheme in double precision: how far the reference history moves
when only its rounding changes. A steep impact rise turns a few milliseconds of lag into tens
of percent pointwise, so the sub-cycled difference is read against that floor as well as
against the fixed tolerance. --precision double runs both schemes in double instead: the
sub-cycling's own difference, away from single precision's rounding.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import h5py

from schemas.case import Case
from solver.coupling.solver import CoupledSolver
from solver.run.runner import Runner
from validate.rolling_tank import flap_bending
from validate.subcycling_measure import (
    bend_text,
    compare,
    interior_text,
    structure_interior,
    within,
)
from validate.yardstick import yardstick

ROOT = Path(__file__).resolve().parent.parent
OUT = ROOT / "docs" / "validation"
TIP = {
    "rolling_tank_deep": "flap_tip",
    "rolling_tank_hanging": "flap_tip",
    "dambreak2d_fsi": "plate_tip",
}
TOLERANCE = 0.05  # largest history difference, as a fraction of the largest tip bending


def hold_fluid_step(solver: CoupledSolver, k: int) -> None:
    """The control: k structure sub-steps per fluid step, while dt_finish_coupled keeps the
    fluid at the single-rate step (its ksub argument stays 1: min(fluid, structure limit))."""
    solver.k = k
    solver.choose_substeps = lambda dt_fluid, dt_struct: k  # type: ignore[method-assign]


def run_mode(
    name: str,
    mode: str,
    end: float,
    work: Path,
    cfl: float | None = None,
    tag: str = "",
    control_k: int = 0,
    precision: str | None = None,
) -> dict[str, object]:
    path = ROOT / "cases" / f"{name}.json"
    d = json.loads(path.read_text())
    d["numerics"]["body_subcycling"] = "off" if mode == "control" else mode
    if cfl is not None:
        d["numerics"]["cfl"] = cfl
    if precision is not None:
        d["numerics"]["precision"] = precision
    d["time"]["output_interval"] = max(d["time"]["output_interval"], end / 4)
    case = Case.model_validate(d)
    out = work / f"{name}_{mode}{tag}.h5"
    runner = Runner(case, out, base_dir=path.parent, end_time=end, progress=False)
    if mode == "control":
        assert isinstance(runner.solver, CoupledSolver)
        hold_fluid_step(runner.solver, control_k)
    runner.run()
    return load_mode(name, mode, work, int(getattr(runner.solver, "k", 1)), tag)


def load_mode(
    name: str, mode: str, work: Path, k: int | None = None, tag: str = ""
) -> dict[str, object]:
    """A finished run's figures from its results file (--from-results rebuilds the record
    without running again; k, the last sub-step count, is then read from the step ratio)."""
    path = ROOT / "cases" / f"{name}.json"
    case = Case.model_validate_json(path.read_text())
    with h5py.File(work / f"{name}_{mode}{tag}.h5", "r") as f:
        tm = json.loads(f.attrs["timing"])
        device = str(f.attrs.get("device", "?"))
        g = f["probes"][TIP[name]]
        t, pos, disp = g["time"][:], g["position"][:], g["displacement"][:]
        interior = structure_interior(f)
    if name.startswith("rolling_tank"):  # the tank's own roll series
        bend = flap_bending(case, t, pos, disp)
    else:
        bend = disp[:, 0]
    return {
        "mode": mode,
        "steps": tm["steps"],
        "sim_time": tm["sim_time"],
        "wall_s": tm["wall_time"],
        "k_last": k,
        "excluded": tm["n_excluded"],
        "stopped": tm["stopped"],
        "particles": tm["n_particles"],
        "t": t,
        "bend": bend,
        "device": device,
        **interior,
    }


def plot(
    a: dict,
    b: dict,
    name: str,
    tag: str = "",
    control: dict | None = None,
    floor: dict | None = None,
) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(8, 3.5))
    ax.plot(a["t"], a["bend"] * 1e3, label=f"single-rate ({a['steps']} steps)")
    ax.plot(
        b["t"], b["bend"] * 1e3, "--", label=f"sub-cycled, k = {b['k_last']} ({b['steps']} steps)"
    )
    if control:
        ax.plot(
            control["t"],
            control["bend"] * 1e3,
            ":",
            label=f"control: k = {control['k_last']} at the single-rate step "
            f"({control['steps']} steps)",
        )
    if floor:
        ax.plot(
            floor["t"],
            floor["bend"] * 1e3,
            "-.",
            lw=1,
            label=f"single-rate in double precision ({floor['steps']} steps)",
        )
    ax.set_xlabel("t [s]")
    ax.set_ylabel("tip bending [mm]")
    ax.set_title(f"{name}: structure sub-cycling against single-rate")
    ax.legend()
    fig.tight_layout()
    path = OUT / f"{name}_subcycling{tag}.png"
    fig.savefig(path, dpi=110)
    return path


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--case", default="rolling_tank_deep", choices=sorted(TIP))
    ap.add_argument("--end", type=float, default=0.4, help="simulated time [s]")
    ap.add_argument("--no-record", action="store_true", help="print only")
    ap.add_argument("--cfl", type=float, help="the case's numerics.cfl replaced (both runs)")
    ap.add_argument(
        "--mode",
        choices=("on", "auto"),
        default="on",
        help="the sub-cycled run's body_subcycling: 'on' (k from the two "
        "limits) or 'auto' (the default's capped k; its record gets _auto)",
    )
    ap.add_argument(
        "--from-results",
        action="store_true",
        help="rebuild the record from results/validate/<case>_{off,MODE}.h5 "
        "(and _control.h5 with --control)",
    )
    ap.add_argument(
        "--keep-single",
        action="store_true",
        help="reuse results/validate/<case>_off.h5 and rerun the sub-cycled runs "
        "(after a change to the sub-cycled scheme only: single-rate is untouched)",
    )
    ap.add_argument(
        "--control",
        action="store_true",
        help="a third run: the sub-cycled coupling at the single-rate fluid step",
    )
    ap.add_argument(
        "--floor",
        action="store_true",
        help="a third run: the single-rate scheme in double precision, the "
        "reference's sensitivity to rounding (reused from its results file with "
        "--from-results)",
    )
    ap.add_argument(
        "--keep-floor",
        action="store_true",
        help="with --floor: reuse results/validate/<case>_off_double.h5 (after a "
        "change that touches single precision only)",
    )
    ap.add_argument(
        "--precision",
        choices=("single", "double"),
        default="single",
        help="both runs' precision; double gets its own results files and record "
        "(_double), away from the single-precision rounding floor",
    )
    ap.add_argument(
        "--note",
        default="",
        help="how the runs were made, for the record (e.g. what shared the cores)",
    )
    a = ap.parse_args()
    if a.floor and a.precision == "double":
        ap.error(
            "--floor is the single-rate scheme in double against single precision: "
            "drop it with --precision double"
        )
    prec = a.precision if a.precision == "double" else None
    work = ROOT / "results" / "validate"
    work.mkdir(parents=True, exist_ok=True)
    tag = (f"_cfl{a.cfl:g}" if a.cfl is not None else "") + ("_double" if prec else "")
    rtag = tag + ("_auto" if a.mode == "auto" else "")  # the record's and the plot's
    if a.from_results:
        single = load_mode(a.case, "off", work, 1, tag)
        sub = load_mode(a.case, a.mode, work, None, tag)
        sub["k_last"] = round(single["steps"] / sub["steps"])
    else:
        single = (
            load_mode(a.case, "off", work, 1, tag)
            if a.keep_single
            else run_mode(a.case, "off", a.end, work, a.cfl, tag, precision=prec)
        )
        sub = run_mode(a.case, a.mode, a.end, work, a.cfl, tag, precision=prec)
    control = None
    if a.control:
        k = int(sub["k_last"])
        if a.from_results and (work / f"{a.case}_control{tag}.h5").is_file():
            control = load_mode(a.case, "control", work, k, tag)
        else:
            control = run_mode(
                a.case, "control", a.end, work, a.cfl, tag, control_k=k, precision=prec
            )
    floor = None
    if a.floor:
        ftag = tag + "_double"
        if (a.from_results or a.keep_floor) and (work / f"{a.case}_off{ftag}.h5").is_file():
            floor = load_mode(a.case, "off", work, 1, ftag)
        else:
            floor = run_mode(a.case, "off", a.end, work, a.cfl, ftag, precision="double")
    c = compare(single, sub)
    for r in (single, sub) + ((control,) if control else ()) + ((floor,) if floor else ()):
        print(json.dumps({k: v for k, v in r.items() if k not in ("t", "bend")}), flush=True)
    print(json.dumps(c))
    cc = cs = None
    if control:
        cc, cs = compare(single, control), compare(control, sub)
        print(json.dumps({"control_vs_single": cc, "sub_vs_control": cs}))
    if a.no_record:
        return
    OUT.mkdir(parents=True, exist_ok=True)
    png = plot(single, sub, a.case, rtag, control, floor)
    cfl_arg = f" --cfl {a.cfl:g}" if a.cfl is not None else ""
    if a.mode == "auto":
        cfl_arg += " --mode auto"
    if prec:
        cfl_arg += " --precision double"
    control_row = control_text = floor_row = floor_text = ""
    if floor:
        cfl_arg += " --floor" + (" --keep-floor" if a.keep_floor else "")
        cf = compare(single, floor)
        print(json.dumps({"floor_vs_single": cf}))
        floor_row = (
            f"| floor: single-rate in double precision | {floor['steps']:,} | 1 | "
            f"{floor['wall_s']:.0f} |\n"
        )
        floor_text = (
            "\n\nThe reference's sensitivity to rounding (the floor run: the single-rate scheme "
            "in double precision, nothing else changed), against single-rate in single: at "
            f"most {cf['max_diff_mm']:.3f} mm ({100 * cf['max_diff_rel_peak']:.1f}% of the "
            f"peak), best lag {cf['lag_ms']:+.1f} ms, aligned {cf['aligned_diff_mm']:.2f} mm "
            f"({100 * cf['aligned_diff_mm'] / cf['peak_mm']:.1f}%). The sub-cycled history "
            f"is {within(c['max_diff_mm'], cf['max_diff_mm'])} that floor pointwise "
            f"({c['max_diff_mm']:.2f} against {cf['max_diff_mm']:.2f} mm), "
            f"{within(c['lag_ms'], cf['lag_ms'])} it in lag ({abs(c['lag_ms']):.1f} against "
            f"{abs(cf['lag_ms']):.1f} ms) and "
            f"{within(c['aligned_diff_mm'], cf['aligned_diff_mm'])} it aligned "
            f"({c['aligned_diff_mm']:.2f} against {cf['aligned_diff_mm']:.2f} mm). The floor "
            f"run's excluded particles: {floor['excluded']}."
        )
    if a.keep_single:
        cfl_arg += " --keep-single"
    if control and cc and cs:
        cfl_arg += " --control"
        control_row = (
            f"| control: sub-cycled coupling at the single-rate step | "
            f"{control['steps']:,} | {control['k_last']} | "
            f"{control['wall_s']:.0f} |\n"
        )
        control_text = (
            "\n\nThe two causes apart (the control run: the sub-cycled coupling, the fluid "
            "held at the single-rate step). The coupling's own error, control against "
            f"single-rate: at most {cc['max_diff_mm']:.3f} mm "
            f"({100 * cc['max_diff_rel_peak']:.1f}% of the peak; tolerance "
            f"{100 * TOLERANCE:.0f}%: "
            f"{'met' if cc['max_diff_rel_peak'] < TOLERANCE else 'NOT met'}), best lag "
            f"{cc['lag_ms']:+.1f} ms. The fluid's {control['k_last']} times larger step, "
            f"sub-cycled against control: at most {cs['max_diff_mm']:.3f} mm "
            f"({100 * cs['max_diff_rel_peak']:.1f}%), best lag {cs['lag_ms']:+.1f} ms "
            f"(aligned: {cs['aligned_diff_mm']:.2f} mm)."
        )
    (OUT / f"{a.case}_subcycling{rtag}.md").write_text(
        f"# {a.case}: structure sub-cycling against single-rate\n\n"
        f"{single['particles']:,} particles, {a.end:g} s simulated, {a.precision} precision"
        + (" (the floor run double)" if floor else "")
        + f", on {single['device']}; "
        f"`python -m validate.subcycling --case {a.case} "
        f"--end {a.end:g}{cfl_arg}` "
        + (
            "(this record from one such run)"
            if not a.from_results
            else "(this record rebuilt with --from-results from the runs' results files)"
        )
        + ("; the single-rate run reused from its results file" if a.keep_single else "")
        + (f"; {a.note}" if a.note else "")
        + "."
        + yardstick(str(single["device"]))
        + "\n\n"
        "| scheme | fluid steps | structure sub-steps per fluid step | wall [s] |\n"
        "|---|---|---|---|\n"
        f"| single-rate | {single['steps']:,} | 1 | {single['wall_s']:.0f} |\n"
        f"| sub-cycled | {sub['steps']:,} | {sub['k_last']} | {sub['wall_s']:.0f} |\n"
        f"{control_row}{floor_row}\n"
        f"Wall-time ratio {c['wall_ratio']:.2f}, fluid-step ratio {c['step_ratio']:.2f}. "
        f"{bend_text(a.case)}: largest "
        f"{c['peak_mm']:.2f} mm single-rate; the two histories differ by at most "
        f"{c['max_diff_mm']:.3f} mm ({100 * c['max_diff_rel_peak']:.1f}% of that; "
        f"tolerance {100 * TOLERANCE:.0f}%, as tests/coupling/test_fsi.py holds the coarse dam "
        f"break FSI to: {'met' if c['max_diff_rel_peak'] < TOLERANCE else 'NOT met'}). "
        f"Peaks: {c['peak_a_mm']:.2f} mm at t = {c['peak_a_t']:.3f} s single-rate, "
        f"{c['peak_b_mm']:.2f} mm at {c['peak_b_t']:.3f} s sub-cycled. Shifted by the lag that "
        f"best aligns them (sub-cycled {abs(c['lag_ms']):.1f} ms "
        f"{'behind' if c['lag_ms'] >= 0 else 'ahead'}), the histories differ by "
        f"at most {c['aligned_diff_mm']:.2f} mm "
        f"({100 * c['aligned_diff_mm'] / c['peak_mm']:.1f}% of the peak). "
        f"Excluded particles: {single['excluded']} and {sub['excluded']}.\n\n"
        + interior_text(
            [("single-rate", single), ("sub-cycled", sub)]
            + ([("control", control)] if control else [])
            + ([("floor", floor)] if floor else [])
        )
        + f"{control_text}{floor_text}\n\n"
        f"![{a.case}]({png.name})\n"
    )
    print(f"-> {OUT / f'{a.case}_subcycling{rtag}.md'}")


if __name__ == "__main__":
    main()

"""Why CSM3's period means drift: the second bending mode seen once per period.

Released from rest, undeflected, each bending mode i of the beam moves as
s_i (1 - cos 2 pi f_i t), s_i its share of the static deflection at point A. uy's upper
turning points fall at t_k = k / f1 and its lower ones half a period later; there mode 2
adds s2 (1 - cos 2 pi f2 t_k), and since f2 t_k = 6 k + (f2 - 6 f1) t_k, that is
s2 (1 - cos 2 pi delta t_k) with delta = f2 - 6 f1: the stroboscope of mode 2 at mode 1's
rate. Both turning points, and with them a period's mean, drift by up to 2 s2 over a beat
of 1 / |delta| seconds. f2 is close to 6 f1 for this beam, so delta is a small difference
of two large numbers, and a period's mean at a given time depends on it. The model is
approximate: mode 1 is flat at its crests, so a period's extreme moves towards mode 2's
nearest crest and gains a little (on two pure modes with these figures the fitted s2 is 10%
above the true one; tests/validate/test_csm3_beat.py).

This reads the CSM3 runs of `make validate` (results/validate, run if missing), measures
f1, f2 and mode 2's amplitude from the spectrum of uy (Hann window, zero-padded, peaks
refined by a parabola through the log magnitudes), fits s2 to the upper turning points
with delta fixed from the spectrum, and writes docs/validation/csm3_beat.md. FEATFLOW's
history (validate/reference/turek_hron_csm3_featflow_l4_dt0p005.csv) is measured the
same way.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from validate.csm3 import OUT, ROOT, run
from validate.periodic import deep_minima, period_between
from validate.reference import featflow_csm3, featflow_csm3_values

DT = 0.005  # resampling step [s]: the probes' and FEATFLOW's interval


def _peak(f: np.ndarray, mag: np.ndarray, lo: float, hi: float) -> tuple[float, float]:
    """Frequency and magnitude of the largest peak in [lo, hi], refined by a parabola
    through the log magnitudes of its bin and the two beside it."""
    idx = np.flatnonzero((f > lo) & (f < hi))
    k = idx[np.argmax(mag[idx])]
    a, b, c = np.log(mag[k - 1 : k + 2])
    off = 0.5 * (a - c) / (a - 2 * b + c)
    return float(f[k] + off * (f[1] - f[0])), float(np.exp(b - 0.25 * (a - c) * off))


def spectrum_modes(t: np.ndarray, y: np.ndarray) -> dict[str, float]:
    """f1, f2 [Hz] and mode 2's amplitude a2 [units of y] of a uy history."""
    tt = np.arange(t[0], t[-1], DT)
    yy = np.interp(tt, t, y)
    yy = yy - yy.mean()
    w = np.hanning(len(tt))
    n = 16 * len(tt)
    mag = np.abs(np.fft.rfft(yy * w, n)) * 2 / w.sum()
    f = np.fft.rfftfreq(n, DT)
    f1, _ = _peak(f, mag, 0.8, 1.4)
    f2, a2 = _peak(f, mag, 5.0, 8.0)
    return {"f1": f1, "f2": f2, "a2": a2, "delta": f2 - 6 * f1}


def turning_points(t: np.ndarray, y: np.ndarray) -> list[dict[str, float]]:
    """Each full period (minimum to minimum): its middle, lowest and highest uy, mean."""
    m = deep_minima(t, y)
    return [
        {"t": 0.5 * (a + b), **period_between(t, y, a, b)}
        for a, b in zip(m[:-1], m[1:], strict=True)
    ]


def fit_s2(periods: list[dict[str, float]], delta: float) -> tuple[float, float] | None:
    """s2 and the rms residual [mm] of the upper turning points against
    c + s2 (1 - cos 2 pi delta t); None where the record is too short a part of the beat
    for s2 to show (less than a tenth of 1 - cos's range covered)."""
    t = np.array([p["t"] for p in periods])  # a period's middle: its maximum, about
    g = 1 - np.cos(2 * np.pi * delta * t)
    if np.ptp(g) < 0.2:
        return None
    a = np.column_stack([np.ones_like(g), g])
    y = np.array([p["max"] for p in periods])
    coef, *_ = np.linalg.lstsq(a, y, rcond=None)
    return float(coef[1]), float(np.sqrt(np.mean((a @ coef - y) ** 2)))


def row(
    label: str, t: np.ndarray, uy_mm: np.ndarray, table_mean: float
) -> tuple[str, dict[str, float]]:
    s = spectrum_modes(t, uy_mm)
    per = turning_points(t, uy_mm)
    fit = fit_s2(per, s["delta"])
    first, last = per[0], per[-1]
    beat = 1 / abs(s["delta"]) if s["delta"] else float("inf")
    fit_s = f"{fit[0]:.2f} ({fit[1]:.2f})" if fit else "-"
    return (
        f"| {label} | {t[-1]:.0f} | {s['f1']:.4f} | {s['f2']:.3f} | "
        f"{s['f2'] / s['f1']:.4f} | {s['delta']:+.4f} | {beat:.0f} | {s['a2']:.2f} | "
        f"{fit_s} | {first['max']:+.2f} -> {last['max']:+.2f} | "
        f"{first['min']:.2f} -> {last['min']:.2f} | {first['mean']:.3f} -> "
        f"{last['mean']:.3f} ({100 * (last['mean'] / table_mean - 1):+.2f}%) |"
    ), {
        **s,
        "t_last": last["t"],
        "mean_first": first["mean"],
        "mean_last": last["mean"],
        "drift": last["mean"] - first["mean"],
    }


def linear_ratios(across: tuple[int, ...]) -> tuple[float, dict[int, float]]:
    """f2/f1 about the reference state: finite elements (validate.beam_fem) and the cell
    drawing's linearised kernel (validate.beam_operator) at each number across."""
    from schemas.case import Case
    from solver.device.opencl import select_device
    from validate.beam_fem import beam_fem
    from validate.beam_operator import BEAM_T, beam_response
    from validate.csm3 import case_dict

    fem = beam_fem(200, 8)
    dev, _ = select_device(None)
    out = {}
    for n in across:
        d = case_dict("cell", BEAM_T / n)
        d["numerics"]["precision"] = "double"
        out[n] = beam_response(Case.model_validate(d), dev)["ratio"]
    return fem["freq2"] / fem["freq"], out


def discussion(
    featflow: dict[str, float], cell4: dict[str, float], cell8: dict[str, float], table: float
) -> list[str]:
    """What the linear operator and FEATFLOW's time step say about delta (10 s rows)."""
    fem, lin = linear_ratios((4, 8, 16))
    f1 = cell8["f1"]
    d_lin = (lin[8] - lin[4]) * f1
    conv = cell8["delta"] + (fem - lin[8]) * f1
    dt = 0.005  # FEATFLOW's history and table
    e1, e2 = ((2 * np.pi * f * dt) ** 2 / 12 for f in (featflow["f1"], featflow["f2"]))
    shift = -(e2 * featflow["f2"] - 6 * e1 * featflow["f1"])
    t = featflow["t_last"]
    drift_conv = featflow["drift"] * (
        (1 - np.cos(2 * np.pi * (featflow["delta"] - shift) * t))
        / (1 - np.cos(2 * np.pi * featflow["delta"] * t))
    )
    return [
        "## delta from the linear operator, and FEATFLOW's time step",
        "",
        "About the reference state (validate.beam_operator, docs/validation/csm3_operator.md) "
        f"f2/f1 is {fem:.4f} by finite elements; the cell drawing's linearised kernel gives "
        f"{lin[4]:.4f}, {lin[8]:.4f} and {lin[16]:.4f} at 4, 8 and 16 across. From 4 to 8 "
        f"across the linear ratio rises by {lin[8] - lin[4]:.4f}, {d_lin:+.4f} Hz of delta at "
        f"f1 = {f1:.3f} Hz; the time-domain delta (10 s rows) rose by "
        f"{cell8['delta'] - cell4['delta']:+.4f} Hz. The linear gap left at 8 across, "
        f"{fem - lin[8]:.4f}, puts the converged drawing's delta near {conv:+.4f} Hz, "
        f"against FEATFLOW's {featflow['delta']:+.4f}.",
        "",
        "One candidate for the difference, not verified here (FEATFLOW's time scheme is "
        "not in this repository's references): its time step. A second-order implicit "
        "scheme of the Crank-Nicolson family lowers a mode's frequency by about "
        "(2 pi f dt)^2 / 12; at dt = 0.005 s that is "
        f"{100 * e2:.2f}% at f2 and {100 * e1:.3f}% at f1, which moves delta by "
        f"{shift:+.4f} Hz: without it FEATFLOW's delta would be about "
        f"{featflow['delta'] - shift:+.4f} Hz, next to the converged drawing's "
        f"{conv:+.4f}. flexsph's explicit step is hundreds of times shorter, so its own "
        "time error in delta is negligible. Scaled by the beat's 1 - cos 2 pi delta t at "
        f"t = {featflow['t_last']:.2f} s, FEATFLOW's period mean would then have moved "
        f"{drift_conv:+.2f} mm from its first period instead of {featflow['drift']:+.2f}, "
        f"to {featflow['mean_first'] + drift_conv:.3f} mm, against its history's "
        f"{featflow['mean_last']:.3f} there and the table's {table:.3f} (the cell drawing "
        f"at dp 0.0025: {cell8['mean_last']:.3f}).",
        "",
    ]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument(
        "--runs",
        default="xml:0.005@10,cell:0.005@10,cell:0.0025@10,"
        "xml:0.005@5,xml:0.0025@5,cell:0.005@5,cell:0.0025@5,cell:0.00125@5",
        help="runs of validate.csm3, each drawing:dp@end",
    )
    ap.add_argument("--precision", default="single")
    a = ap.parse_args()
    work = ROOT / "results" / "validate"
    work.mkdir(parents=True, exist_ok=True)
    table = featflow_csm3_values()["uy_A_mm"]["mean"]
    hist = featflow_csm3()
    text, featflow = row(
        "FEATFLOW level 4, dt 0.005 (history)", hist[:, 0], hist[:, 2] * 1e3, table
    )
    rows, stats = [text], {}
    for tok in a.runs.split(","):
        drawing, _, rest = tok.partition(":")
        dp_s, _, end_s = rest.partition("@")
        res, _ = run(float(dp_s), None, float(end_s), a.precision, work, drawing, reuse=True)
        text, stats[tok] = row(
            f"flexsph {drawing}, dp {dp_s}", res["t"], res["u"][:, 2] * 1e3, table
        )
        rows.append(text)
        print(text, flush=True)
    tail = []
    if "cell:0.005@10" in stats and "cell:0.0025@10" in stats:
        tail = discussion(featflow, stats["cell:0.005@10"], stats["cell:0.0025@10"], table)
    lines = [
        "# CSM3: why a period's mean depends on when it is taken",
        "",
        f"Regenerated by `python -m validate.csm3_beat` (part of `make validate`; "
        f"{Path(__file__).name}'s docstring has the derivation). Point A's uy [mm]. "
        "Released from rest, mode 2 adds s2 (1 - cos 2 pi delta t) to every turning point "
        "of uy, delta = f2 - 6 f1, so both turning points and a period's mean drift by up "
        "to 2 s2 over a beat of 1/|delta| s. f1, f2 and mode 2's amplitude a2 are "
        "measured from the spectrum of uy over the whole record (Hann window); s2 is "
        "fitted to the upper turning points with delta fixed (rms residual in brackets; "
        "'-' where the record covers too little of the beat). The last column's error is "
        f"against FEATFLOW's table (uy mean {table} mm, taken at 10 s). The frequency "
        "resolution of a 5 s record is coarser: compare a drawing's 5 s and 10 s rows "
        "for the uncertainty of delta.",
        "",
        "| run | record [s] | f1 [Hz] | f2 [Hz] | f2/f1 | delta [Hz] | beat [s] | a2 | "
        "s2 fitted | upper turning point, first -> last period | lower turning point | "
        "period mean, first -> last |",
        "|" + "---|" * 12,
        *rows,
        "",
        *tail,
    ]
    (OUT / "csm3_beat.md").write_text("\n".join(lines))
    print(f"wrote {OUT / 'csm3_beat.md'}")


if __name__ == "__main__":
    main()

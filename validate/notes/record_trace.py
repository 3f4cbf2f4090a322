"""A tip-displacement curve read back from a validation record's plot, to compare a rerun with
a record made before records kept their probe series as CSV (docs/validation/<record>/).

The plot is validate.fsi's: the first axes hold the tip's ux in matplotlib's first colour.
Per pixel column, the pixels of that colour (anti-aliased: each pixel is taken as a blend of
the colour and the white background) that continue the curve from the previous column give
the line's centre there, weighted by their share of the colour (a straight piece of line is
symmetric about its centre, steep or not); columns where anything else touches the line
(uz, drawn over it; the legend) are left out. The axes' tick marks turn rows into
millimetres and columns into seconds: at the records' 110 dpi a pixel is about 0.8 mm and
7 ms.

    python -m validate.notes.record_trace docs/validation/rolling_tank_deep.png \\
        results/validate/rolling_tank_deep.h5 --yticks 100,50,0,-50,-100 --xticks 0,1,2,3,4,5
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass
from pathlib import Path

import h5py
import numpy as np

C0 = (31.0, 119.0, 180.0)  # matplotlib's first colour, the records' ux
WHITE = np.array([255.0, 255.0, 255.0])


@dataclass
class Trace:
    t: np.ndarray  # column centres [s]
    y: np.ndarray  # the line's centre in each column [mm] (colour-weighted)
    mm_per_px: float
    s_per_px: float


def _dark(img: np.ndarray) -> np.ndarray:
    return img.sum(axis=2) < 200


def _axes(img: np.ndarray) -> tuple[int, int, int, int, int]:
    """Rows of the first axes' top and bottom spines, its left and right spine columns, and
    the row of the lowest spine (the x tick marks hang below it)."""
    dark = _dark(img)
    rows = np.nonzero(dark.sum(axis=1) > 0.6 * img.shape[1])[0]
    cols = np.nonzero(dark.sum(axis=0) > 0.3 * img.shape[0])[0]
    if len(rows) < 2 or len(cols) < 2:
        raise ValueError("no axes frame found in the plot")
    return int(rows[0]), int(rows[1]), int(cols[0]), int(cols[-1]), int(rows[-1])


def _marks(line: np.ndarray, lo: int, hi: int) -> np.ndarray:
    """Centres of the runs of dark pixels along a line of pixels, between lo and hi."""
    idx = np.nonzero(line[lo:hi])[0] + lo
    if len(idx) == 0:
        return idx.astype(float)
    runs = np.split(idx, np.nonzero(np.diff(idx) > 1)[0] + 1)
    return np.array([r.mean() for r in runs])


def _coverage(sub: np.ndarray, color: tuple[float, float, float]) -> tuple[np.ndarray, np.ndarray]:
    """Each pixel as a blend of the colour over white: the colour's share, and how far the
    pixel is from any such blend."""
    d = WHITE - np.array(color)
    alpha = ((WHITE - sub) @ d) / (d @ d)
    return alpha, np.linalg.norm(sub - (WHITE - alpha[..., None] * d), axis=2)


def trace(
    png: Path, yticks: list[float], xticks: list[float], color: tuple[float, float, float] = C0
) -> Trace:
    """A column where anything else drawn (the uz line drawn over ux, the legend) touches
    this line's pixels may hide part of it, and is left out."""
    from PIL import Image

    img = np.asarray(Image.open(png).convert("RGB")).astype(float)
    top, bottom, left, right, lowest = _axes(img)
    dark = _dark(img)
    yrows = _marks(dark[:, left - 2], top, bottom + 1)
    xcols = _marks(dark[lowest + 2, :], left, right + 1)
    if len(yrows) != len(yticks) or len(xcols) != len(xticks):
        raise ValueError(
            f"found {len(yrows)} y and {len(xcols)} x tick marks, expected "
            f"{len(yticks)} and {len(xticks)}"
        )
    ky, by = np.polyfit(yrows, yticks, 1)
    kx, bx = np.polyfit(xcols, xticks, 1)
    sub = img[top + 1 : bottom, left + 1 : right]
    alpha, resid = _coverage(sub, color)
    mask = (alpha > 0.25) & (resid < 60)
    foreign = (sub.sum(axis=2) < 735) & (resid >= 60)  # not this colour over white
    prev = (0.0 - by) / ky - (top + 1)  # the curve starts at zero
    ts, ys = [], []
    for j in range(sub.shape[1]):
        rows = np.nonzero(mask[:, j])[0]
        if len(rows) == 0:
            continue
        runs = np.split(rows, np.nonzero(np.diff(rows) > 1)[0] + 1)
        run = min(runs, key=lambda r: float(np.abs(r - prev).min()))
        if np.abs(run - prev).min() > 40:  # another curve, the legend: not this line
            continue
        prev = float((run * alpha[run, j]).sum() / alpha[run, j].sum())
        if foreign[max(run.min() - 2, 0) : run.max() + 3, j].any():
            continue  # partly hidden: its centre is not the line's
        ts.append(kx * (j + left + 1) + bx)
        ys.append(ky * (prev + top + 1) + by)
    return Trace(np.array(ts), np.array(ys), abs(ky), abs(kx))


def gaps(tr: Trace, t: np.ndarray, y_mm: np.ndarray) -> np.ndarray:
    """Per traced column inside t's span: |the line's centre - the series at the column's
    centre| [mm] (NaN outside the series' span)."""
    inside = (tr.t >= t[0]) & (tr.t <= t[-1])
    return np.where(inside, np.abs(tr.y - np.interp(tr.t, t, y_mm)), np.nan)


def turning_points(t: np.ndarray, y: np.ndarray, least: float) -> list[int]:
    """Indices of the series' extremes between its crossings of zero, where |y| > least."""
    out = []
    sign = np.sign(y)
    cuts = np.nonzero(np.diff(sign) != 0)[0] + 1
    for seg in np.split(np.arange(len(y)), cuts):
        k = int(seg[np.argmax(np.abs(y[seg]))])
        if abs(y[k]) > least and 0 < k < len(y) - 1:
            out.append(k)
    return out


def compare(tr: Trace, t: np.ndarray, y_mm: np.ndarray) -> str:
    """The rerun against the traced record: over every traced column, and at the rerun's
    turning points (where the record's line is flat and read best)."""
    g = gaps(tr, t, y_mm)
    ok = ~np.isnan(g)
    if not ok.any():
        return "no traced column inside the series' span"
    k = int(np.nanargmax(g))
    text = (
        f"{ok.sum()} traced columns over t = {tr.t[ok][0]:.3f} to {tr.t[ok][-1]:.3f} s "
        f"({tr.mm_per_px:.2f} mm, {tr.s_per_px * 1e3:.1f} ms per pixel): difference "
        f"median {np.nanmedian(g):.2f} mm, 95th percentile {np.nanpercentile(g, 95):.2f}, "
        f"largest {g[k]:.2f} mm at t = {tr.t[k]:.3f} s"
    )
    pts = []
    for i in turning_points(t, y_mm, 10.0):
        near = ok & (np.abs(tr.t - t[i]) <= 0.02)
        if near.any():
            rec = tr.y[near][np.argmax(np.abs(tr.y[near]))]
            pts.append(f"t = {t[i]:.3f} s: {y_mm[i]:+.1f} against {rec:+.1f} mm")
    return text + (("; turning points: " + ", ".join(pts)) if pts else "")


def main() -> None:
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("png", type=Path)
    ap.add_argument("results", type=Path, help="a results file with the tip probe")
    ap.add_argument("--probe", default="flap_tip")
    ap.add_argument("--yticks", required=True, help="the plot's y tick values, top first [mm]")
    ap.add_argument("--xticks", required=True, help="the plot's x tick values [s]")
    a = ap.parse_args()
    tr = trace(
        a.png, [float(v) for v in a.yticks.split(",")], [float(v) for v in a.xticks.split(",")]
    )
    with h5py.File(a.results, "r") as f:
        g = f["probes"][a.probe]
        t, ux = g["time"][:], g["displacement"][:, 0] * 1e3
    print(compare(tr, t, ux))


if __name__ == "__main__":
    main()

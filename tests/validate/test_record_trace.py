"""validate.notes.record_trace reads a tip curve back from a record's plot (for records made before
they kept their probe series as CSV). Reference: a synthetic tip history drawn by the records'
own plot (validate.fsi.plot) is read back to about a pixel (0.78 mm and 7 ms at its 110 dpi;
measured: median 0.83 mm, 95th percentile 1.9 mm, the largest 2.3 mm on the steepest
flanks, where 7 ms is 3.5 mm of this history), and the same history 3 mm higher or lower is
told apart (median 2.5 and 3.5 mm)."""

from __future__ import annotations

import h5py
import numpy as np

import validate.fsi as fsi
from validate.notes.record_trace import compare, gaps, trace, turning_points


def _history(path, t: np.ndarray, ux_mm: np.ndarray) -> None:
    with h5py.File(path, "w") as f:
        g = f.create_group("probes/flap_tip")
        g["time"] = t
        disp = np.zeros((len(t), 3))
        disp[:, 0] = ux_mm * 1e-3
        disp[:, 2] = -0.02 * (1 - np.cos(2 * np.pi * t / 1.2)) / 2
        g["displacement"] = disp


def test_a_plotted_history_reads_back_within_a_pixel(tmp_path, monkeypatch) -> None:
    monkeypatch.setattr(fsi, "OUT", tmp_path)
    t = np.arange(0.0, 5.0 + 1e-9, 0.002)
    ux = 95.0 * np.sin(2 * np.pi * t / 1.2) * np.minimum(t, 1.0)
    _history(tmp_path / "run.h5", t, ux)
    png = fsi.plot(tmp_path / "run.h5", "synthetic", "flap_tip", None)
    tr = trace(png, [100, 50, 0, -50, -100], [0, 1, 2, 3, 4, 5])
    # (where uz, drawn after it, lies on ux, ux is hidden: near t = 0 here)
    assert 0.7 < tr.mm_per_px < 1.0 and tr.t[0] < 0.1 and tr.t[-1] > 4.98
    same = gaps(tr, t, ux)
    assert np.nanmedian(same) < 1.0 and np.nanpercentile(same, 95) < 2.5, same
    for shift in (3.0, -3.0):
        assert np.nanmedian(gaps(tr, t, ux + shift)) > 2.0, shift
    # the turning points, where the line is flat, read back to a pixel
    tp = turning_points(t, ux, 10.0)
    assert len(tp) == 8, tp  # 95 sin(2 pi t / 1.2) over 5 s: 8 extremes inside it
    text = compare(tr, t, ux)
    for part in text.split("turning points: ")[1].split(", "):
        ours, rec = (float(v.split()[0]) for v in part.split(": ")[1].split(" against "))
        assert abs(ours - rec) < 1.0, part

"""What validate/subcycling.py measures on two runs of one case: the bodies' interior
(median and largest speed, det F), the tip histories' largest difference and the lag that
best aligns them, and the text the record says them in."""

from __future__ import annotations

import h5py
import numpy as np

from solver.device.layout import T_BODY


def structure_interior(f: h5py.File) -> dict[str, float]:
    """The bodies' particles over the outputs after t = 0: the largest median speed (and
    when), the largest speed and the det F range. A tip history can agree while the interior
    rattles (particle-scale modes); these say whether it does."""
    g = f["VTKHDF"]
    st = g["Steps"]
    out = {
        "median_speed": 0.0,
        "median_speed_t": 0.0,
        "max_speed": 0.0,
        "det_f_min": 1.0,
        "det_f_max": 1.0,
    }
    for k in range(1, int(st.attrs["NSteps"])):
        m = int(g["NumberOfPoints"][k])

        def col(name: str, k: int = k, m: int = m) -> np.ndarray:
            o = int(st["PointDataOffsets"][name][k])
            return g["PointData"][name][o : o + m]

        body = col("type") == T_BODY
        v = np.linalg.norm(col("velocity")[body], axis=1)
        jd = col("det_F")[body]
        med = float(np.median(v))
        if med > out["median_speed"]:
            out["median_speed"], out["median_speed_t"] = med, float(st["Values"][k])
        out["max_speed"] = max(out["max_speed"], float(v.max()))
        out["det_f_min"] = min(out["det_f_min"], float(jd.min()))
        out["det_f_max"] = max(out["det_f_max"], float(jd.max()))
    return out


def interior_text(runs: list[tuple[str, dict]]) -> str:
    """The bodies' interior, per run, for the record."""
    parts = [
        f"{label}: median speed at most {r['median_speed']:.4f} m/s (t = "
        f"{r['median_speed_t']:.2f} s), largest {r['max_speed']:.3f} m/s, det F "
        f"{r['det_f_min']:.4f}..{r['det_f_max']:.4f}"
        for label, r in runs
    ]
    return (
        "The bodies' particles at the outputs after t = 0 (the tip can agree while the "
        "interior rattles): " + "; ".join(parts) + "."
    )


def bend_text(name: str) -> str:
    """What load_mode's "bend" is for this case."""
    if name.startswith("rolling_tank"):
        return "Tip bending (the tip's offset from the rigidly rolled flap)"
    return "Tip displacement along x"


def best_lag(
    ta: np.ndarray, ya: np.ndarray, tb: np.ndarray, yb: np.ndarray, span: float, t0: float = -np.inf
) -> tuple[float, float]:
    """(largest difference, lag): the lag of b behind a, within +-span in 0.5 ms steps, that
    best aligns the two histories over a's samples from t0 on."""
    best = (np.inf, 0.0)
    for lag in np.arange(-span, span + 1e-5, 0.0005):
        sel = (ta >= t0) & (ta + lag >= tb[0]) & (ta + lag <= tb[-1])
        d = float(np.abs(np.interp(ta[sel] + lag, tb, yb) - ya[sel]).max())
        best = min(best, (d, float(lag)))
    return best


def compare(a: dict, b: dict) -> dict[str, float]:
    """b (sub-cycled) against a (single-rate) on a's sample times; also each run's peak and
    the lag of b behind a (within 20 ms, 0.5 ms steps) that best aligns the two histories,
    so that a shift in time is told apart from a difference in shape."""
    ub = np.interp(a["t"], b["t"], b["bend"])
    peak = float(np.abs(a["bend"]).max())
    diff = float(np.abs(ub - a["bend"]).max())
    ia, ib = int(np.argmax(np.abs(a["bend"]))), int(np.argmax(np.abs(b["bend"])))
    best = min((diff, 0.0), best_lag(a["t"], a["bend"], b["t"], b["bend"], 0.02))
    return {
        "peak_mm": peak * 1e3,
        "max_diff_mm": diff * 1e3,
        "max_diff_rel_peak": diff / peak if peak > 0 else float("nan"),
        "peak_a_mm": float(a["bend"][ia]) * 1e3,
        "peak_a_t": float(a["t"][ia]),
        "peak_b_mm": float(b["bend"][ib]) * 1e3,
        "peak_b_t": float(b["t"][ib]),
        "lag_ms": best[1] * 1e3,
        "aligned_diff_mm": best[0] * 1e3,
        "wall_ratio": b["wall_s"] / a["wall_s"],
        "step_ratio": b["steps"] / a["steps"],
    }


def within(x: float, limit: float) -> str:
    return "within" if abs(x) <= abs(limit) else "outside"

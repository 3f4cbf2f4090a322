"""Probe series from a results file, as CSV (one file per probe)."""

from __future__ import annotations

from pathlib import Path

import h5py
import numpy as np


def read_probes(path: Path) -> dict[str, dict[str, np.ndarray]]:
    out: dict[str, dict[str, np.ndarray]] = {}
    with h5py.File(path, "r") as f:
        for name, g in f.get("probes", {}).items():
            out[name] = {col: g[col][:] for col in g}
    return out


def probe_units(path: Path) -> dict[str, dict[str, str]]:
    with h5py.File(path, "r") as f:
        return {
            name: {col: str(g[col].attrs.get("units", "")) for col in g}
            for name, g in f.get("probes", {}).items()
        }


def probe_table(cols: dict[str, np.ndarray], units: dict[str, str]) -> tuple[list[str], np.ndarray]:
    """One probe as a table: 'time [s]' first, vectors split into _x, _y, _z columns."""
    mats, header = [np.asarray(cols["time"], dtype=float)[:, None]], ["time [s]"]
    for col, v in cols.items():
        if col == "time":
            continue
        v = np.asarray(v, dtype=float)
        unit = units.get(col, "")
        if v.ndim == 2:
            mats.append(v)
            header += [f"{col}_{ax} [{unit}]" for ax in "xyz"[: v.shape[1]]]
        else:
            mats.append(v[:, None])
            header.append(f"{col} [{unit}]")
    return header, np.hstack(mats)


def export_csv(path: Path, outdir: Path) -> list[Path]:
    outdir.mkdir(parents=True, exist_ok=True)
    units = probe_units(path)
    written = []
    for name, cols in read_probes(path).items():
        header, table = probe_table(cols, units.get(name, {}))
        p = outdir / f"{name}.csv"
        np.savetxt(p, table, delimiter=",", header=",".join(header), comments="")
        written.append(p)
    return written

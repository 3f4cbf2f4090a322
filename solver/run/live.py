"""Files a running solver keeps current for whoever watches it (the service's workers):
`progress.json`, replaced atomically, and `probes/<name>.csv`, appended as rows are stored.

Plain files because the HDF5 results cannot be read safely while the solver appends to them
(HDF5 file locking would make a reader block the writer).
"""

from __future__ import annotations

import json
import math
import os
from pathlib import Path

import numpy as np

from solver.run.probe_export import probe_table


class LiveFiles:
    def __init__(self, root: Path, units: dict[str, dict[str, str]]) -> None:
        self.root = Path(root)
        self.units = units
        (self.root / "probes").mkdir(parents=True, exist_ok=True)
        self._base: tuple[float, float] | None = None  # (wall, sim_time) of the first report

    def probes(self, series: dict[str, dict[str, np.ndarray]], start: dict[str, int]) -> None:
        """Write rows start[name]: of each probe; start 0 (re)writes the file whole."""
        for name, cols in series.items():
            header, table = probe_table(cols, self.units.get(name, {}))
            p = self.root / "probes" / f"{name}.csv"
            first = start.get(name, 0)
            if first == 0 or not p.exists():
                tmp = p.with_suffix(".tmp")
                with tmp.open("w") as f:
                    f.write(",".join(header) + "\n")
                    np.savetxt(f, table, delimiter=",", fmt="%.17g")
                os.replace(tmp, p)
            elif len(table) > first:
                with p.open("a") as f:
                    np.savetxt(f, table[first:], delimiter=",", fmt="%.17g")

    def progress(
        self,
        sim_time: float,
        end: float,
        steps: int,
        wall: float,
        steps_run: int,
        state: str = "running",
        stopped: str | None = None,
    ) -> None:
        """steps: the run's step count; steps_run: those taken by this process (a resumed
        run's rate counts only its own). The ETA is the simulated time left over the rate
        since this process's first report: the start-up before it (the first launches, the
        first output) and a resumed run's earlier segments take no part, where counting
        them made early ETAs several times too long."""
        frac = min(1.0, sim_time / end) if end > 0 else 1.0
        sps = steps_run / wall if wall > 0 else 0.0
        if self._base is None:
            self._base = (wall, sim_time)
        w0, t0 = self._base
        rate = (sim_time - t0) / (wall - w0) if wall > w0 and sim_time > t0 else 0.0
        eta = max(end - sim_time, 0.0) / rate if rate > 0 else None
        if state != "running":
            eta = 0.0 if state == "finished" else None
        doc = {
            "state": state,
            "sim_time": sim_time,
            "end_time": end,
            "fraction": frac,
            "steps": steps,
            "steps_per_s": sps,
            "wall_s": wall,
            "eta_s": eta if eta is not None and math.isfinite(eta) else None,
            "stopped": stopped,
        }
        tmp = self.root / "progress.json.tmp"
        tmp.write_text(json.dumps(doc))
        os.replace(tmp, self.root / "progress.json")

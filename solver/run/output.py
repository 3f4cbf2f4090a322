"""Results: one HDF5 file per run in the VTKHDF 2.2 PolyData temporal layout (ParaView >= 5.12).

Each output step is appended with the file opened, extended and closed again, and
`Steps/NSteps` is written last, so a reader that opens the file between two appends sees only
whole steps. Probe series live in `/probes/<name>` beside `/VTKHDF` (VTK ignores them).
"""

from __future__ import annotations

import errno
import json
import shutil
import sys
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import h5py
import numpy as np

VTKHDF_VERSION = (2, 2)
TOPOLOGIES = ("Vertices", "Lines", "Polygons", "Strips")


def _ascii(s: str) -> np.bytes_:
    return np.bytes_(s.encode("ascii"))


def _append(ds: h5py.Dataset, rows: np.ndarray) -> int:
    """Append rows to a resizable dataset; return the offset of the first new row."""
    off = ds.shape[0]
    ds.resize(off + rows.shape[0], axis=0)
    ds[off:] = rows
    return off


def _create(g: h5py.Group, name: str, dtype: object, tail: tuple[int, ...] = ()) -> h5py.Dataset:
    chunk = (4096, *tail) if tail else (4096,)
    return g.create_dataset(
        name,
        shape=(0, *tail),
        maxshape=(None, *tail),
        dtype=dtype,
        chunks=chunk,
        compression="gzip",
        compression_opts=1,
    )


# Room an append is given: twice its arrays' bytes in memory (the dam break's file grows by
# 0.55 of them a step, docs/benchmark.md) and a MiB to close the file cleanly.
SPACE_FACTOR, SPACE_SLACK = 2, 2**20


def ensure_space(path: Path, nbytes: int) -> None:
    """Refuse a write the disk cannot take before HDF5 starts it: an append that runs out
    of space part-way leaves the file damaged (HDF5 is not crash-safe; h5py even crashed)."""
    free = shutil.disk_usage(path.parent).free
    need = SPACE_FACTOR * nbytes + SPACE_SLACK
    if free < need:
        raise OSError(
            errno.ENOSPC,
            f"{path}: no space left on the device ({free:,} bytes free; the next write "
            f"needs about {need:,})",
        )


class ResultsWriter:
    """Writes particle steps and probe series. A step cut short by an exception is dropped
    on the next append; a process killed inside an append can damage the file itself, which
    is why checkpoints keep a copy of it (solver.run.runner)."""

    def __init__(
        self,
        path: Path,
        point_arrays: dict[str, tuple[object, int]],
        attrs: dict[str, object],
        real: type = np.float32,
        append: bool = False,
    ) -> None:
        self.path = Path(path)
        self.arrays = point_arrays  # name -> (dtype, components)
        if append and self.path.exists():
            return
        self.path.parent.mkdir(parents=True, exist_ok=True)
        with self._open("w") as f:
            root = f.create_group("VTKHDF")
            root.attrs["Version"] = np.array(VTKHDF_VERSION, dtype=np.int64)
            root.attrs.create("Type", _ascii("PolyData"), dtype=h5py.string_dtype("ascii", 8))
            _create(root, "NumberOfPoints", np.int64)
            _create(root, "Points", real, (3,))
            for top in TOPOLOGIES:
                t = root.create_group(top)
                for name in ("NumberOfCells", "NumberOfConnectivityIds", "Offsets", "Connectivity"):
                    _create(t, name, np.int64)
            pd = root.create_group("PointData")
            for name, (dt, comps) in point_arrays.items():
                ds = _create(pd, name, dt, (comps,) if comps > 1 else ())
                if name == "velocity":
                    ds.attrs.create("Attribute", _ascii("Vectors"))
            steps = root.create_group("Steps")
            steps.attrs["NSteps"] = np.int64(0)
            for name in ("Values",):
                _create(steps, name, np.float64)
            for name in ("PartOffsets", "NumberOfParts", "PointOffsets"):
                _create(steps, name, np.int64)
            for name in ("CellOffsets", "ConnectivityIdOffsets"):
                _create(steps, name, np.int64, (4,))
            pdo = steps.create_group("PointDataOffsets")
            for name in point_arrays:
                _create(pdo, name, np.int64)
            f.create_group("probes")
            for k, v in attrs.items():
                f.attrs[k] = v

    @contextmanager
    def _open(self, mode: str) -> Iterator[h5py.File]:
        """The results file for one write, flushed before it closes, so that a write the
        disk cannot take (ENOSPC) raises here as an OSError naming the file; HDF5 would
        otherwise report it only while closing, as exceptions Python ignores."""
        swallowed: list[object] = []
        hook = sys.unraisablehook
        sys.unraisablehook = swallowed.append  # h5py's close-time reports of the same error
        try:
            with h5py.File(self.path, mode) as f:
                yield f
                f.flush()
        except (OSError, RuntimeError) as exc:
            first = str(exc).split("\n")[0]
            no_space = "No space left" in str(exc) or getattr(exc, "errno", None) == errno.ENOSPC
            code = errno.ENOSPC if no_space else errno.EIO
            why = "no space left on the device" if no_space else first
            raise OSError(code, f"{self.path}: {why}") from None
        finally:
            sys.unraisablehook = hook

    def write_step(self, time: float, points: np.ndarray, data: dict[str, np.ndarray]) -> None:
        n = int(points.shape[0])
        ensure_space(self.path, points.nbytes + sum(a.nbytes for a in data.values()))
        with self._open("a") as f:
            root = f["VTKHDF"]
            steps = root["Steps"]
            k = int(steps.attrs["NSteps"])
            # A step left half-written by an interrupted writer is cut back first.
            nstored = root["NumberOfPoints"].shape[0]
            if nstored != k:
                self._truncate(f, k)
            pt_off = _append(root["Points"], points.astype(root["Points"].dtype))
            _append(root["NumberOfPoints"], np.array([n], dtype=np.int64))
            cell_offs, conn_offs = [], []
            for top in TOPOLOGIES:
                t = root[top]
                ncell = n if top == "Vertices" else 0
                cell_offs.append(t["Offsets"].shape[0] - k)  # offsets carry one extra per step
                conn_offs.append(t["Connectivity"].shape[0])
                _append(t["NumberOfCells"], np.array([ncell], dtype=np.int64))
                _append(t["NumberOfConnectivityIds"], np.array([ncell], dtype=np.int64))
                _append(t["Offsets"], np.arange(ncell + 1, dtype=np.int64))
                if ncell:
                    _append(t["Connectivity"], np.arange(ncell, dtype=np.int64))
            pdo = steps["PointDataOffsets"]
            for name in self.arrays:
                off = _append(root["PointData"][name], data[name])
                _append(pdo[name], np.array([off], dtype=np.int64))
            _append(steps["Values"], np.array([time], dtype=np.float64))
            _append(steps["PartOffsets"], np.array([k], dtype=np.int64))
            _append(steps["NumberOfParts"], np.array([1], dtype=np.int64))
            _append(steps["PointOffsets"], np.array([pt_off], dtype=np.int64))
            _append(steps["CellOffsets"], np.array([cell_offs], dtype=np.int64))
            _append(steps["ConnectivityIdOffsets"], np.array([conn_offs], dtype=np.int64))
            steps.attrs["NSteps"] = np.int64(k + 1)  # last: the step is now whole

    @staticmethod
    def _truncate(f: h5py.File, k: int) -> None:
        """Drop rows of an unfinished step (after a crash between appends)."""
        root = f["VTKHDF"]
        steps = root["Steps"]
        npts = int(np.sum(root["NumberOfPoints"][:k]))
        root["Points"].resize(npts, axis=0)
        root["NumberOfPoints"].resize(k, axis=0)
        for top in TOPOLOGIES:
            t = root[top]
            nc = int(np.sum(t["NumberOfCells"][:k]))
            for name in ("NumberOfCells", "NumberOfConnectivityIds"):
                t[name].resize(k, axis=0)
            t["Offsets"].resize(nc + k, axis=0)
            t["Connectivity"].resize(nc, axis=0)
        for name in root["PointData"]:
            root["PointData"][name].resize(npts, axis=0)
            steps["PointDataOffsets"][name].resize(k, axis=0)
        for name in (
            "Values",
            "PartOffsets",
            "NumberOfParts",
            "PointOffsets",
            "CellOffsets",
            "ConnectivityIdOffsets",
        ):
            steps[name].resize(k, axis=0)

    def truncate(self, nsteps: int, probe_rows: dict[str, int]) -> None:
        """Cut the file back to its first nsteps output steps and the given probe rows
        (what a checkpoint recorded), dropping what a run wrote after its checkpoint."""
        with self._open("a") as f:
            steps = f["VTKHDF/Steps"]
            if int(steps.attrs["NSteps"]) < nsteps:
                raise ValueError("results file holds fewer steps than the checkpoint")
            steps.attrs["NSteps"] = np.int64(nsteps)
            self._truncate(f, nsteps)
            for name, rows in probe_rows.items():
                g = f["probes"].get(name)
                if g is None:
                    continue
                for col in g:
                    g[col].resize(rows, axis=0)
                g.attrs["rows"] = rows

    def write_probes(
        self,
        series: dict[str, dict[str, np.ndarray]],
        units: dict[str, dict[str, str]],
        start: dict[str, int],
    ) -> None:
        """Append the probe rows from index start[name] on (rows before it are stored)."""
        with self._open("a") as f:
            g = f.require_group("probes")
            for name, cols in series.items():
                pg = g.require_group(name)
                for col, values in cols.items():
                    values = np.asarray(values, dtype=np.float64)
                    tail = values.shape[1:]
                    if col not in pg:
                        ds = _create(pg, col, np.float64, tail)
                        ds.attrs["units"] = units.get(name, {}).get(col, "")
                    ds = pg[col]
                    ds.resize(start[name], axis=0)
                    _append(ds, values[start[name] :])
                pg.attrs["rows"] = len(cols["time"])

    def set_attrs(self, attrs: dict[str, object]) -> None:
        with self._open("a") as f:
            for k, v in attrs.items():
                f.attrs[k] = json.dumps(v) if isinstance(v, dict | list) else v

"""A full disk: a run whose results no longer fit stops with that reason and keeps the
steps it wrote (it ended in an HDF5 traceback). Checked on a small tmpfs, mounted here."""

from __future__ import annotations

import subprocess
import sys

import h5py
import pytest

from ..conftest import ROOT, small_disk


@pytest.fixture
def disk(tmp_path):
    with small_disk(tmp_path / "disk", "2m") as d:
        yield d


def test_a_full_disk_stops_the_run_with_the_reason_and_keeps_its_steps(disk) -> None:
    out = disk / "dambreak.h5"
    r = subprocess.run(
        [sys.executable, "-m", "solver", "run", str(ROOT / "cases" / "dambreak2d.json")]
        + ["-o", str(out), "--end-time", "0.4"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert r.returncode == 1, r.stderr[-800:]
    assert "stopped: could not write" in r.stderr and "Traceback" not in r.stderr, r.stderr[-800:]
    assert "no space left on the device" in r.stderr, r.stderr[-800:]
    with h5py.File(out, "r") as f:  # 2 MB holds a few of the 41 output steps
        assert int(f["VTKHDF/Steps"].attrs["NSteps"]) >= 1

"""Particles that leave the domain are excluded and counted; a run that cannot continue stops
with exit code 1 and the reason, and what it wrote stays readable."""

from __future__ import annotations

import subprocess
import sys

import h5py
import numpy as np

from schemas.case import Case
from solver.run.runner import Runner

from ..conftest import ROOT, load_case_dict


def _leaky_dambreak(max_excluded: float) -> dict:
    d = load_case_dict("dambreak2d.json")
    dp = 0.146 / 30
    d["dp"] = dp
    d["lattice_origin"] = [dp / 2, 0.0, dp / 2]
    d["geometry"][1]["point"] = [-3 * dp, 0.0, -3 * dp]
    # A floor that ends at x = 0.24 m with no right wall, and a domain that ends at 0.26 m:
    # the surge runs off the floor and out of the domain.
    d["geometry"][1]["size"] = [0.24 + 3 * dp, 0.0, 0.45 + 3 * dp]
    d["geometry"][1]["fill"]["faces"] = ["left", "bottom"]
    d["domain"] = {"min": [-0.05, 0.0, -0.05], "max": [0.26, 0.0, 0.6]}
    d["probes"] = []
    d["numerics"]["max_excluded_fraction"] = max_excluded
    d["time"] = {"end": 0.25, "output_interval": 0.05}
    return d


def test_leaving_particles_are_excluded_and_counted(tmp_path) -> None:
    out = tmp_path / "leak.h5"
    s = Runner(Case.model_validate(_leaky_dambreak(1.0)), out, progress=False).run()
    assert s.n_excluded > 0
    with h5py.File(out, "r") as f:
        counts = f["VTKHDF/NumberOfPoints"][:]
        x = f["VTKHDF/Points"][:, 0]
    assert counts[-1] == counts[0] - s.n_excluded
    assert x.max() <= 0.26 + 1e-6
    assert np.all(np.diff(counts) <= 0)


def test_run_that_cannot_continue_stops_with_reason(tmp_path, tmp_case) -> None:
    out = tmp_path / "stop.h5"
    r = subprocess.run(
        [
            sys.executable,
            "-m",
            "solver",
            "run",
            str(tmp_case(_leaky_dambreak(0.01))),
            "-o",
            str(out),
            "-q",
        ],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert r.returncode == 1
    assert "too many particles excluded" in r.stderr and "left the domain" in r.stderr
    with h5py.File(out, "r") as f:
        n = int(f["VTKHDF/Steps"].attrs["NSteps"])
        assert n >= 1 and len(f["VTKHDF/Steps/Values"]) == n
        assert "too many particles excluded" in f.attrs["stopped"]

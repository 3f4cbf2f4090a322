"""run --start-from: a run started from another run's checkpoint with its own outputs and
probes (as DualSPHysics' -partbegin) goes on from that state exactly, in double precision on
the same device, and a case that is not that run's scene is refused naming what differs."""

from __future__ import annotations

import json
from pathlib import Path

import h5py
import numpy as np
import pytest

from schemas.case import Case
from solver.errors import CaseError
from solver.run.runner import Runner

from ..conftest import load_case_dict


def _channel(**time: float) -> dict:
    """The inlet/outlet channel (particles made and removed: the state's counts change)."""
    d = load_case_dict("channel_inout2d.json")
    d["numerics"]["precision"] = "double"
    d["time"] = {"end": 1.0, "output_interval": 0.25, **time}
    return d


def _last_step(path: Path) -> tuple[float, dict[str, np.ndarray]]:
    with h5py.File(path, "r") as f:
        r = f["VTKHDF"]
        n = int(r["Steps"].attrs["NSteps"])
        off = int(r["Steps/PointOffsets"][n - 1])
        cnt = int(r["NumberOfPoints"][n - 1])
        arrays = {"points": r["Points"][off : off + cnt]}
        for k in r["PointData"]:
            arrays[k] = r["PointData"][k][off : off + cnt]
        return float(r["Steps/Values"][n - 1]), arrays


@pytest.fixture(scope="module")
def parent(tmp_path_factory) -> tuple[Path, Path]:
    """An uninterrupted run to 1 s, and one checkpointed at 0.5 s that stopped at 0.65 s."""
    tmp = tmp_path_factory.mktemp("start_from")
    case = Case.model_validate(_channel())
    whole, part = tmp / "whole.h5", tmp / "part.h5"
    Runner(case, whole, progress=False).run()
    Runner(case, part, progress=False, checkpoint_interval=0.5, end_time=0.65).run()
    return whole, part


def test_started_run_goes_on_as_the_parent_would(parent, tmp_path) -> None:
    whole, part = parent
    d = _channel(output_interval=0.125)
    d["name"] = "channel_dense"
    d["probes"][0]["interval"] = 0.01  # the probe five times denser than the parent's
    branch = tmp_path / "branch.h5"
    Runner(Case.model_validate(d), branch, progress=False, start_from=part).run()
    with h5py.File(branch, "r") as f:
        times = f["VTKHDF/Steps/Values"][:]
        started = json.loads(f.attrs["started_from"])
        timing = json.loads(f.attrs["timing"])
        probe_t = f["probes/centre_x2/time"][:]
    # the first output is the checkpoint's state (the first step at or after 0.5 s)
    assert started["run"] == str(part) and times[0] == pytest.approx(started["time"])
    assert 0.5 <= times[0] < 0.5 + 0.01 and np.diff(times).max() < 0.125 + 0.01
    assert probe_t[0] == pytest.approx(times[0]) and np.median(np.diff(probe_t)) < 0.0101
    # the parent's segment (0 to 0.5 s) is kept: what it took to reach the state
    assert timing["segments"][0]["from_time"] == 0.0
    assert timing["segments"][1]["from_time"] == pytest.approx(started["time"])
    # a fluid scene's steps do not depend on where batches end: bit for bit at 1 s
    ta, a = _last_step(whole)
    tb, b = _last_step(branch)
    assert ta == tb
    assert a.keys() == b.keys()
    for k in a:
        np.testing.assert_array_equal(a[k], b[k], err_msg=k)


@pytest.mark.parametrize(
    ("change", "names"),
    [
        (lambda d: d.update(dp=0.04), "dp"),
        (lambda d: d["constants"].update(c0=d["constants"]["c0"] * 1.1), "constants"),
        (
            lambda d: d["probes"].append(
                {"kind": "body_force", "name": "wall", "mk": 0, "interval": 0.1}
            ),
            "probes: body_force",
        ),
        (lambda d: d["time"].update(end=0.4), "time.end"),
    ],
)
def test_another_scene_is_refused_naming_it(parent, tmp_path, change, names: str) -> None:
    d = _channel()
    change(d)
    out = tmp_path / "refused.h5"
    with pytest.raises(CaseError, match=names):
        Runner(Case.model_validate(d), out, progress=False, start_from=parent[1]).run()
    assert not out.exists()  # refused before anything is written


def test_start_from_needs_a_checkpoint_and_not_resume(parent, tmp_path) -> None:
    case = Case.model_validate(_channel())
    with pytest.raises(CaseError, match="no checkpoint"):
        Runner(case, tmp_path / "a.h5", progress=False, start_from=parent[0]).run()
    with pytest.raises(CaseError, match="one or the other"):
        Runner(case, tmp_path / "b.h5", progress=False, resume=True, start_from=parent[1])
    with pytest.raises(CaseError, match="own output"):
        Runner(case, parent[1], progress=False, start_from=parent[1]).run()

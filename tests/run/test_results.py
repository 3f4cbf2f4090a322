"""The results file is read by VTK's vtkHDFReader (the reader ParaView uses): every step, with
the right times and particle counts; probes export to CSV."""

from __future__ import annotations

import h5py
import numpy as np
import pytest

from schemas.case import Case
from solver.run.probe_export import export_csv
from solver.run.runner import Runner

from ..conftest import load_case_dict


@pytest.fixture(scope="module")
def result(tmp_path_factory):
    d = load_case_dict("dambreak2d.json")
    d["time"] = {"end": 0.03, "output_interval": 0.01}
    out = tmp_path_factory.mktemp("res") / "db.h5"
    Runner(Case.model_validate(d), out, progress=False).run()
    return out


def test_vtkhdf_reader_reads_every_step(result) -> None:
    vtk = pytest.importorskip("vtkmodules.vtkIOHDF")
    with h5py.File(result, "r") as f:
        times = f["VTKHDF/Steps/Values"][:]
        counts = f["VTKHDF/NumberOfPoints"][:]
        nsteps = int(f["VTKHDF/Steps"].attrs["NSteps"])
    assert nsteps == 4 and len(times) == 4
    np.testing.assert_allclose(times, [0, 0.01, 0.02, 0.03], atol=1e-4)
    reader = vtk.vtkHDFReader()
    reader.SetFileName(str(result))
    reader.UpdateInformation()
    assert reader.GetNumberOfSteps() == nsteps
    for k in range(nsteps):
        reader.SetStep(k)
        reader.Update()
        out = reader.GetOutput()
        assert out.GetNumberOfPoints() == counts[k]
        assert out.GetNumberOfCells() == counts[k]
        assert abs(reader.GetTimeValue() - times[k]) < 1e-12
        pd = out.GetPointData()
        for name in ("velocity", "density", "pressure", "mk", "id", "type"):
            assert pd.GetArray(name) is not None, name
        assert pd.GetArray("velocity").GetNumberOfComponents() == 3


def test_attributes_and_probes(result, tmp_path) -> None:
    with h5py.File(result, "r") as f:
        assert Case.model_validate_json(f.attrs["case"]).name == "dambreak2d"
        for key in ("flexsph_version", "device", "precision", "timing"):
            assert key in f.attrs
        g = f["probes/wall_p"]
        assert g["time"].attrs["units"] == "s" and g["pressure"].attrs["units"] == "Pa"
        assert len(g["time"]) >= 30  # every 1 ms over 30 ms
    files = export_csv(result, tmp_path)
    assert {p.name for p in files} == {"wall_p.csv", "gauge_mid.csv"}
    data = np.loadtxt(tmp_path / "gauge_mid.csv", delimiter=",", skiprows=1)
    assert data.shape[1] == 2
    # The gauge at x = 2L is dry at first: NaN elevation, then still dry at 30 ms.
    assert np.isnan(data[0, 1])


def test_an_event_on_time_is_not_scheduled_again() -> None:
    """Outputs, probes and checkpoints fire at t >= due - tol; the next due time must count a
    clock within tol below a multiple as on it (the float32 clock read 0.0799999982 s, and
    the old rule scheduled 0.08 again: a second output one step later)."""
    from solver.run.probes import next_multiple

    tol = 5e-9
    t = float(np.float32(0.08))
    assert t < 0.08 and t >= 0.08 - tol
    assert next_multiple(t, 0.02, tol) == pytest.approx(0.10, abs=1e-15)
    assert next_multiple(0.0799, 0.02, tol) == pytest.approx(0.08, abs=1e-15)
    assert next_multiple(0.0800001, 0.02, tol) == pytest.approx(0.10, abs=1e-15)

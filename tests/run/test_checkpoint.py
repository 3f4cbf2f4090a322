"""Checkpoint and resume: a run stopped after a checkpoint and resumed equals an uninterrupted
run bit for bit in double precision on the same device (the cell sort is deterministic and
the checkpoint holds the raw device state)."""

from __future__ import annotations

import json
import os
import signal

import h5py
import numpy as np
import pytest

from schemas.case import Case
from solver.errors import CaseError, RunStopped
from solver.run.runner import Runner, segments_so_far, stop_on_signals

from ..conftest import load_case_dict


def _case(name: str) -> Case:
    sps = name.endswith("+sps")  # the SPS stress is state the next step reads (fluid.cl)
    d = load_case_dict(name.removesuffix("+sps"))
    d["numerics"]["precision"] = "double"
    if sps:
        d["numerics"]["viscosity"] = {"kind": "laminar_sps", "nu": 1e-6}
    if name == "still_water2d.json":
        d["time"] = {"end": 0.06, "output_interval": 0.01}
    elif name == "channel_inout2d.json":  # long enough for the inlet to create particles
        d["time"] = {"end": 1.0, "output_interval": 0.25}
    elif name == "couette_mdbc2d.json":  # the wall passes the period's end
        d["time"] = {"end": 0.6, "output_interval": 0.1}
    else:
        d["time"] = {"end": 0.03, "output_interval": 0.005}
    return Case.model_validate(d)


def _read(path) -> dict[str, np.ndarray]:
    out = {}
    with h5py.File(path, "r") as f:
        r = f["VTKHDF"]
        n = int(r["Steps"].attrs["NSteps"])
        out["times"] = r["Steps/Values"][:n]
        out["points"] = r["Points"][:]
        for k in r["PointData"]:
            out[f"pd/{k}"] = r["PointData"][k][:]
        for name, g in f["probes"].items():
            for col in g:
                out[f"probe/{name}/{col}"] = g[col][:]
    return out


@pytest.mark.parametrize(
    "name",
    [
        "still_water2d.json",
        "turek_hron_csm3.json",
        "channel_inout2d.json",
        "couette_mdbc2d.json",  # mDBC walls, one moving and wrapped at the period
        "dambreak2d.json+sps",  # laminar + SPS
    ],
)
def test_resumed_run_equals_uninterrupted(tmp_path, name: str) -> None:
    case = _case(name)
    whole = tmp_path / "whole.h5"
    Runner(case, whole, progress=False).run()
    split = tmp_path / "split.h5"
    half = case.time.end / 2
    # First part: checkpoints every `half`, then stops a little later (as if killed there).
    Runner(case, split, progress=False, checkpoint_interval=half, end_time=half * 1.3).run()
    assert split.with_suffix(".ckpt.npz").is_file()
    Runner(case, split, progress=False, checkpoint_interval=half, resume=True).run()
    a, b = _read(whole), _read(split)
    assert a.keys() == b.keys()
    for k in a:
        np.testing.assert_array_equal(a[k], b[k], err_msg=k)
    # the resumed segment's rate counts the steps it ran, not the whole run's
    with h5py.File(whole) as f, h5py.File(split) as g:
        tw, ts = (json.loads(h.attrs["timing"]) for h in (f, g))
    assert tw["steps_this_run"] == tw["steps"] == ts["steps"]
    assert 0 < ts["steps_this_run"] < ts["steps"]
    assert ts["steps_per_s"] == pytest.approx(ts["steps_this_run"] / ts["wall_time"])
    # the segments: the first cut at the checkpoint the second resumed from, then the second
    (w,), (s1, s2) = tw["segments"], ts["segments"]
    assert (w["from_step"], w["to_step"], w["to_time"]) == (0, tw["steps"], tw["sim_time"])
    assert s1["from_step"] == 0 and s1["to_step"] == s2["from_step"] > 0
    assert s1["to_time"] == s2["from_time"] == pytest.approx(half, rel=0.05)
    assert s2["to_step"] == ts["steps"] and s2["wall_s"] == ts["wall_time"]
    assert s1["device"] == s2["device"] and s1["precision"] == "double"
    assert ts["wall_time_all_segments"] == pytest.approx(s1["wall_s"] + s2["wall_s"])
    assert s1["wall_s"] > 0


@pytest.mark.parametrize("name", ["still_water2d.json", "channel_inout2d.json"])
def test_a_signal_stops_the_run_checkpointed_where_it_stopped(tmp_path, name: str) -> None:
    """SIGTERM mid-run (a cancel, docker stop) stops it at the end of the batch in flight with
    a checkpoint there, not at the last interval's (none is due: the interval is longer than
    the run), and the resume from it equals an uninterrupted run bit for bit."""
    case = _case(name)
    whole = tmp_path / "whole.h5"
    Runner(case, whole, progress=False).run()
    split = tmp_path / "split.h5"
    iv = 10 * case.time.end
    first = Runner(case, split, progress=False, checkpoint_interval=iv)
    at = 0.37 * case.time.end

    def signal_once(st) -> None:
        if st.time > at and not first.stop_requested:
            os.kill(os.getpid(), signal.SIGTERM)

    first.on_progress = signal_once
    before = signal.getsignal(signal.SIGTERM)
    with (
        pytest.raises(RunStopped, match="stopped on request.*checkpointed"),
        stop_on_signals(first),
    ):
        first.run()
    assert signal.getsignal(signal.SIGTERM) is before  # the handler is put back
    with np.load(split.with_suffix(".ckpt.npz")) as z:
        meta = json.loads(z["meta"].tobytes().decode())
    assert at < meta["time"] < 0.6 * case.time.end
    Runner(case, split, progress=False, checkpoint_interval=iv, resume=True).run()
    a, b = _read(whole), _read(split)
    assert a.keys() == b.keys()
    for k in a:
        np.testing.assert_array_equal(a[k], b[k], err_msg=k)


def test_a_checkpoint_from_before_segments_resumes_with_that_stretch_unknown() -> None:
    (seg,) = segments_so_far({"time": 1.25, "step": 4000, "n_out": 3})
    assert (seg["to_time"], seg["to_step"], seg["from_step"]) == (1.25, 4000, 0)
    assert seg["wall_s"] is None and seg["device"] is None


@pytest.mark.parametrize(
    ("integrator", "subcycling", "mdbc"),
    [("verlet", "off", False), ("symplectic", "auto", False), ("symplectic", "auto", True)],
)
def test_resumed_coupled_run_with_a_pending_kick_equals_uninterrupted(
    tmp_path, integrator: str, subcycling: str, mdbc: bool
) -> None:
    """A coupled step that holds the fluid force over the structure's motion (Verlet, or
    symplectic sub-cycled) carries that force across a checkpoint (complete_fluid_kick needs
    it): the deep rolling tank's CI twin, double; E x 4 so that sub-cycling takes k = 2.
    mdbc: the moving tank and the flap mDBC, whose ghosts turn with the F of the flap's last
    sub-step, which the checkpoint carries too."""
    from validate.rolling_tank import ROOT, coarse_rolling_tank

    d = coarse_rolling_tank("deep").model_dump(mode="json")
    if mdbc:
        d["boundary_conditions"] = [{"mks": [1, 2], "method": "mdbc", "slip": "no_slip"}]
    d["numerics"]["precision"] = "double"
    d["numerics"]["integrator"] = integrator
    d["numerics"]["body_subcycling"] = subcycling
    d["flexible_bodies"][0]["youngs_modulus"] *= 4
    d["time"] = {"end": 0.02, "output_interval": 0.005}
    case = Case.model_validate(d)
    whole, split = tmp_path / "whole.h5", tmp_path / "split.h5"
    uninterrupted = Runner(case, whole, base_dir=ROOT / "cases", progress=False)
    uninterrupted.run()
    assert uninterrupted.solver.k == (2 if subcycling == "auto" else 1)
    Runner(
        case,
        split,
        base_dir=ROOT / "cases",
        progress=False,
        checkpoint_interval=0.01,
        end_time=0.013,
    ).run()
    Runner(
        case, split, base_dir=ROOT / "cases", progress=False, checkpoint_interval=0.01, resume=True
    ).run()
    a, b = _read(whole), _read(split)
    assert a.keys() == b.keys()
    for k in a:
        np.testing.assert_array_equal(a[k], b[k], err_msg=k)


class _Killed(BaseException):
    """Stands for SIGKILL: nothing in the run catches it."""


def test_resume_survives_a_results_file_broken_by_a_kill(tmp_path, monkeypatch) -> None:
    """A process killed inside an HDF5 append can leave earlier chunks unreadable (2 kills in
    30 mid-append did, filter failures on read). Such a file, here its second half zeroed,
    must not cost the run: the resume starts from the copy the checkpoint kept, and the
    result still equals an uninterrupted run's bit for bit; a finished run drops the copy."""
    case = _case("still_water2d.json")
    whole = tmp_path / "whole.h5"
    Runner(case, whole, progress=False).run()
    split = tmp_path / "split.h5"
    half = case.time.end / 2
    first = Runner(case, split, progress=False, checkpoint_interval=half)
    write_output = first._write_output

    def killed_after_the_checkpoint(writer, t: float) -> None:
        if t > half * 1.3:
            raise _Killed
        write_output(writer, t)

    monkeypatch.setattr(first, "_write_output", killed_after_the_checkpoint)
    with pytest.raises(_Killed):
        first.run()
    snapshot = split.with_suffix(".ckpt.h5")
    assert snapshot.is_file()
    size = split.stat().st_size
    with split.open("r+b") as f:
        f.seek(size // 2)
        f.write(bytes(size - size // 2))
    with pytest.raises(OSError), h5py.File(split, "r") as f:  # the damage is real
        for k in f["VTKHDF/PointData"]:
            f["VTKHDF/PointData"][k][:]
    Runner(case, split, progress=False, checkpoint_interval=half, resume=True).run()
    a, b = _read(whole), _read(split)
    assert a.keys() == b.keys()
    for k in a:
        np.testing.assert_array_equal(a[k], b[k], err_msg=k)
    assert not snapshot.exists()


def test_progress_of_a_resumed_run_counts_from_where_it_resumed(monkeypatch, capsys) -> None:
    """A run resumed at t = 2 s of 5 s (step 100,000) that does 1,000 steps and 0.1 s in
    10 s of wall: 100 steps/s and 4 min 50 s to go (2.9 s left at 0.01 s per wall second), not
    the whole run's steps over this segment's wall time. ETAs past a day keep their hours."""
    from solver.device.state import DeviceState
    from solver.run import progress as run_mod

    clock = iter([0.0, 0.0, 10.0])  # construction, begin, update
    monkeypatch.setattr(run_mod.time, "perf_counter", lambda: next(clock))
    prog = run_mod.Progress(5.0, True)
    prog.begin(DeviceState(2.0, 1e-4, 100_000, 10, False, 0, 0, 0))
    prog.update(DeviceState(2.1, 1e-4, 101_000, 10, False, 0, 0, 0), force=True)
    line = capsys.readouterr().err
    assert "100 steps/s" in line and "ETA 00:04:50" in line, line
    assert run_mod.format_duration(1.5 * 86400) == "36:00:00"


def test_the_fsi_record_sums_the_segments_and_names_each_machine() -> None:
    """validate.fsi's record of a run made in segments: each stretch with its machine and
    rate, the kept work's total, and an unknown total where a stretch predates the records."""
    from validate.fsi import run_text

    seg = {"precision": "single", "started": "2026-12-18T09:53:00+00:00"}
    segs = [
        {
            **seg,
            "device": "cpu A",
            "from_time": 0.0,
            "from_step": 0,
            "to_time": 1.3,
            "to_step": 390_000,
            "wall_s": 8_000.0,
        },
        {
            **seg,
            "device": "gpu B",
            "from_time": 1.3,
            "from_step": 390_000,
            "to_time": 5.0,
            "to_step": 1_500_000,
            "wall_s": 1_000.0,
        },
    ]
    timing = {
        "n_particles": 10,
        "sim_time": 5.0,
        "steps": 1_500_000,
        "n_excluded": 0,
        "wall_time": 1_000.0,
        "segments": segs,
        "wall_time_all_segments": 9_000.0,
    }
    text = run_text({"timing": json.dumps(timing), "precision": "single", "device": "gpu B"})
    assert "2 segments" in text and "all segments: 9000 s" in text
    assert "0.00 to 1.30 s on cpu A, 8000 s wall" in text and "(49 steps/s" in text
    assert "1.30 to 5.00 s on gpu B, 1000 s wall" in text and "(1110 steps/s" in text
    segs[0] = {**segments_so_far({"time": 1.3, "step": 390_000})[0]}
    timing.update(segments=segs, wall_time_all_segments=None)
    text = run_text({"timing": json.dumps(timing), "precision": "single", "device": "gpu B"})
    assert "not in the file" in text and "total wall time is not known" in text


def test_a_resume_with_another_case_or_precision_is_refused_and_touches_nothing(tmp_path) -> None:
    case = _case("still_water2d.json")
    out = tmp_path / "run.h5"
    Runner(case, out, progress=False, checkpoint_interval=0.02, end_time=0.03).run()
    before = {p.name: p.read_bytes() for p in tmp_path.iterdir()}
    other = case.model_copy(deep=True)
    other.numerics.cfl = 0.1
    with pytest.raises(CaseError, match="different case"):
        Runner(other, out, progress=False, resume=True).run()
    with pytest.raises(CaseError, match="double precision, not single"):
        Runner(case, out, progress=False, precision="single", resume=True).run()
    assert {p.name: p.read_bytes() for p in tmp_path.iterdir()} == before


def test_a_run_started_before_the_schema_gained_a_field_resumes(tmp_path) -> None:
    """A run of hours spans sessions, and the schema may gain a field (with a default) in
    between: the stored case, read by today's schema, is still this case, so it resumes. A
    value changed since is another run, refused above."""
    case = _case("still_water2d.json")
    out = tmp_path / "run.h5"
    Runner(case, out, progress=False, checkpoint_interval=0.02, end_time=0.03).run()
    old = json.loads(case.model_dump_json())
    del old["boundary_conditions"], old["periodicity"]["x"]  # as the FSI2 run stored it
    for path in (p for p in (out, out.with_suffix(".ckpt.h5")) if p.is_file()):
        with h5py.File(path, "r+") as f:
            f.attrs["case"] = json.dumps(old)
    Runner(case, out, progress=False, resume=True).run()
    with h5py.File(out, "r") as f:
        assert float(f["VTKHDF/Steps/Values"][-1]) == pytest.approx(0.06, abs=1e-3)


def test_progress_to_a_file_or_pipe_is_plain_lines(capsys) -> None:
    """Off a terminal (a service log, CI) progress is whole lines, no carriage returns."""
    from solver.device.state import DeviceState
    from solver.run.progress import Progress

    prog = Progress(1.0, True, tty=False)
    prog.begin(DeviceState(0.0, 1e-4, 0, 10, False, 0, 0, 0))
    prog.update(DeviceState(0.5, 1e-4, 500, 10, False, 0, 0, 0), force=True)
    prog.close()
    err = capsys.readouterr().err
    assert "\r" not in err and err.startswith("progress: t=0.5000/1 s") and err.endswith("\n")


def test_live_eta_counts_from_the_first_report(tmp_path) -> None:
    """The live ETA is the time left over the rate since the first report: a start-up of
    5 s before 0.1% of the run, then 0.1 s simulated per wall second, gives 9 s to go at
    t = 0.101 of 1 s, not the 53 s that counting the start-up gave."""
    import json

    from solver.run.live import LiveFiles

    live = LiveFiles(tmp_path, {})
    live.progress(0.001, 1.0, 10, 5.0, steps_run=10)
    assert json.loads((tmp_path / "progress.json").read_text())["eta_s"] is None
    live.progress(0.101, 1.0, 1010, 6.0, steps_run=1010)
    eta = json.loads((tmp_path / "progress.json").read_text())["eta_s"]
    assert abs(eta - 8.99) < 1e-9
    live.progress(1.0, 1.0, 9000, 15.0, steps_run=9000, state="finished")
    assert json.loads((tmp_path / "progress.json").read_text())["eta_s"] == 0.0


def test_a_resume_may_raise_the_end_and_not_lower_it(tmp_path) -> None:
    """time.end alone may change on a resume (a run goes on past the end it had, as
    DualSPHysics' TimeMax raised on a restart): the resumed file ends where a run to the
    new end does, bit for bit, and its case attribute is the new case. An end before the
    checkpoint is refused naming time.end, touching nothing."""
    case = _case("still_water2d.json")  # to 0.06 s, outputs every 0.01 s
    short = case.model_copy(deep=True)
    short.time.end = 0.03
    whole, out = tmp_path / "whole.h5", tmp_path / "run.h5"
    Runner(case, whole, progress=False).run()
    Runner(short, out, progress=False, checkpoint_interval=0.01).run()
    before = {p.name: p.read_bytes() for p in tmp_path.iterdir()}
    shorter = case.model_copy(deep=True)
    shorter.time.end = 0.015
    with pytest.raises(CaseError, match="time.end"):
        Runner(shorter, out, progress=False, resume=True).run()
    assert {p.name: p.read_bytes() for p in tmp_path.iterdir()} == before
    Runner(case, out, progress=False, checkpoint_interval=0.01, resume=True).run()
    a, b = _read(whole), _read(out)
    assert a.keys() == b.keys()
    for k in a:
        np.testing.assert_array_equal(a[k], b[k], err_msg=k)
    with h5py.File(out) as f:
        assert Case.model_validate_json(f.attrs["case"]).time.end == 0.06

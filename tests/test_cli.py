"""The command line: exit codes and messages."""

from __future__ import annotations

import json
import math
import subprocess
import sys

from .conftest import ROOT, load_case_dict


def _solver(*args: str, stdin: str | None = None) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "solver", *args],
        cwd=ROOT,
        input=stdin,
        capture_output=True,
        text=True,
        timeout=300,
    )


def test_bad_field_exits_2_naming_the_field(tmp_case) -> None:
    d = load_case_dict("still_water2d.json")
    d["numerics"]["cfl"] = 2.0
    r = _solver("run", str(tmp_case(d)), "-o", "/dev/null")
    assert r.returncode == 2
    assert "numerics.cfl" in r.stderr and "(0, 1]" in r.stderr


def test_probe_outside_derived_domain_exits_2(tmp_case) -> None:
    d = load_case_dict("still_water2d.json")
    d["probes"][0]["position"] = [50.0, 0.0, 0.1]
    r = _solver("check", str(tmp_case(d)))
    assert r.returncode == 2
    assert "probes[0]" in r.stderr and "outside the domain" in r.stderr


def test_check_reports_counts_and_dt() -> None:
    r = _solver("check", "cases/still_water2d.json")
    assert r.returncode == 0, r.stderr
    rep = json.loads(r.stdout)
    # 40 x 30 fluid nodes at cell centres; a 3-layer U-shaped wall around a 46 x 43 box:
    # two side walls of 3 x 43 and a floor of 3 x 40 between them.
    assert rep["counts_per_mk"]["10"] == {"count": 1200, "role": "fluid"}
    assert rep["counts_per_mk"]["0"]["count"] == 2 * 3 * 43 + 3 * 40
    assert rep["first_dt"] > 0 and rep["estimated_steps"] > 0
    # a fluid-only scene: all of it is the fluid's (tests/run/test_memory_estimate.py checks the
    # figure against what the solvers allocate)
    assert (
        rep["estimated_device_memory_by_part"] == {"fluid": rep["estimated_device_memory_bytes"]}
        and rep["estimated_device_memory_bytes"] > 0
    )


def test_fluid_cfl_above_the_quiet_range_is_warned(tmp_case) -> None:
    """Above cfl 0.6 the dam break's density noise grows from 0.42% to 6.66% (cfl 0.8,
    docs/stability.md): check reports it under warnings and run says it on stderr, naming
    numerics.cfl; at the default 0.2 neither does."""
    d = load_case_dict("still_water2d.json")
    d["time"] = {"end": 0.002, "output_interval": 0.001}
    assert json.loads(_solver("check", str(tmp_case(d))).stdout)["warnings"] == []
    d["numerics"]["cfl"] = 0.8
    path = tmp_case(d)
    warned = json.loads(_solver("check", str(path)).stdout)["warnings"]
    assert len(warned) == 1 and warned[0].startswith("numerics.cfl: 0.8 is above 0.6")
    r = _solver("run", str(path), "-o", str(path.with_suffix(".h5")), "-q")
    assert r.returncode == 0, r.stderr
    assert "numerics.cfl: 0.8 is above 0.6" in r.stderr


def test_check_reads_standard_input() -> None:
    """`check -` (the service's admission uses it) gives the same report as the file, and
    refuses a bad case from stdin the same way."""
    text = (ROOT / "cases" / "turek_hron_csm3.json").read_text()
    from_file = json.loads(_solver("check", "cases/turek_hron_csm3.json").stdout)
    r = _solver("check", "-", stdin=text)
    assert r.returncode == 0, r.stderr
    assert json.loads(r.stdout) == from_file
    bad = json.loads(text)
    bad["numerics"]["cfl"] = 0.95  # above CSM3's measured stable limit (0.869 allowed)
    r = _solver("check", "-", stdin=json.dumps(bad))
    assert r.returncode == 2 and r.stderr.startswith("error: numerics.cfl: 0.95 is above")


def test_devices_lists_at_least_one() -> None:
    r = _solver("devices")
    assert r.returncode == 0 and r.stdout.startswith("0: ")


def test_unknown_device_exits_2() -> None:
    r = _solver("run", "cases/still_water2d.json", "--device", "no-such-device", "-o", "/dev/null")
    assert r.returncode == 2 and "no device matches" in r.stderr


def _offset(d: dict, off: float) -> dict:
    for g in d["geometry"]:
        g["point"] = [g["point"][0] + off, g["point"][1], g["point"][2]]
    lo = d.get("lattice_origin", [0.0, 0.0, 0.0])
    d["lattice_origin"] = [lo[0] + off, lo[1], lo[2]]
    for p in d.get("probes", []):
        for k in ("position", "point0", "point1"):
            if k in p:
                p[k] = [p[k][0] + off, p[k][1], p[k][2]]
    return d


def test_single_precision_far_from_the_origin_is_refused_up_front(tmp_case) -> None:
    """float32 spacing at 1000 m is 6.1e-5 m: more than 1e-3 dp (dp = 3.65 mm) -> refused by
    check and run, with what to change; double precision is accepted."""
    d = _offset(load_case_dict("still_water2d.json"), 1000.0)
    path = tmp_case(d)
    for cmd in (("check", str(path)), ("run", str(path), "-o", "/dev/null")):
        r = _solver(*cmd)
        assert r.returncode == 2, r.stderr
        assert "numerics.precision" in r.stderr and "use precision 'double'" in r.stderr
    r = _solver("check", str(path), "--precision", "double")
    assert r.returncode == 0, r.stderr


def test_check_estimates_wall_time_from_the_bench_calibration(tmp_path) -> None:
    """With a calibration recorded for the device, check turns particle-steps into seconds;
    without one it says how to get one."""
    import os

    env = {**os.environ, "FLEXSPH_CALIBRATION": str(tmp_path / "cal.json")}

    def check(case: str = "cases/dambreak2d.json") -> dict:
        r = subprocess.run(
            [sys.executable, "-m", "solver", "check", case],
            cwd=ROOT,
            capture_output=True,
            text=True,
            timeout=300,
            env=env,
        )
        assert r.returncode == 0, r.stderr
        return json.loads(r.stdout)

    rep = check()
    assert rep["estimated_wall_s"] is None and "make bench" in rep["estimated_wall_note"]
    assert rep["dt_limited_by"] == "fluid sound speed (h / c0)"
    from solver.device import calibration
    from solver.device.opencl import select_device

    os.environ["FLEXSPH_CALIBRATION"] = env["FLEXSPH_CALIBRATION"]
    label = select_device(None)[1].label
    try:
        calibration.record(label, "single", "symplectic", 2.0e6, 25272)
        rep = check()
        assert abs(rep["estimated_wall_s"] - rep["estimated_particle_steps"] / 2.0e6) < 1e-6
        # by size: 6,542 particles lie between 1,700 (1e6/s) and 25,272 (2e6/s), log-linear
        calibration.record(label, "single", "symplectic", 1.0e6, 1700)
        assert calibration.rate(label, "single", "symplectic", 100) == 1.0e6
        assert calibration.rate(label, "single", "symplectic", 10**6) == 2.0e6
        # a structure-only scene is not priced at a fluid's rate: it has rows of its own
        csm3 = "cases/turek_hron_csm3.json"
        assert check(csm3)["estimated_wall_s"] is None
        calibration.record(label, "single", calibration.STRUCTURE, 1.5e7, 699)
        rep = check(csm3)
        assert abs(rep["estimated_wall_s"] - rep["estimated_particle_steps"] / 1.5e7) < 1e-6
        assert "CSM3" in rep["estimated_wall_note"]
        # nor a 3D scene at a 2D one: a 3D particle-step costs several 2D ones (make bench
        # records rows of its own from the 3D dam break)
        box3d = tmp_path / "box3d.json"
        box3d.write_text(
            json.dumps(
                {
                    "dimension": 3,
                    "dp": 0.02,
                    "numerics": {"integrator": "symplectic"},
                    "geometry": [
                        {
                            "shape": "box",
                            "mk": 10,
                            "role": "fluid",
                            "point": [0, 0, 0],
                            "size": [0.2, 0.2, 0.2],
                        },
                    ],
                    "time": {"end": 0.1, "output_interval": 0.1},
                }
            )
        )
        assert check(str(box3d))["estimated_wall_s"] is None
        calibration.record(label, "single", calibration.fluid_key("symplectic", 3), 5e5, 1000)
        rep = check(str(box3d))
        assert abs(rep["estimated_wall_s"] - rep["estimated_particle_steps"] / 5e5) < 1e-6
        assert "3D dam breaks" in rep["estimated_wall_note"]
    finally:
        del os.environ["FLEXSPH_CALIBRATION"]
    rep = check()
    n = rep["particles"]
    r = 1.0e6 + 1.0e6 * math.log(n / 1700) / math.log(25272 / 1700)
    assert abs(rep["estimated_wall_s"] / (rep["estimated_particle_steps"] / r) - 1) < 1e-9


def test_non_finite_and_extreme_numbers_exit_2_naming_the_field(tmp_path) -> None:
    """NaN or infinite numbers (JSON's NaN / Infinity literals) and numbers past what the
    physics allows are refused before anything is built, naming the field (they gave an
    OpenCL build traceback with -DC0=(nan.0f), or an OverflowError)."""
    base = json.dumps(load_case_dict("still_water2d.json"))
    d = load_case_dict("still_water2d.json")
    cases = {
        "constants.gravity": json.dumps(
            {**d, "constants": {**d["constants"], "gravity": [0, 0, math.nan]}}
        ),
        "time.end": base.replace(f'"end": {json.dumps(d["time"]["end"])}', '"end": Infinity', 1),
        "dp": json.dumps({**d, "dp": 5e-324}),
        "geometry[0]": json.dumps(
            {**d, "geometry": [{**d["geometry"][0], "point": [1e308, 0, 0]}, *d["geometry"][1:]]}
        ),
    }
    for field, text in cases.items():
        p = tmp_path / f"{field.replace('[', '_').replace(']', '')}.json"
        p.write_text(text)
        r = _solver("check", str(p))
        assert r.returncode == 2, (field, r.stderr[-500:])
        assert field in r.stderr and "Traceback" not in r.stderr, (field, r.stderr[-500:])


def test_bad_run_and_probes_arguments_exit_2_without_a_traceback(tmp_path) -> None:
    """Arguments that cannot work are refused before anything is built: a negative end
    time (it ran 0 steps), an output that is a directory or lies under a file, and probes
    of a missing or non-HDF5 file (these ended in tracebacks)."""
    case = str(ROOT / "cases" / "still_water2d.json")
    a_file = tmp_path / "plain.txt"
    a_file.write_text("not hdf5")
    runs = {
        "--end-time": ["run", case, "--end-time", "-1", "-o", str(tmp_path / "o.h5")],
        "-o/--output": ["run", case, "-o", str(tmp_path)],
        "is a file": ["run", case, "-o", str(a_file / "o.h5")],
        "no file at": ["probes", str(tmp_path / "missing.h5"), "--csv", str(tmp_path / "c")],
        "not an HDF5": ["probes", str(a_file), "--csv", str(tmp_path / "c")],
        "one or the other": ["run", case, "--resume", "--start-from", str(a_file)],
        "--start-from: no checkpoint": [
            "run",
            case,
            "--start-from",
            str(tmp_path / "none.h5"),
            "-o",
            str(tmp_path / "s.h5"),
        ],
    }
    for what, args in runs.items():
        r = _solver(*args)
        assert r.returncode == 2, (what, r.stderr[-400:])
        assert what in r.stderr and "Traceback" not in r.stderr, (what, r.stderr[-400:])


def test_run_into_a_pipe_writes_no_carriage_returns(tmp_path) -> None:
    r = _solver(
        "run",
        str(ROOT / "cases" / "still_water2d.json"),
        "--end-time",
        "0.01",
        "-o",
        str(tmp_path / "o.h5"),
    )
    assert r.returncode == 0, r.stderr[-400:]
    assert "\r" not in r.stderr and "progress: t=" in r.stderr


def test_a_case_too_large_to_draw_is_refused_before_drawing(tmp_case) -> None:
    """A geometry of about 1e15 particles is refused from its bound, in seconds, naming dp
    (a 50-million-particle case was drawn for minutes before anything was said)."""
    d = load_case_dict("still_water2d.json")
    d["dimension"] = 3
    d["coefh"] = 1.0
    for g in d["geometry"]:
        g["size"] = [1000.0, 1000.0, 1000.0]
    d["dp"] = 1e-5
    d["probes"] = []
    r = _solver("check", str(tmp_case(d)))
    assert r.returncode == 2 and "dp" in r.stderr and "over the" in r.stderr, r.stderr[-400:]


def test_a_large_scene_is_announced_before_it_is_drawn(monkeypatch) -> None:
    import warnings

    import solver.setup.scene as scene_mod
    from schemas.case import Case

    monkeypatch.setattr(scene_mod, "LARGE_SCENE", 10)
    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always")
        scene_mod.build_scene(Case.model_validate(load_case_dict("still_water2d.json")))
    assert any("drawing up to" in str(x.message) for x in w)

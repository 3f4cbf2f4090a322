"""Importing DualSPHysics GenCase XML (python -m solver import-dsph).

The two XML cases are CaseTurekHronCSM3 and CaseDambreak2D_FSI of the flexible-FSI slides
(which list the six seed cases), reconstructed in tests/data/. Reference counts from the
slides: 699 particles (CSM3) and 27,946 (dam break), as DualSPHysics' GenCase draws them.
"""

from __future__ import annotations

import json
from pathlib import Path

import h5py
import numpy as np
import pytest

from schemas.case import Case
from solver.cli import main
from solver.errors import CaseError
from solver.run.runner import Runner
from solver.setup.geometry import generate
from solver.tools.dsph.importer import ImportFailure, import_dsph
from validate.reference import gate_lift

from ..conftest import CASES, ROOT, load_case_dict

DATA = ROOT / "tests" / "data"
CSM3_XML = DATA / "CaseTurekHronCSM3_Def.xml"
DAMBREAK_XML = DATA / "CaseDambreak2D_FSI_Def.xml"


def _import(xml: Path) -> Case:
    return Case.model_validate(import_dsph(xml).case)


def test_csm3_counts_match_gencase() -> None:
    case = _import(CSM3_XML)
    ps = generate(case, DATA)
    assert ps.n == 699  # the slides: "Particles: 699"
    assert ps.counts_per_mk() == {0: 294, 1: 405}
    body = case.flexible_bodies[0]
    assert (body.mk, body.clamp_mks, body.constitutive_model) == (1, [0], "plane_strain")
    assert (body.density, body.youngs_modulus, body.poisson_ratio) == (1000.0, 1.4e6, 0.4)
    assert case.numerics.cfl == 0.1 and case.constants.c0 == 50.0
    assert case.time.end == 5.0 and case.time.output_interval == 0.02


def _float32_gencase_count(case: Case) -> int:
    """Count with box end points computed as single-precision floats and no tolerance, on the
    lattice through the origin: the hypothesis for GenCase's 27,946."""
    f = np.float32
    geo = []
    for g in case.geometry:
        d = g.model_dump()
        p, s = np.asarray(g.point), np.asarray(g.size)
        lo = [int(np.ceil(f(p[a]) / f(case.dp))) for a in range(3)]
        hi = [int(np.floor((f(p[a]) + f(s[a])) / f(case.dp))) for a in range(3)]
        d["point"] = [lo[a] * case.dp if a != 1 else p[a] for a in range(3)]
        d["size"] = [(hi[a] - lo[a]) * case.dp if a != 1 else s[a] for a in range(3)]
        geo.append(d)
    emu = case.model_dump()
    emu["geometry"], emu["lattice_origin"] = geo, [0.0, 0.0, 0.0]
    return generate(Case.model_validate(emu)).n


def test_dambreak_counts_and_mapping() -> None:
    case = _import(DAMBREAK_XML)
    ps = generate(case, DATA)
    hand = Case.model_validate(load_case_dict("dambreak2d_fsi.json"))
    assert ps.counts_per_mk() == generate(hand, CASES).counts_per_mk()
    # GenCase draws 27,946 (the slides); flexsph draws 27,956. The 10 are the top rows of the
    # gate (5) and of the plate (5): 0.5/0.002 = 249.99998 and 0.09/0.002 = 44.999996 in
    # single precision, so a float end point without tolerance drops them; flexsph computes
    # end points in double with a 1e-6 dp tolerance (solver/setup/geometry.py) and keeps them.
    assert ps.n == 27_956
    assert ps.counts_per_mk() == {0: 1250, 1: 3566, 2: 250, 3: 3090, 240: 19800}
    assert _float32_gencase_count(case) == 27_946
    # DualSPHysics' global mk: the fluid (mkfluid 0) is mk 240.
    assert {g.mk for g in case.geometry if g.role == "fluid"} == {240}
    assert case.constants.rho0 == 997.0 and case.constants.c0 == 28.0
    nu = case.numerics.viscosity
    assert nu.kind == "laminar_sps" and nu.nu == pytest.approx(8.927e-7)  # ViscoTreatment 2
    assert case.numerics.density_diffusion.kind == "fourtakas"
    assert case.numerics.integrator == "symplectic"
    assert case.time.end == 1.0 and case.time.output_interval == 0.01
    assert case.flexible_bodies == hand.flexible_bodies
    gate = case.motions[0]
    assert (gate.kind, gate.mk, gate.start, gate.end, gate.columns) == (
        "translation_series",
        0,
        0.0,
        0.12,
        ["z"],
    )
    ref = gate_lift()
    assert np.allclose(gate.times, ref[:, 0], rtol=0, atol=0)
    assert np.allclose(np.ravel(gate.values), ref[:, 1] - ref[0, 1], rtol=0, atol=1e-15)


def test_not_carried_items_are_listed_by_line() -> None:
    notes = import_dsph(CSM3_XML).notes
    text = "\n".join(notes)
    assert "<shapeout>: not carried" in text
    assert any(n.startswith("line ") and "CoefDtMin" in n for n in notes)
    # carried keys are not listed
    assert "StepAlgorithm" not in text and "TimeMax" not in text


def test_imported_csm3_runs_like_the_hand_written_case(tmp_path) -> None:
    """First period (FEATFLOW period 1.1 s; the first minimum at 0.45 s) to round-off."""
    imported = import_dsph(CSM3_XML).case
    hand = load_case_dict("turek_hron_csm3.json")
    imported["probes"] = hand["probes"]
    series = {}
    for label, d in (("imported", imported), ("hand", hand)):
        out = tmp_path / f"{label}.h5"
        Runner(Case.model_validate(d), out, progress=False, end_time=1.1).run()
        with h5py.File(out, "r") as f:
            g = f["probes/point_A"]
            series[label] = {k: g[k][:] for k in g}
    a, b = series["imported"], series["hand"]
    assert a.keys() == b.keys()
    assert len(a["time"]) == 221  # 0 .. 1.1 s every 0.005 s
    for k in a:  # the same case, the same device: bit for bit
        np.testing.assert_array_equal(a[k], b[k], err_msg=k)
    assert a["displacement"][:, 2].min() < -0.1  # it did swing: first minimum about -0.125 m


def test_malformed_xml_names_the_line(tmp_path) -> None:
    p = tmp_path / "bad_Def.xml"
    p.write_text("<case>\n  <casedef>\n    <constantsdef>\n  </casedef>\n</case>\n")
    with pytest.raises(ImportFailure, match=r"malformed XML at line 4"):
        import_dsph(p)


def _with_mainlist_extra(tmp_path: Path, extra: str) -> Path:
    text = CSM3_XML.read_text().replace('<shapeout file="" />', extra)
    p = tmp_path / "x_Def.xml"
    p.write_text(text)
    return p


def test_unknown_drawing_command_names_line_and_element(tmp_path) -> None:
    p = _with_mainlist_extra(tmp_path, '<drawsquiggle radius="1" />')
    with pytest.raises(ImportFailure, match=r"line 40 <drawsquiggle>: unknown drawing command"):
        import_dsph(p)


def test_missing_motion_file_names_line_and_element(tmp_path) -> None:
    p = tmp_path / "gate_Def.xml"
    p.write_text(DAMBREAK_XML.read_text())  # the CSV is not copied beside it
    with pytest.raises(
        ImportFailure,
        match=r"line \d+ <file>: motion file "
        r"'DambreakGateTimeSeries.csv' not found",
    ):
        import_dsph(p)


def test_cli_import_writes_a_case_and_refuses_with_exit_2(tmp_path, capsys) -> None:
    out = tmp_path / "csm3.json"
    assert main(["import-dsph", str(CSM3_XML), "-o", str(out)]) == 0
    Case.model_validate_json(out.read_text())
    err = capsys.readouterr().err
    assert "not carried" in err and str(out) in err
    p = _with_mainlist_extra(tmp_path, "<drawsquiggle />")
    assert main(["import-dsph", str(p), "-o", str(tmp_path / "x.json")]) == 2
    assert "drawsquiggle" in capsys.readouterr().err


def test_a_case_flexsph_cannot_run_is_refused_with_the_reason(tmp_path) -> None:
    # a beam 3 particles across (0.01 m at dp 0.005) is refused by the structure checks
    text = CSM3_XML.read_text().replace(
        '<size x="0.4" y="0.02" z="0.02" />', '<size x="0.4" y="0.02" z="0.01" />'
    )
    p = tmp_path / "thin_Def.xml"
    p.write_text(text)
    with pytest.raises(CaseError, match=r"refused.*flexible_bodies\[0\].*across"):
        import_dsph(p)
    # a 2D case with an SVK (3D) body is refused by the case model, naming the field
    text = CSM3_XML.read_text().replace('<constitmodel value="1"', '<constitmodel value="3"')
    p.write_text(text)
    with pytest.raises(CaseError, match=r"constitutive_model"):
        import_dsph(p)


_TANK_XML = """<?xml version="1.0" encoding="UTF-8" ?>
<case><casedef>
  <constantsdef><gravity x="0" y="0" z="-9.81" /><rhop0 value="917" />
    <hswl value="0" auto="false" /><gamma value="7" />
    <speedsystem value="3.5" auto="false" /><coefsound value="10" />
    SPEEDSOUND<coefh value="1" /><cflnumber value="0.2" /></constantsdef>
  <geometry><definition dp="0.01"><pointmin x="-0.1" y="0" z="-0.1" />
    <pointmax x="1" y="0" z="1" /></definition>
  <commands><mainlist>
    <setmkfluid mk="0" />
    <drawbox><boxfill>solid</boxfill><point x="0" y="-1" z="0" /><size x="0.5" y="2" z="0.1" />
    </drawbox>
    <setmkbound mk="0" />
    <drawbox><boxfill>bottom | left | right</boxfill><point x="0" y="-1" z="0" />
      <size x="0.5" y="2" z="0.5" /></drawbox>
  </mainlist></commands></geometry>
</casedef>
<execution><parameters><parameter key="TimeMax" value="0.1" /></parameters></execution>
</case>"""


def test_speed_of_sound_follows_gencase(tmp_path) -> None:
    """GenCase: speedsound = coefsound x speedsystem unless speedsound is given, speedsystem
    = sqrt(g hswl) unless given (the XML's own comments). The rolling tanks give speedsystem
    3.5 m/s and hswl 0 (auto off): c0 = 35 m/s, the issue's figure, and the unused hswl = 0
    is reported, not refused."""
    p = tmp_path / "tank_Def.xml"
    p.write_text(_TANK_XML.replace("SPEEDSOUND", '<speedsound value="0" auto="true" />'))
    res = import_dsph(p)
    case = Case.model_validate(res.case)
    assert case.constants.c0 == 35.0 and case.constants.hswl is None
    assert any("<hswl>" in n and "not used" in n for n in res.notes)
    # a given speedsound wins over speedsystem
    p.write_text(_TANK_XML.replace("SPEEDSOUND", '<speedsound value="28" auto="false" />'))
    res = import_dsph(p)
    assert Case.model_validate(res.case).constants.c0 == 28.0
    assert any("<speedsystem>" in n and "not used" in n for n in res.notes)


def test_fillbox_fills_the_void_connected_to_the_seed(tmp_path) -> None:
    """A 2D tank drawn as a face-mode box, filled from a seed: the fluid takes exactly the
    interior nodes below the fill box's top, bounded by the walls."""
    xml = """<?xml version="1.0" encoding="UTF-8" ?>
<case><casedef>
  <constantsdef><gravity x="0" y="0" z="-9.81" /><rhop0 value="1000" />
    <coefsound value="10" /><coefh value="1" /><cflnumber value="0.2" /></constantsdef>
  <geometry><definition dp="0.01"><pointmin x="-0.1" y="0" z="-0.1" />
    <pointmax x="1" y="0" z="1" /></definition>
  <commands><mainlist>
    <setmkbound mk="0" />
    <drawbox><boxfill>bottom | left | right</boxfill><point x="0" y="-1" z="0" />
      <size x="0.5" y="2" z="0.5" /></drawbox>
    <setmkfluid mk="0" />
    <fillbox x="0.25" y="0" z="0.1"><modefill>void</modefill>
      <point x="0" y="-1" z="0" /><size x="0.5" y="2" z="0.2" /></fillbox>
  </mainlist></commands></geometry>
</casedef>
<execution><parameters><parameter key="TimeMax" value="0.1" /></parameters></execution>
</case>"""
    p = tmp_path / "tank_Def.xml"
    p.write_text(xml)
    res = import_dsph(p)
    counts = generate(Case.model_validate(res.case), tmp_path).counts_per_mk()
    # walls: 51 bottom + 2 x 50 sides = 151; fluid: x 0.01..0.49 (49) by z 0.01..0.20 (20)
    assert counts == {0: 151, 240: 49 * 20}
    assert any("fillbox" in n and "980 nodes" in n for n in res.notes)
    json.dumps(res.case)  # inline points serialise


def test_inout_zones_and_shifting_are_carried(tmp_path) -> None:
    """tests/data/CaseChannelInout_Def.xml: DualSPHysics' FSI2 inout zones and Shifting
    parameters with literal numbers. The zone faces are the planes of the boxfill faces the
    mkfluid was drawn as; velocitytimes3 peaks v2 become parabolic mean speeds v2 / 1.5."""
    res = import_dsph(DATA / "CaseChannelInout_Def.xml")
    zin, zout = res.case["inout"]
    assert zin["direction"] == "+x" and zout["direction"] == "-x"
    assert zin["face"] == {"min": [0.0, 0.0, 0.01], "max": [0.0, 0.0, 0.39]}
    assert zout["face"]["min"][0] == 1.0 and zin["layers"] == 8
    assert zin["velocity"]["profile"] == "parabolic"
    assert np.allclose(zin["velocity"]["values"], [0.0, 0.1, 0.2])
    assert zin["density"] == {"mode": "extrapolated"} and zout["density"] == {"mode": "fixed"}
    assert zout["velocity"] == {"mode": "extrapolated"}
    assert (zin["input_treatment"], zout["input_treatment"]) == ("remove", "convert")
    assert res.case["numerics"]["shifting"] == {
        "mode": "full",
        "coefficient": 20.0,
        "free_surface_threshold": None,
    }
    assert any("refilling 2" in n for n in res.notes)
    out = tmp_path / "chx.h5"
    summary = Runner(Case.model_validate(res.case), out, progress=False).run()
    assert summary.removed > 0  # the inlet's remove treatment and the outlet both act


def test_dambreak3d_imports_as_the_case_and_passes_check() -> None:
    """DualSPHysics' CaseDambreak3D_FSI_Def.xml (tests/data): the import draws what
    cases/dambreak3d_fsi.json draws, 2,347,512 particles (the slides' GenCase count is
    2,503,102: the XML's pointmin (-0.009, -0.009, -0.017) puts every box face half a dp
    between lattice nodes, so the count is unambiguous; the lattice through the origin would
    give 2,633,654, and no placement tried gives the slides' figure, which the slides say
    belongs to a validation case the example XML was slightly modified from; docs/
    validation/dambreak3d_fsi.md), and `check` reports its memory: 329 B per particle in single
    precision (773 MB; 257 B without the SPS stress, which laminar + SPS carries in both
    particle sets and its velocity gradient once: 72 B), so 2.5 M fit a 12 GB card and 50 M
    an 80 GB one."""
    from solver.run.check import report
    from solver.setup.scene import build_scene

    xml = DATA / "CaseDambreak3D_FSI_Def.xml"
    case = _import(xml)
    hand = Case.model_validate(load_case_dict("dambreak3d_fsi.json"))
    assert case.geometry == hand.geometry and case.flexible_bodies == hand.flexible_bodies
    assert case.motions == hand.motions and case.numerics == hand.numerics
    scene = build_scene(hand, CASES)
    assert scene.n == 2_347_512
    assert scene.particles.counts_per_mk() == {
        0: 50_000,
        1: 159_200,
        2: 9_800,
        3: 1_128_512,
        240: 1_000_000,
    }
    rep = report(scene, "single")
    per = rep["estimated_device_memory_per_particle"]
    assert per["all"] < 350, per  # measured 329.3
    assert 50e6 * per["all"] < 40 * 2**30  # 50 M particles in well under 80 GB
    assert rep["estimated_device_memory_bytes"] < 2**30

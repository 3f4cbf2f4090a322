"""Inlet/outlet zones: a 2D channel fed by an inlet and drained by an outlet.

Reference: plane Poiseuille flow, u(z) = 6 U (z/H)(1 - z/H) for mean speed U between walls at
z = 0 and H (Re = U H / nu = 10; entrance length about 1.2 H, so the section x = 1.8..2.6 H
is developed). Measured (docs/open-boundaries.md, 2026-12-23): at dp = H/20 the mean speed
through the section is 1.047 U; the RMS error against the parabola is 0.100, 0.089 and 0.110
of the peak at H/10, H/20 and H/40, not falling with dp, because the DBC walls slip (the
first fluid layer moves at about half the mean speed, where the parabola has 0.15 to 0.3):
DBC's limit, not the zones' (with mDBC no-slip walls 0.039 at H/20, docs/walls.md). The
bounds below sit a little above the H/20 figures; they fail if the zones lose or gain mass,
or the profile loses its shape.
"""

from __future__ import annotations

import h5py
import numpy as np
import pytest

from schemas.case import Case
from solver.errors import RunStopped
from solver.run.runner import Runner

from .channel import H, U, channel_dict, poiseuille

DP = 0.05
END = 10.0  # s: steady from about 5 s (the slowest viscous mode decays as exp(-t / 1 s))


@pytest.fixture(scope="module")
def channel(tmp_path_factory) -> tuple[h5py.File, object]:
    out = tmp_path_factory.mktemp("channel") / "channel.h5"
    summary = Runner(Case.model_validate(channel_dict(DP, END)), out, progress=False).run()
    return h5py.File(out, "r"), summary


def _step(f: h5py.File, k: int) -> dict[str, np.ndarray]:
    r = f["VTKHDF"]
    o, m = r["Steps/PointOffsets"][k], r["NumberOfPoints"][k]
    out = {name: r[f"PointData/{name}"][o : o + m] for name in ("velocity", "type", "id", "mk")}
    out["pos"] = r["Points"][o : o + m]
    out["time"] = r["Steps/Values"][k]
    return out


def test_poiseuille_profile(channel) -> None:
    f, _ = channel
    rms, flux, centre = [], [], []
    for k in (-3, -2, -1):  # t = 8, 9, 10 s
        s = _step(f, k)
        sel = (s["type"] == 0) & (s["pos"][:, 0] > 1.8) & (s["pos"][:, 0] < 2.6)
        z, u = s["pos"][sel, 2], s["velocity"][sel, 0]
        rms.append(np.sqrt(np.mean((u - poiseuille(z)) ** 2)) / (1.5 * U))
        flux.append(u.mean())
        centre.append(u[np.abs(z - 0.5 * H) < DP].mean())
    assert abs(np.mean(flux) / U - 1) < 0.05  # mass through the section: the inlet's
    assert np.mean(rms) < 0.11  # measured 0.089
    assert 0.85 < np.mean(centre) / (1.5 * U) < 1.02  # measured 0.91 (DBC slip flattens it)


def test_mass_in_equals_mass_out_in_steady_state(channel) -> None:
    """Created particles come from the inlet only (ids from the drawn count on); between
    t = 5 s and the end the fluid count holds, so the outlet removed as many as the inlet
    made, and the inlet made U H / dp^2 per second."""
    f, summary = channel
    a, b = _step(f, 5), _step(f, -1)
    n0 = int(f["VTKHDF/NumberOfPoints"][0])
    made = lambda s: int(s["id"].max()) + 1 - n0  # noqa: E731 (ids are given in order)
    created = made(b) - made(a)
    count = lambda s: int(np.sum(s["type"] != 1))  # noqa: E731 (fluid and buffers)
    removed = created - (count(b) - count(a))
    rate = U * H / DP**2
    assert abs(created / ((b["time"] - a["time"]) * rate) - 1) < 0.01
    assert abs(removed / created - 1) < 0.02
    assert summary.created > 0 and abs(summary.removed / summary.created - 1) < 0.05


def test_particle_count_bounded(channel) -> None:
    f, _ = channel
    n = f["VTKHDF/NumberOfPoints"][:]
    assert n.max() <= 1.05 * n[0] and n.min() >= 0.95 * n[0]


def test_created_particles_carry_their_zone(channel) -> None:
    f, _ = channel
    s = _step(f, -1)
    n0 = int(f["VTKHDF/NumberOfPoints"][0])
    new = s["id"] >= n0
    assert new.any() and set(np.unique(s["mk"][new])) <= {20}  # the inlet's mk
    buf = s["type"] == 4
    assert set(np.unique(s["mk"][buf & (s["pos"][:, 0] < 0)])) <= {20}
    assert (s["pos"][buf, 0] < 0).any() and (s["pos"][buf, 0] > 3.0).any()


def test_zones_are_deterministic(tmp_path) -> None:
    """Creation and removal order come from a scan, not from atomics: two runs agree bit for
    bit (restarts and cross-device comparisons rely on it)."""
    outs = []
    for k in range(2):
        out = tmp_path / f"r{k}.h5"
        Runner(Case.model_validate(channel_dict(0.1, 1.5)), out, progress=False).run()
        with h5py.File(out, "r") as f:
            s = _step(f, -1)
            order = np.argsort(s["id"])
            outs.append((s["id"][order], s["pos"][order], s["velocity"][order]))
    for a, b in zip(outs[0], outs[1], strict=True):
        assert np.array_equal(a, b)


def test_out_of_slots_stops_with_the_field(tmp_path) -> None:
    d = channel_dict(0.1, 2.0)
    d["inout"] = d["inout"][:1]  # an inlet and no outlet: the count grows
    d["geometry"][0]["size"] = [1.0, 0, H]
    from solver.setup.scene import build_scene

    n = build_scene(Case.model_validate(d)).n
    d["numerics"]["particle_capacity"] = n + 20
    with pytest.raises(RunStopped, match="numerics.particle_capacity"):
        Runner(Case.model_validate(d), tmp_path / "o.h5", progress=False).run()
    assert (tmp_path / "o.h5").exists()  # what it wrote stays

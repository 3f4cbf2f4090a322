"""3D fluid-structure coupling: action and reaction with a St Venant-Kirchhoff body, and the
3D slab (periodic along y) of a small dam break against a plate reproducing its 2D
plane-strain case (validate/slab3d.py)."""

from __future__ import annotations

import warnings

import pytest

from validate.slab3d import compare, run, slab_case

from .test_fsi import momentum_is_kept


@pytest.mark.parametrize("young", [2e5, 2e6])
def test_action_equals_reaction_in_3d(ctx_factory, young: float) -> None:
    """A fluid sphere at 1 m/s strikes a free SVK block, no gravity, no walls: the total
    linear momentum holds to round-off (measured 5e-17 kg m/s against 0.047 at E 2e5, over
    600 steps in double). E 2e6 makes the block's step limit below the fluid's: sub-cycled."""
    assert momentum_is_kept(ctx_factory, 3, young, 6) > 0.05  # it was struck


def test_3d_slab_reproduces_the_2d_plane_strain_plate(tmp_path) -> None:
    """validate/slab3d.py at dp 0.004 to 0.25 s: the 2D case (2,167 particles) and its 3D
    slab, 8 layers periodic along y (17,336 particles, SVK plate, the same h). Measured
    2026-12-24 (single): the tip's largest ux 29.60 mm in 2D and 29.20 mm in 3D; the 3D
    history differs from the 2D one by an RMS 1.36% and at most 5.41% of the 2D peak (on the
    steep rise at 0.15-0.2 s). Bounds: peaks within 4%, RMS under 4%, largest under 12%: the
    two discretise the same plane problem with different kernels (3D's Wendland, 2D's), so
    they agree to the resolution's error, not to round-off. About 100 s on 2 cores."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        r2 = run(slab_case(2, end=0.25), tmp_path / "slab2d.h5")
        r3 = run(slab_case(3, end=0.25), tmp_path / "slab3d.h5")
    c = compare(r2, r3)
    assert c["peak_a"] > 0.02, c  # the plate was struck and bent by 20 mm or more
    assert abs(c["peak_b"] / c["peak_a"] - 1) < 0.04, c
    assert c["rms"] < 0.04 and c["max"] < 0.12, c

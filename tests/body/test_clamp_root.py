"""A plate clamped in a straight wall (validate.clamp_root): each drawing's error against
plane-strain finite elements of the same plate fixed along the wall's face, and the order
at which it falls. The figures and their cause: docs/validation/clamp_root.md."""

from __future__ import annotations

import math

import pytest

from validate.clamp_root import (
    DRAWINGS,
    THICK,
    fem_column_uz,
    fem_plate,
    operator_response,
    plate_case,
)


@pytest.fixture(scope="module")
def fem() -> dict:
    return fem_plate()


def _errors(ctx_factory, fem: dict, drawing: str, across: int) -> tuple[float, float]:  # noqa: ANN001
    r = operator_response(plate_case(across, DRAWINGS[drawing]), ctx_factory().devices[0])
    return r["tip"] / fem_column_uz(fem, r["x_tip"]) - 1, r["freq"] / fem["freq"] - 1


def test_cell_drawing_at_a_wall_clamp_is_first_order(ctx_factory, fem: dict) -> None:
    """Cell-centred, quadratic correction, cell quadrature (cases/turek_hron_csm3_quadratic
    .json's drawing) at 4 and 8 particles across. Measured 2026-12-24 (linearised kernels,
    double): deflection +2.60% and +1.31%, f1 -1.28% and -0.65%. Both errors halve with dp,
    first order, and the deflection's is one extra free length of 0.45 dp (the root held at
    the wall's first particle column, half a dp inside its face). Bounds: the errors within
    a third of the measured ones, their ratio within 1.6 to 2.6 (order 0.7 to 1.4)."""
    e4, f4 = _errors(ctx_factory, fem, "cell", 4)
    e8, f8 = _errors(ctx_factory, fem, "cell", 8)
    assert 0.017 < e4 < 0.035 and 0.009 < e8 < 0.018, (e4, e8)
    assert -0.017 < f4 < -0.008 and -0.009 < f8 < -0.004, (f4, f8)
    assert 1.6 < e4 / e8 < 2.6 and 1.6 < f4 / f8 < 2.6, (e4 / e8, f4 / f8)
    for n, e in ((4, e4), (8, e8)):
        extra = ((1 + e) ** 0.25 - 1) * 0.35 / (THICK / n)  # uz ~ L^4
        assert 0.3 < extra < 0.6, (n, extra)


def test_node_drawing_at_a_wall_clamp_is_stiff_and_slow(ctx_factory, fem: dict) -> None:
    """DualSPHysics' node drawing (n + 1 rows, the plate 4 dp into the wall, linear
    correction, point sum) at 8 and 16 across. Measured 2026-12-24: deflection -5.86% and
    -4.39%, f1 +2.79% and +2.13%: stiff, the error falling at order 0.4 (log2 of 1.33).
    Bounds: within a quarter of the measured errors, the order 0.2 to 0.8."""
    e8, f8 = _errors(ctx_factory, fem, "node", 8)
    e16, f16 = _errors(ctx_factory, fem, "node", 16)
    assert -0.073 < e8 < -0.044 and -0.055 < e16 < -0.033, (e8, e16)
    assert 0.021 < f8 < 0.035 and 0.016 < f16 < 0.027, (f8, f16)
    order = math.log2(e8 / e16)
    assert 0.2 < order < 0.8, order

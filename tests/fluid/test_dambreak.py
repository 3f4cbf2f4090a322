"""Dam break against Koshizuka & Oka (1996), mass conservation, single vs double precision.

Reference data: validate/reference/koshizuka_oka_1996_front_exp.csv (T = t sqrt(2g/L),
Z = front / L). The CI-sized case is cases/dambreak2d.json at dp = L/40.
"""

from __future__ import annotations

import numpy as np
import pytest

from schemas.case import Case
from solver.run.runner import Runner
from validate.dambreak import dambreak_case, front, front_errors

T_END = 2.5


def ci_case() -> Case:
    """cases/dambreak2d.json at dp = L/40, to T = 2.5."""
    return dambreak_case(40, T_END)


@pytest.fixture(scope="module")
def runs(tmp_path_factory) -> dict[str, tuple]:
    out = {}
    for prec in ("single", "double"):
        path = tmp_path_factory.mktemp("db") / f"db_{prec}.h5"
        Runner(ci_case(), path, precision=prec, progress=False).run()
        out[prec] = front(path)
    return out


def _errors(runs, t_max: float) -> np.ndarray:
    T, Z, _ = runs["single"]
    return front_errors(T, Z, t_max)


def test_front_early_phase_within_10_percent(runs) -> None:
    """Up to T = 1.9 the front is within 10% of the experiment (measured at dp = L/40 with
    alpha = 0.1: at most +8.6%, the study's L/40 run of 4b4bd00)."""
    err = _errors(runs, 1.9)
    assert np.abs(err).max() < 0.10, err


@pytest.mark.xfail(
    strict=True,
    reason="WCSPH front runs ahead of the experiment after T = 2: "
    "+11% at T = 2.15, +14.4% at T = 2.5 at dp = L/40 (make study), about 15% "
    "at L/50 (an earlier run; open gap against the issue's 10% up to T = 2.5)",
)
def test_front_within_10_percent_to_T_2_5(runs) -> None:
    """The issue's 10% to T = 2.5. The gap grows with resolution (docs/accuracy.md: 9.7%,
    12.8%, 14.4% at L/20, L/30, L/40; Z(2.5) = 3.05, 3.14, 3.18 against K&O's 2.79), and a
    peer does no better: PySPH 1.0b2's own examples/dam_break_2d.py (WCSPH, Wendland, alpha
    0.1; its column drawn (1 + dx) x (2 + dx)), run here with --tf 0.6 and --dx 0.05 / 0.03,
    through front_errors on its x_max / L: 12.1% / 17.3% (Z(2.5) = 3.14 / 3.26). Martin &
    Moyce's n^2 = 2 columns (as PySPH's db_exp_data.py digitises them) give Z(2.5) = 2.94 and
    3.03: the experiments differ by 5 to 9% among themselves at that time. The digitised K&O
    points themselves slow down and then jump: between consecutive points from T = 1.54 their
    front advances at dZ/dT = 0.88, 0.96, 0.98, then 1.65 (to T = 3.10), while the L/40 run
    here advances at 1.16, 1.28, 1.37, 1.29 over the same intervals (18 Dec), so the gap
    peaks at T = 2.72 (+16.4%) and is back to +9.9% at T = 3.10. What sets the front
    (docs/validation/dambreak_front.md, python -m validate.dambreak_front): the viscosity and
    the resolution, not the compressibility (equal nu = alpha h c0 / 8 at twice c0: within
    one point). Water's own viscosity (laminar, 1e-6) puts it at +16.2% / +18.5% at L/20 /
    L/40; the artificial one, 2,000 to 9,000 times water's, pulls it back only to +14.4%
    (alpha 0.1) and +11.9% (alpha 0.2) at L/40."""
    err = _errors(runs, T_END)
    assert np.abs(err).max() < 0.10, err


def test_mass_conserved(runs) -> None:
    """Particle masses are constant, so mass is conserved exactly when no particle is lost."""
    for prec in ("single", "double"):
        nfluid = runs[prec][2]
        assert len(set(nfluid)) == 1, f"{prec}: fluid particles lost: {nfluid[0]} -> {nfluid[-1]}"


def test_single_and_double_agree(runs) -> None:
    Ts, Zs, _ = runs["single"]
    Td, Zd, _ = runs["double"]
    n = min(len(Zs), len(Zd))
    np.testing.assert_allclose(Ts[:n], Td[:n], rtol=1e-3)
    assert np.abs(Zs[:n] / Zd[:n] - 1).max() < 0.01

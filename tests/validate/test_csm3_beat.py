"""validate.csm3_beat on a signal whose answer is known: two modes released from rest,
uy = -s1 (1 - cos 2 pi f1 t) + s2 (1 - cos 2 pi f2 t), with CSM3's figures (f1 about 1.09 Hz,
FEATFLOW's delta = f2 - 6 f1 about -0.034 Hz, s2 about 1 mm; docs/validation/csm3_beat.md)."""

from __future__ import annotations

import numpy as np

from validate.csm3_beat import fit_s2, spectrum_modes, turning_points

F1, DELTA, S1, S2 = 1.0944, -0.034, 65.0, 1.1


def _signal(end: float) -> tuple[np.ndarray, np.ndarray]:
    t = np.arange(0.0, end, 0.005)
    f2 = 6 * F1 + DELTA
    return t, -S1 * (1 - np.cos(2 * np.pi * F1 * t)) + S2 * (1 - np.cos(2 * np.pi * f2 * t))


def test_spectrum_finds_both_modes_and_their_detuning() -> None:
    s = spectrum_modes(*_signal(10.0))
    assert abs(s["f1"] - F1) < 2e-3 and abs(s["delta"] - DELTA) < 5e-3, s
    assert abs(s["a2"] / S2 - 1) < 0.1, s


def test_turning_points_drift_as_the_stroboscope_says() -> None:
    """The upper turning points near t_k = k / f1 are about s2 (1 - cos 2 pi delta t_k). Not
    exactly: mode 1 is flat at its crest, so a period's maximum moves towards mode 2's
    nearest crest and gains a little (here the fit gives s2 10% high, 1.21 for 1.1, and the
    last period's maximum is 1.72 mm against the formula's 1.51)."""
    t, y = _signal(10.0)
    per = turning_points(t, y)
    s2, rms = fit_s2(per, DELTA)
    assert abs(s2 / S2 - 1) < 0.15 and rms < 0.1, (s2, rms)
    tk = per[-1]["t"]
    assert abs(per[-1]["max"] / (S2 * (1 - np.cos(2 * np.pi * DELTA * tk))) - 1) < 0.2
    # without mode 2 the turning points do not move
    flat = turning_points(t, -S1 * (1 - np.cos(2 * np.pi * F1 * t)))
    assert max(abs(p["max"]) for p in flat) < 0.02  # sampling at 5 ms: 0.01 mm off the crest


def test_no_fit_where_the_record_is_a_small_part_of_the_beat() -> None:
    t, y = _signal(10.0)
    assert fit_s2(turning_points(t, y), 0.001) is None

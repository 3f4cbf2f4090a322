"""The low-pass validate.fsi applies to probe forces before plotting them beside the raw
series: it must keep a slow load (amplitude and timing) and remove the fluid's acoustic
ringing. The signal mimics the deep rolling tank's flap force: a 1 Hz load under ringing at
58 Hz (c0 / (2 x 0.3 m), c0 = 35 m/s) ten times larger, sampled every 2 ms as probes are:
each sample falls on the first step past its interval, up to one step (5 us there) late."""

from __future__ import annotations

import numpy as np

from validate.fsi import low_pass, share_above, uniform


def _signal() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    rng = np.random.default_rng(1)
    t = 0.002 * np.arange(2500) + rng.uniform(0.0, 5e-6, 2500)
    slow = 10.0 * np.sin(2 * np.pi * 1.0 * t)
    return t, slow + 100.0 * np.sin(2 * np.pi * 58.0 * t), slow


def test_low_pass_keeps_the_slow_load_and_its_timing() -> None:
    t, y, slow = _signal()
    tl, lp = low_pass(t, y, 35.0 / (4 * 0.617))  # the deep tank's cut-off, 14.2 Hz
    inner = (tl > 0.5) & (tl < tl[-1] - 0.5)  # away from the ends' transients
    ref = np.interp(tl, t, slow)
    assert np.abs(lp[inner] - ref[inner]).max() < 0.02 * 10.0
    # zero phase: the slow load's peak (t = 2.25 s) stays where it is, within one sample
    one = (tl > 2.0) & (tl < 3.0)
    assert abs(tl[one][np.argmax(lp[one])] - 2.25) < 0.0025


def test_share_above_the_cut_off() -> None:
    t, y, _ = _signal()
    # variance 100^2/2 of ringing against 10^2/2 of load: 99.0% above the cut-off
    _, yu = uniform(t, y)
    _, lp = low_pass(t, y, 14.2)
    assert abs(share_above(yu, lp) - 100 * 100**2 / (100**2 + 10**2)) < 0.5

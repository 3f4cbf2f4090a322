"""The bench's rate on a device, quoted beside a table's wall times (make study, make
stability, the sub-cycling records). It is the calibration on the machine that writes the
report, so a record rebuilt later elsewhere quotes that machine's rate."""

from __future__ import annotations

from solver.device import calibration


def yardstick(dev: str) -> str:
    """The bench's rate on this device, so that wall times compare across machines (two
    Xeon machines here ran the same CSM3 code 3.5 times apart)."""
    r = calibration.rate(dev, "single", "symplectic")
    if r is None:
        return ""
    return (
        f" On this device `make bench` last measured the 2D dam break at {r / 1e6:.2f} M "
        "particle-steps/s (symplectic, single): a yardstick for these wall times."
    )

"""A one-line progress bar on stderr for `run`: simulated time, per cent, steps/s, ETA."""

from __future__ import annotations

import math
import sys
import time

from solver.device.state import DeviceState


def format_duration(seconds: float) -> str:
    """H:MM:SS with as many hours as it takes (gmtime would wrap at a day)."""
    if not math.isfinite(seconds):
        return "--:--:--"
    m, sec = divmod(int(round(seconds)), 60)
    h, m = divmod(m, 60)
    return f"{h:02d}:{m:02d}:{sec:02d}"


class Progress:
    """A one-line progress bar on stderr: simulated time, per cent, steps/s, ETA."""

    def __init__(self, end: float, enabled: bool) -> None:
        self.end, self.enabled = end, enabled
        self.t0 = time.perf_counter()
        self.last = 0.0
        self.start: tuple[float, int] | None = None  # (time, step) where this run began

    def begin(self, st: DeviceState) -> None:
        """Rates and the ETA count from here: a resumed run starts part-way through."""
        self.t0, self.start = time.perf_counter(), (st.time, st.step)

    def update(self, st: DeviceState, force: bool = False) -> None:
        now = time.perf_counter()
        if not self.enabled or (not force and now - self.last < 0.5):
            return
        self.last = now
        el = now - self.t0
        t_start, step_start = self.start or (0.0, 0)
        frac = min(1.0, st.time / self.end) if self.end > 0 else 1.0
        sps = (st.step - step_start) / el if el > 0 else 0.0
        done = st.time - t_start
        eta = el * max(self.end - st.time, 0.0) / done if done > 0 else math.inf
        eta_s = format_duration(eta)
        bar = "#" * int(30 * frac)
        sys.stderr.write(
            f"\r[{bar:<30}] t={st.time:.4f}/{self.end:g} s {100 * frac:5.1f}% "
            f"{sps:7.0f} steps/s ETA {eta_s} "
        )
        sys.stderr.flush()

    def close(self) -> None:
        if self.enabled:
            sys.stderr.write("\n")

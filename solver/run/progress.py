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


# A bar redrawn in place suits a terminal; written to a file or a pipe (a service log, CI)
# it would be one endless line of carriage returns, so there it is a plain line this often.
PLAIN_LINE_EVERY_S = 10.0


class Progress:
    """Progress on stderr: simulated time, per cent, steps/s, ETA; a bar redrawn in place on
    a terminal, plain lines elsewhere."""

    def __init__(self, end: float, enabled: bool, tty: bool | None = None) -> None:
        self.end, self.enabled = end, enabled
        self.tty = sys.stderr.isatty() if tty is None else tty
        self.t0 = time.perf_counter()
        self.last = 0.0
        self.start: tuple[float, int] | None = None  # (time, step) where this run began

    def begin(self, st: DeviceState) -> None:
        """Rates and the ETA count from here: a resumed run starts part-way through."""
        self.t0, self.start = time.perf_counter(), (st.time, st.step)

    def update(self, st: DeviceState, force: bool = False) -> None:
        now = time.perf_counter()
        every = 0.5 if self.tty else PLAIN_LINE_EVERY_S
        if not self.enabled or (not force and now - self.last < every):
            return
        self.last = now
        el = now - self.t0
        t_start, step_start = self.start or (0.0, 0)
        frac = min(1.0, st.time / self.end) if self.end > 0 else 1.0
        sps = (st.step - step_start) / el if el > 0 else 0.0
        done = st.time - t_start
        eta = el * max(self.end - st.time, 0.0) / done if done > 0 else math.inf
        eta_s = format_duration(eta)
        line = f"t={st.time:.4f}/{self.end:g} s {100 * frac:5.1f}% {sps:7.0f} steps/s ETA {eta_s}"
        if self.tty:
            sys.stderr.write(f"\r[{'#' * int(30 * frac):<30}] {line} ")
        else:
            sys.stderr.write(f"progress: {line}\n")
        sys.stderr.flush()

    def close(self) -> None:
        if self.enabled and self.tty:
            sys.stderr.write("\n")

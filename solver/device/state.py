"""The few scalars the host reads back between batches of steps: the state[] and counters[]
buffers every solver keeps (slots in solver/device/layout.py), read once, in one place."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pyopencl as cl

from solver.device.layout import (
    C_CREATED,
    C_DTMIN,
    C_LEN,
    C_NACTIVE,
    C_NAN,
    C_NOSLOT,
    C_OUTPOS,
    C_OUTRHO,
    C_REMOVED,
    C_STEP,
    NAN_INVERTED,
    NAN_STATE,
    S_DT,
    S_LEN,
    S_T,
    S_TC,
)


@dataclass
class DeviceState:
    """The scalars of one read: simulated time, dt, step count and the counters."""

    time: float
    dt: float
    step: int
    n_active: int
    nan: bool
    out_position: int
    out_density: int
    dt_floored: int
    inverted: bool = False  # a flexible body's det F <= 0 somewhere (body.cl)
    created: int = 0  # particles inlet/outlet zones made so far (inout.cl)
    removed: int = 0  # and removed
    no_slot: int = 0  # particles a zone could not make for want of a free slot


def read_device_state(
    queue: cl.CommandQueue, state: cl.Buffer, counters: cl.Buffer, real: type
) -> DeviceState:
    """Read state[] and counters[] (the queue waits for the steps before them)."""
    st = np.empty(S_LEN, dtype=real)
    ct = np.empty(C_LEN, dtype=np.uint32)
    cl.enqueue_copy(queue, st, state, is_blocking=False)
    cl.enqueue_copy(queue, ct, counters, is_blocking=True)
    return DeviceState(
        time=float(st[S_T]) - float(st[S_TC]),
        dt=float(st[S_DT]),
        step=int(ct[C_STEP]),
        n_active=int(ct[C_NACTIVE]),
        nan=bool(ct[C_NAN] & NAN_STATE),
        out_position=int(ct[C_OUTPOS]),
        out_density=int(ct[C_OUTRHO]),
        dt_floored=int(ct[C_DTMIN]),
        inverted=bool(ct[C_NAN] & NAN_INVERTED),
        created=int(ct[C_CREATED]),
        removed=int(ct[C_REMOVED]),
        no_slot=int(ct[C_NOSLOT]),
    )

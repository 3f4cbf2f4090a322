"""One OpenCL context, queue and specialised program, shared by the solvers of a scene."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pyopencl as cl

from solver.programs import BuildSpec, build_program


@dataclass
class Engine:
    device: cl.Device
    ctx: cl.Context
    queue: cl.CommandQueue
    spec: BuildSpec
    program: cl.Program

    @classmethod
    def create(
        cls, device: cl.Device, spec: BuildSpec, lanes: int | None = None, profile: bool = False
    ) -> Engine:
        """lanes: neighbours per SIMD step of the fluid interaction (None: the device's
        choice, see BuildSpec.for_device). profile: a queue that times each launch (bench)."""
        ctx = cl.Context([device])
        spec = spec.for_device(device, lanes)
        props = cl.command_queue_properties.PROFILING_ENABLE if profile else 0
        return cls(
            device=device,
            ctx=ctx,
            queue=cl.CommandQueue(ctx, properties=props),
            spec=spec,
            program=build_program(ctx, spec),
        )


class StepLoop:
    """steps(n) as n calls of step(); a solver that can do better overrides it."""

    def step(self) -> None:
        raise NotImplementedError

    def steps(self, n: int) -> None:
        """Enqueue n steps; returns without waiting."""
        for _ in range(n):
            self.step()


def bound_kernel(program: cl.Program, name: str, *args: object) -> cl.Kernel:
    """A kernel object with its arguments set once (launches in the time loop reuse it)."""
    k = cl.Kernel(program, name)
    k.set_args(*args)
    return k


def snapshot_bytes(
    queue: cl.CommandQueue, buffers: dict[str, cl.Buffer], prefix: str
) -> dict[str, np.ndarray]:
    """Raw bytes of device buffers, keyed prefix/name (bit-exact checkpoints)."""
    out = {}
    for name, buf in buffers.items():
        a = np.empty(buf.size, dtype=np.uint8)
        cl.enqueue_copy(queue, a, buf, is_blocking=False)
        out[f"{prefix}/{name}"] = a
    queue.finish()
    return out

"""One OpenCL context, queue and specialised program, shared by the solvers of a scene."""

from __future__ import annotations

import functools
import re
from dataclasses import dataclass

import numpy as np
import pyopencl as cl

from solver.device.programs import BuildSpec, build_program, kernel_source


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


_KERNEL_HEAD = re.compile(r"__kernel\s+void\s+(\w+)\s*\(")
_COMMENT = re.compile(r"/\*.*?\*/|//[^\n]*", re.S)


def kernel_arg_names(source: str) -> dict[str, tuple[str, ...]]:
    """Each kernel's parameter names as its source writes them, up to the first parameter
    that a macro or a preprocessor line supplies (those are not named)."""
    text = _COMMENT.sub(" ", source)
    out: dict[str, tuple[str, ...]] = {}
    for m in _KERNEL_HEAD.finditer(text):
        end = text.index(")", m.end())
        names: list[str] = []
        for piece in text[m.end() : end].split(","):
            if "#" in piece:
                break
            ids = re.findall(r"[A-Za-z_]\w*", piece)
            macro = next((i for i, t in enumerate(ids) if t.isupper() and len(t) > 1), None)
            if macro is not None:
                if macro > 1:  # "type name MACRO": the name is still written
                    names.append(ids[macro - 1])
                break
            names.append(ids[-1])
        name, got = m.group(1), tuple(names)
        if name in out:  # variants under #if: only the parameters they share are named
            k = next(
                (i for i, (a, b) in enumerate(zip(out[name], got, strict=False)) if a != b), None
            )
            got = got[: min(len(got), len(out[name]))] if k is None else got[:k]
        out[name] = got
    return out


@functools.cache
def _names_of(spec_sources: tuple[str, ...]) -> dict[str, tuple[str, ...]]:
    return kernel_arg_names("\n".join(kernel_source(n) for n in spec_sources))


def set_arg_named(spec: BuildSpec, kernel: cl.Kernel, arg: str, value: object) -> None:
    """Set one argument of a bound kernel by the name its source gives it, so that a
    parameter added or moved in the kernel cannot silently take another's value."""
    names = _names_of(spec.sources)[kernel.function_name]
    if arg not in names:
        raise KeyError(f"kernel {kernel.function_name} has no named parameter {arg!r}")
    kernel.set_arg(names.index(arg), value)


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

"""OpenCL device selection: `--device` by index or name, PYOPENCL_CTX honoured, PoCL fallback.

Devices are listed in one flat, stable order (platform by platform). A device is named by its
index in that list, or by a case-insensitive substring of "platform: device"; a name that
matches several devices is refused, so two platforms with the same name stay unambiguous
(the index still tells them apart).
"""

from __future__ import annotations

import os
from dataclasses import dataclass

import pyopencl as cl


@dataclass(frozen=True)
class DeviceInfo:
    index: int
    platform: str
    name: str
    kind: str
    compute_units: int
    global_mem: int
    fp64: bool
    version: str

    @property
    def label(self) -> str:
        return f"{self.platform}: {self.name}"


def _devices() -> list[tuple[cl.Device, DeviceInfo]]:
    out: list[tuple[cl.Device, DeviceInfo]] = []
    try:
        platforms = cl.get_platforms()
    except cl.LogicError:
        platforms = []
    for p in platforms:
        try:
            devs = p.get_devices()
        except cl.Error:
            continue
        for d in devs:
            info = DeviceInfo(
                index=len(out),
                platform=p.name.strip(),
                name=d.name.strip(),
                kind=cl.device_type.to_string(d.type),
                compute_units=d.max_compute_units,
                global_mem=d.global_mem_size,
                fp64=bool(d.double_fp_config),
                version=d.version.strip(),
            )
            out.append((d, info))
    return out


def list_devices() -> list[DeviceInfo]:
    return [info for _, info in _devices()]


def select_device(spec: str | None = None) -> tuple[cl.Device, DeviceInfo]:
    """Pick a device: spec (index or name), else PYOPENCL_CTX, else a GPU, else the first."""
    devs = _devices()
    if not devs:
        raise RuntimeError(
            "no OpenCL device found: install pocl-binary-distribution (pip) or a GPU driver"
        )
    if spec is None and os.environ.get("PYOPENCL_CTX"):
        ctx = cl.create_some_context(interactive=False)
        d = ctx.devices[0]
        for dev, info in devs:
            if dev.int_ptr == d.int_ptr:
                return dev, info
        spec = None
    if spec is not None:
        s = spec.strip()
        if s.isdigit():
            k = int(s)
            if k >= len(devs):
                raise ValueError(f"--device {k}: only {len(devs)} device(s) (see 'devices')")
            return devs[k]
        hits = [(d, i) for d, i in devs if s.lower() in i.label.lower()]
        if not hits:
            raise ValueError(f"--device '{s}': no device matches (see 'devices')")
        if len(hits) > 1:
            names = ", ".join(f"{i.index}: {i.label}" for _, i in hits)
            raise ValueError(f"--device '{s}' matches several devices ({names}); give an index")
        return hits[0]
    for dev, info in devs:
        if dev.type & cl.device_type.GPU:
            return dev, info
    return devs[0]

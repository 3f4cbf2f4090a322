"""`make bench`, second part: how close the OpenCL interaction pass comes to this CPU's
practical ceiling, and what PoCL made of it at the instruction level.

The dam break of the bench (single precision, about 25,000 particles) is advanced a few
steps; then one interaction pass (interact_fluid) is timed on its own, in both builds of
solver/fluid/kernels/fluid.cl: neighbours one by one (what GPUs build) and 8 at a time as SIMD lanes
(what CPUs build). The same sorted arrays are handed to bench/interaction_ceiling.c, the same
arithmetic as a plain C loop (neighbours one by one), compiled with gcc -O3 -march=native
-fopenmp with the kernel's own build defines and run on every core. All must give the same
accelerations and density rates (checked). The fraction of the ceiling is t_C / t_OpenCL.
PoCL's compiled kernels (its cache, redirected to a scratch directory) are disassembled with
objdump: packed (vector) against scalar floating-point instructions says whether the pair
arithmetic runs on SIMD lanes.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import shutil
import subprocess
import tempfile
import time
from collections import Counter
from pathlib import Path

import numpy as np

from solver.device.layout import C_LEN, C_NACTIVE
from solver.tools import CHECKOUT

ROOT = CHECKOUT
C_SOURCE = ROOT / "bench" / "interaction_ceiling.c"
# arithmetic only: xorps/andps also appear for zeroing and sign flips, which says nothing
FP_OPS = (
    "add",
    "sub",
    "mul",
    "div",
    "sqrt",
    "max",
    "min",
    "fmadd",
    "fmsub",
    "fnmadd",
    "fnmsub",
    "rcp",
    "rsqrt",
)


def _dump(fs, work: Path) -> tuple[int, dict[str, np.ndarray]]:  # noqa: ANN001
    """The set the next interaction reads, as raw arrays (active particles only)."""
    import pyopencl as cl

    z, b, q = fs.sets[1 - fs.parity], fs.b, fs.queue
    counters = np.empty(C_LEN, np.uint32)
    cl.enqueue_copy(q, counters, b["counters"], is_blocking=True)
    n, r = int(counters[C_NACTIVE]), fs.real
    arrays = {
        "pos": (z["pos"], (fs.n, fs.vw), r),
        "vel": (z["vel"], (fs.n, fs.vw), r),
        "rho": (z["rho"], (fs.n,), r),
        "press": (b["press"], (fs.n,), r),
        "code": (z["code"], (fs.n,), np.uint32),
        "pcell": (b["pcell"], (fs.n,), np.uint32),
        "begin": (b["begin"], (fs.ncells + 2,), np.uint32),
    }
    out = {}
    for name, (buf, shape, dt) in arrays.items():
        a = np.empty(shape, dt)
        cl.enqueue_copy(q, a, buf, is_blocking=True)
        out[name] = a if name == "begin" else a[:n]
        out[name].tofile(work / f"{name}.bin")
    return n, out


def _read(fs, name: str, shape: tuple[int, ...]) -> np.ndarray:  # noqa: ANN001
    import pyopencl as cl

    a = np.empty(shape, fs.real)
    cl.enqueue_copy(fs.queue, a, fs.b[name], is_blocking=True)
    return a


def _disassembly(so: Path) -> dict[str, object]:
    if not shutil.which("objdump"):
        return {"found": False}
    text = subprocess.run(
        ["objdump", "-d", "--no-show-raw-insn", str(so)], capture_output=True, text=True, check=True
    ).stdout
    ops: Counter[str] = Counter()
    calls: Counter[str] = Counter()
    for line in text.splitlines():
        m = re.match(r"\s*[0-9a-f]+:\s+(\S+)\s*(.*)", line)
        if m:
            ops[m.group(1)] += 1
            if m.group(1) == "call":
                t = re.search(r"<([^>]+)>", m.group(2))
                calls[t.group(1) if t else m.group(2).strip()] += 1
    arith = re.compile(r"v?(" + "|".join(FP_OPS) + r")\d*(ps|ss|pd|sd)")
    fp = {k: v for k, v in ops.items() if arith.fullmatch(k)}
    packed = sum(v for k, v in fp.items() if k.endswith(("ps", "pd")))
    scalar = sum(v for k, v in fp.items() if k.endswith(("ss", "sd")))
    wide = sum(1 for line in text.splitlines() if "%ymm" in line or "%zmm" in line)
    return {
        "found": True,
        "binary": so.name,
        "instructions": sum(ops.values()),
        "fp_packed": packed,
        "fp_scalar": scalar,
        "ymm_or_zmm_lines": wide,
        "calls": calls.most_common(6),
        "top": ops.most_common(12),
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--device")
    ap.add_argument("--dp-div", type=int, default=105)
    ap.add_argument("--passes", type=int, default=50)
    a = ap.parse_args()
    work = Path(tempfile.mkdtemp(prefix="flexsph-ceiling-"))
    # PoCL reads its cache directory when the platform first loads, which is below.
    os.environ["POCL_CACHE_DIR"] = str(work / "pocl")
    try:
        _measure(a, work)
    finally:
        shutil.rmtree(work, ignore_errors=True)


def _binaries(work: Path) -> set[Path]:
    """PoCL's compiled interact_fluid kernels so far (one per build of the program)."""
    return set((work / "pocl").rglob("interact_fluid/*/interact_fluid.so"))


def _time_passes(fs, kernel, passes: int) -> float:  # noqa: ANN001
    """Best of 3 mean times of `passes` interaction passes on the solver's current state."""
    import pyopencl as cl

    best = float("inf")
    for _ in range(3):
        t0 = time.perf_counter()
        for _ in range(passes):
            cl.enqueue_nd_range_kernel(fs.queue, kernel, fs.g_n, (fs.wg,))
        fs.queue.finish()
        best = min(best, (time.perf_counter() - t0) / passes)
    return best


def _measure(a: argparse.Namespace, work: Path) -> None:
    import pyopencl as cl

    from solver.device.opencl import select_device
    from solver.device.programs import build_program
    from solver.fluid.solver import FluidSolver
    from solver.setup.scene import build_scene
    from solver.tools.bench import dambreak

    dev, info = select_device(a.device)
    scene = build_scene(dambreak(a.dp_div, "symplectic"))
    fs = FluidSolver(scene, dev, "single")
    for _ in range(20):
        fs.step()
    fs.read_state()
    fs.sort()  # the tables and the set the next interaction reads
    fs.queue.finish()
    # the two builds of fluid.cl on the same state: neighbours one by one (GPUs) and
    # 8 at a time as SIMD lanes (CPUs); the device's own choice is the solver's
    chosen = int(fs.spec.defines["NEIGHBOUR_LANES"])
    seen = _binaries(work)  # the solver's own build, run by the steps above
    so_of = {chosen: max(seen)} if seen else {}
    builds: dict[int, tuple[float, dict[str, np.ndarray], dict[str, object]]] = {}
    for lanes in (1, 8):
        k = cl.Kernel(build_program(fs.ctx, fs.spec.for_device(dev, lanes)), "interact_fluid")
        k.set_args(*fs.interact_args(fs.parity))
        t = _time_passes(fs, k, a.passes)
        n, _ = _dump(fs, work)
        out = {"ace": _read(fs, "ace", (fs.n, fs.vw))[:n], "drho": _read(fs, "drho", (fs.n,))[:n]}
        new = _binaries(work) - seen
        if lanes not in so_of and new:
            so_of[lanes] = max(new)
            seen |= new
        builds[lanes] = (t, out, _disassembly(so_of[lanes]) if lanes in so_of else {"found": False})
    best = builds[chosen][0]

    exe = work / "interaction_ceiling"
    cc = shutil.which("gcc") or shutil.which("cc")
    row: dict[str, object] = {
        "particles": n,
        "device": info.label,
        "lanes": chosen,
        "opencl_pass_ms": round(best * 1e3, 3),
        "opencl_one_by_one_ms": round(builds[1][0] * 1e3, 3),
        "opencl_lanes8_ms": round(builds[8][0] * 1e3, 3),
    }
    if cc is None:
        row["c_pass_ms"] = None
        row["note"] = "no C compiler: ceiling not measured"
    else:
        flags = ["-O3", "-march=native", "-fopenmp"] + fs.spec.options()
        built = subprocess.run(
            [cc, *flags, str(C_SOURCE), "-o", str(exe), "-lm"], capture_output=True, text=True
        )
        if built.returncode != 0:
            raise SystemExit(
                f"bench_ceiling: {cc} could not build {C_SOURCE.name} "
                f"(needs OpenMP):\n{built.stderr[-2000:]}"
            )
        env = dict(os.environ, OMP_NUM_THREADS=str(os.cpu_count() or 1))
        res = json.loads(
            subprocess.run(
                [str(exe), str(work), "40"], capture_output=True, text=True, check=True, env=env
            ).stdout
        )
        ace_c = np.fromfile(work / "c_ace.bin", fs.real).reshape(n, fs.vw)
        drho_c = np.fromfile(work / "c_drho.bin", fs.real)
        diffs = {}
        for lanes, (_, out, _) in builds.items():
            diffs[lanes] = max(
                float(np.abs(ace_c - out["ace"]).max() / np.abs(ace_c).max()),
                float(np.abs(drho_c - out["drho"]).max() / np.abs(drho_c).max()),
            )
        row.update(
            c_pass_ms=round(res["best_ms"], 3),
            c_threads=res["threads"],
            c_flags=" ".join(flags[:3]),
            fraction_of_ceiling=round(res["best_ms"] / (best * 1e3), 3),
            fraction_one_by_one=round(res["best_ms"] / (builds[1][0] * 1e3), 3),
            max_diff_rel_one_by_one=diffs[1],
            max_diff_rel_lanes8=diffs[8],
            ns_per_particle_opencl=round(best * 1e9 / n, 1),
            ns_per_particle_c=round(res["best_ms"] * 1e6 / n, 1),
        )
    row["pocl_one_by_one"] = builds[1][2]
    row["pocl_lanes8"] = builds[8][2]
    print(json.dumps(row), flush=True)
    print(
        f"\ninteraction pass, {n} particles, {info.label} (the solver uses "
        f"{'8 lanes' if chosen == 8 else 'one by one'}):"
    )
    for lanes, label in ((1, "neighbours one by one"), (8, "8 neighbours as SIMD lanes")):
        t = builds[lanes][0] * 1e3
        line = f"  OpenCL, {label:<27}{t:>8.3f} ms"
        if row.get("c_pass_ms") is not None:
            line += (
                f"  {row['c_pass_ms'] / t:.2f} of the C loop; results agree with it to "
                f"{diffs[lanes]:.1e}"
            )
        print(line)
        d = builds[lanes][2]
        if d.get("found"):
            print(
                f"    PoCL binary: {d['instructions']} instructions, floating point packed "
                f"{d['fp_packed']} / scalar {d['fp_scalar']}, lines on ymm/zmm "
                f"{d['ymm_or_zmm_lines']}; calls {d['calls']}"
            )
    if row.get("c_pass_ms") is not None:
        print(
            f"  plain C loop {'':<27}{row['c_pass_ms']:>8.3f} ms  ({row['c_threads']} "
            f"threads, {row['c_flags']}, neighbours one by one)"
        )


if __name__ == "__main__":
    main()

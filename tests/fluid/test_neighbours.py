"""Neighbour search and kernel sums, against brute force and exact identities."""

from __future__ import annotations

import numpy as np
import pyopencl as cl
import pytest

from schemas.case import Case
from solver.fluid.buffers import round_up
from solver.fluid.solver import FluidSolver
from solver.setup.scene import build_scene

TEST_CL = (__import__("pathlib").Path(__file__).parent / "cl" / "neighbour_sums.cl").read_text()


def _sums(case: Case, device: cl.Device) -> tuple[dict[str, np.ndarray], np.ndarray, float]:
    scene = build_scene(case)
    fs = FluidSolver(scene, device, "double")  # the constructor sorts once
    opts = fs.spec.options() + [f"-DVOL={case.dp**case.dimension!r}"]
    prg = cl.Program(fs.ctx, fs.spec.source_text() + TEST_CL).build(options=opts)
    n, d = scene.n, case.dimension
    bufs = {
        k: cl.Buffer(fs.ctx, cl.mem_flags.READ_WRITE, n * s)
        for k, s in (("count", 4), ("idsum", 8), ("wsum", 8), ("mom", 8 * d * d))
    }
    s = fs.current
    prg.neighbour_sums(
        fs.queue,
        (round_up(n, 64),),
        (64,),
        fs.b["counters"],
        s["pos"],
        s["id"],
        fs.b["pcell"],
        fs.b["begin"],
        bufs["count"],
        bufs["idsum"],
        bufs["wsum"],
        bufs["mom"],
    )
    out = {
        "count": np.empty(n, np.uint32),
        "idsum": np.empty(n, np.uint64),
        "wsum": np.empty(n),
        "mom": np.empty((n, d, d)),
    }
    for k, a in out.items():
        cl.enqueue_copy(fs.queue, a, bufs[k])
    fs.queue.finish()
    return out, scene.particles.pos, scene.h


def _random_case(dim: int, rng: np.random.Generator) -> Case:
    dp = 0.01
    h = np.sqrt(dim) * dp
    cell = 2 * h
    n = 1500 if dim == 2 else 3000
    box = 0.3 if dim == 2 else 0.12
    pts = rng.uniform(0.0, box, size=(n, 3))
    if dim == 2:
        pts[:, 1] = 0.0
    # Particles exactly on cell faces (the domain starts at 0, cells are 2h wide).
    k = rng.integers(1, int(box / cell), size=(200, 3))
    face = rng.uniform(0.0, box, size=(200, 3))
    axis = rng.integers(0, 3, size=200)
    face[np.arange(200), axis] = k[np.arange(200), axis] * cell
    if dim == 2:
        face[:, 1] = 0.0
    pts = np.concatenate([pts, face])
    return Case.model_validate(
        {
            "dimension": dim,
            "dp": dp,
            "domain": {"min": [0, 0, 0], "max": [box + cell, box + cell, box + cell]},
            "geometry": [{"shape": "particles", "mk": 1, "role": "fluid", "points": pts.tolist()}],
            "time": {"end": 1.0, "output_interval": 1.0},
            "constants": {"c0": 10.0},
        }
    )


@pytest.mark.parametrize("dim", [2, 3])
def test_neighbours_equal_brute_force(ctx_factory, dim: int) -> None:
    device = ctx_factory().devices[0]
    case = _random_case(dim, np.random.default_rng(dim))
    out, pos, h = _sums(case, device)
    d2 = ((pos[:, None, :] - pos[None, :, :]) ** 2).sum(-1)
    near = (d2 < 4 * h * h) & ~np.eye(len(pos), dtype=bool)
    ids = np.arange(len(pos), dtype=np.uint64)
    np.testing.assert_array_equal(out["count"], near.sum(1))
    np.testing.assert_array_equal(out["idsum"], (near * ids[None, :]).sum(1).astype(np.uint64))


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("kernel", ["wendland", "cubic"])
@pytest.mark.parametrize("coefh", [1.0, 2.0])
def test_kernel_sums_on_lattice(ctx_factory, dim: int, kernel: str, coefh: float) -> None:
    """Interior particles of a regular lattice: sum V W = 1 and sum V x_ab (x) grad W = -I
    (partition of unity and gradient consistency).

    These hold up to the lattice quadrature error of the kernel, which depends on h/dp only:
    at coefh = 2 it is below 1e-3 for both kernels (the issue's tolerance); at coefh = 1 the
    Wendland sum in 2D is 1.00635 (a plain numpy sum over the same lattice gives the same
    figure), so there the device result is compared with that independent sum instead.
    """
    device = ctx_factory().devices[0]
    size = 0.24 if dim == 2 else (0.18 if coefh >= 2 else 0.12)
    case = Case.model_validate(
        {
            "dimension": dim,
            "dp": 0.01,
            "lattice_origin": [0.005, 0.005, 0.005],
            "coefh": coefh,
            "geometry": [
                {
                    "shape": "box",
                    "mk": 1,
                    "role": "fluid",
                    "point": [0, 0, 0],
                    "size": [size, size, size],
                }
            ],
            "numerics": {"kernel": kernel},
            "time": {"end": 1.0, "output_interval": 1.0},
            "constants": {"c0": 10.0},
        }
    )
    out, pos, h = _sums(case, device)
    margin = 2 * h + 1e-9
    axes = [0, 2] if dim == 2 else [0, 1, 2]
    interior = np.all((pos[:, axes] > margin) & (pos[:, axes] < size - margin), axis=1)
    assert interior.sum() > 8
    ref_w, ref_m = _lattice_sums(dim, kernel, h / case.dp)
    np.testing.assert_allclose(out["wsum"][interior], ref_w, rtol=1e-10)
    np.testing.assert_allclose(
        out["mom"][interior], np.broadcast_to(ref_m, out["mom"][interior].shape), atol=1e-10
    )
    if coefh >= 2.0:
        np.testing.assert_allclose(out["wsum"][interior], 1.0, atol=1e-3)
        eye = np.broadcast_to(-np.eye(dim), out["mom"][interior].shape)
        np.testing.assert_allclose(out["mom"][interior], eye, atol=1e-3)


def _lattice_sums(dim: int, kernel: str, hr: float) -> tuple[float, np.ndarray]:
    """sum V W and sum V x (x) grad W over an infinite unit lattice, h = hr, in numpy."""
    r = np.arange(-8, 9, dtype=float)
    g = np.stack(np.meshgrid(*([r] * dim), indexing="ij"), -1).reshape(-1, dim)
    d = np.linalg.norm(g, axis=1)
    q = d / hr
    if kernel == "wendland":
        ad = 7 / (4 * np.pi * hr**2) if dim == 2 else 21 / (16 * np.pi * hr**3)
        w = np.where(q < 2, ad * (1 - q / 2) ** 4 * (2 * q + 1), 0.0)
        dw = np.where(q < 2, -5 * q * ad * (1 - q / 2) ** 3, 0.0)
    else:
        ad = 10 / (7 * np.pi * hr**2) if dim == 2 else 1 / (np.pi * hr**3)
        w = np.where(
            q < 1,
            ad * (1 - 1.5 * q**2 + 0.75 * q**3),
            np.where(q < 2, ad * 0.25 * (2 - q) ** 3, 0.0),
        )
        dw = np.where(
            q < 1, ad * (-3 * q + 2.25 * q**2), np.where(q < 2, -0.75 * ad * (2 - q) ** 2, 0.0)
        )
    with np.errstate(invalid="ignore", divide="ignore"):
        fk = np.where(d > 0, dw / (hr * d), 0.0)
    m = np.einsum("ni,nj->ij", g, fk[:, None] * g)
    return float(w.sum()), m


@pytest.mark.parametrize("scan", [(64, 1), (1024, 64), (7, 1), (3000, 8)])
def test_cell_tables_equal_a_host_count(ctx_factory, scan) -> None:
    """The cell scan's begin table and active count equal a host count of the particles per
    cell, for the CPU's layout (64 blocks, one per work-group), a GPU's (1,024 blocks in
    groups of 64), few long blocks, and more blocks than cells (empty blocks); inside each
    cell the particles are in id order."""
    rng = np.random.default_rng(7)
    case = _random_case(2, rng)
    scene = build_scene(case)
    fs = FluidSolver(scene, ctx_factory().devices[0], "double", scan=scan)
    s = fs.current
    pos = np.empty((scene.n, 2))
    begin = np.empty(fs.ncells + 2, np.uint32)
    pid = np.empty(scene.n, np.uint32)
    pcell = np.empty(scene.n, np.uint32)
    cl.enqueue_copy(fs.queue, pid, s["id"])
    cl.enqueue_copy(fs.queue, pcell, fs.b["pcell"])
    cl.enqueue_copy(fs.queue, pos, s["pos"])
    cl.enqueue_copy(fs.queue, begin, fs.b["begin"])
    counters = np.empty(8, np.uint32)
    cl.enqueue_copy(fs.queue, counters, fs.b["counters"], is_blocking=True)
    nc = scene.ncells
    # as cell_of computes it (times the inverse: particles lie exactly on cell faces)
    ij = np.floor((pos - scene.dom_min[[0, 2]]) * (1.0 / scene.cell_size)).astype(int)
    cell = ij[:, 0] + nc[0] * ij[:, 1]
    count = np.bincount(cell, minlength=fs.ncells + 1)
    expect = np.concatenate([[0], np.cumsum(count)])
    assert fs.ncells + 1 > 64
    np.testing.assert_array_equal(begin, expect)
    assert counters[0] == scene.n
    # the sort put each particle in its cell's range, by id inside a cell (the order that
    # makes runs deterministic)
    assert (np.diff(cell) >= 0).all()
    np.testing.assert_array_equal(pcell, cell)  # each sorted particle's cell, as the scans read
    same = np.diff(cell) == 0
    assert (np.diff(pid.astype(np.int64))[same] > 0).all()
    assert sorted(pid) == list(range(scene.n))

"""CellFill (:mod:`hdl.cells.cell_fill`) on its own, in the Amaranth simulator, with
the request-flag memory modelled in the testbench (synchronous read) and its
band-buffer writes recorded.

The expected colours are ``golden.refine2d.cell_fill`` of each job's cell on a random
band image (the job's corner colours taken from it), restricted to the pixels the
engine owns: not a corner, not traced (flag set), and for a cell (not a ``row`` job)
not on band row 0 or ``dbot``. Jobs are written in order (each job's writes come
after the previous one's), nothing is written while ``stall`` is high (given a cycle
ahead on ``stall_next``), and the flag of every write is the one read at its address
two cycles before it.
"""

import random

import numpy as np
import pytest

from cells_bench import SyncMemory, build, phys_addr, run_bench
from golden.refine2d import cell_fill
from hdl.cells.cell_fill import CellFill
from hdl.params import grid_points

GEOS = {"23x20s5y6": (23, 20, 5, 6), "17x17s8y8": (17, 17, 8, 8)}


def _band_heights(h, sy):
    g = grid_points(h, sy)
    return sorted({b - a for a, b in zip(g, g[1:])})


def _random_jobs(rng, cells, w, dbot, n, row_frac=0.2):
    """Random OK cells inside a band ``0..dbot`` (some on its first / last rows) and
    row jobs; ``(x0, x1, dy0, dy1, row)``."""
    sx = [s for s in cells.sizes_x if s <= w - 1]
    sy = [s for s in cells.sizes_y if s <= dbot]
    jobs = []
    while len(jobs) < n:
        if rng.random() < row_frac:
            nx = rng.choice([s for s in sx if s > 1])
            x0, dy = rng.randrange(w - nx), rng.randrange(dbot + 1)
            jobs.append((x0, x0 + nx, dy, dy, 1))
            continue
        nx, ny = rng.choice(sx), rng.choice(sy)
        if nx <= 1 and ny <= 1:
            continue
        x0 = rng.randrange(w - nx)
        dy0 = rng.choice([0, dbot - ny, rng.randrange(dbot - ny + 1)])
        jobs.append((x0, x0 + nx, dy0, dy0 + ny, 0))
    return jobs


def _expected(img, w, dbot, traced, job, fill):
    """``[(band index, colour)]`` of the pixels of ``job`` the engine writes."""
    x0, x1, dy0, dy1, row = job
    idx, vals = cell_fill(img, w, np.array([x0]), np.array([x1]), np.array([dy0]),
                          np.array([dy1]), fill)
    return sorted((int(i), int(v)) for i, v in zip(idx, vals)
                  if not traced[i] and (row or i // w not in (0, dbot)))


def _run(geo_key, fill, seed, n_jobs=25, stall_p=0.3, gap_p=0.3, traced_p=0.2, dbot=None):
    rng = random.Random(seed)
    w, h, s, sy = GEOS[geo_key]
    p, cells, geo = build(w, h, s, sy, eps=10, fill=fill)
    dut = CellFill(geo, cells, fill)
    dbot = rng.choice(_band_heights(h, sy)) if dbot is None else dbot
    ptop = rng.randrange(geo.rows)
    img = np.array([rng.randrange(1 << 24) for _ in range((dbot + 1) * w)], dtype=np.uint32)
    jobs = _random_jobs(rng, cells, w, dbot, n_jobs)
    traced = np.array([rng.random() < traced_p for _ in range((dbot + 1) * w)])
    for x0, x1, dy0, dy1, _ in jobs:                 # a cell's corners are traced
        for x in (x0, x1):
            for dy in (dy0, dy1):
                traced[dy * w + x] = True
    flags = [int(rng.random() < traced_p) for _ in range(geo.depth)]   # other rows
    for i, t in enumerate(traced):
        flags[phys_addr(geo, i % w, i // w, ptop)] = int(t)
    writes = []

    async def bench(ctx):
        mem = SyncMemory(flags)
        ctx.set(dut.dbot, dbot)
        ctx.set(dut.ptop, ptop)
        todo, quiet = list(jobs), 0
        stalls = random.Random(seed + 1000)
        st_next, read_addrs = stalls.random() < stall_p, []
        assert ctx.get(dut.idle)
        for n in range(20000):
            st, st_next = st_next, stalls.random() < stall_p
            jv = bool(todo) and rng.random() >= gap_p
            ctx.set(dut.stall, st)
            ctx.set(dut.stall_next, st_next)
            ctx.set(dut.f_req, mem.out)
            ctx.set(dut.job.valid, jv)
            if todo:
                x0, x1, dy0, dy1, row = todo[0]
                c = [int(img[dy * w + x]) for dy in (dy0, dy1) for x in (x0, x1)]
                ctx.set(dut.job.payload, dict(x0=x0, x1=x1, dy0=dy0, dy1=dy1, row=row,
                                              a=c[0], b=c[1], c=c[2], d=c[3]))
            if ctx.get(dut.w_en):
                assert not st, f"write while stall is high (cycle {n})"
                writes.append((ctx.get(dut.w_addr), ctx.get(dut.w_data)))
                assert read_addrs[-2] == writes[-1][0], f"flag not read two cycles before (cycle {n})"
            if st:
                assert not ctx.get(dut.job.ready), f"job taken while stall is high (cycle {n})"
            if jv and ctx.get(dut.job.ready):
                todo.pop(0)
            quiet = quiet + 1 if not todo and ctx.get(dut.idle) else 0
            read_addrs.append(ctx.get(dut.f_addr))
            mem.edge(read_addrs[-1])
            await ctx.tick()
            if quiet > 8:                            # idle stays idle, nothing written
                break
        else:
            raise AssertionError("jobs not drained")

    run_bench(dut, bench)
    to_phys = {i: phys_addr(geo, i % w, i // w, ptop) for i in range(img.size)}
    traced_addr = {a for i, a in to_phys.items() if traced[i]}
    assert not [a for a, _ in writes if a in traced_addr], "a traced pixel was written"
    k = 0
    for job in jobs:                                 # each job's writes, in job order
        want = sorted((to_phys[i], v) for i, v in _expected(img, w, dbot, traced, job, fill))
        got = sorted(writes[k:k + len(want)])
        assert got == want, f"job {job}: writes {got} != golden {want}"
        k += len(want)
    assert k == len(writes), f"{len(writes) - k} writes beyond the jobs'"
    return jobs, dbot


@pytest.mark.parametrize("geo_key", list(GEOS))
@pytest.mark.parametrize("fill", ["linear", "average"])
def test_random_cells_against_golden(geo_key, fill):
    jobs, dbot = _run(geo_key, fill, seed=len(geo_key) + len(fill))
    assert any(j[2] == 0 for j in jobs) and any(j[3] == dbot for j in jobs)


@pytest.mark.parametrize("seed", range(2))
def test_back_to_back_jobs_no_stall(seed):
    """Jobs always valid and no stall: the next job is taken as the last position of
    the previous one goes, and the writes still follow golden job after job."""
    _run("17x17s8y8", "linear", seed, n_jobs=30, stall_p=0.0, gap_p=0.0, dbot=8)


def test_heavy_stall_and_dense_traced():
    _run("23x20s5y6", "linear", 7, n_jobs=20, stall_p=0.7, gap_p=0.1, traced_p=0.5, dbot=6)


def test_row_jobs_on_band_rows():
    """Row jobs on band rows 0 and ``dbot`` are written (a cell's are not)."""
    rng_jobs = []
    for seed in range(3):
        jobs, dbot = _run("23x20s5y6", "linear", 20 + seed, n_jobs=15, traced_p=0.0, dbot=6)
        rng_jobs += [j for j in jobs if j[4] and j[2] in (0, dbot)]
    assert rng_jobs


def test_two_row_band():
    """A band of two rows (``dbot = 1``): a cell's rows are both band rows, so only
    row jobs write (the cell jobs walk nothing)."""
    jobs, dbot = _run("23x20s5y6", "linear", 11, n_jobs=20, dbot=1)
    assert dbot == 1 and any(not j[4] for j in jobs) and any(j[4] for j in jobs)

"""The parts of the refine2d unit (:mod:`hdl.cells`), each in the Amaranth simulator
against the golden model's definitions (``golden.refine2d``)."""

import random

import numpy as np
import pytest
from amaranth.sim import Simulator

from golden.colour import _channels
from golden.refine2d import cell_fill
from hdl.cells.bilinear import Bilinear
from hdl.cells.corner_test import CornerTest
from hdl.cells.geometry import CellGeometry
from hdl.params import UnitParams, grid_points


def _run(dut, bench, clock=True):
    sim = Simulator(dut)
    if clock:
        sim.add_clock(1e-8)
    sim.add_testbench(bench)
    sim.run()


def _golden_cell_ok(corners, eps, ids=None, m=0):
    """The golden corner test (``golden.refine2d._test_cells`` in words)."""
    b = np.array([[(c >> (8 * k)) & 255 for k in range(3)] for c in corners])
    good = bool(((b.max(axis=0) - b.min(axis=0)) < eps).all()) if eps <= 255 else True
    if eps <= 0:
        good = False
    if m:
        mask = (1 << m) - 1
        good &= len({i & mask for i in ids}) == 1
    return good


@pytest.mark.parametrize("eps,m", [(None, 0), (0, 0), (256, 0), (20, 0), (None, 3)])
def test_corner_test_against_golden(eps, m):
    rng = random.Random(5)
    dut = CornerTest(eps, m)
    cases = []
    for _ in range(150):
        base = rng.randrange(1 << 24)
        spread = rng.choice([0, 3, 19, 20, 21, 255])
        corners = [base ^ rng.randrange(spread + 1) for _ in range(4)]
        ids = [rng.choice([5, 5, 13, 5 | 64]) for _ in range(4)]
        e = rng.choice([0, 1, 20, 21, 255, 256, 300]) if eps is None else eps
        cases.append((corners, ids, e))

    async def bench(ctx):
        for corners, ids, e in cases:
            if eps is None:
                ctx.set(dut.eps, e)
            for k, (c, i) in enumerate(zip(corners, ids)):
                ctx.set(dut.pix, c | (i << 24) if m else c)
                ctx.set(dut.en, 1)
                ctx.set(dut.first, k == 0)
                await ctx.tick()
            ctx.set(dut.en, 0)
            want = _golden_cell_ok(corners, e, ids, m)   # e > 256: every spread passes
            assert ctx.get(dut.ok) == want, (corners, ids, e)

    _run(dut, bench)


def test_bilinear_against_golden_cell_fill():
    """Every inside pixel of every cell size of a geometry, random corners: the
    datapath's colour equals ``golden.refine2d.cell_fill``'s."""
    cells = CellGeometry(1024, 768, 8, 8)
    table, shift = cells.area_reciprocals()
    ww = (cells.max_n ** 2).bit_length()
    rw = max(r.bit_length() for r in table.values())
    dut = Bilinear("linear", ww, rw, shift)
    rng = np.random.default_rng(3)
    sizes = [(nx, ny) for nx in cells.sizes_x for ny in cells.sizes_y if nx > 1 and ny > 1]
    cases = []
    for nx, ny in sizes:
        colours = rng.integers(0, 1 << 24, size=(ny + 1) * (nx + 1)).astype(np.uint32)
        colours[[0, nx, ny * (nx + 1), ny * (nx + 1) + nx]] = [0xFFFFFF, 0, 0x00FF00, 0x123456] \
            if nx == 8 else colours[[0, nx, ny * (nx + 1), ny * (nx + 1) + nx]]
        idx, vals = cell_fill(colours, nx + 1, np.array([0]), np.array([nx]), np.array([0]),
                              np.array([ny]), "linear")
        want = dict(zip(idx.tolist(), vals.tolist()))
        corners = [int(colours[i]) for i in (0, nx, ny * (nx + 1), ny * (nx + 1) + nx)]
        for j in range(1, ny):
            for i in range(1, nx):
                cases.append((nx, ny, i, j, corners, want[j * (nx + 1) + i]))

    async def bench(ctx):
        for nx, ny, i, j, (a, b, c, d), want in cases:
            for port, v in zip((dut.a, dut.b, dut.c, dut.d), (a, b, c, d)):
                ctx.set(port, v)
            ctx.set(dut.wa, (nx - i) * (ny - j))
            ctx.set(dut.wb, i * (ny - j))
            ctx.set(dut.wc, (nx - i) * j)
            ctx.set(dut.wd, i * j)
            ctx.set(dut.half, nx * ny // 2)
            ctx.set(dut.recip, table[nx * ny])
            await ctx.delay(1e-9)
            assert ctx.get(dut.out) == want, (nx, ny, i, j)

    _run(dut, bench, clock=False)


def test_bilinear_average():
    dut = Bilinear("average")
    rng = random.Random(1)
    cases = [[rng.randrange(1 << 24) for _ in range(4)] for _ in range(200)]

    async def bench(ctx):
        for corners in cases:
            for port, v in zip((dut.a, dut.b, dut.c, dut.d), corners):
                ctx.set(port, v)
            await ctx.delay(1e-9)
            ch = [_channels(np.array([c], dtype=np.uint32)) for c in corners]
            want = sum(((int(sum(int(x[k][0]) for x in ch)) >> 2) << (8 * (2 - k)))
                       for k in range(3))
            assert ctx.get(dut.out) == want

    _run(dut, bench, clock=False)


def _brute_queue(width, height, step, step_y):
    """Most cells the breadth-first queue of a band holds when every cell fails, the
    children pushed after each cell is taken (the tester takes the next cell before the
    last one's children are in, which only lowers the count)."""
    from collections import deque
    gx, gy = grid_points(width, step), grid_points(height, step_y)
    xs = list(zip(gx, gx[1:])) or [(0, 0)]
    ys = list(zip(gy, gy[1:])) or [(0, 0)]
    best, levels = 0, 0
    for y0, y1 in ys:
        q = deque((x0, x1, y0, y1, 0) for x0, x1 in xs if x1 - x0 > 1 or y1 - y0 > 1)
        best = max(best, len(q))
        while q:
            x0, x1, a, b, d = q.popleft()
            levels = max(levels, d + 1)
            xm, ym = (x0 + x1) // 2, (a + b) // 2
            xc, yc = x1 - x0 > 1, b - a > 1
            for cy0, cy1 in ([(a, ym), (ym, b)] if yc else [(a, b)]):
                for cx0, cx1 in ([(x0, xm), (xm, x1)] if xc else [(x0, x1)]):
                    if cx1 - cx0 > 1 or cy1 - cy0 > 1:
                        q.append((cx0, cx1, cy0, cy1, d + 1))
            best = max(best, len(q))
    return best, levels


@pytest.mark.parametrize("w,h,s,sy", [(1024, 768, 8, 8), (1024, 768, 5, 8), (100, 30, 7, 3),
                                      (64, 17, 16, 16), (9, 1, 3, 4), (1, 9, 3, 4)])
def test_queue_bound_and_levels(w, h, s, sy):
    g = CellGeometry(w, h, s, sy)
    best, levels = _brute_queue(w, h, s, sy)
    assert g.queue_depth >= best
    assert g.levels == max(levels, 1)
    import golden
    assert g.levels >= max(golden.refine.depth_levels(s), golden.refine.depth_levels(sy)) - 1


def test_step_y_parameters():
    assert UnitParams(64, 16, 8, step_y=8).as_dict()["step_y"] == 8
    assert "step_y" not in UnitParams(64, 16, 8).as_dict()
    for bad, msg in ((dict(step_y=17), "0..16"), (dict(step_y=4, stagger=1), "stagger"),
                     (dict(step_y=4, rows=2), "rows"), (dict(step_y=4, lanes=1), "lanes"),
                     (dict(step_y=4, pending=8), "pending"),
                     (dict(step_y=4, fill_fifo=2), "fill_fifo")):
        with pytest.raises(ValueError, match=msg):
            UnitParams(64, 16, 8, **bad)
    kw = UnitParams(64, 16, 8, eps=None, step_y=3, id_bits=2).golden_kwargs(9)
    assert (kw["mode"], kw["step_y"], kw["eps"], kw["id_bits"]) == ("refine2d", 3, 9, 2)
    with pytest.raises(ValueError, match="eps"):
        UnitParams(64, 16, 8, eps=None, step_y=3).golden_kwargs()

"""RowLauncher: grid returns in any order -> the row's segments in order, rows in order."""

import random

import numpy as np
import pytest

from conftest import run_sim
from hdl.params import UnitParams
from hdl.row_launcher import RowLauncher


@pytest.mark.parametrize("m", [0, 11])
def test_segments_of_complete_rows_in_row_order(m):
    W, H = 23, 4
    p = UnitParams(W, H, 5, 8, rows=2, id_bits=m)
    grid = p.grid
    # with m ID bits the grid store keeps them above the colour (pixel_width bits)
    frame = np.random.default_rng(3).integers(0, 1 << (24 + m), (H, W))
    dut = RowLauncher(p)
    rng = random.Random(1)
    # rows 0 and 1 (slots 0, 1) arrive interleaved in random order, row 1 first complete
    rets = [(y, k) for y in (0, 1) for k in range(len(grid))]
    rng.shuffle(rets)
    rets.remove((0, 0))
    rets.append((0, 0))
    segs = []

    async def bench(ctx):
        for cyc in range(120):
            if rets and cyc % 2 == 0:
                y, k = rets.pop(0)
                ctx.set(dut.grid.valid, 1)
                ctx.set(dut.grid.payload, {"k": k, "slot": y % 2, "data": int(frame[y, grid[k]])})
            else:
                ctx.set(dut.grid.valid, 0)
            ready = rng.random() < 0.7
            ctx.set(dut.seg.ready, ready)
            if ctx.get(dut.seg.valid) and ready:
                s = dut.seg.payload
                segs.append((ctx.get(s.y), ctx.get(s.x0), ctx.get(s.x1), ctx.get(s.a), ctx.get(s.b)))
            await ctx.tick()

    run_sim(dut, bench)
    assert segs == [(y, grid[k], grid[k + 1], int(frame[y, grid[k]]), int(frame[y, grid[k + 1]]))
                    for y in (0, 1) for k in range(len(grid) - 1)]

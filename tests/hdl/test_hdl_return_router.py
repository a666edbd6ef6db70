"""ReturnRouter: issued grid pixels -> grid store and line buffer; strays, duplicates -> err."""

import numpy as np
import pytest

from conftest import run_sim
from hdl.params import UnitParams
from hdl.return_router import ReturnRouter


@pytest.mark.parametrize("tid_bits", [0, 4])
def test_grid_returns_taken_centres_and_strays(tid_bits):
    """Also with ``tid_bits`` (the bitmaps in block RAM, read a cycle ahead; returns with the
    grid ID)."""
    p = UnitParams(23, 4, 5, 8, rows=2, tid_bits=tid_bits)
    # (cycle, y, x, taken by the PE array) offered on pix
    rets = {20: (0, 10, 0), 21: (0, 0, 0), 22: (0, 10, 0),     # a duplicate of (0, 10)
            23: (1, 0, 0),                                       # row 1 never issued
            24: (0, 3, 1),                                       # a waiting centre
            25: (0, 4, 0),                                       # not a grid pixel
            26: (0, 22, 0)}
    log, col = _route(p, rets, seed=7)
    assert log["grid"] == [(0, 2, col(0, 10)), (0, 0, col(0, 0)), (0, 5, col(0, 22))]
    assert log["traced"] == [(0, 10), (0, 0), (0, 3), (0, 22)]
    assert log["err"] == [22, 23, 25]


def _route(p, rets, cycles=40, seed=3):
    """Issue row 0's grid in cycles 0..NG-1; offer ``rets`` {cycle: (y, x, taken)}; log outputs.

    The PE array answers (``ret.ready``) for stage B, two cycles after arrival."""
    grid = p.grid
    # with id_bits, a return's data holds the ID bits above the colour
    frame = np.random.default_rng(seed).integers(0, 1 << p.pixel_width, (p.height, p.width))
    dut = ReturnRouter(p)
    log = {"grid": [], "traced": [], "err": [], "traced_data": [], "ret_data": []}

    async def bench(ctx):
        ctx.set(dut.pix_pad_ok, 1)
        for cyc in range(cycles):
            k = min(cyc, len(grid))
            ctx.set(dut.pos, {"y": 0 if k < len(grid) else 1, "x": grid[k] if k < len(grid) else 0,
                              "k": k % len(grid)})
            ctx.set(dut.issue, cyc < len(grid))
            r = rets.get(cyc)
            ctx.set(dut.pix.valid, r is not None)
            if r:
                ctx.set(dut.pix.payload, {"y": r[0], "x": r[1], "data": int(frame[r[0], r[1]]),
                                          **({"tid": p.grid_tid} if p.tid_bits else {})})
            b = rets.get(cyc - 2)
            ctx.set(dut.ret.ready, bool(b and b[2]) and ctx.get(dut.ret.valid))
            if ctx.get(dut.grid.valid):
                g = dut.grid.payload
                log["grid"].append((ctx.get(g.slot), ctx.get(g.k), ctx.get(g.data)))
            if ctx.get(dut.traced.valid):
                t = dut.traced.payload
                log["traced"].append((ctx.get(t.slot), ctx.get(t.x)))
                log["traced_data"].append(ctx.get(t.data))
            if ctx.get(dut.ret.valid):
                log["ret_data"].append(ctx.get(dut.ret.payload.data))
            if ctx.get(dut.err):
                log["err"].append(cyc - 2)
            await ctx.tick()

    run_sim(dut, bench)
    return log, (lambda y, x: int(frame[y, x]))


@pytest.mark.parametrize("tid_bits", [0, 4])
def test_back_to_back_duplicates_and_the_last_column(tid_bits):
    """A duplicate in the very next cycle is caught (the bitmap is read a cycle before the
    first return's write lands: forwarded); so is one of the last column W-1, whose
    returned-flags are kept apart from the bitmap (W-1 is closer than s to its neighbour)."""
    p = UnitParams(23, 4, 5, 8, rows=2, tid_bits=tid_bits)       # grid 0 5 10 15 20 22: 20 >> 2 == 22 >> 2
    rets = {20: (0, 10, 0), 21: (0, 10, 0),   # duplicate right behind
            22: (0, 22, 0), 23: (0, 22, 0),   # last column, duplicate right behind
            24: (0, 20, 0), 26: (0, 20, 0),   # x >> 2 == 22 >> 2; duplicate a cycle later
            27: (0, 15, 0), 28: (0, 22, 0)}   # last column once more: a duplicate
    log, col = _route(p, rets)
    assert log["grid"] == [(0, 2, col(0, 10)), (0, 5, col(0, 22)), (0, 4, col(0, 20)),
                           (0, 3, col(0, 15))]
    assert log["traced"] == [(0, 10), (0, 22), (0, 20), (0, 15)]
    assert log["err"] == [21, 23, 26, 28]


def test_id_bits_ride_with_the_colour_to_the_pe_array_and_the_grid_store():
    """With id_bits = 11 the ID bits go with the colour through both registers to the
    PE array (``ret``) and the grid store (``grid``); the line buffer gets the colour only."""
    p = UnitParams(23, 4, 5, 8, rows=2, id_bits=11)
    rets = {20: (0, 10, 0), 21: (0, 0, 0), 24: (0, 3, 1), 26: (0, 22, 0)}
    log, col = _route(p, rets, seed=5)
    assert all(col(y, x) >> 24 for y, x, _ in rets.values())    # IDs are there to lose
    assert log["grid"] == [(0, 2, col(0, 10)), (0, 0, col(0, 0)), (0, 5, col(0, 22))]
    assert log["ret_data"] == [col(0, 10), col(0, 0), col(0, 3), col(0, 22)]
    assert log["traced_data"] == [col(y, x) & 0xFFFFFF for y, x in ((0, 10), (0, 0), (0, 3), (0, 22))]
    assert log["err"] == []


@pytest.mark.parametrize("tid_bits", [0, 4])
def test_returns_in_the_cycle_after_their_issue_and_a_reused_slot(tid_bits):
    """Every grid pixel returned one cycle after its issue (its ray transferred at once,
    latency 0: with block RAM the bitmap's issue write lands a cycle late and the return is
    read through the transparency), each again two cycles later (a duplicate); then row 2
    in row 0's slot, the same way: its pixels count as not yet returned."""
    p = UnitParams(23, 4, 5, 8, rows=2, tid_bits=tid_bits)
    grid, ng = p.grid, len(p.grid)
    dut = ReturnRouter(p)
    taken, errors = [], []

    async def bench(ctx):
        ctx.set(dut.pix_pad_ok, 1)
        for y, drain in ((0, 0), (2, 1)):
            ctx.set(dut.y_drain, drain)
            for cyc in range(ng + 6):
                if cyc < ng:
                    ctx.set(dut.pos, {"y": y, "x": grid[cyc], "k": cyc})
                else:
                    ctx.set(dut.pos, {"y": y + 1, "x": 0, "k": 0})
                ctx.set(dut.issue, cyc < ng)
                # first return at issue + 1; its duplicate at issue + 3 (when both are due,
                # the first wins and the duplicate is dropped from the schedule)
                first = 0 <= cyc - 1 < ng
                k = cyc - 1 if first else (cyc - 3 if 0 <= cyc - 3 < ng else None)
                ctx.set(dut.pix.valid, k is not None)
                if k is not None:
                    ctx.set(dut.pix.payload, {"y": y, "x": grid[k], "data": 100 * y + k,
                                              **({"tid": p.grid_tid} if tid_bits else {})})
                if ctx.get(dut.grid.valid):
                    taken.append((y, ctx.get(dut.grid.payload.k)))
                if ctx.get(dut.err):
                    errors.append(y)
                await ctx.tick()
            ctx.set(dut.pix.valid, 0)
            for _ in range(3):
                if ctx.get(dut.grid.valid):
                    taken.append((y, ctx.get(dut.grid.payload.k)))
                if ctx.get(dut.err):
                    errors.append(y)
                await ctx.tick()

    run_sim(dut, bench)
    assert taken == [(0, k) for k in range(ng)] + [(2, k) for k in range(ng)]
    assert errors == [0, 0, 2, 2]      # the duplicates of the last two pixels of each row

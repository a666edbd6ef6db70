"""RowControl: grid issue gated by free slots, refinement priority, return routing, launcher."""

import random

import numpy as np
from conftest import run_sim

from hdl.params import UnitParams
from hdl.row_control import RowControl


def test_grid_issue_slots_routing_and_launch():
    W, H = 23, 8
    p = UnitParams(W, H, 5, 8, "average", rows=2)
    grid = p.grid
    rng = np.random.default_rng(0)
    frame = rng.integers(0, 1 << 24, (H, W)).astype(np.uint32)
    dut = RowControl(p)
    prng = random.Random(1)
    log = {"req": [], "seg": [], "lbw": [], "err": 0}

    async def bench(ctx):
        ctx.set(dut.run, 1)
        ctx.set(dut.ray.ready, 1)
        ctx.set(dut.seg.ready, 1)
        ctx.set(dut.pix_pad_ok, 1)
        pend = []
        for cyc in range(120):
            ctx.set(dut.y_drain, 0 if cyc < 80 else 1)
            # one refinement request at cycle 3 must overtake the grid
            ctx.set(dut.ref.valid, cyc == 3)
            ctx.set(dut.ref.payload, {"y": 0, "x": 2})
            if ctx.get(dut.ray.valid):
                y, x = ctx.get(dut.ray.payload.y), ctx.get(dut.ray.payload.x)
                is_grid = x in grid      # the refinement (0, 2) is no grid pixel
                log["req"].append((y, x, is_grid))
                if is_grid:
                    pend.append((y, x))
            if pend and prng.random() < 0.8:
                y, x = pend.pop(prng.randrange(len(pend)))
                ctx.set(dut.pix.valid, 1)
                ctx.set(dut.pix.payload, {"y": y, "x": x, "data": int(frame[y, x])})
            elif cyc == 50:          # never requested: row 7
                ctx.set(dut.pix.valid, 1)
                ctx.set(dut.pix.payload, {"y": 7, "x": 0, "data": 0})
            else:
                ctx.set(dut.pix.valid, 0)
            ctx.set(dut.ret.ready, 0)
            if ctx.get(dut.seg.valid):
                sg = dut.seg.payload
                log["seg"].append((ctx.get(sg.y), ctx.get(sg.x0), ctx.get(sg.x1),
                                   ctx.get(sg.a), ctx.get(sg.b)))
            if ctx.get(dut.traced.valid):
                log["lbw"].append((ctx.get(dut.traced.payload.slot), ctx.get(dut.traced.payload.x)))
            log["err"] += ctx.get(dut.err)
            await ctx.tick()

    run_sim(dut, bench)
    grid_reqs = [(y, x) for y, x, g in log["req"] if g]
    # rows 0 and 1 fill the two slots; row 2 only after y_drain moves to 1
    want = [(y, x) for y in range(3) for x in grid]
    assert grid_reqs == want
    assert (0, 2, False) in log["req"][:5]                   # the refinement went first
    assert log["err"] == 1
    assert sorted(log["lbw"]) == sorted((y % 2, x) for y in range(3) for x in grid)
    segs = [(y, grid[k], grid[k + 1], int(frame[y, grid[k]]), int(frame[y, grid[k + 1]]))
            for y in range(3) for k in range(len(grid) - 1)]
    assert log["seg"] == segs

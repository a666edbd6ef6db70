"""GridIssuer: the grid of CONTRACT 3 row by row, a row only when its slot is free."""

import random

from conftest import run_sim
from hdl.grid_issuer import GridIssuer
from hdl.params import UnitParams


def test_rows_issued_in_order_gated_by_the_drain_row():
    W, H = 23, 6
    p = UnitParams(W, H, 5, 8, rows=2)
    dut = GridIssuer(p)
    rng = random.Random(4)
    got = []

    async def bench(ctx):
        ctx.set(dut.run, 1)
        for cyc in range(300):
            ctx.set(dut.y_drain, 0 if cyc < 100 else 2 if cyc < 200 else 4)
            ready = rng.random() < 0.7
            ctx.set(dut.grid.ready, ready)
            if ctx.get(dut.grid.valid) and ready:
                y, x = ctx.get(dut.grid.payload.y), ctx.get(dut.grid.payload.x)
                assert ctx.get(dut.pos.y) == y and ctx.get(dut.pos.x) == x
                got.append((cyc, y, x))
            await ctx.tick()

    run_sim(dut, bench)
    want = [(y, x) for y in range(H) for x in p.grid]
    assert [(y, x) for _, y, x in got] == want
    # rows 0, 1 fill both slots; rows 2, 3 only after y_drain = 2; rows 4, 5 after 4
    assert all(c < 100 for c, y, _ in got if y < 2)
    assert all(100 <= c < 200 for c, y, _ in got if 2 <= y < 4)
    assert all(c >= 200 for c, y, _ in got if y >= 4)


def test_nothing_issued_without_run():
    p = UnitParams(16, 4, 4, 8)
    dut = GridIssuer(p)

    async def bench(ctx):
        ctx.set(dut.grid.ready, 1)
        for _ in range(20):
            assert not ctx.get(dut.grid.valid)
            await ctx.tick()

    run_sim(dut, bench)

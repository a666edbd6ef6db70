"""RayArbiter: registered output, refinements first, payload held while stalled."""

import random

from conftest import run_sim
from hdl.params import UnitParams
from hdl.ray_arbiter import RayArbiter


def test_refinements_first_and_payload_held_while_stalled():
    p = UnitParams(64, 16, 5, 8)
    dut = RayArbiter(p)
    rng = random.Random(2)
    refs = [(1, x) for x in range(1, 20)]
    grids = [(0, x) for x in range(0, 60, 5)]
    out = []

    async def bench(ctx):
        held = None
        for cyc in range(200):
            if refs and rng.random() < 0.4:
                ctx.set(dut.ref.valid, 1)
                ctx.set(dut.ref.payload, {"y": refs[0][0], "x": refs[0][1]})
            else:
                ctx.set(dut.ref.valid, 0)
            ctx.set(dut.grid.valid, bool(grids))
            if grids:
                ctx.set(dut.grid.payload, {"y": grids[0][0], "x": grids[0][1]})
            ready = rng.random() < 0.6
            ctx.set(dut.ray.ready, ready)
            valid = ctx.get(dut.ray.valid)
            tag = (ctx.get(dut.ray.payload.y), ctx.get(dut.ray.payload.x))
            if held is not None:
                assert valid and tag == held, f"cycle {cyc}: payload changed before transfer"
            held = tag if valid and not ready else None
            if valid and ready:
                out.append(tag)
            ref_taken = ctx.get(dut.ref.valid) and ctx.get(dut.ref.ready)
            grid_taken = bool(grids) and ctx.get(dut.grid.ready)
            assert not (ctx.get(dut.ref.valid) and ctx.get(dut.grid.ready)), "grid taken over a ref"
            if ref_taken:
                refs.pop(0)
            if grid_taken:
                grids.pop(0)
            await ctx.tick()

    run_sim(dut, bench)
    assert not refs and not grids
    assert [t for t in out if t[0] == 1] == [(1, x) for x in range(1, 20)]
    assert [t for t in out if t[0] == 0] == [(0, x) for x in range(0, 60, 5)]

"""FrameBufferWriter: line buffer, row completion and raster-order m_fb stream."""

import random

import numpy as np
from conftest import run_sim

from hdl.fb_writer import FrameBufferWriter
from hdl.params import UnitParams


def test_rows_written_in_any_order_come_out_in_raster_order():
    W, H = 13, 9
    p = UnitParams(W, H, 4, 8, "average", rows=4, base=77)
    rng = np.random.default_rng(1)
    frame = rng.integers(0, 1 << 24, (H, W)).astype(np.uint32)
    prng = random.Random(2)
    dut = FrameBufferWriter(p)
    out = []

    async def bench(ctx):
        next_row = 0
        todo = []     # (slot, y, x) still to write, of rows whose slot is free
        cyc = 0
        while len(out) < W * H and cyc < 5000:
            yd = ctx.get(dut.y_drain)
            while next_row < H and next_row < yd + p.rows:
                todo += [(next_row % p.rows, next_row, x) for x in range(W)]
                next_row += 1
            prng.shuffle(todo)
            # a traced write on the priority port, a fill write on the other
            ctx.set(dut.traced.valid, 0)
            ctx.set(dut.fill.valid, 0)
            if todo and prng.random() < 0.5:
                s, y, x = todo.pop()
                ctx.set(dut.traced.valid, 1)
                ctx.set(dut.traced.payload, {"slot": s, "x": x, "data": int(frame[y, x])})
            if todo:
                s, y, x = todo[-1]
                ctx.set(dut.fill.valid, 1)
                ctx.set(dut.fill.payload, {"slot": s, "x": x, "data": int(frame[y, x])})
                if ctx.get(dut.fill.ready):
                    todo.pop()
            r = prng.random() < 0.7
            ctx.set(dut.fb.ready, r)
            if ctx.get(dut.fb.valid) and r:
                b = dut.fb.payload
                out.append((ctx.get(b.data), ctx.get(b.addr), ctx.get(b.first),
                            ctx.get(b.last), ctx.get(dut.frame_done)))
            await ctx.tick()
            cyc += 1

    run_sim(dut, bench)
    assert len(out) == W * H
    assert [o[0] for o in out] == [int(v) for v in frame.ravel()]
    assert [o[1] for o in out] == [77 + k for k in range(W * H)]
    assert [o[2] for o in out] == [k == 0 for k in range(W * H)]
    assert [o[3] for o in out] == [k % W == W - 1 for k in range(W * H)]
    assert [o[4] for o in out] == [k == W * H - 1 for k in range(W * H)]

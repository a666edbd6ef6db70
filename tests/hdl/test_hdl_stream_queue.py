"""StreamQueue: struct payloads in and out in order, level, back-pressure when full."""

import random

import pytest
from amaranth.lib import data

from conftest import run_sim, stream_get, stream_put
from hdl.block_queue import BlockQueue
from hdl.stream_queue import StreamQueue

LAYOUT = data.StructLayout({"a": 5, "b": 11})


@pytest.mark.parametrize("make", [
    lambda: StreamQueue(LAYOUT, 4), lambda: StreamQueue(LAYOUT, 4, distributed=True),
    lambda: BlockQueue(LAYOUT, 4), lambda: BlockQueue(LAYOUT, 5),
], ids=["lut", "distributed", "block4", "block5"])
def test_payloads_come_out_in_order_with_random_pauses(make):
    """Also the block-RAM queue (``hdl/block_queue.py``), at a depth that is not a power of two."""
    dut = make()
    sent = [{"a": k % 32, "b": (k * 97) % 2048} for k in range(40)]
    got = []
    rng = random.Random(5)

    async def producer(ctx):
        for v in sent:
            for _ in range(rng.randrange(3)):
                await ctx.tick()
            await stream_put(ctx, dut.w, v)

    async def consumer(ctx):
        for _ in sent:
            for _ in range(rng.randrange(3)):
                await ctx.tick()
            got.append(await stream_get(ctx, dut.r))

    run_sim(dut, producer, consumer)
    assert [{"a": g.a, "b": g.b} for g in got] == sent


@pytest.mark.parametrize("kind", [{}, {"distributed": True}])
def test_full_queue_refuses_and_level_counts(kind):
    dut = StreamQueue(LAYOUT, 3, **kind)

    async def bench(ctx):
        for k in range(3):
            assert ctx.get(dut.level) == k
            await stream_put(ctx, dut.w, {"a": k, "b": k})
        assert ctx.get(dut.level) == 3
        assert not ctx.get(dut.w.ready)
        assert ctx.get(dut.r.valid) and ctx.get(dut.r.payload.a) == 0

    run_sim(dut, bench)


@pytest.mark.parametrize("kind", [{}, {"distributed": True}])
def test_registered_valid_and_ready_follow_the_level_under_random_traffic(kind):
    """r.valid and w.ready are registers: they must equal level != 0 and level != depth."""
    depth = 3
    dut = StreamQueue(LAYOUT, depth, **kind)
    rng = random.Random(11)
    seen = set()

    async def bench(ctx):
        for k in range(300):
            level = ctx.get(dut.level)
            assert ctx.get(dut.r.valid) == (level != 0), (k, level)
            assert ctx.get(dut.w.ready) == (level != depth), (k, level)
            # a writer that ignores ready (as the PE array's queues may) and a reader
            ctx.set(dut.w.valid, rng.random() < 0.55)
            ctx.set(dut.w.payload, {"a": k % 32, "b": k})
            ctx.set(dut.r.ready, rng.random() < 0.45)
            seen.add(level)
            await ctx.tick()

    run_sim(dut, bench)
    assert seen == set(range(depth + 1))

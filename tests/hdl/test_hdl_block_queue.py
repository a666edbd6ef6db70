"""BlockQueue: the head held while refused, two cycles into an empty queue, capacity (its
order under random pauses: ``test_hdl_stream_queue.py``)."""

import random

import pytest
from amaranth.lib import data

from conftest import run_sim, stream_get, stream_put
from hdl.block_queue import BlockQueue

LAYOUT = data.StructLayout({"a": 5, "b": 11})


@pytest.mark.parametrize("depth", [3, 8])
def test_head_is_held_while_refused_and_a_write_into_an_empty_queue_takes_two_cycles(depth):
    """Under random traffic from a writer that ignores ``ready`` (as the PE array's queues
    may, never overfilling), ``ready`` is "fewer than depth + 1 held", and the head equals a model FIFO's oldest payload written at
    least two cycles ago, and stays put while not taken."""
    dut = BlockQueue(LAYOUT, depth)
    rng = random.Random(2)
    taken = []

    async def bench(ctx):
        model, ages = [], []          # payloads in order, and the cycle each was written
        held = None
        for cyc in range(400):
            valid = ctx.get(dut.r.valid)
            assert valid == bool(model and ages[0] <= cyc - 2), (cyc, ages[:1])
            if valid:
                head = {"a": ctx.get(dut.r.payload.a), "b": ctx.get(dut.r.payload.b)}
                assert head == model[0], (cyc, head, model[:2])
                if held is not None:
                    assert head == held, cyc           # a refused head stays
            ready = rng.random() < 0.5
            ctx.set(dut.r.ready, ready)
            held = head if valid and not ready else None
            room = len(model) < depth + 1         # before this cycle's read
            assert ctx.get(dut.w.ready) == room, cyc
            if valid and ready:
                taken.append(model.pop(0))
                ages.pop(0)
            push = rng.random() < 0.6 and room
            ctx.set(dut.w.valid, push)
            ctx.set(dut.w.payload, {"a": cyc % 32, "b": cyc})
            if push:
                model.append({"a": cyc % 32, "b": cyc})
                ages.append(cyc)
            await ctx.tick()

    run_sim(dut, bench)
    assert len(taken) > 150


def test_full_after_depth_plus_one_payloads():
    depth = 4
    dut = BlockQueue(LAYOUT, depth)

    async def bench(ctx):
        for k in range(depth + 1):
            assert ctx.get(dut.w.ready), k
            await stream_put(ctx, dut.w, {"a": k, "b": k})
            await ctx.tick()          # the head moves out of the memory meanwhile
        assert not ctx.get(dut.w.ready)
        assert ctx.get(dut.r.valid) and ctx.get(dut.r.payload.a) == 0
        for k in range(depth + 1):
            assert (await stream_get(ctx, dut.r)).a == k
        await ctx.tick()
        assert not ctx.get(dut.r.valid) and ctx.get(dut.w.ready)

    run_sim(dut, bench)


def test_bad_depth_is_refused():
    with pytest.raises(ValueError, match="depth must be an integer >= 1"):
        BlockQueue(LAYOUT, 0)

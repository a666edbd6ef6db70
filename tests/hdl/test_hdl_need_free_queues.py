"""NeedFreeQueues: the need queue and the free list share one block RAM; each keeps its
order, and a number freed is handed out from the next cycle, as from a LUT-RAM FIFO."""

import random

import pytest

from conftest import run_sim
from hdl.need_free_queues import NeedFreeQueues
from hdl.params import UnitParams


@pytest.mark.parametrize("depth, seed", [(8, 1), (6, 2)])
def test_both_queues_in_order_and_the_free_head_from_the_next_cycle(depth, seed):
    """Random traffic as the entry store makes it: a cycle writes a need word or frees a
    number (never both), the requests take the need head at random, allocations take the
    free head at random. The free head must be valid exactly when a number freed before
    this cycle is still in the list, and be the oldest; the need head, when valid, the
    oldest need word."""
    p = UnitParams(64, 8, 8, 8, pending=depth, tid_bits=4)
    dut = NeedFreeQueues(p, depth)
    rng = random.Random(seed)
    taken = {"need": [], "free": []}

    async def bench(ctx):
        need, free = [], []
        for cyc in range(600):
            f_valid = ctx.get(dut.free.valid)
            assert f_valid == bool(free), (cyc, free[:2])
            if f_valid:
                assert ctx.get(dut.free.payload) == free[0], cyc
            n_valid = ctx.get(dut.need.valid)
            if n_valid:
                head = dut.need.payload
                assert (ctx.get(head.id), ctx.get(head.y), ctx.get(head.m)) == need[0], cyc
            # one write at most: a need word or a freed number
            kind = rng.choice(["need", "free", None, None])
            if kind == "need" and len(need) >= depth or kind == "free" and len(free) >= depth:
                kind = None
            alloc = f_valid and kind != "free" and rng.random() < 0.5
            request = n_valid and rng.random() < 0.6
            ctx.set(dut.free.ready, alloc)
            ctx.set(dut.need.ready, request)
            if alloc:
                taken["free"].append(free.pop(0))
            if request:
                taken["need"].append(need.pop(0))
            ctx.set(dut.need_w.valid, kind == "need")
            ctx.set(dut.free_w.valid, kind == "free")
            if kind == "need":
                word = (cyc % depth, cyc % 8, cyc % 64)
                ctx.set(dut.need_w.payload, {"id": word[0], "y": word[1], "m": word[2]})
                need.append(word)
            elif kind == "free":
                ctx.set(dut.free_w.payload, cyc % depth)
                free.append(cyc % depth)
            await ctx.tick()

    run_sim(dut, bench)
    assert len(taken["need"]) > 80 and len(taken["free"]) > 80


def test_a_need_head_taken_in_a_write_cycle_is_replaced_a_cycle_later():
    """Port A writes or reads the need queue: a head taken in a cycle with a need write (or
    a freed number written to the memory) is replaced in the first cycle without one; a
    number freed into an empty free list bypasses the memory and does not delay it."""
    p = UnitParams(64, 8, 8, 8, pending=8, tid_bits=4)
    dut = NeedFreeQueues(p, 8)

    async def write(ctx, port, payload):
        ctx.set(port.valid, 1)
        ctx.set(port.payload, payload)

    async def bench(ctx):
        for k in range(4):
            await write(ctx, dut.need_w, {"id": k, "y": k, "m": k})
            await ctx.tick()
        ctx.set(dut.need_w.valid, 0)
        await ctx.tick()
        assert ctx.get(dut.need.valid) and ctx.get(dut.need.payload.id) == 0
        ctx.set(dut.need.ready, 1)
        await write(ctx, dut.need_w, {"id": 7, "y": 7, "m": 7})    # a write as 0 leaves
        await ctx.tick()
        ctx.set(dut.need_w.valid, 0)
        assert not ctx.get(dut.need.valid)     # port A was writing: no read yet
        await write(ctx, dut.free_w, 5)        # into the empty free list: no write
        await ctx.tick()
        assert ctx.get(dut.need.valid) and ctx.get(dut.need.payload.id) == 1
        await write(ctx, dut.free_w, 6)        # behind 5: written to the memory
        await ctx.tick()
        ctx.set(dut.free_w.valid, 0)
        assert ctx.get(dut.free.valid) and ctx.get(dut.free.payload) == 5
        assert not ctx.get(dut.need.valid)     # 1 left as 6 was written
        for k in (2, 3, 7):
            await ctx.tick()
            assert ctx.get(dut.need.valid) and ctx.get(dut.need.payload.id) == k

    run_sim(dut, bench)


def test_need_words_written_into_an_empty_queue_come_out_the_next_cycle():
    """Port A reads write-first: a need word written while the need queue's memory is empty
    and its head is free or taken is the head in the next cycle, so a burst of need writes
    at one per clock, each head taken at once, goes out at one per clock (the head is never
    starved by the writes). Interleaved frees do not hold it up either."""
    p = UnitParams(64, 8, 8, 8, pending=8, tid_bits=4)
    dut = NeedFreeQueues(p, 8)
    heads = []

    async def bench(ctx):
        ctx.set(dut.need.ready, 1)
        ctx.set(dut.free.ready, 0)
        for cyc in range(12):
            if ctx.get(dut.need.valid):
                heads.append((cyc, ctx.get(dut.need.payload.id)))
            free = cyc % 4 == 3                     # a freed number instead, now and then
            ctx.set(dut.free_w.valid, free)
            ctx.set(dut.free_w.payload, cyc % 8)
            ctx.set(dut.need_w.valid, not free)
            ctx.set(dut.need_w.payload, {"id": cyc % 8, "y": 1, "m": cyc})
            await ctx.tick()

    run_sim(dut, bench)
    written = [c for c in range(11) if c % 4 != 3]
    assert heads == [(c + 1, c % 8) for c in written]

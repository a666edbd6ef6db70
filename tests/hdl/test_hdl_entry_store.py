"""EntryStore: numbering (fresh, then freed), need queue, return queue with payloads."""

import pytest

from conftest import run_sim
from hdl.entry_store import EntryStore
from hdl.params import UnitParams


def _entry(k, m=0):
    """An entry payload; with ``m`` ID bits, distinct IDs above the end colours."""
    mask = (1 << m) - 1
    return {"y": k % 4, "x0": k, "x1": k + 6, "m": k + 3,
            "a": 0x100000 * k | (((5 * k + 1) & mask) << 24),
            "b": 0xABC + k | ((mask ^ k) << 24 if m else 0)}


@pytest.mark.parametrize("m", [0, 11])
def test_numbers_queues_and_payloads(m):
    p = UnitParams(64, 8, 8, 8, pending=4, id_bits=m)
    dut = EntryStore(p)
    cm = lambda k: 0x5000 + k | (((3 * k + 2) & ((1 << m) - 1)) << 24)    # noqa: E731

    async def bench(ctx):
        ids = []
        for k in range(4):                      # allocate and write four entries
            ctx.set(dut.alloc, 1)
            ids.append(ctx.get(dut.alloc_id))
            ctx.set(dut.write.valid, 1)
            ctx.set(dut.write.payload, {"id": ids[-1], "entry": _entry(k, m)})
            await ctx.tick()
        ctx.set(dut.alloc, 0)
        ctx.set(dut.write.valid, 0)
        assert ids == [0, 1, 2, 3]
        assert not ctx.get(dut.empty)
        for k in range(4):                      # the need queue in write order
            assert ctx.get(dut.need.valid)
            n = dut.need.payload
            assert (ctx.get(n.id), ctx.get(n.y), ctx.get(n.m)) == (k, k % 4, k + 3)
            ctx.set(dut.need.ready, 1)
            await ctx.tick()
        ctx.set(dut.need.ready, 0)
        assert not ctx.get(dut.need.valid)
        for k in (2, 0):                        # centres return out of order
            ctx.set(dut.centre.valid, 1)
            ctx.set(dut.centre.payload, {"id": k, "cm": cm(k)})
            await ctx.tick()
        ctx.set(dut.centre.valid, 0)
        for k in (2, 0):                        # fetched with their payloads, then freed
            f = dut.fetch.payload
            assert ctx.get(dut.fetch.valid)
            assert ctx.get(f.id) == k and ctx.get(f.cm) == cm(k)
            assert {n: ctx.get(getattr(f.entry, n)) for n in _entry(k, m)} == _entry(k, m)
            ctx.set(dut.fetch.ready, 1)
            ctx.set(dut.free.valid, 1)
            ctx.set(dut.free.payload, k)
            await ctx.tick()
        ctx.set(dut.fetch.ready, 0)
        ctx.set(dut.free.valid, 0)
        await ctx.tick()
        assert ctx.get(dut.alloc_id) == 2       # fresh numbers used up: the freed ones
        ctx.set(dut.alloc, 1)
        await ctx.tick()
        assert ctx.get(dut.alloc_id) == 0
        ctx.set(dut.alloc, 0)
        for k in (1, 3, 2):
            ctx.set(dut.free.valid, 1)
            ctx.set(dut.free.payload, k)
            await ctx.tick()
        ctx.set(dut.free.valid, 0)
        await ctx.tick()
        assert ctx.get(dut.empty)

    run_sim(dut, bench)


def test_return_queue_head_under_simultaneous_push_and_pop():
    """The return queue's head number is a register: it must follow pushes and pops in every
    combination (empty, one left and leaving while another arrives, several queued),
    with the payload read at it, for a depth that is not a power of two."""
    import random
    P = 5
    p = UnitParams(64, 8, 8, 8, pending=P)
    dut = EntryStore(p)
    rng = random.Random(9)
    fetched, pushed = [], []

    async def bench(ctx):
        for k in range(P):                      # entries 0..P-1 with known payloads
            ctx.set(dut.alloc, 1)
            ctx.set(dut.write.valid, 1)
            ctx.set(dut.write.payload, {"id": k, "entry": _entry(k)})
            await ctx.tick()
        ctx.set(dut.alloc, 0)
        ctx.set(dut.write.valid, 0)
        queued = []
        for cyc in range(400):
            push = rng.random() < 0.5 and len(queued) < P
            pop = rng.random() < 0.5
            if ctx.get(dut.fetch.valid):
                f = dut.fetch.payload
                k = ctx.get(f.id)
                assert queued and k == queued[0][0], (cyc, k, queued)
                assert ctx.get(f.cm) == queued[0][1]
                assert ctx.get(f.entry.x0) == k and ctx.get(f.entry.m) == k + 3
            else:
                assert not queued
            ctx.set(dut.fetch.ready, pop)
            if pop and queued:
                fetched.append(queued.pop(0))
            ident = rng.randrange(P)
            ctx.set(dut.centre.valid, push)
            ctx.set(dut.centre.payload, {"id": ident, "cm": cyc})
            if push:
                queued.append((ident, cyc))
                pushed.append(ident)
            await ctx.tick()

    run_sim(dut, bench)
    assert len(fetched) > 150


def test_need_queue_head_under_simultaneous_push_and_pop():
    """The need queue's head number is a register as well: entry writes push, taken
    requests pop, in every combination; the head's tag comes with it."""
    import random
    P = 6
    p = UnitParams(64, 8, 8, 8, pending=P)
    dut = EntryStore(p)
    rng = random.Random(4)
    popped = []

    async def bench(ctx):
        queued = []
        for cyc in range(400):
            if ctx.get(dut.need.valid):
                n = dut.need.payload
                assert queued and (ctx.get(n.id), ctx.get(n.y), ctx.get(n.m)) == queued[0], cyc
            else:
                assert not queued
            pop = rng.random() < 0.5
            push = rng.random() < 0.5 and len(queued) < P     # never into a full queue
            ctx.set(dut.need.ready, pop)
            if pop and queued:
                popped.append(queued.pop(0))
            k = rng.randrange(P)
            ctx.set(dut.write.valid, push)
            ctx.set(dut.write.payload, {"id": k, "entry": _entry(cyc % 50)})
            if push:
                e = _entry(cyc % 50)
                queued.append((k, e["y"], e["m"]))
            await ctx.tick()

    run_sim(dut, bench)
    assert len(popped) > 150

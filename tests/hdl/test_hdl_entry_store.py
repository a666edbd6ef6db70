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


async def _until(ctx, signal, limit=4):
    """Tick until ``signal`` is high (the block-RAM queues take a few cycles more)."""
    for _ in range(limit):
        if ctx.get(signal):
            return
        await ctx.tick()
    assert ctx.get(signal)


@pytest.mark.parametrize("m, tid", [(0, 0), (11, 0), (0, 3), (11, 3)])
def test_numbers_queues_and_payloads(m, tid):
    """Also with ``tid_bits`` (block RAM: the payload stored as ``(y, x0, n)``, ``x1`` and
    ``m`` recomputed on the read, the queues' heads a few cycles later)."""
    p = UnitParams(64, 8, 8, 8, pending=4, id_bits=m, tid_bits=tid)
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
            await _until(ctx, dut.need.valid)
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
            await _until(ctx, dut.fetch.valid)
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


@pytest.mark.parametrize("lanes_ready", [0.3, 0.8])
def test_block_ram_fetch_in_return_order_with_payloads_held_while_refused(lanes_ready):
    """``tid_bits``: the return queue and the payload read behind it in block RAM. Under
    random centre returns and a fetch that refuses at random, every returned entry comes
    out once, in return order, with its own payload (``x1``, ``m`` recomputed), and a
    refused fetch keeps its payload."""
    import random
    P = 8
    p = UnitParams(64, 8, 8, 8, pending=P, tid_bits=4)
    dut = EntryStore(p)
    rng = random.Random(int(lanes_ready * 10))
    fetched, returned = [], []

    def entry(k, gen):
        return {"y": (k + gen) % 8, "x0": 3 * k + gen, "x1": 3 * k + gen + 1 + (k + gen) % 8,
                "m": 3 * k + gen + (1 + (k + gen) % 8) // 2, "a": 0x10101 * k + gen,
                "b": 0xF0F0F0 ^ (k << 4 | gen)}

    async def bench(ctx):
        waiting = list(range(P))               # entries whose centre may return
        gens = [0] * P
        for k in range(P):
            ctx.set(dut.write.valid, 1)
            ctx.set(dut.write.payload, {"id": k, "entry": entry(k, 0)})
            await ctx.tick()
        ctx.set(dut.write.valid, 0)
        held = None
        for cyc in range(500):
            valid = ctx.get(dut.fetch.valid)
            if valid:
                f = dut.fetch.payload
                got = (ctx.get(f.id), ctx.get(f.cm),
                       {n: ctx.get(getattr(f.entry, n)) for n in entry(0, 0)})
                if held is not None:
                    assert got == held, cyc
            ready = rng.random() < lanes_ready
            ctx.set(dut.fetch.ready, ready)
            held = got if valid and not ready else None
            rewrite = None
            if valid and ready:
                fetched.append(got)
                k = got[0]                     # rewritten (a new generation), returns again
                gens[k] += 1
                rewrite = k
            ret = rng.random() < 0.4 and bool(waiting)
            if ret:
                k = waiting.pop(rng.randrange(len(waiting)))
                returned.append((k, cyc, entry(k, gens[k])))
            ctx.set(dut.centre.valid, bool(ret))
            if ret:
                ctx.set(dut.centre.payload, {"id": k, "cm": cyc})
            ctx.set(dut.write.valid, rewrite is not None)
            if rewrite is not None:
                ctx.set(dut.write.payload, {"id": rewrite, "entry": entry(rewrite, gens[rewrite])})
            await ctx.tick()
            if rewrite is not None:
                waiting.append(rewrite)

    run_sim(dut, bench)
    assert len(fetched) > 100
    assert fetched == [(k, cm, e) for k, cm, e in returned[:len(fetched)]]

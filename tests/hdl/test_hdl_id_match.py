"""IdMatch (``tid_bits``): a return is taken by the ID it echoes, only from a waiting entry
with the same coordinates, once; and never by what the memories held before a start."""

from amaranth import Module, Signal, ResetInserter

from conftest import run_sim
from hdl.id_match import IdMatch
from hdl.params import UnitParams
from match_bench import offer_return


def _bench_parts(dut, hits):
    async def request(ctx, eid, y, m):
        ctx.set(dut.need.valid, 1)
        ctx.set(dut.need.payload, {"id": eid, "y": y, "m": m})
        assert ctx.get(dut.ref.valid) and ctx.get(dut.ref.payload.tid) == eid
        await ctx.tick()
        ctx.set(dut.need.valid, 0)

    async def offer(ctx, tid, y, x, data):
        """The return's ID as it arrives, then its tag (``pre``), then the return itself
        (``ret``), a cycle apart as the router gives them; returns whether it was taken."""
        ctx.set(dut.arrive, tid)
        await ctx.tick()
        return await offer_return(ctx, dut, hits, {"y": y, "x": x, "tid": tid},
                                  {"y": y, "x": x, "data": data, "tid": tid})

    return request, offer


def test_returns_taken_by_their_id_once_with_their_coordinates():
    p = UnitParams(64, 16, 8, 8, pending=4, rows=4, tid_bits=3)
    dut = IdMatch(p)
    hits = []
    request, offer = _bench_parts(dut, hits)

    async def bench(ctx):
        ctx.set(dut.y_drain, 1)
        ctx.set(dut.ref.ready, 1)
        for eid, (y, m) in enumerate([(1, 3), (2, 3), (4, 40)]):
            await request(ctx, eid, y, m)
        assert await offer(ctx, 1, 2, 3, 0x222222)         # entry 1
        assert not await offer(ctx, 1, 2, 3, 0x333333)     # again: no longer waiting
        assert not await offer(ctx, 0, 2, 3, 0x444444)     # entry 0's ID, entry 1's pixel
        assert not await offer(ctx, 3, 1, 3, 0x454545)     # an ID never handed out
        assert not await offer(ctx, 7, 1, 3, 0x464646)     # the grid ID (>= pending)
        assert await offer(ctx, 2, 4, 40, 0x555555)        # entry 2
        assert not await offer(ctx, 0, 5, 3, 0x666666)     # entry 0's ID, row 5's slot
        ctx.set(dut.y_drain, 2)                            # row 1 has left the window
        assert not await offer(ctx, 0, 1, 3, 0x777777)
        ctx.set(dut.y_drain, 1)
        await request(ctx, 1, 3, 9)                        # entry 1 reused: waits again
        assert await offer(ctx, 1, 3, 9, 0x888888)
        assert await offer(ctx, 0, 1, 3, 0x999999)

    run_sim(dut, bench)
    assert hits == [(1, 0x222222), (2, 0x555555), (1, 0x888888), (0, 0x999999)]


def test_what_the_memories_held_before_a_start_is_never_taken():
    """Entries waiting when the unit restarts (a start resets its registers, not its
    memories): their returns must not be taken until each is requested again."""
    p = UnitParams(64, 16, 8, 8, pending=4, rows=4, tid_bits=3)
    dut = IdMatch(p)
    restart = Signal()
    top = Module()
    top.submodules.match = ResetInserter(restart)(dut)
    hits = []
    request, offer = _bench_parts(dut, hits)

    async def bench(ctx):
        ctx.set(dut.y_drain, 0)
        ctx.set(dut.ref.ready, 1)
        for eid in range(4):
            await request(ctx, eid, 2, 10 + eid)
        ctx.set(restart, 1)
        await ctx.tick()
        ctx.set(restart, 0)
        for eid in range(4):                               # stale: waiting before the start
            assert not await offer(ctx, eid, 2, 10 + eid, eid)
        await request(ctx, 0, 2, 10)                       # first requests come in order
        assert not await offer(ctx, 1, 2, 11, 0x11)
        assert await offer(ctx, 0, 2, 10, 0x10)
        await request(ctx, 1, 2, 11)
        assert await offer(ctx, 1, 2, 11, 0x11)

    run_sim(top, bench)
    assert hits == [(0, 0x10), (1, 0x11)]


def test_back_to_back_returns_and_a_duplicate_right_behind():
    """Returns one per clock (arrive, pre and ret of three returns in the same cycle); a
    duplicate right behind its first return is not taken, nor one two cycles behind."""
    p = UnitParams(64, 16, 8, 8, pending=4, rows=4, tid_bits=3)
    dut = IdMatch(p)
    stream = [(0, 2, 3), (0, 2, 3), (1, 1, 3), (2, 4, 40), (0, 2, 3), (1, 1, 3), (3, 3, 9)]
    taken, hits = [], []
    request, _ = _bench_parts(dut, hits)

    async def bench(ctx):
        ctx.set(dut.y_drain, 1)
        ctx.set(dut.ref.ready, 1)
        for eid, (y, m) in enumerate([(2, 3), (1, 3), (4, 40), (3, 9)]):
            await request(ctx, eid, y, m)
        for cyc in range(len(stream) + 2):
            if cyc < len(stream):
                ctx.set(dut.arrive, stream[cyc][0])
            if 0 <= cyc - 1 < len(stream):
                tid, y, x = stream[cyc - 1]
                ctx.set(dut.pre, {"y": y, "x": x, "tid": tid})
            if 0 <= cyc - 2 < len(stream):
                tid, y, x = stream[cyc - 2]
                ctx.set(dut.ret.valid, 1)
                ctx.set(dut.ret.payload, {"y": y, "x": x, "data": cyc, "tid": tid})
                taken.append(ctx.get(dut.ret.ready))
            await ctx.tick()
            ctx.set(dut.ret.valid, 0)

    run_sim(dut, bench)
    assert taken == [True, False, True, True, False, False, True]

"""TagMatch: requested centres wait; a return matches only a waiting tag in the window."""

from conftest import run_sim
from hdl.params import UnitParams
from hdl.tag_match import TagMatch
from match_bench import offer_return


def test_requests_waiting_tags_hits_and_duplicates():
    p = UnitParams(64, 16, 8, 8, pending=4, rows=4)
    dut = TagMatch(p)
    hits = []

    async def offer(ctx, y, x, data):
        """pre in one cycle, ret in the next; returns whether it was taken."""
        return await offer_return(ctx, dut, hits, {"y": y, "x": x}, {"y": y, "x": x, "data": data})

    async def bench(ctx):
        ctx.set(dut.y_drain, 1)
        ctx.set(dut.ref.ready, 1)
        for eid, (y, m) in enumerate([(1, 3), (2, 3), (4, 40)]):
            ctx.set(dut.need.valid, 1)
            ctx.set(dut.need.payload, {"id": eid, "y": y, "m": m})
            assert ctx.get(dut.ref.valid)
            assert (ctx.get(dut.ref.payload.y), ctx.get(dut.ref.payload.x)) == (y, m)
            await ctx.tick()
        ctx.set(dut.need.valid, 0)
        assert await offer(ctx, 2, 3, 0x222222)        # entry 1
        assert not await offer(ctx, 2, 3, 0x333333)    # duplicate: no longer waiting
        assert not await offer(ctx, 5, 3, 0x444444)    # slot of row 1, never requested for row 5
        assert await offer(ctx, 4, 40, 0x555555)       # entry 2
        assert not await offer(ctx, 3, 40, 0x666666)   # other row, same x
        ctx.set(dut.y_drain, 2)                        # row 1 has left the window
        assert not await offer(ctx, 1, 3, 0x777777)

    run_sim(dut, bench)
    assert hits == [(1, 0x222222), (2, 0x555555)]


def test_back_to_back_returns_duplicate_in_the_next_cycle_is_not_taken():
    """Returns one per clock (pre of the next beside ret of this one), as the router gives them.

    A duplicate right behind its first return was matched while its entry still waited;
    it must not be taken. Different tags back to back are both taken, and a duplicate
    two cycles behind is not taken either.
    """
    p = UnitParams(64, 16, 8, 8, pending=4, rows=4)
    dut = TagMatch(p)
    stream = [(2, 3), (2, 3), (1, 3), (4, 40), (2, 3), (1, 3), (3, 9), (4, 40)]
    taken, hits = [], []

    async def bench(ctx):
        ctx.set(dut.y_drain, 1)
        ctx.set(dut.ref.ready, 1)
        for eid, (y, m) in enumerate([(1, 3), (2, 3), (4, 40), (3, 9)]):
            ctx.set(dut.need.valid, 1)
            ctx.set(dut.need.payload, {"id": eid, "y": y, "m": m})
            await ctx.tick()
        ctx.set(dut.need.valid, 0)
        for cyc in range(len(stream) + 2):
            if cyc < len(stream):
                ctx.set(dut.pre, {"y": stream[cyc][0], "x": stream[cyc][1]})
            b = cyc - 1
            ctx.set(dut.ret.valid, 0 <= b < len(stream))
            if 0 <= b < len(stream):
                ctx.set(dut.ret.payload, {"y": stream[b][0], "x": stream[b][1], "data": b})
                taken.append(bool(ctx.get(dut.ret.ready)))
            if ctx.get(dut.centre.valid):
                hits.append((ctx.get(dut.centre.payload.id), ctx.get(dut.centre.payload.cm)))
            await ctx.tick()

    run_sim(dut, bench)
    assert taken == [True, False, True, True, False, False, True, False]
    assert hits == [(1, 0), (0, 2), (2, 3), (3, 6)]

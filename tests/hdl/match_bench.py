"""The return side of a match stage's bench (TagMatch, IdMatch): one return offered."""


async def offer_return(ctx, dut, hits, pre, ret):
    """Offer one return as the router gives it: its tag on ``pre``, then the return itself
    on ``ret`` a cycle later. A centre the stage hands on is appended to ``hits`` as ``(entry,
    colour)``. Returns whether the return was taken."""
    ctx.set(dut.pre, pre)
    await ctx.tick()
    ctx.set(dut.ret.valid, 1)
    ctx.set(dut.ret.payload, ret)
    taken = ctx.get(dut.ret.ready)
    await ctx.tick()
    ctx.set(dut.ret.valid, 0)
    if ctx.get(dut.centre.valid):
        hits.append((ctx.get(dut.centre.payload.id), ctx.get(dut.centre.payload.cm)))
    return taken

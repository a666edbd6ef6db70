"""GridMap (grid classification of a column, one constant multiply) against grid_points."""

import pytest
from amaranth.sim import Simulator

from hdl.const_arith import GridMap, divisibility_reciprocal
from hdl.params import grid_points


@pytest.mark.parametrize("stages", [0, 1])
@pytest.mark.parametrize("width,step", [(1, 1), (2, 2), (33, 8), (64, 5), (100, 7), (1024, 5),
                                        (1000, 3), (640, 64), (97, 1), (8192, 63)])
def test_every_column_classified_like_the_grid(width, step, stages):
    xw = max(1, (width - 1).bit_length())
    grid = grid_points(width, step)
    kw = max(1, (len(grid) - 1).bit_length())
    dut = GridMap(width, step, xw, kw, stages=stages)
    index = {x: k for k, x in enumerate(grid)}
    xs = range(1 << xw) if width <= 1100 else list(range(0, 1 << xw, 7)) + [width - 1]
    bad = []

    async def bench(ctx):
        for x in xs:
            ctx.set(dut.x, x)
            if stages:
                await ctx.tick()
                ctx.set(dut.x, (x * 7 + 3) % (1 << xw))   # the next x must not matter
            g = ctx.get(dut.is_grid)
            if ctx.get(dut.in_range) != (x < width) or g != (x in index) \
                    or (g and ctx.get(dut.k) != index[x]):
                bad.append(x)

    sim = Simulator(dut)
    if stages:
        sim.add_clock(1e-8)
    sim.add_testbench(bench)
    sim.run()
    assert not bad, bad[:10]


def test_bad_stages():
    with pytest.raises(ValueError, match="stages"):
        GridMap(64, 5, 6, 4, stages=2)


def test_divisibility_reciprocal_rejects_a_zero_divisor():
    with pytest.raises(ValueError, match="divisor"):
        divisibility_reciprocal(0, 10)

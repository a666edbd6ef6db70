"""BandBuffer (:mod:`hdl.cells.band_buffer`) on its own, in the Amaranth simulator.

Random writes and reads over every physical row, with the read enable low at random:
``r_data`` must be, every cycle, the word the testbench's model (a memory read two
enabled cycles deep, a write landing at the clock edge after the read of the same
cycle: :class:`cells_bench.SyncMemory` with ``stages=2``) gives, for geometries of one
bank, of banks of two rows with a short last bank (W = 1024, R = 9: the unit's at
``N = 8``) and of one row per bank (W = 2048).
"""

import random

import pytest

from cells_bench import SyncMemory, build, run_bench
from hdl.cells.band_buffer import BandBuffer

GEOS = {"64x24y8": (64, 24, 8), "1024x16y8": (1024, 16, 8), "2048x8y4": (2048, 8, 4)}
BANKS = {"64x24y8": 1, "1024x16y8": 5, "2048x8y4": 5}


@pytest.mark.parametrize("geo_key", list(GEOS))
def test_reads_two_enabled_cycles_deep_against_a_model(geo_key):
    w, h, sy = GEOS[geo_key]
    _, _, geo = build(w, h, 8, sy, eps=10, id_bits=2)
    dut = BandBuffer(geo)
    assert dut.banks == BANKS[geo_key]
    rng = random.Random(len(geo_key))
    init = [rng.randrange(1 << 26) for _ in range(geo.depth)]

    async def bench(ctx):
        model = SyncMemory([0] * geo.depth, stages=2)
        for a, v in enumerate(init):                 # fill, reading nothing that counts
            ctx.set(dut.w_en, 1)
            ctx.set(dut.w_addr, a)
            ctx.set(dut.w_data, v)
            ctx.set(dut.r_en, 0)
            model.edge(0, [(a, v)], en=False)
            await ctx.tick()
        hot = [rng.randrange(geo.depth) for _ in range(8)]  # read and written often
        for n in range(3000):
            addr = rng.choice(hot) if rng.random() < 0.3 else rng.randrange(geo.depth)
            en = rng.random() < 0.7
            writes = []
            if rng.random() < 0.4:
                wa = rng.choice(hot + [addr]) if rng.random() < 0.5 else rng.randrange(geo.depth)
                writes = [(wa, rng.randrange(1 << 26))]
            ctx.set(dut.r_addr, addr)
            ctx.set(dut.r_en, en)
            ctx.set(dut.w_en, bool(writes))
            if writes:
                ctx.set(dut.w_addr, writes[0][0])
                ctx.set(dut.w_data, writes[0][1])
            if n >= 2:
                assert ctx.get(dut.r_data) == model.out, f"cycle {n}"
            model.edge(addr, writes, en=en)
            await ctx.tick()

    run_bench(dut, bench)

"""BandOutput (:mod:`hdl.cells.band_output`) on its own, in the Amaranth simulator,
with the band buffer and the flags modelled in the testbench (synchronous read, the band
buffer two stages deep;
a flag clear lands at the clock edge).

The bands of a frame are written out one ``go`` after another, as the band control
does (rows ``0..dbot - 1`` of each band, all rows of the last; physical rows from
``ptop``, wrapping at ``R``): the ``m_fb`` beats must be the frame's pixels in raster
order (the ID bits above the colour dropped) with ``addr = base + y*W + x`` running
on from band to band, ``first`` on the frame's first pixel only, ``last`` at
``x = W - 1``; each pixel's flags cleared once, as it is read, never while
``stall`` is high; ``idle`` when everything has gone out; AXI rule on ``fb``.
"""

import random

import pytest

from cells_bench import SyncMemory, StableCheck, build, phys_addr, run_bench
from hdl.cells.band_output import BandOutput
from hdl.params import grid_points

FIELDS = ("data", "first", "last", "addr")


def _bands(h, sy, rows):
    """``(top, ptop, last)`` of each band, as ``hdl.cells.band_control`` steps them."""
    g = grid_points(h, sy)
    out, ptop = [], 0
    pairs = list(zip(g, g[1:])) or [(0, 0)]
    for k, (top, bot) in enumerate(pairs):
        final = k == len(pairs) - 1
        out.append((top, ptop, bot - top if final else bot - top - 1))
        ptop = (ptop + bot - top) % rows
    return out


def _run(w, h, sy, base, seed, ready_p=0.6, stall_p=0.3, stall_on_transfer=True):
    """Write a frame out band by band; ``stall_on_transfer=False`` keeps ``stall``
    low in the cycles in which a beat is transferred (``fb`` valid and ready)."""
    rng = random.Random(seed)
    p, cells, geo = build(w, h, 4, sy, eps=10, base=base, id_bits=2)
    dut = BandOutput(geo)
    bands = _bands(h, sy, geo.rows)
    frame = [[rng.randrange(1 << 26) for _ in range(w)] for _ in range(h)]
    beats, clears = [], []

    async def bench(ctx):
        mp = SyncMemory([rng.randrange(1 << 26) for _ in range(geo.depth)], stages=2)
        mf = SyncMemory([rng.randrange(1, 4) for _ in range(geo.depth)])
        axi, n = StableCheck("fb"), 0
        assert ctx.get(dut.idle)
        for top, ptop, last in bands:
            for dy in range(last + 2):               # the band's rows (and the one kept)
                if top + dy < h:
                    for x in range(w):
                        mp.words[phys_addr(geo, x, dy, ptop)] = frame[top + dy][x]
            ctx.set(dut.ptop, ptop)
            ctx.set(dut.last, last)
            band_clears, started = [], False
            for _ in range(40 * w * (last + 1) + 40):
                st, rd = rng.random() < stall_p, rng.random() < ready_p
                if not stall_on_transfer and ctx.get(dut.fb.valid) and rd:
                    st = False
                ctx.set(dut.pix, mp.out)
                ctx.set(dut.stall, st)
                ctx.set(dut.fb.ready, rd)
                idle = ctx.get(dut.idle)
                if started and idle:
                    assert len(beats) == (top + last + 1) * w, "idle before the band went out"
                    break
                go = idle and not started
                ctx.set(dut.go, go)
                started |= go
                v = ctx.get(dut.fb.valid)
                beat = tuple(ctx.get(getattr(dut.fb.payload, f)) for f in FIELDS)
                axi.cycle(n, v, rd, beat)
                if v and rd:
                    beats.append(beat)
                a, fw = ctx.get(dut.addr), ctx.get(dut.fw_en)
                writes = []
                if fw:
                    assert not st, f"flag clear while stall is high (cycle {n})"
                    assert ctx.get(dut.fw_addr) == a, "the clear is not the pixel read"
                    band_clears.append(a)
                    writes = [(a, 0)]
                mp.edge(a, en=ctx.get(dut.en))
                mf.edge(a, writes)
                await ctx.tick()
                n += 1
            else:
                raise AssertionError(f"band at row {top} not written out")
            ctx.set(dut.go, 0)
            want = [phys_addr(geo, x, dy, ptop) for dy in range(last + 1) for x in range(w)]
            assert band_clears == want, f"band at row {top}: clears / reads out of order"
            clears.append(band_clears)
        cleared = {a for c in clears for a in c}
        assert all(mf.words[a] == 0 for a in cleared)

    run_bench(dut, bench)
    want = [(frame[y][x] & 0xFFFFFF, int(y == 0 and x == 0), int(x == w - 1), base + y * w + x)
            for y in range(h) for x in range(w)]
    assert len(beats) == len(want)
    for k, (g, e) in enumerate(zip(beats, want)):
        assert g == e, f"beat {k} (y={k // w}, x={k % w}): {g} != {e}"
    return bands


@pytest.mark.parametrize("seed", range(2))
def test_frame_of_bands(seed):
    """Several bands, the physical rows wrapping (R = 5), random back-pressure and
    stall (kept low in the cycles a beat is transferred)."""
    bands = _run(13, 12, 4, 1000, seed, stall_on_transfer=False)
    assert len(bands) >= 3 and any(ptop + last >= 5 for _, ptop, last in bands)


def test_two_bands_no_pressure():
    _run(9, 5, 2, 0, 3, ready_p=1.0, stall_p=0.0)


def test_heavy_pressure_odd_sizes():
    _run(7, 11, 3, 77, 4, ready_p=0.3, stall_p=0.5, stall_on_transfer=False)


def test_one_row_bands():
    """``s_y = 1``: bands of two rows, one row out per band."""
    _run(6, 5, 1, 12345, 5, stall_on_transfer=False)


def test_stall_in_a_transfer_cycle():
    """``m_fb`` always ready, one stall pulse while beats are going out: every beat
    must still go out once (a beat transferred in a stall cycle once went out twice)."""
    _run(9, 5, 2, 0, 3, ready_p=1.0, stall_p=0.05)


@pytest.mark.parametrize("seed", range(2))
def test_frame_of_bands_random_stall(seed):
    _run(13, 12, 4, 1000, seed)


def test_stray_returns_during_output_at_the_unit_ports():
    """The same defect at the unit's ports: never-requested returns (``x >= W``, counted
    errors) arriving while a band is written out with ``m_fb`` always ready; the frame
    simulation must see every m_fb address once, in raster order."""
    import numpy as np
    from hdl import InterpUnit
    from sim.amaranth_frame import simulate_frame
    w, h = 20, 9
    unit = InterpUnit(w, h, 5, 40, "average", step_y=4)
    frame = np.full((h, w), 0x202020, dtype=np.uint32)
    strays = [(c, 0, 25, 0x777777) for c in range(20, 600, 7)]
    run = simulate_frame(unit, frame, latency=3, reorder=False, seed=1, inject=strays,
                         fb_rate=1.0)
    assert run.fb_writes == w * h and run.stats["stat_errors"] == len(strays)

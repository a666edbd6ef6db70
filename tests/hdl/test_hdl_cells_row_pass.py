"""RowPass (:mod:`hdl.cells.row_pass`) on its own, in the Amaranth simulator, with the
band buffer and the request flags modelled in the testbench (synchronous read, both
at the address the pass presents; the band buffer two stages deep).

On a row with random traced pixels (``x = 0`` and ``W - 1`` always traced) the jobs
must be exactly the spans between consecutive traced pixels with a pixel inside, in
order, as ``row`` jobs on that band row with the traced ends' colours (the ID bits
above the colour dropped), under random job back-pressure (AXI rule on ``job``).
"""

import random

import pytest

from cells_bench import SyncMemory, StableCheck, build, phys_addr, run_bench
from hdl.cells.row_pass import RowPass

FIELDS = ("x0", "x1", "dy0", "dy1", "row", "a", "b", "c", "d")


def _want(row_pix, traced, dy):
    xs = [x for x, t in enumerate(traced) if t]
    return [(xa, xb, dy, dy, 1, row_pix[xa] & 0xFFFFFF, row_pix[xb] & 0xFFFFFF,
             row_pix[xa] & 0xFFFFFF, row_pix[xb] & 0xFFFFFF)
            for xa, xb in zip(xs, xs[1:]) if xb - xa > 1]


def _run(w, sy, passes, seed, ready_p=0.6):
    """``passes``: list of ``(dy, ptop, density)``; every pass on the same modelled
    memories (random pixels with ID bits, random flags on every other row)."""
    rng = random.Random(seed)
    p, cells, geo = build(w, 12, 4, sy, eps=10, id_bits=3)
    dut = RowPass(geo)
    pix = [rng.randrange(1 << 27) for _ in range(geo.depth)]
    req = [int(rng.random() < 0.5) for _ in range(geo.depth)]
    wants, gots, rows = [], [], []
    for dy, ptop, dens in passes:
        traced = [1] + [int(rng.random() < dens) for _ in range(w - 2)] + [1] if w > 1 else [1]
        addr = [phys_addr(geo, x, dy, ptop) for x in range(w)]
        rows.append(list(zip(addr, traced)))
        wants.append(_want([pix[a] for a in addr], traced, dy))

    async def bench(ctx):
        mp, mf = SyncMemory(pix, stages=2), SyncMemory(req)   # the band buffer: two stages
        axi, n = StableCheck("job"), 0
        for (dy, ptop, _), row in zip(passes, rows):
            got = []
            for a, t in row:                         # this pass's row of flags
                mf.words[a] = t
            ctx.set(dut.ptop, ptop)
            ctx.set(dut.dy, dy)
            started = False
            for _ in range(20 * w + 40):
                rd = rng.random() < ready_p
                ctx.set(dut.pix, mp.out)
                ctx.set(dut.req, mf.out)
                ctx.set(dut.job.ready, rd)
                idle = ctx.get(dut.idle)
                if started and idle:
                    break
                go = idle and not started
                ctx.set(dut.go, go)
                started |= go
                v = ctx.get(dut.job.valid)
                job = tuple(ctx.get(getattr(dut.job.payload, f)) for f in FIELDS)
                axi.cycle(n, v, rd, job)
                if v and rd:
                    got.append(job)
                a = ctx.get(dut.addr)
                en = ctx.get(dut.en)
                mp.edge(a, en=en)
                mf.edge(a, en=en)
                await ctx.tick()
                n += 1
            else:
                raise AssertionError(f"pass over row {dy} did not end")
            ctx.set(dut.go, 0)
            gots.append(got)

    run_bench(dut, bench)
    for (dy, ptop, _), want, got in zip(passes, wants, gots):
        assert got == want, f"row {dy} (ptop {ptop}): jobs {got} != spans {want}"
    return wants


@pytest.mark.parametrize("seed", range(3))
def test_random_rows(seed):
    rng = random.Random(seed)
    sy = 5
    passes = [(rng.randrange(sy + 1), rng.randrange(sy + 1), rng.choice([0.1, 0.3, 0.6]))
              for _ in range(6)]
    wants = _run(23, sy, passes, seed)
    assert any(wants) and any(len(w) > 2 for w in wants)


def test_extremes():
    """Only the row's ends traced (one job over the whole row), every pixel traced
    (no job), the row wrapping to physical row 0; and without back-pressure."""
    sy = 3
    passes = [(0, 0, 0.0), (3, 2, 1.0), (3, 3, 0.0), (1, 3, 0.5)]
    wants = _run(29, sy, passes, 4, ready_p=0.5)
    assert len(wants[0]) == 1 and wants[0][0][:2] == (0, 28) and wants[1] == []
    _run(29, sy, passes, 5, ready_p=1.0)


@pytest.mark.parametrize("w", [2, 3, 4])
def test_narrow_rows(w):
    _run(w, 2, [(dy, 1, 0.5) for dy in range(3)] * 2, w)

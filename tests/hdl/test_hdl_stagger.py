"""The staggered grid (``stagger = 1``): each changed part and the whole unit against golden.

Row ``y``'s grid is ``golden.refine.row_grid(W, s, y, 1)``; a grid pixel's index is
its position in that grid. Whole frames run with random latency, reordering and
frame-buffer back-pressure (:func:`test_hdl_top.check_frame`, which compares the
frame, the ray set and the ``stat_*`` counters with ``golden.interpolate`` at the
unit's ``stagger``).
"""

import random

import numpy as np
import pytest
from amaranth.sim import Simulator

import golden
from golden.refine import row_grid
from conftest import run_sim
from hdl import InterpUnit
from hdl.grid_issuer import GridIssuer
from hdl.params import UnitParams
from hdl.return_router import ReturnRouter
from hdl.row_launcher import RowLauncher
from hdl.stagger import (StaggerGridMap, offset_width, residue_reciprocal, row_offset,
                         row_offsets, stagger_grid_points)
from test_hdl_top import _scene_rows, adversarial_frame, check_frame


# ---------------------------------------------------------------- parameters and geometry


@pytest.mark.parametrize("bad", [2, -1, True, "1", 1.0, None])
def test_bad_stagger_values_name_the_allowed_ones(bad):
    with pytest.raises(ValueError, match=r"stagger must be 0 or 1 \(allowed values 0, 1\)"):
        UnitParams(24, 6, 5, 8, stagger=bad)
    with pytest.raises(ValueError, match="stagger"):
        InterpUnit(24, 6, 5, 8, stagger=bad)


@pytest.mark.parametrize("w,h,s,staggered", [
    (24, 6, 5, True), (24, 1, 5, False), (24, 6, 2, False), (24, 6, 1, False),
    (2, 6, 5, False), (3, 6, 5, True), (1, 9, 7, False), (64, 2, 6, True)])
def test_staggered_only_where_a_row_grid_differs(w, h, s, staggered):
    p = UnitParams(w, h, s, 8, stagger=1)
    assert p.staggered == staggered
    grids = [row_grid(w, s, y, 1).tolist() for y in range(h)]
    assert staggered == any(g != p.grid for g in grids)
    assert p.ngrid == max(len(g) for g in grids)
    assert not UnitParams(w, h, s, 8).staggered


@pytest.mark.parametrize("w", [1, 2, 3, 4, 7, 23, 64, 100])
@pytest.mark.parametrize("s", [1, 2, 3, 4, 5, 6, 8, 13])
def test_grid_points_and_offsets_like_golden(w, s):
    for y in range(2 * s + 1):
        assert row_offset(s, y) == ((s // 2 + 1) * y) % s
        assert stagger_grid_points(w, s, row_offset(s, y)) == row_grid(w, s, y, 1).tolist()
    assert row_offsets(s, 2 * s) == sorted({row_offset(s, y) for y in range(2 * s)})


@pytest.mark.parametrize("s,limit", [(3, 200), (5, 1029), (7, 1000), (6, 64), (64, 8256)])
def test_residue_reciprocal_gives_quotient_and_residue(s, limit):
    mult, shift, thr = residue_reciprocal(s, limit)
    for x in range(limit):
        f = (x * mult) % (1 << shift)
        assert (x * mult) >> shift == x // s
        assert [r for r in range(s) if thr[r] <= f < thr[r + 1]] == [x % s]


# ---------------------------------------------------------------- the grid map


@pytest.mark.parametrize("width,step", [(23, 5), (3, 5), (64, 8), (40, 6), (1024, 5), (17, 3)])
def test_stagger_grid_map_classifies_every_column_of_every_offset(width, step):
    xw = max(1, (width - 1).bit_length())
    ng = max(len(stagger_grid_points(width, step, o)) for o in range(step))
    kw = max(1, (ng - 1).bit_length())
    dut = StaggerGridMap(width, step, xw, kw)
    xs = range(1 << xw) if width <= 100 else list(range(0, 1 << xw, 3)) + [width - 1, width - 2]
    bad = []

    async def bench(ctx):
        for o in range(step):
            index = {x: k for k, x in enumerate(stagger_grid_points(width, step, o))}
            for x in xs:
                ctx.set(dut.x, x)
                await ctx.tick()
                ctx.set(dut.x, (x * 7 + 3) % (1 << xw))   # the next x must not matter
                ctx.set(dut.o, o)
                g = ctx.get(dut.is_grid)
                k = ctx.get(dut.k) + ctx.get(dut.k_inc)
                if ctx.get(dut.in_range) != (x < width) or g != (x in index) \
                        or (g and k != index[x]):
                    bad.append((o, x))

    sim = Simulator(dut)
    sim.add_clock(1e-8)
    sim.add_testbench(bench)
    sim.run()
    assert not bad, bad[:10]


# ---------------------------------------------------------------- grid issuer


@pytest.mark.parametrize("w,h,s,rows", [(23, 7, 5, 2), (3, 6, 5, 4), (30, 9, 8, 4), (13, 5, 6, 2)])
def test_issuer_offers_each_rows_staggered_grid_and_its_offset(w, h, s, rows):
    p = UnitParams(w, h, s, 8, rows=rows, stagger=1)
    dut = GridIssuer(p)
    rng = random.Random(w)
    got, offsets = [], {}
    ow = offset_width(s)

    async def bench(ctx):
        ctx.set(dut.run, 1)
        drain = 0
        for cyc in range(40 * h * w // s + 200):
            if cyc % 37 == 36:
                drain = min(h, drain + 1)
            ctx.set(dut.y_drain, drain)
            ready = rng.random() < 0.7
            ctx.set(dut.grid.ready, ready)
            if ctx.get(dut.grid.valid) and ready:
                y, x = ctx.get(dut.grid.payload.y), ctx.get(dut.grid.payload.x)
                assert y < drain + rows
                got.append((y, x))
            await ctx.tick()
            table = ctx.get(dut.offsets)
            for y in {y for y, _ in got}:     # each issued row's slot holds its offset ...
                if y + rows > max(y for y, _ in got):   # ... until the slot is reused
                    offsets[y] = (table >> (ow * (y % rows))) & ((1 << ow) - 1)

    run_sim(dut, bench)
    assert got == [(y, int(x)) for y in range(h) for x in row_grid(w, s, y, 1)]
    assert offsets == {y: row_offset(s, y) for y in range(h)}


# ---------------------------------------------------------------- row launcher


@pytest.mark.parametrize("w,h,s", [(23, 7, 5), (4, 8, 7), (31, 9, 8)])
def test_launcher_walks_each_rows_staggered_grid(w, h, s):
    p = UnitParams(w, h, s, 8, rows=2, stagger=1)
    frame = np.random.default_rng(w).integers(0, 1 << 24, (h, w))
    dut = RowLauncher(p)
    rng = random.Random(s)
    grids = [row_grid(w, s, y, 1).tolist() for y in range(h)]
    segs = []
    want = [(y, g[k], g[k + 1], int(frame[y, g[k]]), int(frame[y, g[k + 1]]))
            for y, g in enumerate(grids) for k in range(len(g) - 1)]

    async def bench(ctx):
        for pair in range(0, h, 2):           # rows 2i, 2i+1 (both slots), interleaved
            rets = [(y, k) for y in (pair, pair + 1) if y < h for k in range(len(grids[y]))]
            rng.shuffle(rets)
            done = len([sg for sg in want if sg[0] < min(h, pair + 2)])
            for cyc in range(400):
                if rets and cyc % 2 == 0:
                    y, k = rets.pop(0)
                    ctx.set(dut.grid.valid, 1)
                    ctx.set(dut.grid.payload, {"k": k, "slot": y % 2,
                                               "data": int(frame[y, grids[y][k]])})
                else:
                    ctx.set(dut.grid.valid, 0)
                ready = rng.random() < 0.7
                ctx.set(dut.seg.ready, ready)
                if ctx.get(dut.seg.valid) and ready:
                    sg = dut.seg.payload
                    segs.append((ctx.get(sg.y), ctx.get(sg.x0), ctx.get(sg.x1),
                                 ctx.get(sg.a), ctx.get(sg.b)))
                await ctx.tick()
                if not rets and len(segs) == done:
                    break
            # no segment of a row before all of its grid pixels have returned
            assert len(segs) == done, (pair, len(segs), done)

    run_sim(dut, bench)
    assert segs == want


# ---------------------------------------------------------------- return router


def _route_staggered(p, y, rets, cycles=60):
    """Issue row ``y``'s staggered grid (rows below ``y`` done), offset table set; offer
    ``rets`` {cycle: x} of row ``y``; log grid returns (k, data), traced x and errors."""
    grid = row_grid(p.width, p.step, y, 1).tolist()
    ow = offset_width(p.step)
    dut = ReturnRouter(p)
    log = {"grid": [], "traced": [], "err": []}
    table = sum(row_offset(p.step, r) << (ow * (r % p.rows)) for r in range(y - p.rows + 1, y + 1)
                if r >= 0)

    async def bench(ctx):
        ctx.set(dut.pix_pad_ok, 1)
        ctx.set(dut.offsets, table)
        ctx.set(dut.y_drain, max(0, y - p.rows + 1))
        for cyc in range(cycles):
            k = min(cyc, len(grid))
            last = k == len(grid)
            ctx.set(dut.pos, {"y": y + 1 if last else y, "x": 0 if last else grid[k], "k": k})
            ctx.set(dut.issue, not last)
            x = rets.get(cyc)
            ctx.set(dut.pix.valid, x is not None)
            if x is not None:
                ctx.set(dut.pix.payload, {"y": y, "x": x, "data": 1000 + x})
            if ctx.get(dut.grid.valid):
                g = dut.grid.payload
                log["grid"].append((ctx.get(g.slot), ctx.get(g.k), ctx.get(g.data)))
            if ctx.get(dut.traced.valid):
                log["traced"].append(ctx.get(dut.traced.payload.x))
            if ctx.get(dut.err):
                log["err"].append(cyc - 2)
            await ctx.tick()

    run_sim(dut, bench)
    return log, grid


def test_router_first_column_and_offset_column_kept_apart():
    """Row 2 of W=23, s=5 has offset 1: grid 0 1 6 11 16 21 22; 0 >> 2 == 1 >> 2 and
    21 >> 2 == 22 >> 2, so pixel 0 (and W-1) keep their own returned flags."""
    p = UnitParams(23, 7, 5, 8, rows=4, stagger=1)
    assert row_offset(5, 2) == 1
    rets = {20: 1, 21: 0, 22: 1, 23: 0, 24: 2, 25: 5, 26: 22, 27: 21, 28: 22, 29: 16, 31: 11,
            33: 6, 35: 6}
    log, grid = _route_staggered(p, 2, rets)
    assert grid == [0, 1, 6, 11, 16, 21, 22]
    assert log["grid"] == [(2, grid.index(x), 1000 + x) for x in (1, 0, 22, 21, 16, 11, 6)]
    assert log["traced"] == [1, 0, 22, 21, 16, 11, 6]
    # duplicates of 1 and 0, non-grid 2 and 5 (5 is row 0's grid), duplicates of 22 and 6
    assert log["err"] == [22, 23, 24, 25, 28, 35]


@pytest.mark.parametrize("y", range(5))
def test_router_every_offset_maps_to_the_grid_index(y):
    p = UnitParams(23, 7, 5, 8, rows=4, stagger=1)
    grid = row_grid(23, 5, y, 1).tolist()
    order = grid[::-1]
    log, _ = _route_staggered(p, y, {20 + 2 * i: x for i, x in enumerate(order)})
    assert log["grid"] == [(y % 4, grid.index(x), 1000 + x) for x in order]
    assert log["err"] == []


# ---------------------------------------------------------------- whole unit


CONFIGS = [
    # (W, H, s, eps, fill, unit kwargs): offsets 0..s-1 all reached when H >= s
    (24, 6, 5, 8, "linear", {}),
    (23, 7, 5, 8, "average", {"rows": 2}),          # W - 1 not on any row's grid
    (3, 6, 5, 8, "linear", {}),                      # W < s
    (4, 9, 7, 0, "linear", {}),                      # W < s, eps 0 (everything traced)
    (37, 9, 8, None, "linear", {"lanes": 1}),        # eps port; offsets 0, 5, 2, 7, 4, 1, 6, 3
    (40, 6, 6, 30, "average", {"pending": 3}),       # offsets 0, 4, 2 only (gcd 2); minimal pending
    (29, 4, 3, 20, "linear", {"fill_fifo": 2}),
    (24, 1, 5, 8, "linear", {}),                     # H = 1: the plain unit
    (33, 5, 16, 64, "linear", {"rows": 2}),
]


@pytest.mark.parametrize("cfg", CONFIGS, ids=lambda c: f"{c[0]}x{c[1]}s{c[2]}e{c[3]}{c[4][0]}")
def test_staggered_frames_match_golden(cfg):
    w, h, s, eps, fill, kw = cfg
    unit = InterpUnit(w, h, s, eps, fill, stagger=1, **kw)
    run = check_frame(unit, adversarial_frame(w, h, seed=w + 1),
                      eps_value=20 if eps is None else None, latency=(0, 40), fb_rate=0.7,
                      seed=w + h)
    assert run.stats["stat_errors"] == 0


def test_staggered_long_latency_slow_tracer_in_order():
    unit = InterpUnit(31, 6, 5, 12, "linear", stagger=1, pending=2, rows=2)
    frame = np.random.default_rng(8).integers(0, 1 << 24, (6, 31)).astype(np.uint32)
    check_frame(unit, frame, latency=(0, 200), ray_rate=0.5, fb_rate=0.4, seed=3)
    check_frame(unit, frame, latency=9, reorder=False, seed=1)


@pytest.mark.parametrize("scene,w,h,s,eps", [("cornell", 40, 6, 5, 8), ("spheres", 36, 5, 4, 16)])
def test_staggered_real_scene_rows(scene, w, h, s, eps):
    check_frame(InterpUnit(w, h, s, eps, "linear", stagger=1), _scene_rows(scene, w, h),
                latency=(0, 64), fb_rate=0.8, seed=s)


def test_stagger_changes_the_ray_set():
    """The check above compares with golden at the unit's stagger; make sure that differs."""
    frame = adversarial_frame(24, 6, seed=25)
    plain = golden.interpolate(frame, golden.Params(width=24, height=6, step=5, eps=8,
                                                    fill="linear"))
    run = check_frame(InterpUnit(24, 6, 5, 8, "linear", stagger=1), frame, latency=(0, 8),
                      seed=2)
    assert not np.array_equal(run.traced, plain.traced)

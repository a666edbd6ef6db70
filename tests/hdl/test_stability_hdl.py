"""Extreme cases and robustness of :class:`hdl.InterpUnit` in the Amaranth simulator (issue 7).

Reuses the owners' whole-frame harness (:func:`sim.amaranth_frame.simulate_frame`,
which checks the AXI4-Stream rules, raster order, ``tuser``/``tlast`` and
``m_fb_addr`` of every write) and ``check_frame`` of ``tests/hdl/test_hdl_top.py``
(ray set and frame bit-exact against the golden model, statistics). Only what
those tests do not already cover is here: the step at and beyond ``W``,
``eps = 0`` / ``256`` stated as their own properties, the alternating-pixel
worst case, saturated linear ramps, a reset in every cycle of a frame,
``start`` held high for a whole frame, and never-requested returns at any time.
"""

import numpy as np
import pytest

import golden
from conftest import pack
from hdl import InterpUnit
from sim.amaranth_frame import simulate_frame
from test_hdl_top import adversarial_frame, check_frame

WHITE, BLACK = 0xFFFFFF, 0x000000


def _noise(h, w, seed):
    return np.random.default_rng(seed).integers(0, 1 << 24, (h, w)).astype(np.uint32)


# ------------------------------------------------------------- sizes and steps


@pytest.mark.parametrize("s", [8, 9, 10, 64])
def test_step_at_and_beyond_the_width(s):
    """W = 9: s = W-1, W, W+1, 64 all give the grid {0, 8}; noise refines to every pixel."""
    frame = _noise(3, 9, s)
    frame[1] = 0x445566
    run = check_frame(InterpUnit(9, 3, s, 24, "linear"), frame, latency=(0, 6), fb_rate=0.7,
                      seed=s)
    assert run.traced[1].tolist() == [True] + [False] * 7 + [True]


def test_one_by_one_frame():
    frame = np.array([[0xABCDEF]], dtype=np.uint32)
    run = check_frame(InterpUnit(1, 1, 1, 0, "average"), frame, latency=(0, 3), fb_rate=0.5)
    assert run.requests == [(0, 0)] and run.frame[0, 0] == 0xABCDEF


@pytest.mark.parametrize("fill", ["average", "linear"])
def test_eps_zero_writes_the_reference_frame_bit_for_bit(fill):
    """eps = 0: nothing is OK, every pixel is requested once and written as traced."""
    W, H = 23, 4
    frame = adversarial_frame(W, H, seed=11)
    run = check_frame(InterpUnit(W, H, 6, 0, fill), frame, latency=(0, 30), fb_rate=0.6, seed=3)
    assert sorted(run.requests) == [(y, x) for y in range(H) for x in range(W)]
    assert np.array_equal(run.frame, frame)
    assert run.stats["stat_ok_segments"] == 0


@pytest.mark.parametrize("fill", ["average", "linear"])
def test_eps_256_requests_only_the_grid(fill):
    """eps = 256: everything is OK, the rays are exactly the grid of every row."""
    W, H, s = 23, 4, 6
    frame = _noise(H, W, 7)
    run = check_frame(InterpUnit(W, H, s, 256, fill), frame, latency=(0, 30), fb_rate=0.6, seed=4)
    grid = golden.grid_positions(W, s).tolist()           # 0, 6, 12, 18, 22
    assert sorted(run.requests) == [(y, x) for y in range(H) for x in grid]
    assert run.stats["stat_failed_tests"] == 0


@pytest.mark.parametrize("s", [2, 3, 5, 8])
def test_alternating_pixels_worst_case(s):
    """Black/white every pixel: the refinement's worst case; at most W rays a row."""
    W, H = 33, 3
    x = np.arange(W)
    frame = np.tile(np.where(x % 2 == 0, WHITE, BLACK).astype(np.uint32), (H, 1))
    frame[1] = np.where(x % 2 == 0, BLACK, WHITE)
    run = check_frame(InterpUnit(W, H, s, 100, "linear", pending=max(1, s // 2)), frame,
                      latency=(0, 40), fb_rate=0.8, seed=s)
    assert (run.traced.sum(axis=1) <= W).all()
    assert run.stats["stat_rays"] == len(run.requests) <= W * H


def test_saturated_ramps_linear_fill():
    """Ramps clipped at 0 and 255 and full-range steps, linear fill, all OK."""
    W, H = 60, 3
    x = np.arange(W)
    up = np.clip(x * 9 - 100, 0, 255)
    frame = np.stack([pack(up, 255 - up, np.full(W, 255)),
                      pack(np.where(x < 30, 0, 255), np.where(x < 30, 255, 0), up),
                      pack(np.full(W, 255), up, np.full(W, 0))]).astype(np.uint32)
    for eps in (64, 256):
        run = check_frame(InterpUnit(W, H, 16, eps, "linear"), frame, latency=(0, 10), seed=eps)
        out = run.frame
        assert ((out >> 16) & 255)[2].min() == 255 and (out & 255)[0].min() == 255


# ------------------------------------------------------------- reset and start


def _partial_frame_then_reset(k, frame, seen):
    """``before_start`` hook: start a frame, run it ``k`` cycles with a 2-cycle tracer
    and a ready frame buffer, pulse ``rst`` once, then record the outputs."""
    async def hook(ctx, dut, rst):
        xw = dut.params.xw
        ctx.set(dut.start, 1)
        await ctx.tick()
        ctx.set(dut.start, 0)
        ctx.set(dut.m_ray_tready, 1)
        ctx.set(dut.m_fb_tready, 1)
        queue = []
        for cyc in range(k):
            if ctx.get(dut.m_ray_tvalid):
                queue.append((cyc + 2, ctx.get(dut.m_ray_tdata)))
            if queue and queue[0][0] <= cyc:
                d = queue.pop(0)[1]
                ctx.set(dut.s_pix_tvalid, 1)
                ctx.set(dut.s_pix_tuser, d)
                ctx.set(dut.s_pix_tdata, int(frame[d >> xw, d & ((1 << xw) - 1)]))
            else:
                ctx.set(dut.s_pix_tvalid, 0)
            await ctx.tick()
            seen.setdefault("busy", []).append(ctx.get(dut.busy))
        ctx.set(dut.s_pix_tvalid, 0)
        ctx.set(rst, 1)
        await ctx.tick()
        ctx.set(rst, 0)
        seen["after"] = tuple(ctx.get(getattr(dut, n)) for n in (
            "busy", "done", "m_ray_tvalid", "m_fb_tvalid", "error", "stat_errors"))
    return hook


def test_reset_in_every_cycle_of_a_frame():
    """A reset at each cycle of a frame (idle, grid issue, launch, refinement,
    fill, drain, the done pulse and after) returns the unit to idle with no output,
    and the next frame is exact."""
    W, H = 8, 2
    frame = adversarial_frame(W, H, seed=5)
    clean = adversarial_frame(W, H, seed=2)
    unit = InterpUnit(W, H, 3, 10, "average", rows=2, pending=2, fill_fifo=2)
    ref_cycles = simulate_frame(unit, frame, latency=2, reorder=False).done_cycle
    assert ref_cycles > 20
    states = set()
    for k in range(ref_cycles + 3):
        seen = {}
        check_frame(unit, clean, before_start=_partial_frame_then_reset(k, frame, seen),
                    latency=(0, 4), fb_rate=0.8, seed=k)
        assert seen["after"] == (0, 0, 0, 0, 0, 0), k
        states.add(tuple(seen.get("busy", [])[-1:]))
    assert states == {(), (0,), (1,)}        # reset while idle (k = 0, after done) and busy


def test_start_held_high_for_the_whole_frame_is_ignored_while_busy():
    """``start`` high in every cycle from the accepted one until just before ``done``:
    the run is the one without it, cycle for cycle (same requests, same done cycle)."""
    unit = InterpUnit(20, 3, 4, 12, "linear")
    frame = adversarial_frame(20, 3, seed=9)
    quiet = check_frame(unit, frame, latency=(0, 15), fb_rate=0.7, seed=6)
    held = check_frame(unit, frame, latency=(0, 15), fb_rate=0.7, seed=6,
                       extra_starts=range(0, quiet.done_cycle - 1))
    assert quiet.done_cycle > 60
    assert held.done_cycle == quiet.done_cycle and held.requests == quiet.requests


def test_return_in_the_start_cycle_is_counted():
    """A stray return transferred (s_pix_tready is 1) in the very cycle ``start`` is
    accepted was never requested by the new frame: it must be counted and flag error."""
    W, H = 8, 2
    frame = adversarial_frame(W, H, seed=1)
    unit = InterpUnit(W, H, 3, 10, "average")

    async def stray_with_start(ctx, dut, rst):
        ctx.set(dut.s_pix_tvalid, 1)
        ctx.set(dut.s_pix_tuser, 5)         # tag (0, 5): nobody asked for it
        ctx.set(dut.s_pix_tdata, 0x777777)
        ctx.set(dut.start, 1)
        await ctx.tick()                    # start accepted with the return on s_pix
        ctx.set(dut.start, 0)
        ctx.set(dut.s_pix_tvalid, 0)
        await ctx.tick()
        await ctx.tick()
        seen["after"] = (ctx.get(dut.error), ctx.get(dut.stat_errors))

    seen = {}
    # the harness starts its own frame after the hook: the hook's frame is reset first
    check_frame(unit, frame, before_start=_then_reset(stray_with_start), latency=(0, 3))
    assert seen["after"] == (1, 1)


def _then_reset(hook):
    """Run ``hook`` and then a one-cycle reset (so the harness' own frame starts clean)."""
    async def run(ctx, dut, rst):
        await hook(ctx, dut, rst)
        ctx.set(rst, 1)
        await ctx.tick()
        ctx.set(rst, 0)
    return run


# ------------------------------------------------------------- never-requested returns


def test_never_requested_returns_at_any_time_are_counted_and_dropped():
    """Returns of pixels the frame never requests (interior pixels of OK segments),
    outside the frame (x >= W) and with non-zero tuser padding, injected all through
    the frame: each one is counted, the sticky error is set, the frame is exact."""
    W, H, s, eps = 13, 4, 4, 40
    frame = np.full((H, W), 0x303030, dtype=np.uint32)
    frame[:, 8] = 0xFFFFFF                  # grid pixel 8 differs: (4, 8), (8, 12) refine
    ref = golden.interpolate(frame, golden.Params(W, H, s, eps, "average"))
    never = [(y, x) for y in range(H) for x in range(W) if not ref.traced[y, x]]
    assert len(never) >= 20
    unit = InterpUnit(W, H, s, eps, "average")
    pad_y = 1 << unit.params.yw                 # y bits beyond YW land in the padding
    assert unit.params.coord_bytes_width > unit.params.xw + unit.params.yw
    strays = [(c, y, x) for c, (y, x) in zip(range(0, 75, 3), never)]
    strays += [(5, 0, 13), (37, 2, 15), (40, pad_y, 1), (61, pad_y | 3, 0)]
    run = check_frame(unit, frame, latency=(0, 20), fb_rate=0.7, seed=8, inject=strays)
    assert run.done_cycle > max(c for c, _, _ in strays)          # injected during the frame
    assert run.stats["stat_errors"] == len(strays)
    assert run.stats["error"] == 1
    assert run.stats["stat_failed_tests"] >= 2 * H          # the refinement did run


def test_stray_return_of_a_tag_still_on_offer_is_an_error():
    """A return carrying the tag of a request that is on offer on m_ray but not yet
    transferred (m_ray_tready low) was never requested: CONTRACT 4 wants it counted and
    dropped, and the frame to complete exactly once the real request is answered."""
    W, H, s = 8, 2, 3
    frame = adversarial_frame(W, H, seed=4)
    unit = InterpUnit(W, H, s, 10, "average", rows=2, pending=2, fill_fifo=2)
    ref = golden.interpolate(frame, golden.Params(W, H, s, 10, "average"))
    from amaranth.sim import Simulator
    from amaranth import Module, ClockDomain
    m = Module()
    m.domains.sync = ClockDomain("sync")
    m.submodules.unit = unit
    out = {}

    async def bench(ctx):
        xw = unit.params.xw
        ctx.set(unit.start, 1)
        await ctx.tick()
        ctx.set(unit.start, 0)
        for _ in range(8):                       # m_ray_tready is low: the first request waits
            await ctx.tick()
            if ctx.get(unit.m_ray_tvalid):
                break
        assert ctx.get(unit.m_ray_tvalid) and ctx.get(unit.m_ray_tdata) == 0  # (0, 0) on offer
        ctx.set(unit.s_pix_tvalid, 1)            # the stray: tag (0, 0), a wrong colour
        ctx.set(unit.s_pix_tuser, 0)
        ctx.set(unit.s_pix_tdata, 0x123456)
        await ctx.tick()
        ctx.set(unit.s_pix_tvalid, 0)
        ctx.set(unit.m_fb_tready, 1)
        ctx.set(unit.m_ray_tready, 1)
        queue, pixels = [], []
        for _ in range(400):
            if ctx.get(unit.m_ray_tvalid):
                queue.append(ctx.get(unit.m_ray_tdata))
            if ctx.get(unit.m_fb_tvalid):
                pixels.append(ctx.get(unit.m_fb_tdata))
            if queue:
                d = queue.pop(0)
                ctx.set(unit.s_pix_tvalid, 1)
                ctx.set(unit.s_pix_tuser, d)
                ctx.set(unit.s_pix_tdata, int(frame[d >> xw, d & ((1 << xw) - 1)]))
            else:
                ctx.set(unit.s_pix_tvalid, 0)
            await ctx.tick()
            if ctx.get(unit.done):
                break
        out.update(pixels=pixels, errors=ctx.get(unit.stat_errors))

    sim = Simulator(m)
    sim.add_clock(1e-8)
    sim.add_testbench(bench)
    sim.run()
    assert out["errors"] == 1
    assert out["pixels"] == ref.frame.ravel().tolist()


def test_cycle_bench_names_the_scenes_on_an_unknown_one(capsys):
    from sim.cycle_bench import main, scene_names
    with pytest.raises(SystemExit) as exc:
        main(["--scene", "nope", "--sizes", "8x2", "--latencies", "0"])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert "error:" in err and "nope" in err
    assert all(name in err for name in scene_names())
    with pytest.raises(SystemExit):
        main(["--help"])
    out = capsys.readouterr().out
    assert all(name in out for name in scene_names())

"""The refine2d unit (``InterpUnit(step_y=N)``, :mod:`hdl.cells`) on whole frames against
the golden model's ``refine2d`` (Amaranth simulation).

Every run uses random tracer latency, out-of-order returns and random frame-buffer
back-pressure unless stated; :func:`sim.amaranth_frame.simulate_frame` also checks the
AXI4-Stream rules, raster order, ``tuser``/``tlast`` and ``m_fb_addr`` of every write,
and :func:`test_hdl_top.check_against_golden` the frame, the ray set (each pixel once)
and the counters (OK and failed cells).
"""

import numpy as np
import pytest

import golden
from hdl import InterpUnit
from test_hdl_top import adversarial_frame, check_against_golden, _scene_rows


def blocky_frame(width, height, seed=0, block=4, noise=3):
    """Flat blocks of random colour with a little noise: cells that pass, cells that
    fail at every depth, and shared cut points between neighbouring cells."""
    rng = np.random.default_rng(seed)
    base = rng.integers(0, 256, (height // block + 2, width // block + 2, 3))
    img = np.kron(base, np.ones((block, block, 1)))[:height, :width].astype(np.int64)
    img = np.clip(img + rng.integers(0, noise, img.shape), 0, 255)
    return (img[..., 0] << 16 | img[..., 1] << 8 | img[..., 2]).astype(np.uint32)


CONFIGS = [
    # (W, H, s, s_y, eps, fill)
    (24, 10, 4, 4, 20, "linear"),
    (24, 10, 4, 4, 20, "average"),
    (37, 13, 5, 3, 12, "linear"),        # W, H not multiples of the steps
    (37, 13, 5, 8, 12, "average"),
    (33, 17, 7, 16, 30, "linear"),       # the largest s_y
    (16, 9, 8, 8, 0, "linear"),          # eps 0: every cell fails, every pixel traced
    (16, 9, 8, 8, 256, "linear"),        # eps 256: every cell passes
    (20, 12, 3, 1, 16, "linear"),        # s_y = 1: bands of two rows
    (18, 11, 1, 5, 16, "linear"),        # s = 1: cells one pixel wide
    (40, 9, 16, 2, 24, "linear"),
]


@pytest.mark.parametrize("cfg", CONFIGS, ids=lambda c: "{}x{}s{}sy{}e{}{}".format(*c[:5], c[5][0]))
def test_blocky_frames(cfg):
    w, h, s, sy, eps, fill = cfg
    unit = InterpUnit(w, h, s, eps, fill, step_y=sy)
    check_against_golden(unit, blocky_frame(w, h, seed=s + sy), latency=(0, 40), fb_rate=0.7,
                         seed=sy)


@pytest.mark.parametrize("cfg", [(24, 9, 5, 4, 8, "linear"), (30, 7, 4, 3, 24, "average")])
def test_adversarial_frames(cfg):
    w, h, s, sy, eps, fill = cfg
    unit = InterpUnit(w, h, s, eps, fill, step_y=sy)
    check_against_golden(unit, adversarial_frame(w, h, seed=sy), latency=(0, 30), fb_rate=0.6,
                         seed=1)


@pytest.mark.parametrize("w,h", [(1, 1), (1, 6), (6, 1), (2, 2), (3, 2), (2, 5), (4, 4)])
def test_tiny_frames(w, h):
    unit = InterpUnit(w, h, 2, 10, "linear", step_y=2)
    check_against_golden(unit, blocky_frame(w, h, seed=w * 7 + h, block=1), latency=(0, 5),
                         fb_rate=0.8, seed=w + h)


def test_eps_port_value_is_used():
    w, h = 24, 9
    frame = blocky_frame(w, h, seed=4)
    unit = InterpUnit(w, h, 4, None, "linear", step_y=4)
    runs = [check_against_golden(unit, frame, eps_value=e, latency=(0, 8), seed=e)[0]
            for e in (3, 200)]
    assert runs[0].stats["stat_rays"] > runs[1].stats["stat_rays"]


@pytest.mark.parametrize("m", [1, 8])
def test_id_bits_decide(m):
    """Flat colour everywhere, so only the IDs fail cells: a vertical ID boundary in
    the middle and IDs that differ only above bit ``m`` elsewhere (which must not count)."""
    w, h = 24, 10
    frame = np.full((h, w), 0x406080, dtype=np.uint32)
    ids = np.where(np.arange(w)[None, :] < 11, 3, 3 ^ (1 << (m - 1))) * np.ones((h, 1), int)
    ids = (ids | (np.arange(h)[:, None] << m)).astype(np.uint16)   # above bit m: ignored
    unit = InterpUnit(w, h, 4, 16, "linear", step_y=4, id_bits=m)
    run, ref = check_against_golden(unit, frame, ids=ids, latency=(0, 10), fb_rate=0.8, seed=m)
    plain = golden.interpolate(frame, golden.Params(**InterpUnit(w, h, 4, 16, "linear",
                                                                 step_y=4).params.golden_kwargs()))
    assert ref.accounting.rays > plain.accounting.rays     # the IDs decided some cells


@pytest.mark.parametrize("scene,w,h,s,sy,eps", [
    ("cornell", 48, 9, 8, 8, 8),
    ("spheres", 40, 9, 5, 4, 16),
    ("thin", 30, 7, 8, 3, 24),
])
def test_real_scene_rows(scene, w, h, s, sy, eps):
    unit = InterpUnit(w, h, s, eps, "linear", step_y=sy)
    check_against_golden(unit, _scene_rows(scene, w, h), latency=(0, 64), fb_rate=0.8, seed=s)


def test_slow_tracer_and_in_order_returns():
    unit = InterpUnit(24, 9, 4, 10, "average", step_y=4)
    check_against_golden(unit, blocky_frame(24, 9, seed=2), latency=(20, 90), ray_rate=0.3,
                         fb_rate=0.4, seed=5)
    check_against_golden(unit, blocky_frame(24, 9, seed=3), latency=7, reorder=False, seed=1)


def test_start_while_busy_is_ignored():
    unit = InterpUnit(24, 9, 4, 10, "linear", step_y=4)
    run, _ = check_against_golden(unit, blocky_frame(24, 9, seed=6), latency=(0, 20),
                                  fb_rate=0.8, extra_starts=(0, 3, 40, 100), seed=2)
    assert run.done_cycle > 100


# ------------------------------------------------------- frames after frames, resets, errors

async def _answer_rays(ctx, dut, frame, xw, *, cycles=100000, every=1, until_done=True):
    """Start a frame on ``dut`` and answer its rays from ``frame`` in order, each from the
    cycle after its transfer on (a return every ``every`` cycles at most; ``m_ray_tready``
    is always high), the frame buffer always ready, for ``cycles`` cycles or up to
    ``done``; the return valid is low at the end."""
    ctx.set(dut.start, 1)
    await ctx.tick()
    ctx.set(dut.start, 0)
    ctx.set(dut.m_ray_tready, 1)
    ctx.set(dut.m_fb_tready, 1)
    queue = []
    for cyc in range(cycles):
        # a ray transferred in an earlier cycle (never one still on offer)
        if queue and cyc % every == 0:
            d = queue.pop(0)
            ctx.set(dut.s_pix_tvalid, 1)
            ctx.set(dut.s_pix_tuser, d)
            ctx.set(dut.s_pix_tdata, int(frame[d >> xw, d & ((1 << xw) - 1)]))
        else:
            ctx.set(dut.s_pix_tvalid, 0)
        if ctx.get(dut.m_ray_tvalid):
            queue.append(ctx.get(dut.m_ray_tdata))
        await ctx.tick()
        if until_done and ctx.get(dut.done):
            break
    ctx.set(dut.s_pix_tvalid, 0)


def test_second_frame_after_a_complete_one():
    """The flags are cleared only after a reset or an unfinished frame; a frame after a
    complete one (a different picture) starts without the clear and must be exact too."""
    w, h = 24, 9
    unit = InterpUnit(w, h, 4, 12, "linear", step_y=4)
    first = blocky_frame(w, h, seed=11)
    done = {}

    async def one_frame_first(ctx, dut, rst):
        await _answer_rays(ctx, dut, first, unit.params.xw)
        await ctx.tick()
        done["cycles"] = ctx.get(dut.stat_cycles)

    run, _ = check_against_golden(unit, blocky_frame(w, h, seed=12), before_start=one_frame_first,
                                  latency=(0, 12), fb_rate=0.7, seed=3)
    assert done["cycles"] > 0
    # with a fixed timing: the clear of R * 2**XW = 5 * 32 cycles is left out of the
    # second frame, and nothing else changes
    timing = dict(latency=3, reorder=False, seed=3)
    after, _ = check_against_golden(unit, blocky_frame(w, h, seed=12), before_start=one_frame_first,
                                    **timing)
    fresh, _ = check_against_golden(unit, blocky_frame(w, h, seed=12), **timing)
    assert after.stats["stat_cycles"] == fresh.stats["stat_cycles"] - 5 * 32


def test_reset_mid_frame_then_clean_frame():
    w, h = 24, 9
    unit = InterpUnit(w, h, 4, 12, "linear", step_y=4)
    junk = blocky_frame(w, h, seed=7, block=2)
    seen = {}

    async def partial_frame_then_reset(ctx, dut, rst):
        # past the clear, into the first band, then a reset
        await _answer_rays(ctx, dut, junk, unit.params.xw, cycles=400, every=2, until_done=False)
        seen["rays"] = ctx.get(dut.stat_rays)
        seen["busy_before"] = ctx.get(dut.busy)
        ctx.set(rst, 1)
        await ctx.tick()
        ctx.set(rst, 0)
        await ctx.tick()
        seen["after"] = (ctx.get(dut.busy), ctx.get(dut.m_ray_tvalid), ctx.get(dut.m_fb_tvalid),
                         ctx.get(dut.done), ctx.get(dut.error))

    check_against_golden(unit, blocky_frame(w, h, seed=8), before_start=partial_frame_then_reset,
                         latency=(0, 12), fb_rate=0.7, seed=3)
    assert seen["busy_before"] == 1 and seen["rays"] > 10
    assert seen["after"] == (0, 0, 0, 0, 0)


def test_unrequested_and_duplicate_returns_are_counted_and_dropped():
    """Never-requested returns (a pixel of the band not requested, a pixel of a later
    band, x >= W, a return while idle before the frame) and a second return of every
    grid pixel of the first band: each counted once, none changes the frame."""
    w, h, s, sy = 20, 9, 5, 4
    unit = InterpUnit(w, h, s, 40, "average", step_y=sy)
    frame = np.full((h, w), 0x202020, dtype=np.uint32)    # every cell passes: grid rays only
    first, _ = check_against_golden(unit, frame, latency=3, reorder=False, seed=1)
    back = {yx: c + 4 for yx, c in zip(first.requests, first.request_cycles)}
    # a second return of each grid pixel of band 0 (while its band is processed or
    # written out: the flags say returned, or already cleared); the strays come last, so
    # that none of them delays a real return behind a duplicate
    dups = sorted((back[(y, x)] + d, y, x, 0x777777) for y in (0, 4) for x in (0, 5, 10, 15, 19)
                  for d in (8, 25))
    late = dups[-1][0] + 1
    inject = dups + [(late, 1, 2, 0x777777), (late, 8, 5, 0x777777), (late, 0, 25, 0x777777)]
    run, _ = check_against_golden(unit, frame, latency=3, reorder=False, seed=1, inject=inject,
                                  stale=[(2, 3)])
    # (the stale return before the start counts for the frame before: cleared at start)
    assert run.stats["stat_errors"] == len(inject)
    assert run.stats["error"] == 1

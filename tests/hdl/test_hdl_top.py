"""InterpUnit on whole frames against the golden model (Amaranth simulation).

Every run uses random tracer latency, out-of-order returns and random
frame-buffer back-pressure unless stated; the harness
(:func:`sim.amaranth_frame.simulate_frame`) also checks the AXI4-Stream rules,
raster order, ``tuser``/``tlast`` and ``m_fb_addr`` of every write.
"""

import numpy as np
import pytest

import golden
from conftest import pack
from hdl import InterpUnit
from sim.amaranth_frame import simulate_frame


def adversarial_frame(width, height, seed=0):
    """Rows that stress the refinement: alternating black/white, one-pixel spikes,
    saturated ramps, noise, flat colour and a soft ramp, cycled over the rows."""
    rng = np.random.default_rng(seed)
    x = np.arange(width)
    kinds = []
    kinds.append(np.where(x % 2 == 0, 0xFFFFFF, 0x000000))                     # alternating
    spikes = np.full(width, 0x404040)
    spikes[rng.choice(width, size=max(1, width // 7), replace=False)] = 0xFFFFFF
    kinds.append(spikes)                                                          # spikes
    ramp = np.clip(x * 40, 0, 255)
    kinds.append(pack(ramp, 255 - ramp, np.full(width, 255)))                    # saturated ramp
    kinds.append(rng.integers(0, 1 << 24, width))                                # noise
    kinds.append(np.full(width, 0x123456))                                        # flat
    kinds.append(pack((x * 3) & 255, (x * 2 + 10) & 255, (200 - x) & 255))     # soft ramp (wraps)
    rows = [kinds[(y + seed) % len(kinds)] for y in range(height)]
    return np.array(rows, dtype=np.uint32).reshape(height, width)


def check_against_golden(unit, frame, *, eps_value=None, ids=None, **sim_kw):
    """Simulate ``unit`` on ``frame`` (with the ID words ``ids`` on ``s_pix_tuser`` when
    given); assert frame, ray set and counters bit-exact against the golden model at the
    unit's parameters (``UnitParams.golden_kwargs``: ``stagger``, ``id_bits``, ``step_y``).
    Returns ``(run, ref)``."""
    p = unit.params
    run = simulate_frame(unit, frame, eps=eps_value, ids=ids, **sim_kw)
    ref = golden.interpolate(frame, golden.Params(**p.golden_kwargs(eps_value)),
                             ids=ids if p.id_bits else None)
    assert run.fb_writes == p.width * p.height
    assert len(run.requests) == len(set(run.requests)), "a pixel was requested twice"
    assert np.array_equal(run.traced, ref.traced), "ray set differs from the model's"
    bad = np.argwhere(run.frame != ref.frame)
    assert bad.size == 0, f"frame differs at (y, x) {bad[:5].tolist()}"
    acc = ref.accounting
    assert run.stats["stat_rays"] == acc.rays
    assert run.stats["stat_ok_segments"] == acc.ok_segments
    assert run.stats["stat_failed_tests"] == acc.failed_tests
    assert run.stats["stat_cycles"] == run.done_cycle
    return run, ref


def check_frame(unit, frame, **kw):
    """:func:`check_against_golden`; returns the run."""
    return check_against_golden(unit, frame, **kw)[0]

CONFIGS = [
    # (W, H, s, eps, fill, unit kwargs)
    (24, 6, 5, 8, "average", {}),
    (24, 6, 5, 8, "linear", {}),
    (40, 4, 7, 30, "linear", {"lanes": 1}),
    (17, 5, 3, None, "average", {"pending": 4}),
    (33, 3, 64, 256, "linear", {}),
    (16, 4, 1, 0, "average", {}),
    (30, 3, 16, 64, "linear", {"rows": 2, "pending": 8}),
    (9, 4, 4, 0, "linear", {"lanes": 1, "fill_fifo": 2}),
]


@pytest.mark.parametrize("cfg", CONFIGS, ids=lambda c: f"{c[0]}x{c[1]}s{c[2]}e{c[3]}{c[4][0]}")
def test_adversarial_frames(cfg):
    w, h, s, eps, fill, kw = cfg
    unit = InterpUnit(w, h, s, eps, fill, **kw)
    frame = adversarial_frame(w, h, seed=w)
    check_frame(unit, frame, eps_value=20 if eps is None else None,
                latency=(0, 40), fb_rate=0.7, seed=w + h)


@pytest.mark.parametrize("w,h", [(1, 3), (2, 2), (5, 1), (7, 2)])
def test_tiny_frames(w, h):
    unit = InterpUnit(w, h, 4, 10, "linear")
    check_frame(unit, adversarial_frame(w, h, seed=3), latency=(0, 5), fb_rate=0.5, seed=1)


def test_deadlock_free_with_minimal_pending_table_and_long_latency():
    """P = s // 2 (the smallest allowed), noise everywhere, latency up to 256."""
    unit = InterpUnit(32, 3, 8, 4, "average", pending=4, rows=2)
    rng = np.random.default_rng(5)
    frame = rng.integers(0, 1 << 24, (3, 32)).astype(np.uint32)
    check_frame(unit, frame, latency=(0, 256), fb_rate=0.6, seed=9)


def test_slow_tracer_and_slow_frame_buffer():
    unit = InterpUnit(20, 4, 5, 12, "linear")
    check_frame(unit, adversarial_frame(20, 4, seed=2), latency=(10, 30), ray_rate=0.3,
                fb_rate=0.2, seed=4)


def test_in_order_fixed_latency():
    unit = InterpUnit(24, 4, 6, 16, "average", base=1000)
    check_frame(unit, adversarial_frame(24, 4, seed=1), latency=7, reorder=False, seed=0)


def test_eps_port_value_is_used():
    frame = adversarial_frame(24, 4, seed=4)
    unit = InterpUnit(24, 4, 5, None, "linear")
    for e in (0, 9, 256):
        check_frame(InterpUnit(24, 4, 5, None, "linear"), frame, eps_value=e, latency=(0, 8), seed=e)
    del unit


def test_start_while_busy_is_ignored():
    unit = InterpUnit(24, 4, 5, 8, "linear")
    run = check_frame(unit, adversarial_frame(24, 4, seed=6), latency=(0, 20), fb_rate=0.8,
                      extra_starts=(0, 3, 40, 100), seed=2)
    assert run.done_cycle > 100


def test_reset_mid_frame_then_clean_frame():
    w, h = 24, 4
    unit = InterpUnit(w, h, 5, 8, "linear")
    junk = adversarial_frame(w, h, seed=7)
    seen = {}

    async def partial_frame_then_reset(ctx, dut, rst):
        # start a frame, let it issue rays and get some returns, then reset it
        ctx.set(dut.start, 1)
        await ctx.tick()
        ctx.set(dut.start, 0)
        ctx.set(dut.m_ray_tready, 1)
        ctx.set(dut.m_fb_tready, 1)
        queue = []
        for cyc in range(60):
            if ctx.get(dut.m_ray_tvalid):
                d = ctx.get(dut.m_ray_tdata)
                queue.append(d)
            if queue and cyc % 2 == 0:
                d = queue.pop(0)
                ctx.set(dut.s_pix_tvalid, 1)
                ctx.set(dut.s_pix_tuser, d)
                ctx.set(dut.s_pix_tdata, int(junk[d >> unit.params.xw, d & ((1 << unit.params.xw) - 1)]))
            else:
                ctx.set(dut.s_pix_tvalid, 0)
            await ctx.tick()
        seen["busy_before"] = ctx.get(dut.busy)
        ctx.set(dut.s_pix_tvalid, 0)
        ctx.set(rst, 1)
        await ctx.tick()
        ctx.set(rst, 0)
        await ctx.tick()
        seen["after"] = (ctx.get(dut.busy), ctx.get(dut.m_ray_tvalid), ctx.get(dut.m_fb_tvalid),
                         ctx.get(dut.done), ctx.get(dut.error))

    check_frame(unit, adversarial_frame(w, h, seed=8), before_start=partial_frame_then_reset,
                latency=(0, 12), fb_rate=0.7, seed=3)
    assert seen["busy_before"] == 1
    assert seen["after"] == (0, 0, 0, 0, 0)


def test_unrequested_returns_are_counted_and_dropped():
    w, h = 20, 4
    unit = InterpUnit(w, h, 5, 40, "average")
    frame = np.full((h, w), 0x202020, dtype=np.uint32)     # only the grid is traced
    # (1, 2) is not a grid pixel; (3, 15) is a grid pixel of a row only requested later;
    # x = 25 is outside the frame
    inject = [(0, 1, 2), (0, 3, 15), (0, 0, 25)]
    unit_run = check_frame(unit, frame, latency=(0, 3), inject=inject, seed=1)
    assert unit_run.stats["stat_errors"] == 3
    assert unit_run.stats["error"] == 1


def test_bad_parameters_rejected():
    with pytest.raises(ValueError, match="width"):
        InterpUnit(0, 4, 5, 8)
    with pytest.raises(ValueError, match="pending"):
        InterpUnit(64, 4, 16, 8, pending=7)
    with pytest.raises(ValueError, match="rows"):
        InterpUnit(64, 4, 16, 8, rows=3)
    with pytest.raises(ValueError, match="fill"):
        InterpUnit(64, 4, 16, 8, fill="cubic")


def _scene_rows(scene, width, rows, full_height=32):
    """``rows`` rows from the middle of a ``width x full_height`` render of ``scene``."""
    import tracer
    import tracer.scenes
    img = np.asarray(tracer.Tracer(tracer.scenes.build(scene), width, full_height).render(),
                     dtype=np.uint32)
    y0 = (full_height - rows) // 2
    return np.ascontiguousarray(img[y0:y0 + rows])


@pytest.mark.parametrize("scene,w,h,s,eps,fill,kw", [
    ("cornell", 40, 4, 5, 8, "linear", {}),
    ("spheres", 36, 4, 4, 16, "average", {"lanes": 1}),
    ("thin", 30, 3, 8, 24, "linear", {"pending": 4}),
    ("gradient", 48, 2, 16, 4, "linear", {}),
])
def test_real_scene_rows(scene, w, h, s, eps, fill, kw):
    frame = _scene_rows(scene, w, h)
    unit = InterpUnit(w, h, s, eps, fill, **kw)
    check_frame(unit, frame, latency=(0, 64), fb_rate=0.8, seed=s)


# ------------------------------------------------------------- returns that must be errors


@pytest.mark.parametrize("tag", [(0, 0), (0, 5), (2, 3)])
def test_return_in_the_start_cycle_is_an_error_of_the_new_frame(tag):
    """A return transferred in the cycle ``start`` is accepted was never requested by
    the new frame (here also grid pixels (0, 0), (0, 5) of it): counted once, sticky
    error set, and its colour (0x777777) never reaches the frame."""
    unit = InterpUnit(20, 4, 5, 12, "linear")
    run = check_frame(unit, adversarial_frame(20, 4, seed=3), latency=(0, 6), fb_rate=0.8,
                      seed=2, start_return=tag)
    assert (run.stats["stat_errors"], run.stats["error"]) == (1, 1)


@pytest.mark.parametrize("arrive", [0, 1, 2, 4])
def test_stray_of_a_grid_tag_not_yet_transferred_is_an_error(arrive):
    """``m_ray_tready`` is low for cycles 0..4 after start. (0, 0) is loaded into the
    ray register in cycle 0 and on offer from cycle 1; a return tagged (0, 0) in cycle
    ``arrive`` (one cycle before it is on offer, or while it is stalled) precedes the
    transfer: an error, and the real return later is the one that counts."""
    W, H = 20, 3
    unit = InterpUnit(W, H, 5, 12, "average", rows=2)
    frame = adversarial_frame(W, H, seed=5)
    run = check_frame(unit, frame, latency=(0, 6), seed=arrive, ray_stall=range(5),
                      inject=[(arrive, 0, 0, 0x777777)])
    assert (run.stats["stat_errors"], run.stats["error"]) == (1, 1)


def test_stray_of_a_centre_tag_on_offer_is_an_error():
    """The same for a refinement (centre) tag: with every ray stalled except the grid
    of row 0, the first centre of row 0 stays on offer; a return of it (with a wrong
    colour) is an error and its colour is not used."""
    W, H, s = 16, 1, 8
    frame = np.zeros((H, W), dtype=np.uint32)
    frame[0, 8:] = 0xFFFFFF                    # (0, 8) fails: centre (0, 4) and on
    unit = InterpUnit(W, H, s, 10, "average")
    # grid 0, 8, 15 goes out in cycles 1..3; then m_ray is stalled from cycle 4 to 40
    run = check_frame(unit, frame, latency=0, reorder=False, seed=0,
                      ray_stall=range(4, 41), inject=[(30, 0, 4, 0x777777)])
    assert run.requests[:4] == [(0, 0), (0, 8), (0, 15), (0, 4)]
    assert (run.stats["stat_errors"], run.stats["error"]) == (1, 1)


@pytest.mark.parametrize("lanes", [1, 2])
def test_duplicate_grid_returns_are_errors_and_do_not_corrupt_the_frame(lanes):
    """Every grid pixel of rows 0..3 returns a second time, at many moments (the row's
    grid still incomplete, complete but not launched, launched, drained): each
    duplicate is counted and dropped, and the frame is still exact (a duplicate taken
    as a return would complete a row's grid or line early)."""
    W, H, s = 24, 4, 5
    unit = InterpUnit(W, H, s, 8, "linear", rows=2, lanes=lanes)
    frame = adversarial_frame(W, H, seed=2)
    grid = golden.grid_positions(W, s).tolist()
    first = check_frame(unit, frame, latency=3, reorder=False, seed=0)
    # a request transferred in cycle c returns in cycle c + 4 (and, in order, first)
    back = {yx: c + 4 for yx, c in zip(first.requests, first.request_cycles)}
    dups = sorted((back[(y, x)] + d, y, x) for y in range(H) for x in grid for d in (1, 25))
    run = check_frame(unit, frame, latency=3, reorder=False, seed=0, inject=dups)
    assert run.stats["stat_errors"] == len(dups) == 2 * H * len(grid)
    assert run.stats["error"] == 1

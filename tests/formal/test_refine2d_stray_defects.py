"""The stray-return defects the formal checks found in the ``refine2d`` unit (``step_y > 0``),
reproduced in Amaranth simulation (``docs/STABILITY.md`` section 4, D9 and D10).

Both are fixed (commit df56a20): these tests failed before the fix. The formal
environment still leaves their timings out (``exclude_known_defects``): the checks with
those exclusions dropped have not been rerun to their depths.
"""

import pytest
from amaranth import ClockDomain, Module
from amaranth.sim import Simulator

from hdl import InterpUnit

UNIT = dict(width=3, height=3, step=2, step_y=2, eps=16, fill="linear")
#: corners that pass with eps 16 (only they are traced) and corners that fail
PASS = {(0, 0): 0x10F000, (2, 0): 0x1FEF0A, (0, 2): 0x14E80C, (2, 2): 0x1AF20F}
FAIL = {(0, 0): 0x000000, (2, 0): 0xFFFFFF}


def _run(colour, strays=None, resets=(), starts=(0,), cycles=200):
    """Run the unit with an ideal tracer (each ray answered in the next cycle) and
    ``strays`` (``{cycle: (x, y)}``, never-requested returns that take the cycle).

    Returns
    -------
    list of (cycle, busy, done, stat_errors, error)
    """
    u = InterpUnit(**UNIT)
    p = u.params
    strays = strays or {}
    top = Module()
    top.domains.sync = cd = ClockDomain()
    top.submodules.u = u
    rec = []

    async def bench(ctx):
        ctx.set(u.m_ray_tready, 1)
        ctx.set(u.m_fb_tready, 1)
        pending = []
        for cyc in range(cycles):
            ctx.set(u.start, int(cyc in starts))
            ctx.set(cd.rst, int(cyc in resets))
            if cyc in strays:
                x, y = strays[cyc]
                ctx.set(u.s_pix_tvalid, 1)
                ctx.set(u.s_pix_tuser, x | (y << p.xw))
                ctx.set(u.s_pix_tdata, 0x123456)
            elif pending and cyc not in resets:
                tag = pending.pop(0)
                x, y = tag & ((1 << p.xw) - 1), tag >> p.xw
                ctx.set(u.s_pix_tvalid, 1)
                ctx.set(u.s_pix_tuser, tag)
                ctx.set(u.s_pix_tdata, colour(x, y, cyc))
            else:
                ctx.set(u.s_pix_tvalid, 0)
            rec.append((cyc, ctx.get(u.busy), ctx.get(u.done), ctx.get(u.stat_errors),
                        ctx.get(u.error)))
            if ctx.get(u.m_ray_tvalid):
                pending.append(ctx.get(u.m_ray_tdata))
            if cyc in resets:
                pending.clear()
            await ctx.tick()

    sim = Simulator(top)
    sim.add_clock(1e-6)
    sim.add_testbench(bench)
    sim.run()
    return rec


def _passing(x, y, cyc):
    return PASS.get((x, y), 0x808080)


def test_the_ideal_run_completes_without_errors():
    rec = _run(_passing)
    done = [c for c, _, d, _, _ in rec if d]
    assert len(done) == 1 and rec[-1][3] == 0 and rec[-1][4] == 0


def test_strays_in_the_last_busy_and_the_first_idle_cycle_count_twice():
    done = [c for c, _, d, _, _ in _run(_passing) if d][0]
    # the same run (the strays carry tags outside the frame: x = 3 >= W)
    rec = _run(_passing, strays={done - 1: (3, 0), done: (3, 1)})
    assert rec[done - 1][1] == 1 and rec[done][1] == 0          # busy, then idle
    assert rec[done + 4][3] == 2


@pytest.mark.parametrize("delay", [4, 6])
def test_a_stray_after_a_reset_while_busy_is_counted_and_the_frame_completes(delay):
    reset = 45           # the first frame's cell failed; its cut points are being requested

    def colour(x, y, cyc):
        return FAIL.get((x, y), 0x10F000) if cyc < reset else PASS.get((x, y), 0x808080)

    rec = _run(colour, resets=(reset,), starts=(0, reset + 2), cycles=300,
               strays={reset + delay: (1, 1)})
    assert [c for c, _, d, _, _ in rec if d and c > reset], "the second frame never completed"
    assert rec[-1][3] == 1 and rec[-1][4] == 1

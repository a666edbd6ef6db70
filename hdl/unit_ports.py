"""The ports of CONTRACT section 4 and the frame statistics every unit keeps.

:func:`unit_signature` is the one definition of the top-level ports (both
:class:`hdl.top.InterpUnit` and :class:`hdl.cells.unit.Refine2dUnit` have them);
:func:`frame_statistics` the ``start``/``busy``/``done`` control and the counters
that do not depend on the algorithm.
"""

from amaranth import Signal
from amaranth.lib.wiring import In, Out

__all__ = ["unit_signature", "frame_statistics"]


def unit_signature(p):
    """Member dict of the contract ports of a unit with parameters ``p`` (``eps`` only
    with an ``eps`` port; ``m_ray_tid`` and ``s_pix_tid`` only with ``tid_bits``)."""
    cw = p.coord_bytes_width
    sig = {
        "start": In(1), "busy": Out(1), "done": Out(1),
        "m_ray_tvalid": Out(1), "m_ray_tready": In(1), "m_ray_tdata": Out(cw),
        "s_pix_tvalid": In(1), "s_pix_tready": Out(1), "s_pix_tdata": In(24),
        "s_pix_tuser": In(p.tuser_width),
        "m_fb_tvalid": Out(1), "m_fb_tready": In(1), "m_fb_tdata": Out(24),
        "m_fb_tuser": Out(1), "m_fb_tlast": Out(1), "m_fb_addr": Out(p.addr_width),
        "stat_rays": Out(p.count_width), "stat_ok_segments": Out(p.count_width),
        "stat_failed_tests": Out(p.count_width), "stat_cycles": Out(p.cycle_width),
        "stat_errors": Out(p.count_width), "error": Out(1),
    }
    if p.tid_bits:      # request IDs, after the streams they ride on
        sig["m_ray_tid"] = Out(p.tid_bits)
        sig["s_pix_tid"] = In(p.tid_bits)
    if p.eps is None:
        sig = {"eps": In(9), **sig}
    return sig


def frame_statistics(m, unit, accept, frame_done, ok_inc, fail_inc):
    """``busy``, ``done``, ``stat_cycles``, ``stat_rays``, ``stat_ok_segments`` and
    ``stat_failed_tests`` of ``unit``; ``stat_errors`` is set to the return of the
    accept cycle (a return in the cycle a start is accepted was never requested by the
    new frame; ``s_pix_tready`` is always 1, so ``tvalid`` is a transfer)."""
    p = unit.params
    cycles = Signal(p.cycle_width)
    m.d.sync += unit.done.eq(0)
    with m.If(accept):
        m.d.sync += [unit.busy.eq(1), cycles.eq(1), unit.stat_rays.eq(0),
                     unit.stat_ok_segments.eq(0), unit.stat_failed_tests.eq(0),
                     unit.stat_errors.eq(unit.s_pix_tvalid)]
    with m.Elif(unit.busy):
        m.d.sync += cycles.eq(cycles + 1)
        with m.If(frame_done):
            m.d.sync += [unit.busy.eq(0), unit.done.eq(1), unit.stat_cycles.eq(cycles)]
        with m.If(unit.m_ray_tvalid & unit.m_ray_tready):
            m.d.sync += unit.stat_rays.eq(unit.stat_rays + 1)
        m.d.sync += [
            unit.stat_ok_segments.eq(unit.stat_ok_segments + ok_inc),
            unit.stat_failed_tests.eq(unit.stat_failed_tests + fail_inc),
        ]

"""The stray-return count of :class:`formal.unit_properties.UnitProperties`.

A return the unit never asked for (a *stray*) must be counted in ``stat_errors`` and
raise ``error``, neither more nor less, at the cycle the unit's pipeline classifies it:
three cycles after it arrives in the row unit, and in the ``refine2d`` unit three cycles
while busy or one while idle. The known defects an older check had to exclude are named
where their assumptions are (``exclude_known_defects``).
"""

from amaranth import C, Mux, Signal, ResetSignal
from amaranth.hdl import Assume

__all__ = ["stray_count"]


def stray_count(props, m, u, c):
    """The count of stray returns the unit must keep: ``stat_errors`` and ``error`` against
    the expected count of the row unit or the ``refine2d`` unit, with their covers."""
    A, V = props.assertion, props.cover
    exp_errors = Signal(len(u.stat_errors), name="exp_errors")
    exp_flag = Signal(name="exp_error_flag")
    if u.params.step_y:
        counted = _strays_cells(props, m, u, c, exp_errors, exp_flag)
    else:
        counted = _strays_rows(props, m, u, c, exp_errors, exp_flag)
    m.d.comb += A(u.stat_errors == exp_errors, "errors: stat_errors counts the stray returns")
    m.d.comb += A(u.error == exp_flag, "errors: error is high exactly after a stray return")
    if props.strays:
        m.d.comb += V(counted & ~ResetSignal(), "errors: a stray is counted")
        m.d.comb += V(u.done & (exp_errors != 0), "done: a frame completes after a stray")
        if u.params.step_y:
            busy_count = counted & ~ResetSignal() & (c.req != 0)
            m.d.comb += V(busy_count, "errors: a stray counted with a ray outstanding")

def _strays_rows(props, m, u, c, exp_errors, exp_flag):
    """The row unit's count: every stray three cycles after it arrives."""
    stray_d1 = Signal(name="stray_d1")
    stray_d2 = Signal(name="stray_d2")
    stray_now = c.pix_fire & ~c.legit
    # a stray is counted three cycles after it arrives (the unit registers it
    # twice, classifies it, then counts it); one in the cycle a start is accepted
    # counts for the new frame, from the next cycle on; one in the cycle before an
    # accepted start is cleared with the abandoned frame: neither flagged nor counted
    m.d.sync += [stray_d1.eq(stray_now & ~c.accept), stray_d2.eq(stray_d1 & ~c.accept)]
    with m.If(stray_d2 | (c.accept & stray_now)):
        m.d.sync += exp_flag.eq(1)
    with m.If(c.accept):
        m.d.sync += exp_errors.eq(Mux(props.mutate != "errors", stray_now, 0))
    with m.Elif(stray_d2 & (props.mutate != "errors")):
        m.d.sync += exp_errors.eq(exp_errors + 1)
    return stray_d2

def _strays_cells(props, m, u, c, exp_errors, exp_flag):
    """The ``refine2d`` unit's count: a stray while busy three cycles after it arrives
    (the return port reads its flags, registers them and classifies it; a start
    accepted in between drops it with the old frame), one while idle in the next
    cycle; one in the cycle a start is accepted counts for the new frame; one
    classified in the cycle of an accepted start sets ``error`` but is cleared with
    the old frame."""
    p = u.params
    npix = p.width * p.height
    stray_now = c.pix_fire & ~c.legit
    idle_stray = Signal(name="idle_stray")
    busy_d1, busy_d2 = Signal(name="busy_stray_d1"), Signal(name="busy_stray_d2")
    m.d.comb += idle_stray.eq(stray_now & ~u.busy & ~c.accept)
    m.d.sync += [busy_d1.eq(stray_now & u.busy), busy_d2.eq(busy_d1 & ~c.accept)]
    with m.If(busy_d2 | idle_stray | (c.accept & stray_now)):
        m.d.sync += exp_flag.eq(1)
    with m.If(c.accept):
        m.d.sync += exp_errors.eq(Mux(props.mutate != "errors", stray_now, 0))
    with m.Else():
        if props.mutate != "errors":
            m.d.sync += exp_errors.eq(exp_errors + busy_d2 + idle_stray)
    if props.strays and props.exclude_known_defects:
        # D9: two strays counted in one cycle (the last busy one and the first idle one)
        m.d.comb += Assume(~(busy_d2 & idle_stray))
        # L1 (a stray naming a pixel whose ray is queued: its request flag is set when
        # it is queued, before the transfer) and D10 (after a reset while busy, the
        # flags of the abandoned frame stay until the next frame has cleared them):
        # a stray names a pixel inside the frame only if the frame never traces it
        # (golden, with colours); without colours, only tags outside the frame
        untraced = 0
        if props.traced is not None:
            untraced = C(sum(1 << i for i, t in enumerate(props.traced) if not t), npix)
            untraced = untraced.bit_select(c.q_idx, 1)
        m.d.comb += Assume(~(stray_now & c.q_inside) | untraced)
    return busy_d2 | idle_stray

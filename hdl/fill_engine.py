"""Fill engine: turns fill jobs into one interior-pixel line-buffer write per clock.

A job (from the PE array) holds up to two adjacent OK segments sharing the
middle colour: half 0 ``(x0, x0+n0, c0, c1)`` and half 1
``(x0+n0, x0+n0+n1, c1, c2)``. Jobs wait in a small FIFO; the engine walks the
interior pixels of each enabled half without a bubble between halves or
jobs, computes each colour with :class:`~hdl.interp_datapath.InterpDatapath`
(pipelined, two register stages) and offers it in a registered write request;
the whole pipeline holds while the line buffer's write port is taken by a
traced colour (``fill.ready`` low).
"""

from amaranth import Module, Signal
from amaranth.lib import wiring, stream
from amaranth.lib.wiring import In, Out

from .interp_datapath import InterpDatapath
from .payloads import fill_job_layout, lb_write_layout
from .stream_queue import StreamQueue

__all__ = ["FillEngine"]


class FillEngine(wiring.Component):
    """Fill-job queue and interior pixel writer.

    Parameters
    ----------
    params : UnitParams

    Attributes
    ----------
    job : In(stream.Signature(fill_job_layout))
        Fill jobs in (queued).
    fill : Out(stream.Signature(lb_write_layout))
        Line-buffer write requests out (registered).
    idle : out
        No job queued or in progress.
    job_level : out
        With ``tid_bits``: jobs in the queue (a register), for the segment pipeline's
        admission of grid segments (:attr:`~hdl.params.UnitParams.grid_job_limit`).
    """

    def __init__(self, params):
        p = params
        self.p = p
        super().__init__({
            "job": In(stream.Signature(fill_job_layout(p))),
            "fill": Out(stream.Signature(lb_write_layout(p))),
            "idle": Out(1),
            **({"job_level": Out(range(p.fill_fifo + 1))} if p.grid_job_limit else {}),
        })

    def elaborate(self, platform):
        m = Module()
        p = self.p
        # with block-RAM entries (tid_bits) the job queue is LUT-RAM, not flip-flops
        m.submodules.q = q = StreamQueue(fill_job_layout(p), p.fill_fifo,
                                         distributed=p.block_ram_entries)
        wiring.connect(m, wiring.flipped(self.job), q.w)
        if p.grid_job_limit:
            m.d.comb += self.job_level.eq(q.level)
        rj = q.r.payload
        wr = self.fill.payload

        # current half
        cv = Signal()
        c_slot = Signal(p.sw)
        c_x = Signal(p.xw)            # x of the next pixel
        c_i = Signal(p.nw)            # its position in the half
        c_n = Signal(p.nw)
        c_a, c_b = Signal(24), Signal(24)
        p_en = Signal()               # half 1 still to do
        p_n = Signal(p.nw)
        p_c = Signal(24)

        # the datapath is pipelined (two register stages); the pixel's slot and x
        # travel beside it, and every stage advances together when the output
        # register can take a pixel (``adv``)
        m.submodules.dp = dp = InterpDatapath(p.fill, p.step, latency=2)
        m.d.comb += [dp.a.eq(c_a), dp.b.eq(c_b)]
        if p.fill == "linear":
            m.d.comb += [dp.n.eq(c_n), dp.i.eq(c_i)]

        adv = ~self.fill.valid | self.fill.ready
        emit = cv & adv
        # the half's last pixel, kept in a register (set when a half is loaded or
        # stepped) so that the job queue's read does not wait on a compare
        c_last = Signal()
        last = c_last
        s1_valid, s2_valid = Signal(), Signal()
        s1_slot, s2_slot = Signal(p.sw), Signal(p.sw)
        s1_x, s2_x = Signal(p.xw), Signal(p.xw)
        m.d.comb += dp.en.eq(adv)
        with m.If(adv):
            m.d.sync += [
                s1_valid.eq(cv), s1_slot.eq(c_slot), s1_x.eq(c_x),
                s2_valid.eq(s1_valid), s2_slot.eq(s1_slot), s2_x.eq(s1_x),
                self.fill.valid.eq(s2_valid), wr.slot.eq(s2_slot), wr.x.eq(s2_x),
                wr.data.eq(dp.c),
            ]
        with m.If(emit):
            with m.If(~last):
                m.d.sync += [c_i.eq(c_i + 1), c_x.eq(c_x + 1), c_last.eq(c_i + 2 == c_n)]
            with m.Elif(p_en):
                m.d.sync += [c_i.eq(1), c_x.eq(c_x + 2), c_n.eq(p_n), c_last.eq(p_n == 2),
                             c_a.eq(c_b), c_b.eq(p_c), p_en.eq(0)]
            with m.Else():
                m.d.sync += cv.eq(0)
        take = (~cv | (emit & last & ~p_en)) & q.r.valid
        m.d.comb += q.r.ready.eq(take)
        with m.If(take):
            m.d.sync += [cv.eq(1), c_slot.eq(rj.slot), c_i.eq(1)]
            with m.If(rj.en0):
                m.d.sync += [c_x.eq(rj.x0 + 1), c_n.eq(rj.n0), c_last.eq(rj.n0 == 2),
                             c_a.eq(rj.c0), c_b.eq(rj.c1),
                             p_en.eq(rj.en1), p_n.eq(rj.n1), p_c.eq(rj.c2)]
            with m.Else():
                m.d.sync += [c_x.eq(rj.x0 + rj.n0 + 1), c_n.eq(rj.n1), c_last.eq(rj.n1 == 2),
                             c_a.eq(rj.c1),
                             c_b.eq(rj.c2), p_en.eq(0)]
        m.d.comb += self.idle.eq(~cv & ~q.r.valid & ~s1_valid & ~s2_valid & ~self.fill.valid)
        return m

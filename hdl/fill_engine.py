"""Fill engine: turns fill jobs into one interior-pixel line-buffer write per clock.

A job (from the PE array) holds up to two adjacent OK segments sharing the
middle colour: half 0 ``(x0, x0+n0, c0, c1)`` and half 1
``(x0+n0, x0+n0+n1, c1, c2)``. Jobs wait in a small FIFO; the engine walks the
interior pixels of each enabled half without a bubble between halves or
jobs, computes each colour with :class:`~hdl.interp_datapath.InterpDatapath`
(pipelined, two register stages) and offers it in a registered write request;
the whole pipeline holds while the line buffer's write port is taken by a
traced colour (``wr_ready`` low).
"""

from amaranth import Module, Signal, Mux, Cat
from amaranth.lib import wiring, fifo, data
from amaranth.lib.wiring import In, Out

from .interp_datapath import InterpDatapath

__all__ = ["FillEngine"]


class FillEngine(wiring.Component):
    """Fill-job queue and interior pixel writer.

    Parameters
    ----------
    params : UnitParams

    Attributes
    ----------
    job_valid, job_ready, job_slot, job_x0, job_n0, job_n1, job_c0, job_c1, job_c2, job_en0, job_en1
        Fill jobs in.
    wr_valid, wr_ready, wr_slot, wr_x, wr_data
        Line-buffer write requests out (registered).
    idle : out
        No job queued or in progress.
    """

    def __init__(self, params):
        p = params
        self.p = p
        self.job_layout = data.StructLayout({
            "slot": p.sw, "x0": p.xw, "n0": p.nw, "n1": p.nw,
            "c0": 24, "c1": 24, "c2": 24, "en0": 1, "en1": 1,
        })
        super().__init__({
            "job_valid": In(1), "job_ready": Out(1), "job_slot": In(p.sw), "job_x0": In(p.xw),
            "job_n0": In(p.nw), "job_n1": In(p.nw), "job_c0": In(24), "job_c1": In(24),
            "job_c2": In(24), "job_en0": In(1), "job_en1": In(1),
            "wr_valid": Out(1), "wr_ready": In(1), "wr_slot": Out(p.sw), "wr_x": Out(p.xw),
            "wr_data": Out(24), "idle": Out(1),
        })

    def elaborate(self, platform):
        m = Module()
        p = self.p
        lay = self.job_layout
        m.submodules.q = q = fifo.SyncFIFO(width=lay.size, depth=p.fill_fifo)
        wj = data.View(lay, q.w_data)
        m.d.comb += [
            wj.slot.eq(self.job_slot), wj.x0.eq(self.job_x0), wj.n0.eq(self.job_n0),
            wj.n1.eq(self.job_n1), wj.c0.eq(self.job_c0), wj.c1.eq(self.job_c1),
            wj.c2.eq(self.job_c2), wj.en0.eq(self.job_en0), wj.en1.eq(self.job_en1),
            q.w_en.eq(self.job_valid),
            self.job_ready.eq(q.w_rdy),
        ]
        rj = data.View(lay, q.r_data)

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

        adv = ~self.wr_valid | self.wr_ready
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
                self.wr_valid.eq(s2_valid), self.wr_slot.eq(s2_slot), self.wr_x.eq(s2_x),
                self.wr_data.eq(dp.c),
            ]
        with m.If(emit):
            with m.If(~last):
                m.d.sync += [c_i.eq(c_i + 1), c_x.eq(c_x + 1), c_last.eq(c_i + 2 == c_n)]
            with m.Elif(p_en):
                m.d.sync += [c_i.eq(1), c_x.eq(c_x + 2), c_n.eq(p_n), c_last.eq(p_n == 2),
                             c_a.eq(c_b), c_b.eq(p_c), p_en.eq(0)]
            with m.Else():
                m.d.sync += cv.eq(0)
        take = (~cv | (emit & last & ~p_en)) & q.r_rdy
        m.d.comb += q.r_en.eq(take)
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
        m.d.comb += self.idle.eq(~cv & ~q.r_rdy & ~s1_valid & ~s2_valid & ~self.wr_valid)
        return m

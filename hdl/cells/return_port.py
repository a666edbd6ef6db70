"""Returns of ``refine2d``: checked against the request flags, then written.

A return is taken every cycle (``s_pix_tready`` stays high) and takes three cycles.
In its first its band row and address are formed and its flags are read; in the
second the flags are registered (nothing but a register after the block RAM's
output); in the third it is accepted when it is in the band being processed
(``top <= y <= bot``, ``x < W``, zero padding), was requested and its request has
left (it is not the one still on offer on ``m_ray``), and has not been returned yet
(the returns accepted in the two cycles before, whose flag writes its read did not
see, are compared by address, the compares made a cycle ahead). An accepted return
writes its pixel and sets its return flag; any other is counted (``err``) and
dropped. ``busy`` (the third cycle holds a return) and ``busy_next`` (the second
does: ``busy`` of the next cycle) are registers, so the writers that yield the
memories' write ports to a return look only at them.
"""

from amaranth import Module, Signal
from amaranth.lib import wiring
from amaranth.lib.wiring import In, Out

from ..params import bits_for

__all__ = ["ReturnPort"]


class ReturnPort(wiring.Component):
    """Return check and write (see the module docstring).

    Parameters
    ----------
    geo : BandGeometry

    Attributes
    ----------
    valid, x, y, data, pad_ok : in
        The return on ``s_pix`` this cycle.
    run : in
        The frame takes returns (from its first band on: before that, and outside a
        frame, every return is an error).
    q_valid, q_x, q_y : in
        The request on offer on ``m_ray`` (not transferred yet: a return naming it
        is never-requested).
    top, bot, ptop : in
        The band: first and last row, the first row's physical row.
    f_addr : out; f_req, f_ret : in
        Flag read port (address now, flags the next cycle).
    busy, busy_next : out
    w_en, w_addr, w_data : out
        Band-buffer and flag write (the flags become requested and returned).
    accept, err : out
    """

    def __init__(self, geo):
        self.geo = geo
        p = geo.p
        aw = bits_for(geo.depth - 1)
        super().__init__({
            "valid": In(1), "x": In(p.xw), "y": In(p.yw), "data": In(p.pixel_width),
            "pad_ok": In(1), "run": In(1), "q_valid": In(1), "q_x": In(p.xw), "q_y": In(p.yw),
            "top": In(p.yw), "bot": In(p.yw), "ptop": In(geo.prw),
            "f_addr": Out(aw), "f_req": In(1), "f_ret": In(1), "busy": Out(1),
            "busy_next": Out(1),
            "w_en": Out(1), "w_addr": Out(aw), "w_data": Out(p.pixel_width),
            "accept": Out(1), "err": Out(1),
        })

    def elaborate(self, platform):
        m = Module()
        geo, p = self.geo, self.geo.p
        dy = Signal(p.yw)
        m.d.comb += dy.eq(self.y - self.top)
        pr = geo.prow(m, self.ptop, dy[:geo.dyw], "ret_prow")
        in_band = Signal()
        m.d.comb += [
            in_band.eq(self.run & self.pad_ok & (self.x < p.width) & (self.y >= self.top)
                       & (self.y <= self.bot)
                       & ~(self.q_valid & (self.q_x == self.x) & (self.q_y == self.y))),
            self.f_addr.eq(geo.addr(self.x, pr)),
        ]
        # stage 2: the flags registered; stage 3 (``busy``): the decision
        band2, addr2, data2 = Signal(), Signal.like(self.f_addr), Signal.like(self.data)
        req3, ret3, band3 = Signal(), Signal(), Signal()
        addr3, data3 = Signal.like(self.f_addr), Signal.like(self.data)
        m.d.sync += [self.busy_next.eq(self.valid), band2.eq(in_band), addr2.eq(self.f_addr),
                     data2.eq(self.data),
                     self.busy.eq(self.busy_next), band3.eq(band2), addr3.eq(addr2),
                     data3.eq(data2), req3.eq(self.f_req), ret3.eq(self.f_ret)]
        # the returns accepted in the two cycles before stage 3: the one in stage 3 now
        # (compared with stage 2's address, ANDed with its accept next cycle) and the
        # one accepted a cycle ago (compared now, registered)
        same_as_3, last_ok, seen_older = Signal(), Signal(), Signal()
        last_addr = Signal.like(self.f_addr)
        m.d.sync += [same_as_3.eq(addr2 == addr3), last_ok.eq(self.accept),
                     last_addr.eq(addr3), seen_older.eq(last_ok & (last_addr == addr2))]
        seen = (last_ok & same_as_3) | seen_older
        m.d.comb += [
            self.accept.eq(self.busy & band3 & req3 & ~ret3 & ~seen),
            self.err.eq(self.busy & ~self.accept),
            self.w_en.eq(self.accept), self.w_addr.eq(addr3), self.w_data.eq(data3),
        ]
        return m

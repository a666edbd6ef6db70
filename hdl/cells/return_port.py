"""Returns of ``refine2d``: checked against the request flags, then written.

A return is taken every cycle (``s_pix_tready`` stays high). In its first cycle
its band row and address are formed and its flags are read; in the second it is
accepted when it is in the band being processed (``top <= y <= bot``, ``x < W``,
zero padding), was requested and its request has left (it is not the one still on
offer on ``m_ray``), and has not been returned yet (the return accepted in
the cycle before, whose flag write is not visible yet, is compared by address).
An accepted return writes its pixel and sets its return flag; any other is counted
(``err``) and dropped. ``busy`` (the second cycle holds a return) is a register,
so the writers that yield the memories' write ports to a return look only at it.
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
        Flag read port.
    busy : out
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
        r_band = Signal()
        r_addr = Signal.like(self.f_addr)
        r_data = Signal.like(self.data)
        m.d.sync += [self.busy.eq(self.valid), r_band.eq(in_band), r_addr.eq(self.f_addr),
                     r_data.eq(self.data)]
        last_ok, last_addr = Signal(), Signal.like(self.f_addr)
        seen = last_ok & (last_addr == r_addr)
        m.d.comb += [
            self.accept.eq(self.busy & r_band & self.f_req & ~self.f_ret & ~seen),
            self.err.eq(self.busy & ~self.accept),
            self.w_en.eq(self.accept), self.w_addr.eq(r_addr), self.w_data.eq(r_data),
        ]
        m.d.sync += [last_ok.eq(self.accept), last_addr.eq(r_addr)]
        return m

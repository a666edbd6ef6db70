"""The 1D pass over a row that two bands share (or the frame's first or last row).

Every pixel of such a row that is not traced lies on an edge of OK cells above or
below it, and the deepest of those edges runs between the nearest traced pixels to
its left and right (the cells' sides on the row are nested, a deeper cell's side is
shorter and no traced pixel lies inside the deepest one). So its fill is the 1D fill
between those two traced pixels, which is what ``golden.refine2d`` writes there. The
pass reads the row's request flags and pixels left to right and hands each span
between two traced pixels that has a pixel inside to the fill engine as a ``row``
job. A pixel takes three stages: read (the read ports keep their data while the
enable is low), its flag registered (the band buffer's second stage), and its flag
and colour registered, where the span it ends is decided; while the fill-job queue
refuses a span, every stage holds (the read ports' enable).
"""

from amaranth import Module, Signal
from amaranth.lib import wiring, stream
from amaranth.lib.wiring import In, Out

from ..params import bits_for
from .cell_fill import fill_job_layout

__all__ = ["RowPass"]


class RowPass(wiring.Component):
    """Row pass (see the module docstring).

    Parameters
    ----------
    geo : BandGeometry

    Attributes
    ----------
    go : in
        Start a pass over band row ``dy`` (while idle).
    dy, ptop : in
    addr, en : out; pix, req : in
        Read of the band buffer and the flags (address and enable now; the flag the
        next cycle, the pixel two enabled cycles later; held while the enable is low).
    job : Out(stream.Signature(fill_job_layout))
    idle : out
    """

    def __init__(self, geo):
        self.geo = geo
        super().__init__({
            "go": In(1), "dy": In(geo.dyw), "ptop": In(geo.prw),
            "addr": Out(bits_for(geo.depth - 1)), "en": Out(1), "pix": In(geo.p.pixel_width), "req": In(1),
            "job": Out(stream.Signature(fill_job_layout(geo))), "idle": Out(1),
        })

    def elaborate(self, platform):
        m = Module()
        geo, w = self.geo, self.geo.p.width
        run = Signal()
        x = Signal(range(w + 1))
        # stage A: the pixel read; A2: its flag registered (its pixel in the band
        # buffer's registers); stage B: its flag and colour registered
        a_v, a_x = Signal(), Signal(geo.xw)
        a2_v, a2_x, a2_req = Signal(), Signal(geo.xw), Signal()
        dv, dx, d_req, d_pix = Signal(), Signal(geo.xw), Signal(), Signal(24)
        xa, ca = Signal(geo.xw), Signal(24)
        row = Signal(geo.dyw)
        emit = dv & d_req & (dx - xa > 1)
        adv = ~(emit & ~self.job.ready)
        pr = geo.prow(m, self.ptop, row, "pass_prow")
        m.d.comb += [self.addr.eq(geo.addr(x, pr)), self.en.eq(adv)]
        j = self.job.payload
        m.d.comb += [
            self.job.valid.eq(emit), j.x0.eq(xa), j.x1.eq(dx), j.dy0.eq(row), j.dy1.eq(row),
            j.row.eq(1), j.a.eq(ca), j.b.eq(d_pix), j.c.eq(ca), j.d.eq(d_pix),
            self.idle.eq(~run & ~a_v & ~a2_v & ~dv),
        ]
        with m.If(self.go & ~run & ~a_v & ~a2_v & ~dv):
            m.d.sync += [run.eq(1), x.eq(0), row.eq(self.dy), xa.eq(0)]
        with m.If(adv):
            with m.If(dv & d_req):
                m.d.sync += [xa.eq(dx), ca.eq(d_pix)]
            m.d.sync += [dv.eq(a2_v), dx.eq(a2_x), d_req.eq(a2_req), d_pix.eq(self.pix[:24]),
                         a2_v.eq(a_v), a2_x.eq(a_x), a2_req.eq(self.req),
                         a_v.eq(run & (x < w)), a_x.eq(x)]
            with m.If(run):
                m.d.sync += x.eq(x + 1)
                with m.If(x == w - 1):
                    m.d.sync += run.eq(0)
        return m

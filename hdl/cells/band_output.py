"""Writes finished rows of the band buffer out to ``m_fb`` in raster order.

Rows ``0..last`` of the band (band rows) are read one pixel per clock while
``m_fb`` takes them, and each pixel's flags are cleared as it is read, so its
physical row is clean for the band that reuses it. The frame-buffer address runs
on from one band to the next (``base + y*W + x``). The flag clear yields the
flags' write port to a return (``stall``).
"""

from amaranth import Module, Signal
from amaranth.lib import wiring, data, stream
from amaranth.lib.wiring import In, Out

from ..params import bits_for

__all__ = ["BandOutput", "fb_beat_layout"]


def fb_beat_layout(p):
    """A frame-buffer write: colour, first pixel of the frame, last of its row, address."""
    return data.StructLayout({"data": 24, "first": 1, "last": 1, "addr": p.addr_width})


class BandOutput(wiring.Component):
    """Raster output of band rows (see the module docstring).

    Parameters
    ----------
    geo : BandGeometry

    Attributes
    ----------
    go : in
        Write out band rows ``0..last`` (while idle).
    last, ptop : in
    stall : in
    addr, en : out; pix : in
        Band-buffer read (address and enable now, pixel two enabled cycles later; held
        while the enable is low).
    fw_en, fw_addr : out
        Flag clear.
    fb : Out(stream.Signature(fb_beat_layout))
    idle : out
    """

    def __init__(self, geo):
        self.geo = geo
        p = geo.p
        aw = bits_for(geo.depth - 1)
        super().__init__({
            "go": In(1), "last": In(geo.dyw), "ptop": In(geo.prw), "stall": In(1),
            "addr": Out(aw), "en": Out(1), "pix": In(p.pixel_width), "fw_en": Out(1), "fw_addr": Out(aw),
            "fb": Out(stream.Signature(fb_beat_layout(p))), "idle": Out(1),
        })

    def elaborate(self, platform):
        m = Module()
        geo, p = self.geo, self.geo.p
        w = p.width
        run = Signal()
        x, dy, last = Signal(geo.xw), Signal(geo.dyw), Signal(geo.dyw)
        # a pipeline that advances while the output register is free or moves out: the
        # read (its pixel in the band buffer's first stage), the buffer's registers, the
        # output register (the pixel on ``pix`` two enabled cycles after its read)
        v1, last1, addr1 = Signal(), Signal(), Signal(p.addr_width)
        v2, last2, addr2 = Signal(), Signal(), Signal(p.addr_width)
        fa = Signal(p.addr_width, init=p.base)       # address of the next pixel read
        adv = ~self.fb.valid | self.fb.ready
        # a read as the pipeline advances; never while a return writes the flags (the
        # clear would collide): a bubble instead. The read port's enable is ``adv``.
        rd = run & ~self.stall & adv
        pr = geo.prow(m, self.ptop, dy, "out_prow")
        here = geo.addr(x, pr)
        m.d.comb += [self.addr.eq(here), self.en.eq(adv), self.fw_en.eq(rd),
                     self.fw_addr.eq(here),
                     self.idle.eq(~run & ~v1 & ~v2 & ~self.fb.valid)]
        with m.If(self.go & ~run):
            m.d.sync += [run.eq(1), x.eq(0), dy.eq(0), last.eq(self.last)]
        with m.If(adv):
            m.d.sync += [self.fb.valid.eq(v2), self.fb.payload.data.eq(self.pix[:24]),
                         self.fb.payload.last.eq(last2), self.fb.payload.addr.eq(addr2),
                         self.fb.payload.first.eq(addr2 == p.base),
                         v2.eq(v1), last2.eq(last1), addr2.eq(addr1),
                         v1.eq(rd), last1.eq(x == w - 1), addr1.eq(fa)]
        with m.If(rd):
            m.d.sync += [fa.eq(fa + 1), x.eq(x + 1)]
            with m.If(x == w - 1):
                m.d.sync += [x.eq(0), dy.eq(dy + 1)]
                with m.If(dy == last):
                    m.d.sync += run.eq(0)
        return m

"""Tests one cell after another and decides what becomes of each.

A cell (``x0, x1`` and band rows ``dy0, dy1``) is taken from the queue, its four
corners are read from the band buffer (one per cycle) into a
:class:`~hdl.cells.corner_test.CornerTest`. An OK cell becomes a fill job with its
corners' colours. A failed cell is cut through its centre (only along a side longer
than 1, as ``golden.refine2d``): its new pixels (the centre and the edge midpoints,
up to five) go out as request candidates, then its children (two or four; a child
with both sides at most 1 has no pixel to fill and is left out) back to the queue.
"""

from amaranth import Module, Signal, Mux, Array
from amaranth.lib import wiring, data, stream
from amaranth.lib.wiring import In, Out

from ..params import bits_for
from .corner_test import CornerTest
from .cell_fill import fill_job_layout
from .ray_requests import candidate_layout

__all__ = ["CellTester", "cell_layout"]


def cell_layout(geo):
    """A cell: columns ``x0 <= x1`` and band rows ``dy0 <= dy1`` of its corners."""
    return data.StructLayout({"x0": geo.xw, "x1": geo.xw, "dy0": geo.dyw, "dy1": geo.dyw})


def live(x0, x1, y0, y1):
    """A cell with a pixel that is not a corner."""
    return (x1 - x0 > 1) | (y1 - y0 > 1)


class CellTester(wiring.Component):
    """Cell test and cut (see the module docstring).

    Parameters
    ----------
    geo : BandGeometry

    Attributes
    ----------
    cell : In(stream.Signature(cell_layout))
    ptop : in
    c_addr : out; c_data : in
        Band-buffer read port (address now, pixel the next cycle).
    eps : in (only with an ``eps`` port)
    cand : Out(stream.Signature(candidate_layout))
    child : Out(stream.Signature(cell_layout))
    job : Out(stream.Signature(fill_job_layout))
    ok_inc, fail_inc : out
        A cell was found OK / failed this cycle.
    idle : out
    """

    def __init__(self, geo):
        self.geo = geo
        p = geo.p
        sig = {
            "cell": In(stream.Signature(cell_layout(geo))), "ptop": In(geo.prw),
            "c_addr": Out(bits_for(geo.depth - 1)), "c_data": In(p.pixel_width),
            "cand": Out(stream.Signature(candidate_layout(geo))),
            "child": Out(stream.Signature(cell_layout(geo))),
            "job": Out(stream.Signature(fill_job_layout(geo))),
            "ok_inc": Out(1), "fail_inc": Out(1), "idle": Out(1),
        }
        if p.eps is None:
            sig["eps"] = In(9)
        super().__init__(sig)

    def elaborate(self, platform):
        m = Module()
        geo, p = self.geo, self.geo.p
        m.submodules.test = t = CornerTest(p.eps, p.id_bits)
        if p.eps is None:
            m.d.comb += t.eps.eq(self.eps)
        c = Signal(cell_layout(geo))
        cols = [Signal(24, name=f"corner{k}") for k in range(4)]
        k = Signal(range(6))
        xm, ym = Signal(geo.xw), Signal(geo.dyw)
        xcut, ycut = Signal(), Signal()
        m.d.comb += [xm.eq((c.x0 + c.x1) >> 1), ym.eq((c.dy0 + c.dy1) >> 1),
                     xcut.eq(c.x1 - c.x0 > 1), ycut.eq(c.dy1 - c.dy0 > 1)]
        # corner k: A (x0, dy0), B (x1, dy0), C (x0, dy1), D (x1, dy1)
        kx = Mux(k[0], c.x1, c.x0)
        ky = Mux(k[1], c.dy1, c.dy0)
        pr = geo.prow(m, self.ptop, ky, "corner_prow")
        m.d.comb += self.c_addr.eq(geo.addr(kx, pr))
        with m.FSM():
            with m.State("IDLE"):
                m.d.comb += [self.cell.ready.eq(1), self.idle.eq(~self.cell.valid)]
                with m.If(self.cell.valid):
                    m.d.sync += [c.eq(self.cell.payload), k.eq(0)]
                    m.next = "READ"
            with m.State("READ"):
                # address of corner k this cycle, its pixel the next; k = 4: the last pixel
                m.d.sync += k.eq(k + 1)
                with m.If(k != 0):
                    m.d.comb += [t.en.eq(1), t.first.eq(k == 1), t.pix.eq(self.c_data)]
                    m.d.sync += Array(cols)[k - 1].eq(self.c_data[:24])
                with m.If(k == 4):
                    m.next = "DECIDE"
            with m.State("DECIDE"):
                self._decide(m, t, c, cols, k)
            with m.State("CANDIDATES"):
                self._candidates(m, c, xm, ym, xcut, ycut, k)
            with m.State("CHILDREN"):
                self._children(m, c, xm, ym, xcut, ycut, k)
        return m

    def _decide(self, m, t, c, cols, k):
        job = self.job.payload
        m.d.comb += [job.x0.eq(c.x0), job.x1.eq(c.x1), job.dy0.eq(c.dy0), job.dy1.eq(c.dy1),
                     job.row.eq(0), job.a.eq(cols[0]), job.b.eq(cols[1]),
                     job.c.eq(cols[2]), job.d.eq(cols[3])]
        with m.If(t.ok):
            m.d.comb += self.job.valid.eq(1)
            with m.If(self.job.ready):
                m.d.comb += self.ok_inc.eq(1)
                m.next = "IDLE"
        with m.Else():
            m.d.comb += self.fail_inc.eq(1)
            m.d.sync += k.eq(0)
            m.next = "CANDIDATES"

    def _candidates(self, m, c, xm, ym, xcut, ycut, k):
        """Up to five new pixels: top and bottom midpoints, left and right midpoints, centre."""
        want = Array([xcut, xcut, ycut, ycut, xcut & ycut, 0])[k]
        cx = Array([xm, xm, c.x0, c.x1, xm, xm])[k]
        cy = Array([c.dy0, c.dy1, ym, ym, ym, ym])[k]
        m.d.comb += [self.cand.valid.eq(want), self.cand.payload.x.eq(cx),
                     self.cand.payload.dy.eq(cy)]
        with m.If(~want | self.cand.ready):
            m.d.sync += k.eq(k + 1)
            with m.If(k == 4):
                m.d.sync += k.eq(0)
                m.next = "CHILDREN"

    def _children(self, m, c, xm, ym, xcut, ycut, k):
        """Children in the order (left, top), (right, top), (left, bottom), (right, bottom)."""
        a, b = k[0], k[1]
        x0 = Mux(a, xm, c.x0)
        x1 = Mux(a, c.x1, Mux(xcut, xm, c.x1))
        y0 = Mux(b, ym, c.dy0)
        y1 = Mux(b, c.dy1, Mux(ycut, ym, c.dy1))
        want = (xcut | ~a) & (ycut | ~b) & live(x0, x1, y0, y1)
        ch = self.child.payload
        m.d.comb += [self.child.valid.eq(want), ch.x0.eq(x0), ch.x1.eq(x1),
                     ch.dy0.eq(y0), ch.dy1.eq(y1)]
        with m.If(~want | self.child.ready):
            m.d.sync += k.eq(k + 1)
            with m.If(k == 3):
                m.next = "IDLE"

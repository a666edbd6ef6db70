"""Tests one cell after another and decides what becomes of each.

Two stages. The read stage takes a cell (``x0, x1`` and band rows ``dy0, dy1``) from
the queue and reads its four corners from the band buffer (one per cycle; each
registered after the buffer's two stages, so tested three cycles after its address) into a
:class:`~hdl.cells.corner_test.CornerTest`; the emit stage meanwhile finishes the cell
before: an OK cell becomes a fill job with its corners' colours; a failed cell is cut through its centre (only along a side longer
than 1, as ``golden.refine2d``): its new pixels (the centre and the edge midpoints,
up to five) go out as request candidates and its children (two or four; a child
with both sides at most 1 has no pixel to fill and is left out) back to the queue,
one of each per cycle.
"""

from amaranth import Module, Signal, Mux, Array, C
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
        Band-buffer read port (address now, pixel two cycles later).
    eps : in (only with an ``eps`` port)
    cand : Out(stream.Signature(candidate_layout))
    child : Out(stream.Signature(cell_layout))
    job : Out(stream.Signature(fill_job_layout))
    ok_inc, fail_inc : out
        A cell was found OK / failed the cycle before (registers: the statistics'
        counters do not wait on the corner test's compares).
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
        # read stage: the cell whose corners are read
        rc = Signal(cell_layout(geo))
        cols = [Signal(24, name=f"corner{k}") for k in range(4)]
        k = Signal(range(7))
        c_reg = Signal.like(self.c_data)   # the pixel addressed three cycles before
        m.d.sync += c_reg.eq(self.c_data)
        # emit stage: a tested cell, its corners' colours and its result
        e_full, e_ok, ek = Signal(), Signal(), Signal(range(5))
        c = Signal(cell_layout(geo))
        ecols = [Signal(24, name=f"e_corner{n}") for n in range(4)]
        # corner k: A (x0, dy0), B (x1, dy0), C (x0, dy1), D (x1, dy1)
        kx = Mux(k[0], rc.x1, rc.x0)
        ky = Mux(k[1], rc.dy1, rc.dy0)
        pr = geo.prow(m, self.ptop, ky, "corner_prow")
        m.d.comb += self.c_addr.eq(geo.addr(kx, pr))
        self.cut, cut_loads = self._cut(m, rc)
        e_done = Signal()                         # the emit stage finishes its cell now
        r_idle = Signal()
        # the emit stage first: a cell moved into it below overrides its updates
        with m.If(e_done):
            m.d.sync += e_full.eq(0)
        with m.If(e_full & ~e_ok):
            self._emit(m, c, ek, e_done)
        self._job(m, c, ecols, e_full & e_ok, e_done)
        # read stage: 0 idle, 1 reading, 2 tested (an If chain: every code of the
        # state register covered)
        state = Signal(2)
        m.d.sync += [self.ok_inc.eq(0), self.fail_inc.eq(0)]
        with m.If(state == 0):
            m.d.comb += [self.cell.ready.eq(1), r_idle.eq(1)]
            with m.If(self.cell.valid):
                m.d.sync += [rc.eq(self.cell.payload), k.eq(0)]
                m.d.sync += state.eq(1)
        with m.Elif(state == 1):
            # address of corner k this cycle, its pixel in c_reg three cycles later (the
            # band buffer's two stages and c_reg); k = 6: the last pixel
            m.d.sync += k.eq(k + 1)
            with m.If(k >= 3):
                m.d.comb += [t.en.eq(1), t.first.eq(k == 3), t.pix.eq(c_reg)]
                for n, col in enumerate(cols):
                    with m.If(k == n + 3):
                        m.d.sync += col.eq(c_reg[:24])
            with m.If(k == 6):
                m.d.sync += state.eq(2)
        with m.Else():
            with m.If(~e_full | e_done):
                m.d.sync += [e_full.eq(1), e_ok.eq(t.ok), ek.eq(0), c.eq(rc)] + cut_loads
                m.d.sync += [ec.eq(col) for ec, col in zip(ecols, cols)]
                m.d.sync += [self.ok_inc.eq(t.ok), self.fail_inc.eq(~t.ok)]
                m.d.sync += state.eq(0)
        m.d.comb += self.idle.eq(r_idle & ~self.cell.valid & ~e_full)
        return m

    def _job(self, m, c, cols, want, e_done):
        job = self.job.payload
        m.d.comb += [job.x0.eq(c.x0), job.x1.eq(c.x1), job.dy0.eq(c.dy0), job.dy1.eq(c.dy1),
                     job.row.eq(0), job.a.eq(cols[0]), job.b.eq(cols[1]),
                     job.c.eq(cols[2]), job.d.eq(cols[3]), self.job.valid.eq(want)]
        with m.If(want & self.job.ready):
            m.d.comb += e_done.eq(1)

    def _cut(self, m, c):
        """The cut of cell ``c`` as registers loaded with the emit stage (so the emit
        stage's streams hang on registers only): centre ``xm``, ``ym``, the sides cut,
        and which of the four children have a pixel to fill."""
        xm, ym = Signal(self.geo.xw), Signal(self.geo.dyw)
        xcut, ycut = Signal(), Signal()
        m.d.comb += [xm.eq((c.x0 + c.x1) >> 1), ym.eq((c.dy0 + c.dy1) >> 1),
                     xcut.eq(c.x1 - c.x0 > 1), ycut.eq(c.dy1 - c.dy0 > 1)]
        bits = []
        for n in range(4):
            a, b = n & 1, n >> 1
            x0 = xm if a else c.x0
            x1 = c.x1 if a else Mux(xcut, xm, c.x1)
            y0 = ym if b else c.dy0
            y1 = c.dy1 if b else Mux(ycut, ym, c.dy1)
            bits.append((xcut if a else 1) & (ycut if b else 1) & live(x0, x1, y0, y1))
        now = (xm, ym, xcut, ycut, bits)
        regs = (Signal(self.geo.xw, name="e_xm"), Signal(self.geo.dyw, name="e_ym"),
                Signal(name="e_xcut"), Signal(name="e_ycut"),
                [Signal(name=f"e_child{n}") for n in range(4)])
        loads = [r.eq(v) for r, v in zip(regs[:4], now[:4])] + \
                [r.eq(v) for r, v in zip(regs[4], now[4])]
        return regs, loads

    def _emit(self, m, c, k, e_done):
        """A failed cell: candidate ``k`` (top and bottom midpoints, left and right
        midpoints, centre) and child ``k`` ((left, top), (right, top), (left, bottom),
        (right, bottom)) in the same cycle, ``k = 0..4``."""
        xm, ym, xcut, ycut, kmask = self.cut
        # tables padded to every code of k (Verilator: no CASEINCOMPLETE)
        pad = (1 << len(k)) - 5
        want_c = Array([xcut, xcut, ycut, ycut, xcut & ycut] + [C(0, 1)] * pad)[k]
        cx = Array([xm, xm, c.x0, c.x1] + [xm] * (pad + 1))[k]
        cy = Array([c.dy0, c.dy1] + [ym] * (pad + 3))[k]
        # candidate k and child k are two streams: each is offered until it transfers
        sent_c, sent_k = Signal(), Signal()
        m.d.comb += [self.cand.valid.eq(want_c & ~sent_c), self.cand.payload.x.eq(cx),
                     self.cand.payload.dy.eq(cy)]
        a, b = k[0], k[1]
        x0 = Mux(a, xm, c.x0)
        x1 = Mux(a, c.x1, Mux(xcut, xm, c.x1))
        y0 = Mux(b, ym, c.dy0)
        y1 = Mux(b, c.dy1, Mux(ycut, ym, c.dy1))
        want_k = Array(list(kmask) + [C(0, 1)] * (pad + 1))[k]
        ch = self.child.payload
        m.d.comb += [self.child.valid.eq(want_k & ~sent_k), ch.x0.eq(x0), ch.x1.eq(x1),
                     ch.dy0.eq(y0), ch.dy1.eq(y1)]
        done_c = ~self.cand.valid | self.cand.ready
        done_k = ~self.child.valid | self.child.ready
        with m.If(done_c & done_k):
            m.d.sync += [k.eq(k + 1), sent_c.eq(0), sent_k.eq(0)]
            with m.If(k == 4):
                m.d.comb += e_done.eq(1)
        with m.Else():
            m.d.sync += [sent_c.eq(sent_c | (self.cand.valid & self.cand.ready)),
                         sent_k.eq(sent_k | (self.child.valid & self.child.ready))]

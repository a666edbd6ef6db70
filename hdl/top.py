"""The interpolation unit: top level with exactly the ports of CONTRACT section 4.

``InterpUnit(width, height, step, eps=None|int, fill="average"|"linear", ...)``
connects the streams (:mod:`hdl.payloads`) of
:class:`~hdl.row_control.RowControl`, :class:`~hdl.pe_array.PEArray`,
:class:`~hdl.fill_engine.FillEngine` and
:class:`~hdl.fb_writer.FrameBufferWriter` (one ``wiring.connect`` per stream),
adapts the flat contract ports to them, and adds the frame control
(``start``/``busy``/``done``), the latched tolerance and the statistics.
An accepted ``start`` also synchronously clears every datapath register, so
a frame never sees state left over from the one before.
"""

from amaranth import Module, Signal, Cat, ResetInserter
from amaranth.lib import wiring
from amaranth.lib.wiring import In

from .params import UnitParams
from .row_control import RowControl
from .pe_array import PEArray
from .fill_engine import FillEngine
from .fb_writer import FrameBufferWriter
from .unit_ports import unit_signature, frame_statistics

__all__ = ["InterpUnit"]


class InterpUnit(wiring.Component):
    """Row interpixel interpolation unit (CONTRACT section 4).

    Parameters
    ----------
    width, height, step, eps, fill, base, rows, pending, lanes, fill_fifo, stagger, id_bits, step_y, tid_bits
        See :class:`~hdl.params.UnitParams`; alternatively pass ``params=``.

    Attributes
    ----------
    start, busy, done
        Frame control.
    eps : Signal(9), in
        Tolerance, only when ``eps`` is ``None``; sampled at ``start``.
    m_ray_tvalid, m_ray_tready, m_ray_tdata
        Ray requests ``{y, x}``.
    s_pix_tvalid, s_pix_tready, s_pix_tdata, s_pix_tuser
        Traced colours, ``tuser`` = ``{y, x}`` of the request, any order; with
        ``id_bits = m > 0``, ``tuser`` = ``{id[m-1:0], pad, y, x}`` (the ID bits
        above the byte-padded coordinates).
    m_fb_tvalid, m_fb_tready, m_fb_tdata, m_fb_tuser, m_fb_tlast, m_fb_addr
        Frame-buffer writes in raster order.
    m_ray_tid, s_pix_tid
        Only with ``tid_bits = T > 0``: the request's ``T``-bit ID and its echo on the
        return (a centre ray's PE entry number, or the grid ID ``2**T - 1``).
    stat_rays, stat_ok_segments, stat_failed_tests : out
        Rays requested, passed and failed ``ok()`` tests of the current /
        last frame (cleared at ``start``).
    stat_cycles : out
        Cycles of the last completed frame (``start`` accepted to ``done``).
    stat_errors : out
        Returns that were never requested by this frame, or duplicates of a grid
        pixel already returned (dropped), this frame; a return in the cycle
        ``start`` is accepted counts for the new frame.
    error : out
        Sticky: some return was dropped since reset.
    """

    def __init__(self, width=None, height=None, step=None, eps=None, fill="average", *,
                 base=0, rows=None, pending=None, lanes=2, fill_fifo=None, stagger=0, id_bits=0,
                 step_y=0, tid_bits=0,
                 params=None):
        if params is None:
            params = UnitParams(width=width, height=height, step=step, eps=eps, fill=fill,
                                base=base, rows=rows, pending=pending, lanes=lanes,
                                fill_fifo=fill_fifo, stagger=stagger, id_bits=id_bits,
                                step_y=step_y, tid_bits=tid_bits)
        elif not isinstance(params, UnitParams):
            raise TypeError(f"params must be a UnitParams, not {params!r}")
        self.params = p = params
        super().__init__(unit_signature(p))

    def elaborate(self, platform):
        if self.params.step_y:
            return self._elaborate_cells()
        m = Module()
        p = self.params
        xw, yw, cw = p.xw, p.yw, p.coord_bytes_width

        accept = Signal()
        m.d.comb += accept.eq(self.start & ~self.busy)

        rc = RowControl(p)
        pe = PEArray(p)
        fe = FillEngine(p)
        fb = FrameBufferWriter(p)
        for name, sub in (("rowctl", rc), ("pe", pe), ("fill", fe), ("fbw", fb)):
            m.submodules[name] = ResetInserter(accept)(sub)

        if p.eps is None:
            eps_r = Signal(9)
            with m.If(accept):
                m.d.sync += eps_r.eq(self.eps)
            m.d.comb += pe.eps.eq(eps_r)

        # the flat contract ports <-> the internal streams
        ray, pix, beat = rc.ray.payload, rc.pix.payload, fb.fb.payload
        m.d.comb += [
            self.m_ray_tvalid.eq(rc.ray.valid), rc.ray.ready.eq(self.m_ray_tready),
            self.m_ray_tdata.eq(Cat(ray.x, ray.y)),
            rc.pix.valid.eq(self.s_pix_tvalid), self.s_pix_tready.eq(rc.pix.ready),
            pix.x.eq(self.s_pix_tuser[:xw]), pix.y.eq(self.s_pix_tuser[xw:xw + yw]),
            pix.data.eq(Cat(self.s_pix_tdata, self.s_pix_tuser[cw:]) if p.id_bits
                        else self.s_pix_tdata),     # the ID bits above the colour
            rc.pix_pad_ok.eq(self.s_pix_tuser[xw + yw:cw] == 0 if cw > xw + yw else 1),
            self.m_fb_tvalid.eq(fb.fb.valid), fb.fb.ready.eq(self.m_fb_tready),
            self.m_fb_tdata.eq(beat.data), self.m_fb_tuser.eq(beat.first),
            self.m_fb_tlast.eq(beat.last), self.m_fb_addr.eq(beat.addr),
        ]
        if p.tid_bits:      # the request ID out with the ray, echoed back with the return
            m.d.comb += [self.m_ray_tid.eq(ray.tid), pix.tid.eq(self.s_pix_tid),
                         pe.arrive.eq(self.s_pix_tid), pe.job_level.eq(fe.job_level)]
        m.d.comb += [rc.run.eq(self.busy), rc.y_drain.eq(fb.y_drain), pe.y_drain.eq(fb.y_drain),
                     pe.pre.eq(rc.pre)]
        wiring.connect(m, pe.ref, rc.ref)             # centre-ray requests
        wiring.connect(m, rc.ret, pe.ret)             # returns offered to the tag match
        wiring.connect(m, rc.seg, pe.seg)             # grid segments
        wiring.connect(m, pe.job, fe.job)             # fill jobs
        wiring.connect(m, rc.traced, fb.traced)       # traced colours -> line buffer
        wiring.connect(m, fe.fill, fb.fill)           # interior pixels -> line buffer

        # frame control
        frame_statistics(m, self, accept, fb.frame_done, pe.ok_inc, pe.fail_inc)
        # stat_errors + 1 is kept in its own register, so a dropped return only
        # selects it (the increment's carry chain is off the return router's path)
        errors_next = Signal(p.count_width, init=1)
        with m.If(accept):
            m.d.sync += errors_next.eq(self.s_pix_tvalid + 1)
        with m.If(rc.err | (accept & self.s_pix_tvalid)):
            m.d.sync += self.error.eq(1)
            with m.If(~accept):
                m.d.sync += [self.stat_errors.eq(errors_next), errors_next.eq(errors_next + 1)]
        return m

    def _elaborate_cells(self):
        """``step_y > 0``: the 2D adaptive step unit (:mod:`hdl.cells`) behind these ports."""
        from .cells import Refine2dUnit
        m = Module()
        m.submodules.cells = u = Refine2dUnit(self.params)
        for name, member in self.signature.members.items():
            ours, theirs = getattr(self, name), getattr(u, name)
            m.d.comb += (theirs.eq(ours) if member.flow == In else ours.eq(theirs))
        return m

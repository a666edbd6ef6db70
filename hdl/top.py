"""The interpolation unit: top level with exactly the ports of SPEC section 4.

``InterpUnit(width, height, step, eps=None|int, fill="average"|"linear", ...)``
wires :class:`~hdl.row_control.RowControl`, :class:`~hdl.pe_array.PEArray`,
:class:`~hdl.fill_engine.FillEngine` and
:class:`~hdl.fb_writer.FrameBufferWriter`, and adds the frame control
(``start``/``busy``/``done``), the latched tolerance and the statistics.
An accepted ``start`` also synchronously clears every datapath register, so
a frame never sees state left over from the one before.
"""

from amaranth import Module, Signal, Cat, ResetInserter
from amaranth.lib import wiring
from amaranth.lib.wiring import In, Out

from .params import UnitParams
from .row_control import RowControl
from .pe_array import PEArray
from .fill_engine import FillEngine
from .fb_writer import FrameBufferWriter

__all__ = ["InterpUnit"]


class InterpUnit(wiring.Component):
    """Row interpixel interpolation unit (SPEC section 4).

    Parameters
    ----------
    width, height, step, eps, fill, base, rows, pending, lanes, fill_fifo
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
        Traced colours, ``tuser`` = ``{y, x}`` of the request, any order.
    m_fb_tvalid, m_fb_tready, m_fb_tdata, m_fb_tuser, m_fb_tlast, m_fb_addr
        Frame-buffer writes in raster order.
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
                 base=0, rows=None, pending=None, lanes=2, fill_fifo=4, params=None):
        if params is None:
            params = UnitParams(width=width, height=height, step=step, eps=eps, fill=fill,
                                base=base, rows=rows, pending=pending, lanes=lanes,
                                fill_fifo=fill_fifo)
        elif not isinstance(params, UnitParams):
            raise TypeError(f"params must be a UnitParams, not {params!r}")
        self.params = p = params
        cw = p.coord_bytes_width
        sig = {
            "start": In(1), "busy": Out(1), "done": Out(1),
            "m_ray_tvalid": Out(1), "m_ray_tready": In(1), "m_ray_tdata": Out(cw),
            "s_pix_tvalid": In(1), "s_pix_tready": Out(1), "s_pix_tdata": In(24),
            "s_pix_tuser": In(cw),
            "m_fb_tvalid": Out(1), "m_fb_tready": In(1), "m_fb_tdata": Out(24),
            "m_fb_tuser": Out(1), "m_fb_tlast": Out(1), "m_fb_addr": Out(p.addr_width),
            "stat_rays": Out(p.count_width), "stat_ok_segments": Out(p.count_width),
            "stat_failed_tests": Out(p.count_width), "stat_cycles": Out(p.cycle_width),
            "stat_errors": Out(p.count_width), "error": Out(1),
        }
        if p.eps is None:
            sig = {"eps": In(9), **sig}
        super().__init__(sig)

    def elaborate(self, platform):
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

        # ray requests and returns
        m.d.comb += [
            rc.run.eq(self.busy),
            rc.y_drain.eq(fb.y_drain), pe.y_drain.eq(fb.y_drain),
            self.m_ray_tvalid.eq(rc.ray_valid),
            rc.ray_ready.eq(self.m_ray_tready),
            self.m_ray_tdata.eq(Cat(rc.ray_x, rc.ray_y)),
            rc.ref_valid.eq(pe.req_valid), pe.req_ready.eq(rc.ref_ready),
            rc.ref_y.eq(pe.req_y), rc.ref_x.eq(pe.req_x),
            rc.pix_valid.eq(self.s_pix_tvalid), self.s_pix_tready.eq(rc.pix_ready),
            rc.pix_x.eq(self.s_pix_tuser[:xw]), rc.pix_y.eq(self.s_pix_tuser[xw:xw + yw]),
            rc.pix_data.eq(self.s_pix_tdata),
            rc.pix_pad_ok.eq(self.s_pix_tuser[xw + yw:] == 0 if cw > xw + yw else 1),
            pe.pre_y.eq(rc.pre_y), pe.pre_x.eq(rc.pre_x),
            pe.ret_valid.eq(rc.ret_valid), pe.ret_y.eq(rc.ret_y), pe.ret_x.eq(rc.ret_x),
            pe.ret_data.eq(rc.ret_data), rc.ret_hit.eq(pe.ret_hit),
            # grid segments
            pe.grid_valid.eq(rc.seg_valid), rc.seg_ready.eq(pe.grid_ready),
            pe.grid_y.eq(rc.seg_y), pe.grid_x0.eq(rc.seg_x0), pe.grid_x1.eq(rc.seg_x1),
            pe.grid_a.eq(rc.seg_a), pe.grid_b.eq(rc.seg_b),
            # fill jobs
            fe.job_valid.eq(pe.fill_valid), pe.fill_ready.eq(fe.job_ready),
            fe.job_slot.eq(pe.fill_slot), fe.job_x0.eq(pe.fill_x0),
            fe.job_n0.eq(pe.fill_n0), fe.job_n1.eq(pe.fill_n1),
            fe.job_c0.eq(pe.fill_c0), fe.job_c1.eq(pe.fill_c1), fe.job_c2.eq(pe.fill_c2),
            fe.job_en0.eq(pe.fill_en0), fe.job_en1.eq(pe.fill_en1),
            # line buffer writes
            fb.ret_valid.eq(rc.lbw_valid), fb.ret_slot.eq(rc.lbw_slot),
            fb.ret_x.eq(rc.lbw_x), fb.ret_data.eq(rc.lbw_data),
            fb.fill_valid.eq(fe.wr_valid), fe.wr_ready.eq(fb.fill_ready),
            fb.fill_slot.eq(fe.wr_slot), fb.fill_x.eq(fe.wr_x), fb.fill_data.eq(fe.wr_data),
            # frame-buffer stream
            self.m_fb_tvalid.eq(fb.fb_valid), fb.fb_ready.eq(self.m_fb_tready),
            self.m_fb_tdata.eq(fb.fb_data), self.m_fb_tuser.eq(fb.fb_first),
            self.m_fb_tlast.eq(fb.fb_last), self.m_fb_addr.eq(fb.fb_addr),
        ]

        # frame control
        cycles = Signal(p.cycle_width)
        m.d.sync += self.done.eq(0)
        with m.If(accept):
            # a return in the cycle a start is accepted was never requested by the new
            # frame, and the inserted reset clears RowControl's return register: count
            # it here (tready is always 1, so tvalid is a transfer)
            m.d.sync += [self.busy.eq(1), cycles.eq(1), self.stat_rays.eq(0),
                         self.stat_ok_segments.eq(0), self.stat_failed_tests.eq(0),
                         self.stat_errors.eq(self.s_pix_tvalid)]
        with m.Elif(self.busy):
            m.d.sync += cycles.eq(cycles + 1)
            with m.If(fb.frame_done):
                m.d.sync += [self.busy.eq(0), self.done.eq(1), self.stat_cycles.eq(cycles)]
            with m.If(self.m_ray_tvalid & self.m_ray_tready):
                m.d.sync += self.stat_rays.eq(self.stat_rays + 1)
            m.d.sync += [
                self.stat_ok_segments.eq(self.stat_ok_segments + pe.ok_inc),
                self.stat_failed_tests.eq(self.stat_failed_tests + pe.fail_inc),
            ]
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

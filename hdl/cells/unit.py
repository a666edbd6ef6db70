"""``refine2d`` unit: :class:`~hdl.cells.band_control.BandControl` behind the ports of
CONTRACT section 4 and the frame control of :class:`hdl.top.InterpUnit`."""

from amaranth import Module, Signal, Cat, ResetInserter
from amaranth.lib import wiring

from ..unit_ports import unit_signature, frame_statistics
from .band_control import BandControl

__all__ = ["Refine2dUnit"]


class Refine2dUnit(wiring.Component):
    """The 2D adaptive step unit; ports, frame control and statistics as
    :class:`hdl.top.InterpUnit` (``stat_ok_segments`` / ``stat_failed_tests`` count
    OK and failed cells).

    Parameters
    ----------
    params : UnitParams
        With ``step_y > 0``.
    """

    def __init__(self, params):
        if not params.step_y:
            raise ValueError("Refine2dUnit needs step_y in 1..16 (step_y = 0 is the row unit)")
        self.params = p = params
        super().__init__(unit_signature(p))

    def elaborate(self, platform):
        m = Module()
        p = self.params
        xw, yw, cw = p.xw, p.yw, p.coord_bytes_width
        accept = Signal()
        m.d.comb += accept.eq(self.start & ~self.busy)
        m.submodules.bands = bc = ResetInserter(accept)(BandControl(p))
        if p.eps is None:
            eps_r = Signal(9)
            with m.If(accept):
                m.d.sync += eps_r.eq(self.eps)
            m.d.comb += bc.eps.eq(eps_r)
        # every row written out clears its flags: after a frame that ended they are clean
        clean, need_clear = Signal(), Signal(init=1)
        with m.If(accept):
            m.d.sync += [need_clear.eq(~clean), clean.eq(0)]
        with m.If(bc.frame_done):
            m.d.sync += clean.eq(1)
        m.d.comb += bc.need_clear.eq(need_clear)
        ray, beat = bc.ray.payload, bc.fb.payload
        m.d.comb += [
            bc.run.eq(self.busy),
            self.m_ray_tvalid.eq(bc.ray.valid), bc.ray.ready.eq(self.m_ray_tready),
            self.m_ray_tdata.eq(Cat(ray.x, ray.y)),
            self.s_pix_tready.eq(1),
            bc.pix_valid.eq(self.s_pix_tvalid & self.busy),
            bc.pix_x.eq(self.s_pix_tuser[:xw]), bc.pix_y.eq(self.s_pix_tuser[xw:xw + yw]),
            bc.pix_data.eq(Cat(self.s_pix_tdata, self.s_pix_tuser[cw:]) if p.id_bits
                           else self.s_pix_tdata),
            bc.pix_pad_ok.eq(self.s_pix_tuser[xw + yw:cw] == 0 if cw > xw + yw else 1),
            self.m_fb_tvalid.eq(bc.fb.valid), bc.fb.ready.eq(self.m_fb_tready),
            self.m_fb_tdata.eq(beat.data), self.m_fb_tuser.eq(beat.first),
            self.m_fb_tlast.eq(beat.last), self.m_fb_addr.eq(beat.addr),
        ]
        self._frame_control(m, bc, accept)
        return m

    def _frame_control(self, m, bc, accept):
        frame_statistics(m, self, accept, bc.frame_done, bc.ok_inc, bc.fail_inc)
        # a return while idle (never requested) is an error as well; it may meet the
        # band control's error of a return one cycle older (the last busy cycle): both count
        idle_stray = self.s_pix_tvalid & ~self.busy & ~accept
        with m.If(idle_stray | bc.err | (accept & self.s_pix_tvalid)):
            m.d.sync += self.error.eq(1)
            with m.If(~accept):
                m.d.sync += self.stat_errors.eq(self.stat_errors + idle_stray + bc.err)
        return m

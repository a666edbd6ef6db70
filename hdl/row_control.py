"""Row and refinement control: grid requests, ray arbitration, return routing, row launcher.

Four parts, each its own component, connected here:

- :class:`~hdl.grid_issuer.GridIssuer`: for rows ``y = 0..H-1`` requests the
  grid pixels of CONTRACT 3, starting a row only when its line-buffer slot
  ``y mod R`` is free (the frame-buffer writer has drained row ``y - R``);
- :class:`~hdl.ray_arbiter.RayArbiter`: one registered ``m_ray`` output;
  centre-pixel refinements from the PE array have priority over grid requests;
- :class:`~hdl.return_router.ReturnRouter`: every return is registered twice
  (``s_pix_tready`` is always high), then classified: the centre of a waiting PE
  entry, a requested grid pixel (to the grid colour store, counted), or an error
  (counted and dropped); traced colours of both good kinds go to the line buffer;
- :class:`~hdl.row_launcher.RowLauncher`: once every grid pixel of row ``y`` has
  returned (rows are launched in order), walks the grid colour store and hands
  the PE array the row's grid segments, one per clock.
"""

from amaranth import Module
from amaranth.lib import wiring, stream
from amaranth.lib.wiring import In, Out

from .grid_issuer import GridIssuer
from .ray_arbiter import RayArbiter
from .return_router import ReturnRouter
from .row_launcher import RowLauncher
from .payloads import ray_layout, return_layout, lb_write_layout, segment_layout

__all__ = ["RowControl"]


class RowControl(wiring.Component):
    """Grid issue, ray arbitration, return routing and row launching.

    Parameters
    ----------
    params : UnitParams

    Attributes
    ----------
    run : in
        A frame is in progress (gates grid issue).
    y_drain : in
        Row the frame-buffer writer is draining (rows below are out).
    ray : Out(stream.Signature(ray_layout))
        The ray-request stream (registered; AXI4-Stream rules).
    ref : In(stream.Signature(ray_layout))
        Refinement requests from the PE array.
    pix : In(stream.Signature(return_layout, always_ready=True))
        Returns from the tracer.
    pix_pad_ok : in
        The padding bits of the return's ``tuser`` are zero (else it is an error).
    pre : Out(ray_layout)
        A return's tag as it arrived (stage A), for the PE array's tag match.
    ret : Out(stream.Signature(return_layout))
        The return one cycle later (stage B), offered to the PE array, whose
        ``ready`` says it was a waiting centre (taken there).
    traced : Out(stream.Signature(lb_write_layout, always_ready=True))
        Traced colour to write into the line buffer (registered).
    seg : Out(stream.Signature(segment_layout))
        Grid segments to the PE array.
    err : out
        A return that was never requested was dropped this cycle.
    """

    def __init__(self, params):
        p = self.p = params
        super().__init__({
            "run": In(1), "y_drain": In(p.yw + 1),
            "ray": Out(stream.Signature(ray_layout(p))),
            "ref": In(stream.Signature(ray_layout(p))),
            "pix": In(stream.Signature(return_layout(p), always_ready=True)),
            "pix_pad_ok": In(1),
            "pre": Out(ray_layout(p)),
            "ret": Out(stream.Signature(return_layout(p))),
            "traced": Out(stream.Signature(lb_write_layout(p), always_ready=True)),
            "seg": Out(stream.Signature(segment_layout(p))),
            "err": Out(1),
        })

    def elaborate(self, platform):
        m = Module()
        p = self.p
        m.submodules.issuer = issuer = GridIssuer(p)
        m.submodules.arbiter = arb = RayArbiter(p)
        m.submodules.router = router = ReturnRouter(p)
        m.submodules.launcher = launcher = RowLauncher(p)
        m.d.comb += [issuer.run.eq(self.run), issuer.y_drain.eq(self.y_drain),
                     router.y_drain.eq(self.y_drain), router.pix_pad_ok.eq(self.pix_pad_ok),
                     self.err.eq(router.err)]
        wiring.connect(m, issuer.grid, arb.grid)
        wiring.connect(m, wiring.flipped(self.ref), arb.ref)
        wiring.connect(m, arb.ray, wiring.flipped(self.ray))
        # the router watches the m_ray register and the issuer's position
        m.d.comb += [
            router.offer.eq(arb.ray.payload), router.offered.eq(arb.ray.valid),
            router.stalled.eq(arb.ray.valid & ~arb.ray.ready),
            router.pos.eq(issuer.pos), router.issue.eq(issuer.grid.valid & issuer.grid.ready),
        ]
        if p.staggered:   # the row offset of each slot, for the router's grid map
            m.d.comb += router.offsets.eq(issuer.offsets)
        wiring.connect(m, wiring.flipped(self.pix), router.pix)
        m.d.comb += self.pre.eq(router.pre)
        wiring.connect(m, router.ret, wiring.flipped(self.ret))
        wiring.connect(m, router.traced, wiring.flipped(self.traced))
        wiring.connect(m, router.grid, launcher.grid)
        wiring.connect(m, launcher.seg, wiring.flipped(self.seg))
        return m

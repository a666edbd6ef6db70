"""Ray requests of ``refine2d``: each pixel of a band requested once.

Candidates (a pixel of the band: ``x`` and band row ``dy``) come from the grid and
from the cut points of failed cells; neighbouring cells share cut points, so a
candidate whose request flag is already set is dropped. Otherwise its flag is set
and ``{y, x}`` is queued for ``m_ray``. One candidate per two cycles: the flag is read,
then checked and written; a flag write waits while ``stall`` is high (a return writes
the flags). ``outstanding`` counts rays queued and not yet returned.
"""

from amaranth import Module, Signal, Mux
from amaranth.lib import wiring, data, stream
from amaranth.lib.wiring import In, Out

from ..params import bits_for
from ..stream_queue import StreamQueue

__all__ = ["RayRequests", "candidate_layout"]


def candidate_layout(geo):
    """A pixel of the band: ``x`` and its band row ``dy``."""
    return data.StructLayout({"x": geo.xw, "dy": geo.dyw})


class RayRequests(wiring.Component):
    """Deduplicating ray issue (see the module docstring).

    Parameters
    ----------
    geo : BandGeometry
    queue : int
        Depth of the ray queue in front of ``m_ray``.

    Attributes
    ----------
    cand : In(stream.Signature(candidate_layout))
    top, ptop : in
        The band's first row ``y`` and its physical row.
    stall : in
    f_addr : out; f_req : in
        Flag read port (address now, request flag the next cycle).
    fw_en, fw_addr : out
        Flag write (request flag set, return flag clear).
    ray : Out(stream.Signature({x, y}))
    ret : in
        A valid return this cycle (``outstanding`` minus one).
    outstanding : out
    idle : out
        No candidate being checked and the ray queue empty.
    """

    def __init__(self, geo, queue=8):
        self.geo, self.queue = geo, queue
        p = geo.p
        aw = bits_for(geo.depth - 1)
        self.ray_layout = self.ray_layout_of(p)
        super().__init__({
            "cand": In(stream.Signature(candidate_layout(geo))),
            "top": In(p.yw), "ptop": In(geo.prw), "stall": In(1),
            "f_addr": Out(aw), "f_req": In(1), "fw_en": Out(1), "fw_addr": Out(aw),
            "ray": Out(stream.Signature(self.ray_layout)),
            "ret": In(1), "outstanding": Out(bits_for(geo.depth)), "idle": Out(1),
        })

    @staticmethod
    def ray_layout_of(p):
        """Payload of a ray request: ``x`` and ``y``."""
        return data.StructLayout({"x": p.xw, "y": p.yw})

    def elaborate(self, platform):
        m = Module()
        geo = self.geo
        m.submodules.rays = q = StreamQueue(self.ray_layout, self.queue)
        wiring.connect(m, q.r, wiring.flipped(self.ray))
        held = Signal()                          # a candidate whose flag was read
        c = Signal(candidate_layout(geo))
        pr = geo.prow(m, self.ptop, c.dy, "held_prow")
        addr = geo.addr(c.x, pr)
        pn = geo.prow(m, self.ptop, self.cand.payload.dy, "cand_prow")
        # the flag is read in the cycle a candidate is taken, and again each cycle it waits
        m.d.comb += [self.f_addr.eq(Mux(held, addr, geo.addr(self.cand.payload.x, pn))),
                     self.fw_addr.eq(addr)]
        # a held candidate is decided once the flag write may go and the queue has room
        decide = held & ~self.stall & q.w.ready
        new = decide & ~self.f_req
        m.d.comb += [
            self.cand.ready.eq(~held),
            self.fw_en.eq(new),
            q.w.valid.eq(new), q.w.payload.x.eq(c.x), q.w.payload.y.eq(self.top + c.dy),
        ]
        with m.If(self.cand.valid & ~held):
            m.d.sync += [c.eq(self.cand.payload), held.eq(1)]
        with m.If(decide):
            m.d.sync += held.eq(0)
        m.d.sync += self.outstanding.eq(self.outstanding + new - self.ret)
        m.d.comb += self.idle.eq(~held & ~q.r.valid & (q.level == 0))
        return m

"""Ray requests of ``refine2d``: each pixel of a band requested once.

Candidates (a pixel of the band: ``x`` and band row ``dy``) come from the grid and
from the cut points of failed cells; neighbouring cells share cut points, so a
candidate whose request flag is already set is dropped. Otherwise its flag is set
and ``{y, x}`` goes to the ``ray`` register (on offer until it transfers; a return
naming it before that is never-requested, :class:`~hdl.cells.return_port.ReturnPort`
compares with it). One candidate per cycle: its flag is read in
the cycle it is taken and checked and written in the next (the flag written in the
cycle before is compared by address, as it is not readable yet); a decision waits
while ``stall`` is high (a return writes the flags) or the register is full, and the
flag is read again meanwhile. ``outstanding`` counts rays queued and not yet returned.
"""

from amaranth import Module, Signal, Mux
from amaranth.lib import wiring, data, stream
from amaranth.lib.wiring import In, Out

from ..params import bits_for

__all__ = ["RayRequests", "candidate_layout"]


def candidate_layout(geo):
    """A pixel of the band: ``x`` and its band row ``dy``."""
    return data.StructLayout({"x": geo.xw, "dy": geo.dyw})


class RayRequests(wiring.Component):
    """Deduplicating ray issue (see the module docstring).

    Parameters
    ----------
    geo : BandGeometry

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
        A register.
    ret : in
        A valid return this cycle (``outstanding`` minus one).
    outstanding : out
    idle : out
        No candidate being checked and no request on offer.
    """

    def __init__(self, geo):
        self.geo = geo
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
        # the request on offer is a register (no queue): a return naming a pixel whose
        # request has not been transferred yet is recognised by comparing with it
        room = ~self.ray.valid | self.ray.ready
        held = Signal()                          # a candidate whose flag is being read
        c = Signal(candidate_layout(geo))
        pr = geo.prow(m, self.ptop, c.dy, "held_prow")
        addr = geo.addr(c.x, pr)
        pn = geo.prow(m, self.ptop, self.cand.payload.dy, "cand_prow")
        # decided this cycle: once the flag write may go and the queue has room
        decide = held & ~self.stall & room
        # the flag written in the cycle before is not visible to this cycle's read yet
        last_new, last_addr = Signal(), Signal.like(addr)
        dup = last_new & (last_addr == addr)
        new = decide & ~self.f_req & ~dup
        take = ~held | decide
        m.d.comb += [
            # the flag is read in the cycle a candidate is taken, and again while it waits
            self.f_addr.eq(Mux(take, geo.addr(self.cand.payload.x, pn), addr)),
            self.fw_addr.eq(addr), self.cand.ready.eq(take), self.fw_en.eq(new),
        ]
        with m.If(new):
            m.d.sync += [self.ray.valid.eq(1), self.ray.payload.x.eq(c.x),
                         self.ray.payload.y.eq(self.top + c.dy)]
        with m.Elif(self.ray.ready):
            m.d.sync += self.ray.valid.eq(0)
        with m.If(take):
            m.d.sync += [c.eq(self.cand.payload), held.eq(self.cand.valid)]
        m.d.sync += [last_new.eq(new), last_addr.eq(addr)]
        # (a return is taken only for a pixel whose ray went out: never below 0)
        dec = self.ret & ((self.outstanding != 0) | new)
        m.d.sync += self.outstanding.eq(self.outstanding + new - dec)
        m.d.comb += self.idle.eq(~held & ~self.ray.valid)
        return m

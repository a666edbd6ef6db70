"""Ray requests of ``refine2d``: each pixel of a band requested once.

Candidates (a pixel of the band: ``x`` and band row ``dy``) come from the grid and
from the cut points of failed cells; neighbouring cells share cut points, so a
candidate whose request flag is already set is dropped. Otherwise its flag is set
and ``{y, x}`` goes to the ``ray`` register (on offer until it transfers; a return
naming it before that is never-requested, :class:`~hdl.cells.return_port.ReturnPort`
compares with it). One candidate per cycle, in two stages: its flag is read in the
cycle it is taken (stage A holds it while the read port keeps its data: the read
enable is the take), registered as it moves on to stage B, and checked and written
there. A decision waits while ``stall`` is high (a return writes the flags) or the
register is full. Only this component sets request flags while it works, so the
flags its read did not see are those of the (at most two) candidates decided after
the read, the ones ahead of it in stages A and B: the last two decisions are kept and
compared by address (forgotten once both stages are empty, when every write is
visible). ``outstanding`` counts rays queued and not yet returned.
"""

from amaranth import Module, Signal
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
    f_addr, f_en : out; f_req : in
        Flag read port (address and enable now, request flag the next cycle; held
        while the enable is low).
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
            "f_addr": Out(aw), "f_en": Out(1), "f_req": In(1),
            "fw_en": Out(1), "fw_addr": Out(aw),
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
        aw = len(self.f_addr)
        # the request on offer is a register (no queue): a return naming a pixel whose
        # request has not been transferred yet is recognised by comparing with it
        room = ~self.ray.valid | self.ray.ready
        # stage A: a candidate whose flag is being read; stage B: its flag registered
        a_full, b_full, b_req = Signal(), Signal(), Signal()
        a_c, b_c = Signal(candidate_layout(geo)), Signal(candidate_layout(geo))
        a_addr, b_addr = Signal(aw), Signal(aw)
        pn = geo.prow(m, self.ptop, self.cand.payload.dy, "cand_prow")
        decide = b_full & ~self.stall & room
        b_free = ~b_full | decide
        take = ~a_full | b_free
        # the last two decisions that set a flag (flag writes a stage-B read may miss)
        last = [(Signal(name=f"last{n}_new"), Signal(aw, name=f"last{n}_addr")) for n in (1, 2)]
        dup = Signal()
        m.d.comb += dup.eq((last[0][0] & (last[0][1] == b_addr))
                           | (last[1][0] & (last[1][1] == b_addr)))
        new = decide & ~b_req & ~dup
        m.d.comb += [
            self.f_addr.eq(geo.addr(self.cand.payload.x, pn)), self.f_en.eq(take),
            self.fw_addr.eq(b_addr), self.cand.ready.eq(take), self.fw_en.eq(new),
        ]
        with m.If(new):
            m.d.sync += [self.ray.valid.eq(1), self.ray.payload.x.eq(b_c.x),
                         self.ray.payload.y.eq(self.top + b_c.dy)]
        with m.Elif(self.ray.ready):
            m.d.sync += self.ray.valid.eq(0)
        with m.If(take):
            m.d.sync += [a_c.eq(self.cand.payload), a_addr.eq(self.f_addr),
                         a_full.eq(self.cand.valid)]
        with m.If(b_free):
            m.d.sync += [b_c.eq(a_c), b_addr.eq(a_addr), b_req.eq(self.f_req),
                         b_full.eq(a_full)]
        with m.If(decide):
            m.d.sync += [last[0][0].eq(new), last[0][1].eq(b_addr),
                         last[1][0].eq(last[0][0]), last[1][1].eq(last[0][1])]
        with m.Elif(~a_full & ~b_full):
            m.d.sync += [last[0][0].eq(0), last[1][0].eq(0)]
        # (a return is taken only for a pixel whose ray went out: never below 0)
        dec = self.ret & ((self.outstanding != 0) | new)
        m.d.sync += self.outstanding.eq(self.outstanding + new - dec)
        m.d.comb += self.idle.eq(~a_full & ~b_full & ~self.ray.valid)
        return m

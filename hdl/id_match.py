"""ID match of the PE array (generation option ``tid_bits``): a return addresses its entry.

With ``tid_bits = T > 0`` every centre-ray request carries its PE entry's number as
its ID (``m_ray_tid``) and the tracer echoes it on the return (``s_pix_tid``), so
a return names the entry it belongs to: there is no associative match. In place
of :class:`~hdl.tag_match.TagMatch`'s ``P`` tag registers and comparators, its
``P``-input OR and encoder, this keeps

- the ``wait`` bit of every entry in a register (set when its centre ray is
  loaded into ``m_ray``, cleared by its return), read at the return's ID;
- the centre tag ``(slot, m)`` of every entry in one LUT-RAM of ``P`` words
  (written when the ray is loaded, read at the return's ID), compared with the
  return's own ``{y, x}`` by *one* comparator: an ID that is in flight but came
  back with another pixel's coordinates (a late duplicate of an entry's earlier
  centre ray, after the entry was reused, or a tracer fault) is not taken.

A return is taken (``ret.ready``) when its ID is below ``P``, that entry waits,
the stored tag equals the return's and its ``y`` lies in the rows in flight: the
same conditions as the tag match's, at the same pipeline times. The lookup is
made on the return as it arrived (``pre``) and registered; a duplicate right
behind the first return (same ID, whose wait bit the first one clears in the
cycle in between) is caught by one registered "same ID as the return taken in the
cycle before". A return not taken goes on to the return router's grid check and
otherwise is an error (counted, dropped): an ID never handed out, one not in
flight, one returned twice, or the grid ID on a pixel that is not a requested
grid pixel.
"""

from amaranth import Module, Signal, Cat
from amaranth.lib import memory

from .params import slot_of
from .payloads import entry_id_bits
from .tag_match import TagMatch, centre_requests

__all__ = ["IdMatch"]


class IdMatch(TagMatch):
    """Wait bits and centre tags of the PE entries, addressed by the returned ID.

    Parameters
    ----------
    params : UnitParams
        With ``tid_bits > 0``.

    Attributes
    ----------
    need, ref, y_drain, pre, ret, centre
        As :class:`~hdl.tag_match.TagMatch`'s; ``ref`` carries the entry number as
        its ``tid``, ``pre`` and ``ret`` the echoed ``tid``.
    """

    def __init__(self, params):
        if not params.tid_bits:
            raise ValueError("IdMatch needs tid_bits > 0 (TagMatch matches returns without IDs)")
        super().__init__(params)

    def elaborate(self, platform):
        m = Module()
        p = self.p
        P, iw, sw = p.pending, entry_id_bits(p), p.sw
        nh, pre, ret = self.need.payload, self.pre, self.ret.payload
        req_fire = centre_requests(m, self.need, self.ref)
        m.d.comb += self.ref.payload.tid.eq(nh.id)      # the entry number is the request's ID
        # centre tags {slot, m} by entry number
        m.submodules.tags = tags = memory.Memory(shape=sw + p.xw, depth=P, init=[])
        tag_w = tags.write_port()
        tag_r = tags.read_port(domain="comb")
        m.d.comb += [tag_w.addr.eq(nh.id), tag_w.data.eq(Cat(nh.m, slot_of(nh.y, sw))),
                     tag_w.en.eq(req_fire), tag_r.addr.eq(pre.tid[:iw])]
        waiting = Signal(P)
        # stage A: the arriving return's entry waits (an ID >= P has no wait bit) with its tag
        pre_waits = (waiting >> pre.tid)[0]
        pre_same = tag_r.data == Cat(pre.x, slot_of(pre.y, sw))
        in_window = (pre.y >= self.y_drain) & (pre.y < self.y_drain + p.rows)
        hit = self.ret.ready
        # a duplicate right behind: the same ID as the return taken this cycle (its wait
        # bit is cleared at this edge, after pre_waits was read)
        dup = (pre.tid == ret.tid) & hit
        # two registers, so the wait-bit multiplexer and the tag compare do not share a
        # cycle's logic with the window's carry compares and the duplicate term
        entry_ok, win_ok = Signal(), Signal()
        m.d.sync += [entry_ok.eq(pre_waits & pre_same), win_ok.eq(in_window & ~dup)]
        m.d.comb += hit.eq(self.ret.valid & entry_ok & win_ok)
        c = self.centre.payload
        m.d.sync += [self.centre.valid.eq(hit), c.id.eq(ret.tid[:iw]), c.cm.eq(ret.data)]
        wait_set, wait_clr = Signal(P), Signal(P)
        for j in range(P):
            m.d.comb += [wait_set[j].eq(req_fire & (nh.id == j)),
                         wait_clr[j].eq(hit & (ret.tid == j))]
        m.d.sync += waiting.eq((waiting & ~wait_clr) | wait_set)
        return m

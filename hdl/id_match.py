"""ID match of the PE array (generation option ``tid_bits``): a return addresses its entry.

With ``tid_bits = T > 0`` every centre-ray request carries its PE entry's number as
its ID (``m_ray_tid``) and the tracer echoes it on the return (``s_pix_tid``), so
a return names the entry it belongs to: there is no associative match. In place
of :class:`~hdl.tag_match.TagMatch`'s ``P`` tag registers and comparators, its
``P``-input OR and encoder, this keeps

- the centre tag ``(slot, m)`` of every entry in one block RAM of ``P`` words (written
  the cycle after the ray is loaded, read synchronously at the arriving return's ID,
  ``arrive``, so the word is in the memory's output register when the return is on
  stage A; a word written in the cycle of that read is forwarded from registers),
  compared with the return's own ``{y, x}`` by *one* comparator: an ID that is in flight
  but came back with another pixel's coordinates (a late duplicate of an entry's earlier
  centre ray, after the entry was reused, or a tracer fault) is not taken;
- the ``wait`` bit of every entry as a pair that needs no clearing: ``set`` in the tag's
  word, written ``~clear[id]`` when the ray is loaded, and ``clear``, a 1-bit LUT-RAM
  written ``set[id]`` by the return taken; entry ``id`` waits iff ``set[id] != clear[id]``.
  What the pair holds after a start is stale, so an entry also counts as waiting only once
  it has been requested since the start: entries are handed out fresh in the order
  ``0, 1, ...`` and the need queue keeps that order, so their first requests come in
  that order too and one counter (``requested``) says which have had one.

A return is taken (``ret.ready``) when its ID is below ``P``, that entry waits,
the stored tag equals the return's and its ``y`` lies in the rows in flight: the
same conditions as the tag match's, at the same pipeline times. The lookup is
made on the return as it arrived (``pre``): the wait test is registered, and the tag
word too, compared on stage B (``ret``, the same return a cycle later), so the tag
memory's output goes to registers through little logic; a duplicate
right behind the first return (same ID, whose wait bit the first one clears in the
cycle in between) is caught by one registered "same ID as the return taken in the
cycle before". A return not taken goes on to the return router's grid check and
otherwise is an error (counted, dropped): an ID never handed out, one not in
flight, one returned twice, or the grid ID on a pixel that is not a requested
grid pixel.
"""

from amaranth import Module, Signal, Cat, Mux
from amaranth.lib import memory, data
from amaranth.lib.wiring import In

from .block_queue import BLOCK_RAM_NO_RW_CHECK
from .params import slot_of
from .payloads import entry_id_bits
from .tag_match import TagMatch, centre_requests, match_signature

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
    arrive : in
        The ID of the return arriving now (one cycle before it is on ``pre``): the
        tag memory's read address.
    """

    def __init__(self, params):
        if not params.tid_bits:
            raise ValueError("IdMatch needs tid_bits > 0 (TagMatch matches returns without IDs)")
        self.p = params
        super(TagMatch, self).__init__({**match_signature(params), "arrive": In(params.tid_bits)})

    def elaborate(self, platform):
        m = Module()
        p = self.p
        P, iw, sw = p.pending, entry_id_bits(p), p.sw
        nh, pre, ret = self.need.payload, self.pre, self.ret.payload
        req_fire = centre_requests(m, self.need, self.ref)
        m.d.comb += self.ref.payload.tid.eq(nh.id)      # the entry number is the request's ID
        # by entry number: the centre tag {slot, m} and the set half of the wait pair
        tag_layout = data.StructLayout({"m": p.xw, "slot": sw, "set": 1})
        m.submodules.tags = tags = memory.Memory(shape=tag_layout, depth=P, init=[],
                                                 attrs=BLOCK_RAM_NO_RW_CHECK)
        tag_w = tags.write_port()
        # at the arriving ID: on stage A. The tag is written a cycle after the request, so
        # a return in the cycle of its ray's transfer reads it in the cycle of its write:
        # that word is forwarded (below), the memory's read then is not used
        tag_r = tags.read_port(domain="sync")
        m.submodules.clears = clears = memory.Memory(shape=1, depth=P, init=[])
        clear_w = clears.write_port()
        clear_r = clears.read_port(domain="comb")       # at stage A's ID
        clear_rn = clears.read_port(domain="comb")      # at the request's ID, registered
        requested = Signal(range(P + 1))                # entries 0..requested-1 asked for
        # the request registered, so that the clear bit is read at a register (not at the
        # need queue's block-RAM output) and the tag written in the next cycle
        req_id, req_write = Signal(iw), Signal()
        req_m, req_slot = Signal(p.xw), Signal(sw)
        m.d.sync += [req_id.eq(nh.id), req_write.eq(req_fire), req_m.eq(nh.m),
                     req_slot.eq(slot_of(nh.y, sw))]
        m.d.comb += [tag_w.addr.eq(req_id), tag_w.en.eq(req_write), tag_w.data.m.eq(req_m),
                     tag_w.data.slot.eq(req_slot), tag_w.data.set.eq(~clear_rn.data),
                     clear_rn.addr.eq(req_id),
                     tag_r.addr.eq(self.arrive[:iw]), clear_r.addr.eq(pre.tid[:iw])]
        # counted from the registered request too (a return of it is on stage A two cycles
        # after the request at the earliest)
        with m.If(req_write & (req_id == requested)):
            m.d.sync += requested.eq(requested + 1)
        # the tag written as the arriving ID reads it, kept for stage A (forwarded there)
        fwd, fwd_tag = Signal(), Signal(tag_layout)
        m.d.sync += [fwd.eq(req_write & (self.arrive[:iw] == req_id)), fwd_tag.m.eq(req_m),
                     fwd_tag.slot.eq(req_slot), fwd_tag.set.eq(~clear_rn.data)]
        # stage A: the wait test (an ID >= P is never below requested) registered, with the
        # tag word as read and the forwarded word's compare; the stored tag is compared on
        # stage B with the return's own coordinates there, so the block RAM's output (a
        # late clock-to-out) reaches registers through two LUT4 at most (the wait test) and
        # its compare starts from registers
        pre_set = Mux(fwd, fwd_tag.set, tag_r.data.set)
        in_window = (pre.y >= self.y_drain) & (pre.y < self.y_drain + p.rows)
        hit = self.ret.ready
        # a duplicate right behind: the same ID as the return taken this cycle (its wait
        # pair is made equal at this edge, after the wait test read it)
        dup = (pre.tid == ret.tid) & hit
        r_tag, r_fwd, r_fwd_same = Signal(tag_layout), Signal(), Signal()
        waits_ok, win_ok, r_set = Signal(), Signal(), Signal()
        m.d.sync += [
            r_tag.eq(tag_r.data), r_fwd.eq(fwd),
            r_fwd_same.eq(Cat(fwd_tag.m, fwd_tag.slot) == Cat(pre.x, slot_of(pre.y, sw))),
            waits_ok.eq((pre_set != clear_r.data) & (pre.tid < requested)),
            win_ok.eq(in_window & ~dup), r_set.eq(pre_set),
        ]
        same = Mux(r_fwd, r_fwd_same, Cat(r_tag.m, r_tag.slot) == Cat(ret.x, slot_of(ret.y, sw)))
        m.d.comb += hit.eq(self.ret.valid & waits_ok & same & win_ok)
        c = self.centre.payload
        m.d.sync += [self.centre.valid.eq(hit), c.id.eq(ret.tid[:iw]), c.cm.eq(ret.data)]
        m.d.comb += [clear_w.addr.eq(ret.tid[:iw]), clear_w.data.eq(r_set),
                     clear_w.en.eq(hit)]
        return m

"""Tag match of the PE array: centre-ray requests, waiting tags, return matching.

The head of the need queue is offered as a centre-ray request (``ref``). When
it is taken, its entry starts *waiting*: a ``wait`` bit and the centre tag
``(slot, m)`` in registers (the row is identified by its line-buffer slot,
since the rows in flight ``y_drain .. y_drain + R - 1`` have distinct slots, and
the return's ``y`` is checked to be in that window). Every return is compared
with every waiting tag (``P`` comparators of ``SW + XW`` bits).

The tags are compared with the return as it arrived (``pre``, one cycle
before it is offered on ``ret``) and the match is registered, so an entry that
starts waiting in between does not match (its tag was not transferred before
the return arrived); the registered match is ANDed with the current wait bits,
so one whose wait bit was cleared in between (a duplicate) no longer matches
(the AND is taken as a registered "same tag as the return hit in the cycle
before", see ``elaborate``).
A hit is taken (``ret.ready``) and its centre colour pushed, one cycle later
(registered), into the return queue (``centre``).
"""

from amaranth import Module, Signal, Cat
from amaranth.lib import wiring, stream
from amaranth.lib.wiring import In, Out

from .params import slot_of
from .payloads import entry_id_bits, need_layout, ray_layout, return_layout, centre_layout

__all__ = ["TagMatch", "match_signature", "centre_requests"]


def centre_requests(m, need, ref):
    """The need queue's head ``need`` offered as the centre-ray request ``ref``; returns
    "taken this cycle" (the entry starts waiting)."""
    nh = need.payload
    req_fire = Signal()
    m.d.comb += [
        ref.valid.eq(need.valid),
        ref.payload.y.eq(nh.y), ref.payload.x.eq(nh.m),
        req_fire.eq(need.valid & ref.ready),
        need.ready.eq(ref.ready),
    ]
    return req_fire


def match_signature(p):
    """Ports of a return matcher of the PE array (:class:`TagMatch`, or
    :class:`~hdl.id_match.IdMatch` with ``tid_bits``)."""
    return {
        "need": In(stream.Signature(need_layout(p))),
        "ref": Out(stream.Signature(ray_layout(p))),
        "y_drain": In(p.yw + 1),
        "pre": In(ray_layout(p)),
        "ret": In(stream.Signature(return_layout(p))),
        "centre": Out(stream.Signature(centre_layout(p), always_ready=True)),
    }


class TagMatch(wiring.Component):
    """Waiting tags of the PE entries and their match against returns.

    Parameters
    ----------
    params : UnitParams

    Attributes
    ----------
    need : In(stream.Signature(need_layout))
        Entries waiting for their centre ray request.
    ref : Out(stream.Signature(ray_layout))
        Centre-ray requests (the need queue's head).
    y_drain : in
        Lowest row still in flight.
    pre : In(ray_layout)
        The tag of a return one cycle before it is offered on ``ret``.
    ret : In(stream.Signature(return_layout))
        A return offered for one cycle; ``ready`` (out): it was the centre of a
        waiting entry and is taken here.
    centre : Out(stream.Signature(centre_layout, always_ready=True))
        The matched entry and its centre colour (registered).
    """

    def __init__(self, params):
        self.p = params
        super().__init__(match_signature(params))

    def elaborate(self, platform):
        m = Module()
        p = self.p
        P, iw, sw = p.pending, entry_id_bits(p), p.sw
        waiting = Signal(P)
        tag_x = [Signal(p.xw, name=f"tag_x{j}") for j in range(P)]
        tag_s = [Signal(sw, name=f"tag_s{j}") for j in range(P)]
        nh = self.need.payload
        req_fire = centre_requests(m, self.need, self.ref)
        pre_slot = slot_of(self.pre.y, sw)
        hits_pre = Signal(P)
        for j in range(P):
            same = (tag_x[j] == self.pre.x) & (tag_s[j] == pre_slot)
            m.d.comb += hits_pre[j].eq(waiting[j] & same)
        hits_r = Signal(P)
        # the OR over the entries, started here: groups of four, registered
        ng = (P + 3) // 4
        groups_r = Signal(ng)
        m.d.sync += [hits_r.eq(hits_pre),
                     groups_r.eq(Cat(*[hits_pre[4 * g:4 * g + 4].any() for g in range(ng)]))]
        in_window = (self.pre.y >= self.y_drain) & (self.pre.y < self.y_drain + p.rows)
        # hits_r & waiting, without the AND per entry: at most one waiting entry has a
        # given tag (live segments of a row are disjoint, the rows in flight have
        # distinct slots), and a bit of hits_r is cleared from waiting between the
        # compare and now only by a hit, in the cycle before, of a return with the
        # same tag (dup): the entry of that hit is the only one hits_r can hold.
        # win_ok: in the window and not such a duplicate, one register
        hits = hits_r
        hit = self.ret.ready
        win_ok = Signal()
        ret_slot = slot_of(self.ret.payload.y, sw)
        dup = (self.pre.x == self.ret.payload.x) & (pre_slot == ret_slot)
        m.d.sync += win_ok.eq(in_window & ~(dup & hit))
        m.d.comb += hit.eq(self.ret.valid & win_ok & groups_r.any())
        hit_id = Signal(iw)
        for b in range(iw):
            m.d.comb += hit_id[b].eq(Cat(*[hits[j] for j in range(P) if (j >> b) & 1]).any()
                                     if any((j >> b) & 1 for j in range(P)) else 0)
        c = self.centre.payload
        m.d.sync += [self.centre.valid.eq(hit), c.id.eq(hit_id), c.cm.eq(self.ret.payload.data)]

        wait_set = Signal(P)
        wait_clr = Signal(P)
        for j in range(P):
            m.d.comb += [wait_set[j].eq(req_fire & (nh.id == j)), wait_clr[j].eq(hit & hits[j])]
            with m.If(wait_set[j]):
                m.d.sync += [tag_x[j].eq(nh.m), tag_s[j].eq(slot_of(nh.y, sw))]
        m.d.sync += waiting.eq((waiting & ~wait_clr) | wait_set)
        return m

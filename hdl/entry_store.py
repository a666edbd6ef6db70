"""Entry store of the PE array: entry payloads, need / return / free queues, numbering.

Storage, chosen so that nothing grows with the number of entries ``P`` but
memory depth:

- entry payloads ``(y, x0, x1, m, a, b)``: one LUT-RAM of ``P`` words (one
  write port, one asynchronous read port, read at the return queue's head);
- *need* queue: entries written and waiting for their centre ray request (its
  head's entry number in a register, as the return queue's);
- *return* queue: entries whose centre colour has returned; the entry number
  at its head is kept in a register (a copy of the queue's head, loaded from
  the number pushed or from the queue's next slot), so the payload read at the
  head does not wait on a LUT-RAM read of the queue;
- *free* queue: entry numbers given back; before them a counter hands out the
  numbers ``0..P-1`` once after a start.

All three queues hold every entry, so a writer never waits (their ``ready`` is
not looked at; the PE array's reservation keeps the live entries at most ``P``).

With :attr:`~hdl.params.UnitParams.block_ram_entries` (``tid_bits``) the payloads
(as :func:`~hdl.payloads.stored_entry_layout`), the return queue
(:class:`~hdl.block_queue.BlockQueue`, the entry number inside the queue's word) and
the need queue and free list (:class:`~hdl.need_free_queues.NeedFreeQueues`, one
memory) are block RAM read synchronously: the need queue's and the free list's heads
are their memory's output registers (a number freed into an empty list is handed out
from the next cycle, which the reservation argument relies on); the return queue's
head is read out of its memory into the output register, its number addresses the
payload memory (written a cycle after the segment pipeline's write, from registers), and
the payload, registered by that memory one cycle later, is offered
on ``fetch`` with the number and the centre colour copied beside it (a pipeline stage
that holds while ``fetch`` is refused).
"""

from amaranth import Module, Signal, Mux
from amaranth.lib import wiring, memory, stream
from amaranth.lib.wiring import In, Out

from .block_queue import BlockQueue, BLOCK_RAM_NO_RW_CHECK
from .need_free_queues import NeedFreeQueues
from .payloads import (entry_id_bits, entry_layout, entry_write_layout, need_layout,
                       centre_layout, returned_entry_layout, stored_entry_layout)
from .stream_queue import StreamQueue

__all__ = ["EntryStore"]


class EntryStore(wiring.Component):
    """``pending`` entries: payload memory and the queues between their states.

    Parameters
    ----------
    params : UnitParams

    Attributes
    ----------
    write : In(stream.Signature(entry_write_layout, always_ready=True))
        Write an entry's payload; the entry joins the need queue.
    need : Out(stream.Signature(need_layout))
        Head of the need queue.
    centre : In(stream.Signature(centre_layout, always_ready=True))
        An entry's centre colour has returned: to the return queue.
    fetch : Out(stream.Signature(returned_entry_layout))
        Head of the return queue, with the entry's payload.
    alloc : in
        A new entry number is taken this cycle: ``alloc_id`` (out).
    free : In(stream.Signature(entry_id_bits, always_ready=True))
        An entry number given back.
    empty : out
        No entry is live.
    """

    def __init__(self, params):
        p = self.p = params
        iw = entry_id_bits(p)
        super().__init__({
            "write": In(stream.Signature(entry_write_layout(p), always_ready=True)),
            "need": Out(stream.Signature(need_layout(p))),
            "centre": In(stream.Signature(centre_layout(p), always_ready=True)),
            "fetch": Out(stream.Signature(returned_entry_layout(p))),
            "alloc": In(1), "alloc_id": Out(iw),
            "free": In(stream.Signature(iw, always_ready=True)),
            "empty": Out(1),
        })

    def elaborate(self, platform):
        m = Module()
        store = self._block_ram_store if self.p.block_ram_entries else self._lut_ram_store
        self._numbering(m, store(m))
        return m

    def _lut_ram_store(self, m):
        """Payload LUT-RAM read asynchronously at the return queue's head; LUT-RAM queues."""
        p = self.p
        P = p.pending
        m.submodules.pay = pay = memory.Memory(shape=entry_layout(p), depth=P, init=[])
        pay_w = pay.write_port()
        pay_r = pay.read_port(domain="comb")
        m.submodules.need_q = need_q = StreamQueue(need_layout(p), P)
        m.submodules.ret_q = ret_q = StreamQueue(p.pixel_width, P)     # centre colours (and ID bits)
        m.submodules.free_q = free_q = StreamQueue(entry_id_bits(p), P)
        free = (free_q.w, free_q.r)

        wr = self.write.payload
        m.d.comb += [
            pay_w.addr.eq(wr.id), pay_w.data.eq(wr.entry), pay_w.en.eq(self.write.valid),
            need_q.w.payload.id.eq(wr.id), need_q.w.payload.y.eq(wr.entry.y),
            need_q.w.payload.m.eq(wr.entry.m), need_q.w.valid.eq(self.write.valid),
        ]
        # the need queue's head number from a register too (it selects the wait bit set
        # when its centre ray is taken)
        nq = self.need.payload
        m.d.comb += [self.need.valid.eq(need_q.r.valid), need_q.r.ready.eq(self.need.ready),
                     nq.y.eq(need_q.r.payload.y), nq.m.eq(need_q.r.payload.m),
                     nq.id.eq(self._head_ids(m, "need_ids", need_q, wr.id))]
        m.d.comb += [ret_q.w.payload.eq(self.centre.payload.cm), ret_q.w.valid.eq(self.centre.valid)]
        head_id = self._head_ids(m, "ret_ids", ret_q, self.centre.payload.id)
        fe = self.fetch.payload
        m.d.comb += [
            pay_r.addr.eq(head_id),
            fe.id.eq(head_id), fe.cm.eq(ret_q.r.payload), fe.entry.eq(pay_r.data),
            self.fetch.valid.eq(ret_q.r.valid), ret_q.r.ready.eq(self.fetch.ready),
        ]
        return free

    def _block_ram_store(self, m):
        """Payload block RAM read synchronously after the return queue's head; block-RAM
        need and return queues."""
        p = self.p
        P, nw = p.pending, p.nw
        # no word it reads in the cycle of a write to the same address is used: the write
        # is made a cycle late (below), and an entry's word is fetched only after its
        # centre ray has been requested and returned, many cycles after its write (a read
        # while the return queue's head is not valid is at a stale number, and dropped)
        m.submodules.pay = pay = memory.Memory(shape=stored_entry_layout(p), depth=P, init=[],
                                               attrs=BLOCK_RAM_NO_RW_CHECK)
        pay_w = pay.write_port()
        pay_r = pay.read_port(domain="sync")
        m.submodules.queues = queues = NeedFreeQueues(p, P)
        m.submodules.ret_q = ret_q = BlockQueue(centre_layout(p), P)
        wr, e = self.write.payload, self.write.payload.entry
        need_q = queues.need_w
        # the payload write registered: its address (the free list's head, a block-RAM
        # output, through the segment pipeline's choice of number) and its data reach the
        # memory a cycle later, off the cycle that chose them
        w_id, w_entry, w_en = Signal(entry_id_bits(p)), Signal(stored_entry_layout(p)), Signal()
        m.d.sync += [
            w_id.eq(wr.id), w_en.eq(self.write.valid),
            w_entry.y.eq(e.y), w_entry.x0.eq(e.x0), w_entry.n.eq(e.x1[:nw] - e.x0[:nw]),
            w_entry.a.eq(e.a), w_entry.b.eq(e.b),
        ]
        m.d.comb += [
            pay_w.addr.eq(w_id), pay_w.en.eq(w_en), pay_w.data.eq(w_entry),
            need_q.payload.id.eq(wr.id), need_q.payload.y.eq(e.y),
            need_q.payload.m.eq(e.m), need_q.valid.eq(self.write.valid),
        ]
        wiring.connect(m, queues.need, wiring.flipped(self.need))
        m.d.comb += [ret_q.w.payload.eq(self.centre.payload), ret_q.w.valid.eq(self.centre.valid)]
        # the fetch stage: the payload read at the return queue's head number, registered
        # by the memory, with the number and the centre colour copied beside it
        fetch_id, fetch_cm = Signal(entry_id_bits(p)), Signal(p.pixel_width)
        advance = ~self.fetch.valid | self.fetch.ready
        head = ret_q.r.payload
        m.d.comb += [pay_r.addr.eq(head.id), pay_r.en.eq(advance), ret_q.r.ready.eq(advance)]
        with m.If(advance):
            m.d.sync += [self.fetch.valid.eq(ret_q.r.valid), fetch_id.eq(head.id),
                         fetch_cm.eq(head.cm)]
        stored, fe = pay_r.data, self.fetch.payload
        m.d.comb += [
            fe.id.eq(fetch_id), fe.cm.eq(fetch_cm),
            fe.entry.y.eq(stored.y), fe.entry.x0.eq(stored.x0), fe.entry.a.eq(stored.a),
            fe.entry.b.eq(stored.b), fe.entry.x1.eq(stored.x0 + stored.n),
            fe.entry.m.eq(stored.x0 + (stored.n >> 1)),
        ]
        return queues.free_w, queues.free

    def _numbering(self, m, free):
        """Entry numbers: ``0..P-1`` once after a start, then the free list's (``free``: its
        sink and source)."""
        P = self.p.pending
        free_w, free_r = free
        fresh = Signal(range(P + 1))     # numbers 0..fresh-1 have been handed out
        live = Signal(range(P + 1))
        from_fresh = fresh < P
        m.d.comb += [
            self.alloc_id.eq(Mux(from_fresh, fresh, free_r.payload)),
            free_r.ready.eq(self.alloc & ~from_fresh),
            free_w.payload.eq(self.free.payload), free_w.valid.eq(self.free.valid),
            self.empty.eq(live == 0),
        ]
        with m.If(self.alloc & from_fresh):
            m.d.sync += fresh.eq(fresh + 1)
        m.d.sync += live.eq(live + self.alloc - self.free.valid)

    def _head_ids(self, m, name, q, push_id):
        """Entry numbers of queue ``q`` (beside it); returns the head's, a register.

        The numbers are kept in their own LUT-RAM with the queue's order; the head is
        a register equal to the RAM's word at the read pointer whenever the queue is
        not empty: loaded with the pushed number when the queue is empty (or holds one
        that leaves), else with the next slot's word when the head leaves.
        """
        P, iw = self.p.pending, entry_id_bits(self.p)
        m.submodules[name] = ids = memory.Memory(shape=iw, depth=P, init=[])
        ids_w = ids.write_port()
        ids_r = ids.read_port(domain="comb")
        wptr, rptr1 = Signal(range(P)), Signal(range(P), init=1 % P)   # rptr1 = read pointer + 1
        push = q.w.valid & q.w.ready
        pop = q.r.valid & q.r.ready
        step = lambda v: Mux(v == P - 1, 0, v + 1)     # noqa: E731
        m.d.comb += [ids_w.addr.eq(wptr), ids_w.data.eq(push_id),
                     ids_w.en.eq(push), ids_r.addr.eq(rptr1)]
        head = Signal(iw)
        with m.If(push):
            m.d.sync += wptr.eq(step(wptr))
        with m.If(pop):
            m.d.sync += rptr1.eq(step(rptr1))
        with m.If(push & (~q.r.valid | (pop & (q.level == 1)))):
            m.d.sync += head.eq(push_id)
        with m.Elif(pop):
            m.d.sync += head.eq(ids_r.data)
        return head

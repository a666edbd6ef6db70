"""The PE array's need queue and free list in one block RAM (``tid_bits``).

Both are FIFOs of entry words: the need queue of ``(id, y, m)`` (entries waiting for their
centre ray request), the free list of entry numbers given back. They never take a word
in the same cycle -- an entry is either written (and needs its ray) or freed by the
segment pipeline's act stage, never both -- so one write serves both, and the memory
(``2 * 2**ceil(log2(depth))`` words, the need queue in the lower half) needs the two
ports of one block RAM:

- port A writes the word pushed (a need word, or a free number in the need word's ``id``
  bits), and in the cycles without a write reads the need queue: its output register is
  the need queue's head (a head taken in a cycle with a write is replaced a cycle later;
  one write port, as two would make synthesis split the memory over two block RAMs).
  The read is write-first (transparent for port A's write, the block RAM's own mode): a
  need word written while the need queue's memory is empty and its head free (or taken
  in that cycle) is read in its write cycle and is the head in the next one, so a burst
  of entry writes, one per clock, does not starve the centre-ray requests (``hdl/
  ARCHITECTURE.md``, "One pixel per clock with request IDs");
- port B reads the free list: its output register is the free list's head, except for a
  number pushed into an empty free list, which becomes the head at once from a register
  beside it (so a number freed is handed out again from the next cycle, as from a
  LUT-RAM FIFO: the PE array's reservation relies on it).
"""

from amaranth import Module, Signal, Cat, Mux
from amaranth.lib import wiring, memory, stream
from amaranth.lib.wiring import In, Out

from .payloads import entry_id_bits, need_layout

__all__ = ["NeedFreeQueues"]


class NeedFreeQueues(wiring.Component):
    """Need queue and free list of ``depth`` words each, in one two-port block RAM.

    Parameters
    ----------
    params : UnitParams
    depth : int
        Words each queue holds (the PE array's ``pending``; the memory's output registers
        hold one more each).

    Attributes
    ----------
    need_w : In(stream.Signature(need_layout))
        Need words in; never valid together with ``free_w`` (``ready`` is not looked at:
        the queue holds every entry).
    need : Out(stream.Signature(need_layout))
        The need queue's head (port A's output register).
    free_w : In(stream.Signature(entry_id_bits))
        Numbers given back.
    free : Out(stream.Signature(entry_id_bits))
        The free list's head.
    """

    def __init__(self, params, depth):
        self.p = params
        self.depth = depth
        iw = entry_id_bits(params)
        super().__init__({
            "need_w": In(stream.Signature(need_layout(params))),
            "need": Out(stream.Signature(need_layout(params))),
            "free_w": In(stream.Signature(iw)),
            "free": Out(stream.Signature(iw)),
        })

    def elaborate(self, platform):
        m = Module()
        p, D = self.p, self.depth
        pw = max(1, (D - 1).bit_length())
        layout = need_layout(p)
        m.submodules.storage = storage = memory.Memory(shape=layout, depth=2 << pw, init=[],
                                                       attrs={"ram_style": "block"})
        a_write = storage.write_port()
        # write-first on port A: a need word written into an empty need queue whose head is
        # free (or taken this cycle) is read in its own write cycle, straight into the head
        a_read = storage.read_port(domain="sync", transparent_for=(a_write,))
        b_read = storage.read_port(domain="sync")
        need_in, free_in = self.need_w.payload, self.free_w.payload
        need_wptr, need_rptr = self._counters(m, "need", pw)
        free_wptr, free_rptr = self._counters(m, "free", pw)
        # a number pushed into an empty free list bypasses the memory (below)
        free_valid, free_stored = Signal(), Signal()
        bypass, bypassed, bypass_held = Signal(), Signal(len(free_in)), Signal()
        free_push_mem = self.free_w.valid & ~bypass
        writing = self.need_w.valid | free_push_mem

        # port A: the write, else the need queue's read, at one address
        need_push = self.need_w.valid
        need_load = self._head(m, "need", self.need, need_push, idle=~writing, through=need_push)
        a_addr = Signal(pw + 1)
        m.d.comb += [
            a_addr.eq(Mux(free_push_mem, Cat(free_wptr, 1),
                          Mux(need_push, Cat(need_wptr, 0), Cat(need_rptr, 0)))),
            a_write.addr.eq(a_addr), a_read.addr.eq(a_addr),
            a_write.en.eq(writing), a_read.en.eq(need_load),
            a_write.data.id.eq(Mux(free_push_mem, free_in, need_in.id)),
            a_write.data.y.eq(need_in.y), a_write.data.m.eq(need_in.m),
            self.need.payload.eq(a_read.data),
        ]
        # port B: the free list's read
        free_load = self._head(m, "free", self.free, free_push_mem, idle=1, valid=free_valid,
                               nonempty=free_stored)
        m.d.comb += [bypass.eq(self.free_w.valid & ~free_valid & ~free_stored),
                     b_read.addr.eq(Cat(free_rptr, 1)), b_read.en.eq(free_load),
                     self.free.payload.eq(Mux(bypass_held, bypassed, b_read.data.id))]
        with m.If(bypass):
            m.d.sync += [free_valid.eq(1), bypassed.eq(free_in), bypass_held.eq(1)]
        with m.Elif(free_load):
            m.d.sync += bypass_held.eq(0)
        m.d.comb += self.free.valid.eq(free_valid)
        self._advance(m, need_push, need_load, need_wptr, need_rptr)
        self._advance(m, free_push_mem, free_load, free_wptr, free_rptr)
        return m

    def _counters(self, m, name, pw):
        """Write and read pointers of one queue."""
        return Signal(pw, name=f"{name}_wptr"), Signal(pw, name=f"{name}_rptr")

    def _advance(self, m, push, load, wptr, rptr):
        """Pointers step on a write and on a read (wrapping at ``depth``)."""
        step = lambda v: Mux(v == self.depth - 1, 0, v + 1)    # noqa: E731
        with m.If(push):
            m.d.sync += wptr.eq(step(wptr))
        with m.If(load):
            m.d.sync += rptr.eq(step(rptr))

    def _head(self, m, name, out, push, *, idle, valid=None, nonempty=None, through=None):
        """A head register fed by a memory read (``load``, returned) in a cycle its port
        does not write (``idle``), or (``through``: a write-first port) in the cycle of a
        write into an empty memory, which the head then takes at once: ``valid`` set by a
        load, cleared when taken; ``nonempty``: words in the memory (a register)."""
        D = self.depth
        stored = Signal(range(D + 1), name=f"{name}_stored")
        nonempty = Signal(name=f"{name}_nonempty") if nonempty is None else nonempty
        valid = out.valid if valid is None else valid
        load = Signal(name=f"{name}_load")
        source = nonempty & idle if through is None else (nonempty & idle) | (through & ~nonempty)
        m.d.comb += load.eq(source & (~valid | out.ready))
        with m.If(load):
            m.d.sync += valid.eq(1)
        with m.Elif(out.ready):
            m.d.sync += valid.eq(0)
        if through is None:
            more = push
        else:       # a word written and read in the same cycle never stays in the memory
            more = push & (nonempty | ~load)
        m.d.sync += [stored.eq(stored + push - load),
                     nonempty.eq(more | (nonempty & ~(load & (stored == 1))))]
        return load

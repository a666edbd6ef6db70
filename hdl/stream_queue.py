"""A synchronous FIFO between two streams of one payload layout.

:class:`StreamQueue` is ``amaranth.lib.fifo.SyncFIFO`` seen as a stream sink
``w`` and a stream source ``r`` carrying a shape (usually a
``data.StructLayout`` of :mod:`hdl.payloads`), so nobody has to view the
FIFO's raw bits as a struct by hand. ``r.valid`` equals the FIFO's ``r_rdy`` and
``w.ready`` its ``w_rdy`` (which a producer that knows there is room may ignore,
as the PE array's queues do), each kept in a register of its own (a copy,
updated with the level) so that a hand-shake never waits on the level compare.
With ``distributed=True`` the same FIFO is built here with its memory marked
``ram_style = "distributed"``, so that synthesis puts even a shallow one in LUT-RAM
(a 4-deep ``SyncFIFO`` of wide payloads otherwise becomes flip-flops and multiplexers).
"""

from amaranth import Module, Shape, Signal, Mux
from amaranth.lib import wiring, fifo, memory, stream
from amaranth.lib.wiring import In, Out

__all__ = ["StreamQueue"]


class StreamQueue(wiring.Component):
    """FIFO of ``depth`` payloads of ``shape``, stream in and out.

    Parameters
    ----------
    shape : shape-castable
        Payload shape of both streams.
    depth : int
        Number of payloads it holds.
    distributed : bool
        Keep the payloads in LUT-RAM whatever the depth (same ports and cycles).

    Attributes
    ----------
    w : In(stream.Signature(shape))
        Payloads in (taken when ``valid & ready``).
    r : Out(stream.Signature(shape))
        Payloads out, oldest first.
    level : Out(range(depth + 1))
        Payloads held.
    """

    def __init__(self, shape, depth, *, distributed=False):
        self.shape = shape
        self.depth = depth
        self.distributed = distributed
        super().__init__({
            "w": In(stream.Signature(shape)),
            "r": Out(stream.Signature(shape)),
            "level": Out(range(depth + 1)),
        })

    def elaborate(self, platform):
        m = Module()
        if self.distributed:
            q = _LutRamFifo(width=Shape.cast(self.shape).width, depth=self.depth)
        else:
            q = fifo.SyncFIFO(width=Shape.cast(self.shape).width, depth=self.depth)
        m.submodules.fifo = q
        # "not empty" and "not full" kept in registers, equal to the FIFO's r_rdy
        # (level != 0) and w_rdy (level != depth), so that readers and writers
        # hand-shaking on them do not wait on a compare of the level
        nonempty, notfull = Signal(), Signal(init=1)
        push, pop = self.w.valid & notfull, self.r.ready & nonempty
        m.d.sync += [
            nonempty.eq(push | (nonempty & ~(pop & (q.level == 1)))),
            notfull.eq(pop | (notfull & ~(push & (q.level == self.depth - 1)))),
        ]
        m.d.comb += [
            q.w_data.eq(self.w.payload), q.w_en.eq(self.w.valid), self.w.ready.eq(notfull),
            self.r.payload.eq(q.r_data), self.r.valid.eq(nonempty), q.r_en.eq(self.r.ready),
            self.level.eq(q.level),
        ]
        return m


class _LutRamFifo(fifo.SyncFIFO):
    """``SyncFIFO`` (same ports and cycles) whose memory is at least 16 words deep, the depth
    of one ``RAM16X1D``, and marked ``ram_style = "distributed"``: synthesis maps a memory
    that shallow to flip-flops otherwise (the attribute does not survive the Verilog)."""

    def elaborate(self, platform):
        m = Module()
        D = self.depth
        m.submodules.storage = storage = memory.Memory(
            shape=self.width, depth=max(D, 16), init=[], attrs={"ram_style": "distributed"})
        w_port = storage.write_port()
        r_port = storage.read_port(domain="comb")
        produce, consume = Signal(range(D)), Signal(range(D))
        push, pop = self.w_en & self.w_rdy, self.r_en & self.r_rdy
        step = lambda v: Mux(v == D - 1, 0, v + 1)     # noqa: E731
        m.d.comb += [self.w_rdy.eq(self.level != D), self.r_rdy.eq(self.level != 0),
                     self.w_level.eq(self.level), self.r_level.eq(self.level),
                     w_port.addr.eq(produce), w_port.data.eq(self.w_data), w_port.en.eq(push),
                     r_port.addr.eq(consume), self.r_data.eq(r_port.data)]
        with m.If(push):
            m.d.sync += produce.eq(step(produce))
        with m.If(pop):
            m.d.sync += consume.eq(step(consume))
        m.d.sync += self.level.eq(self.level + push - pop)
        return m


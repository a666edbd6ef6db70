"""A synchronous FIFO between two streams of one payload layout.

:class:`StreamQueue` is ``amaranth.lib.fifo.SyncFIFO`` seen as a stream sink
``w`` and a stream source ``r`` carrying a shape (usually a
``data.StructLayout`` of :mod:`hdl.payloads`), so nobody has to view the
FIFO's raw bits as a struct by hand. ``r.valid`` equals the FIFO's ``r_rdy`` and
``w.ready`` its ``w_rdy`` (which a producer that knows there is room may ignore,
as the PE array's queues do), each kept in a register of its own (a copy,
updated with the level) so that a hand-shake never waits on the level compare.
"""

from amaranth import Module, Shape, Signal
from amaranth.lib import wiring, fifo, stream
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

    Attributes
    ----------
    w : In(stream.Signature(shape))
        Payloads in (taken when ``valid & ready``).
    r : Out(stream.Signature(shape))
        Payloads out, oldest first.
    level : Out(range(depth + 1))
        Payloads held.
    """

    def __init__(self, shape, depth):
        self.shape = shape
        self.depth = depth
        super().__init__({
            "w": In(stream.Signature(shape)),
            "r": Out(stream.Signature(shape)),
            "level": Out(range(depth + 1)),
        })

    def elaborate(self, platform):
        m = Module()
        m.submodules.fifo = q = fifo.SyncFIFO(width=Shape.cast(self.shape).width, depth=self.depth)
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

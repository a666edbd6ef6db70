"""A synchronous FIFO between two streams of one payload layout.

:class:`StreamQueue` is ``amaranth.lib.fifo.SyncFIFO`` seen as a stream sink
``w`` and a stream source ``r`` carrying a shape (usually a
``data.StructLayout`` of :mod:`hdl.payloads`), so nobody has to view the
FIFO's raw bits as a struct by hand. It adds no logic to the FIFO: ``r.valid``
is the FIFO's ``r_rdy``, ``w.ready`` its ``w_rdy`` (which a producer that
knows there is room may ignore, as the PE array's queues do).
"""

from amaranth import Module, Shape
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
        m.d.comb += [
            q.w_data.eq(self.w.payload), q.w_en.eq(self.w.valid), self.w.ready.eq(q.w_rdy),
            self.r.payload.eq(q.r_data), self.r.valid.eq(q.r_rdy), q.r_en.eq(self.r.ready),
            self.level.eq(q.level),
        ]
        return m

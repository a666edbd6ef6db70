"""A FIFO in block RAM between two streams: its head is the memory's output register.

:class:`BlockQueue` keeps its payloads in a memory read synchronously (so synthesis
maps it to block RAM; the memory is also marked ``ram_style = "block"`` for flows that
keep attributes, and ``no_rw_check``: :data:`BLOCK_RAM_NO_RW_CHECK`, as it is never read at
the address written in the same cycle) and presents the oldest one in the read port's
output register: ``r.payload`` is a register, and ``r.valid`` too. A
payload written into an empty queue reaches the output two cycles later (one more
than :class:`~hdl.stream_queue.StreamQueue`, whose LUT-RAM is read asynchronously);
after that one payload leaves per clock. It holds ``depth + 1`` payloads (``depth``
in the memory and one in the output register); ``w.ready`` (a register) says there is
room, and writers that know there always is (the PE array's queues) may ignore it.
"""

from amaranth import Module, Shape, Signal, Mux
from amaranth.lib import wiring, memory, stream
from amaranth.lib.wiring import In, Out

__all__ = ["BlockQueue", "BLOCK_RAM_NO_RW_CHECK"]

#: Attributes of a block-RAM memory whose word read in the cycle of a write to the same
#: address is never used (never read so, or the read's value replaced by the design's own
#: forwarding): ``no_rw_check`` tells synthesis that what such a read returns does not
#: matter, so no collision logic is built around the block RAM (Yosys otherwise delays the
#: write a cycle and forwards it to the read, a compare and a multiplexer on the read's
#: output; ``gen.verilog`` keeps this one attribute in the Verilog it writes).
BLOCK_RAM_NO_RW_CHECK = {"ram_style": "block", "no_rw_check": 1}


class BlockQueue(wiring.Component):
    """FIFO of ``depth + 1`` payloads of ``shape`` in block RAM, stream in and out.

    Parameters
    ----------
    shape : shape-castable
        Payload shape of both streams.
    depth : int
        Payloads held in the memory (the output register holds one more).

    Attributes
    ----------
    w : In(stream.Signature(shape))
        Payloads in (taken when ``valid & ready``).
    r : Out(stream.Signature(shape))
        The oldest payload, in the memory's output register (registered ``valid``).
    """

    def __init__(self, shape, depth):
        if not isinstance(depth, int) or depth < 1:
            raise ValueError(f"BlockQueue depth must be an integer >= 1, got {depth!r}")
        self.shape = shape
        self.depth = depth
        super().__init__({
            "w": In(stream.Signature(shape)),
            "r": Out(stream.Signature(shape)),
        })

    def elaborate(self, platform):
        m = Module()
        D = self.depth
        # a read and a write in one cycle are at different addresses: the read needs a
        # payload in the memory and the write room, so 0 < stored < D and consume != produce
        m.submodules.storage = storage = memory.Memory(
            shape=Shape.cast(self.shape).width, depth=D, init=[], attrs=BLOCK_RAM_NO_RW_CHECK)
        w_port = storage.write_port()
        r_port = storage.read_port(domain="sync")
        produce, consume = Signal(range(D)), Signal(range(D))
        stored = Signal(range(D + 1))        # payloads in the memory (not the output register)
        # "stored != 0" and "stored != D" in registers of their own, updated with it
        nonempty, notfull = Signal(), Signal(init=1)
        push = self.w.valid & notfull
        load = nonempty & (~self.r.valid | self.r.ready)    # memory -> output register
        step = lambda v: Mux(v == D - 1, 0, v + 1) if D & (D - 1) else v + 1   # noqa: E731
        m.d.comb += [
            w_port.addr.eq(produce), w_port.data.eq(self.w.payload), w_port.en.eq(push),
            r_port.addr.eq(consume), r_port.en.eq(load),
            self.r.payload.eq(r_port.data), self.w.ready.eq(notfull),
        ]
        with m.If(push):
            m.d.sync += produce.eq(step(produce))
        with m.If(load):
            m.d.sync += [consume.eq(step(consume)), self.r.valid.eq(1)]
        with m.Elif(self.r.ready):
            m.d.sync += self.r.valid.eq(0)
        m.d.sync += [
            stored.eq(stored + push - load),
            nonempty.eq(push | (nonempty & ~(load & (stored == 1)))),
            notfull.eq(load | (notfull & ~(push & (stored == D - 1)))),
        ]
        return m

"""Frame-buffer writer: line buffer in block RAM and the raster-order output stream.

The line buffer (``lib.memory``, 24 bits x ``R * 2**XW``, address
``{slot, x}``) has one write port, shared by traced colours (priority; they
are never refused) and fill-engine pixels, and one synchronous read port for
the output. Every pixel of a row is written exactly once, so a per-slot
counter reaching ``W`` marks the row complete. Rows are drained in order
``y = 0..H-1`` through a small FIFO that absorbs the read latency and
``m_fb_tready`` back-pressure; ``tuser``, ``tlast`` and the address
``base + y*W + x`` (incremented, no multiplier) come from output-side
counters. The slot is freed once the row's last pixel has been read.
"""

from amaranth import Module, Signal, Array, Cat
from amaranth.lib import wiring, memory, stream
from amaranth.lib.wiring import In, Out

from .params import slot_of
from .payloads import lb_write_layout, fb_beat_layout
from .stream_queue import StreamQueue

__all__ = ["FrameBufferWriter"]


class FrameBufferWriter(wiring.Component):
    """Line buffer, row completion tracking and ``m_fb`` stream.

    Parameters
    ----------
    params : UnitParams
    out_depth : int
        Depth of the output FIFO (at least 3 for one pixel per clock).

    Attributes
    ----------
    traced : In(stream.Signature(lb_write_layout, always_ready=True))
        Traced colour write (always accepted).
    fill : In(stream.Signature(lb_write_layout))
        Fill-engine write (accepted when no traced colour is written).
    y_drain : out
        Row being drained; rows below it are out of the line buffer.
    fb : Out(stream.Signature(fb_beat_layout))
        The frame-buffer stream.
    frame_done : out
        The last pixel of the frame transfers this cycle.
    """

    def __init__(self, params, out_depth=4):
        p = self.p = params
        self._out_depth = out_depth
        super().__init__({
            "traced": In(stream.Signature(lb_write_layout(p), always_ready=True)),
            "fill": In(stream.Signature(lb_write_layout(p))),
            "y_drain": Out(p.yw + 1),
            "fb": Out(stream.Signature(fb_beat_layout(p))),
            "frame_done": Out(1),
        })

    def elaborate(self, platform):
        m = Module()
        p = self.p
        W, H, R = p.width, p.height, p.rows
        m.submodules.lb = lb = memory.Memory(shape=24, depth=p.lb_depth, init=[])
        wp = lb.write_port()
        rp = lb.read_port(domain="sync")

        # ---- write arbitration and row completion ---------------------------
        w_en = Signal()
        w_slot = Signal(p.sw)
        tr, fl = self.traced.payload, self.fill.payload
        m.d.comb += self.fill.ready.eq(~self.traced.valid)
        with m.If(self.traced.valid):
            m.d.comb += [w_en.eq(1), w_slot.eq(tr.slot),
                         wp.addr.eq(Cat(tr.x, tr.slot)), wp.data.eq(tr.data)]
        with m.Elif(self.fill.valid):
            m.d.comb += [w_en.eq(1), w_slot.eq(fl.slot),
                         wp.addr.eq(Cat(fl.x, fl.slot)), wp.data.eq(fl.data)]
        m.d.comb += wp.en.eq(w_en)
        wcount = Array(Signal(range(W + 1), name=f"wcount{j}") for j in range(R))

        # ---- drain --------------------------------------------------------------
        yd = self.y_drain
        dslot = Signal(p.sw)
        m.d.comb += dslot.eq(slot_of(yd, p.sw))
        rx = Signal(p.xw)
        # with block-RAM entries (tid_bits) the output queue is LUT-RAM, not flip-flops
        m.submodules.ob = ob = StreamQueue(24, self._out_depth, distributed=p.block_ram_entries)
        pend = Signal()
        space = (ob.level + pend) < self._out_depth
        # per-slot "row complete" flags and "yd < H", kept in registers (the
        # same values as wcount[dslot] == W and yd < H) so that the drain's read
        # enable, the slot clear and the y_drain step do not wait on compares
        full = Signal(R)
        yd_ok = Signal(init=H > 0)
        row_done = yd_ok & (full >> dslot)[0]
        rd = Signal()
        m.d.comb += rd.eq(row_done & space)
        m.d.comb += [rp.addr.eq(Cat(rx, dslot)), rp.en.eq(rd)]
        m.d.sync += pend.eq(rd)
        free_slot = Signal()
        rx_last = Signal(init=W == 1)     # rx == W - 1
        with m.If(rd):
            with m.If(rx_last):
                m.d.sync += [rx.eq(0), rx_last.eq(W == 1), yd.eq(yd + 1), yd_ok.eq(yd + 1 < H)]
                m.d.comb += free_slot.eq(1)
            with m.Else():
                m.d.sync += [rx.eq(rx + 1), rx_last.eq(rx + 1 == W - 1)]
        for j in range(R):
            with m.If(free_slot & (dslot == j)):
                m.d.sync += [wcount[j].eq(0), full[j].eq(0)]
            with m.Elif(w_en & (w_slot == j)):
                m.d.sync += [wcount[j].eq(wcount[j] + 1), full[j].eq(wcount[j] == W - 1)]
        m.d.comb += [ob.w.payload.eq(rp.data), ob.w.valid.eq(pend)]

        # ---- output stream -----------------------------------------------------
        ox = Signal(p.xw)
        oy = Signal(p.yw)
        oaddr = Signal(p.addr_width, init=p.base)
        beat = self.fb.payload
        xfer = ob.r.valid & self.fb.ready
        m.d.comb += [
            self.fb.valid.eq(ob.r.valid), beat.data.eq(ob.r.payload), ob.r.ready.eq(self.fb.ready),
            beat.first.eq((ox == 0) & (oy == 0)), beat.last.eq(ox == W - 1),
            beat.addr.eq(oaddr),
        ]
        with m.If(xfer):
            with m.If(ox == W - 1):
                m.d.sync += [ox.eq(0), oy.eq(oy + 1)]
                with m.If(oy == H - 1):
                    m.d.comb += self.frame_done.eq(1)
                    m.d.sync += [oy.eq(0), oaddr.eq(p.base)]
                with m.Else():
                    m.d.sync += oaddr.eq(oaddr + 1)
            with m.Else():
                m.d.sync += [ox.eq(ox + 1), oaddr.eq(oaddr + 1)]
        return m

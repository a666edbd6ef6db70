"""Row launcher: grid colour store, per-slot grid counters, grid segments out.

Every first return of a requested grid pixel (``grid``) is written into the
grid colour store (``rows * 2**KW`` x ``pixel_width`` bits: the colour and, with
``id_bits``, its ID bits; address ``{slot, k}``) and
counted for its slot. Once all ``NG`` grid pixels of row ``y`` have returned
(rows are launched in order), the launcher walks the store and hands the PE
array the row's grid segments ``(y, x_k, x_k+1, c_k, c_k+1)``, one per clock,
then clears the slot's counter.

With a staggered grid (:attr:`~hdl.params.UnitParams.staggered`) a row has
``NG(o_y)`` grid pixels (:mod:`hdl.stagger`): each slot's counter counts *down*
from the grid size of its row (reset to those of rows ``0..R-1``, reloaded at
launch with that of row ``y + R``, the next row in the slot), so "complete" is
the same registered compare with a constant; the walk's ``x`` follows
``0, o_y, o_y + s, ..., W-1``. The offsets of the launched row and of the row
``R`` below it are registers, updated once per row.
"""

from amaranth import Module, Signal, Mux, Array, Cat, C
from amaranth.lib import wiring, memory, stream
from amaranth.lib.wiring import In, Out

from .params import slot_of
from .payloads import grid_return_layout, segment_layout
from .stagger import (offset_width, offset_increment, next_offset, constant_table, grid_sizes,
                      row_offset)

__all__ = ["RowLauncher"]


class RowLauncher(wiring.Component):
    """Grid store and segment walker.

    Parameters
    ----------
    params : UnitParams

    Attributes
    ----------
    grid : In(stream.Signature(grid_return_layout, always_ready=True))
        First returns of requested grid pixels.
    seg : Out(stream.Signature(segment_layout))
        Grid segments of the launched rows, in row order.
    """

    def __init__(self, params):
        p = self.p = params
        super().__init__({
            "grid": In(stream.Signature(grid_return_layout(p), always_ready=True)),
            "seg": Out(stream.Signature(segment_layout(p))),
        })

    def elaborate(self, platform):
        m = Module()
        p = self.p
        if p.staggered:
            return self._elaborate_staggered(m)
        W, H, s, R, NG, kw = p.width, p.height, p.step, p.rows, p.ngrid, p.kw
        g = self.grid.payload
        m.submodules.gstore = gstore = memory.Memory(shape=p.pixel_width, depth=p.grid_store_depth,
                                                  init=[])
        gwp = gstore.write_port()
        grp = gstore.read_port(domain="sync")
        m.d.comb += [gwp.addr.eq(Cat(g.k, g.slot)), gwp.data.eq(g.data), gwp.en.eq(self.grid.valid)]
        gcount = Array(Signal(range(NG + 1), name=f"gcount{j}") for j in range(R))

        ly = Signal(p.yw + 1)        # next row to launch
        lslot = slot_of(ly, p.sw)
        lk0 = Signal()               # the colour on grp.data is k = 0 (a row's first)
        lk_last = Signal()           # ... is k = NG - 1 (the row's last)
        lrd = Signal(kw + 1)         # next k to read
        lx = Signal(p.xw)            # x of the colour on grp.data
        px = Signal(p.xw)            # previous grid x
        pc = Signal(p.pixel_width)   # previous grid colour (and ID bits)
        running = Signal()
        # gcount[j] == NG and ly < H kept in registers (the same values), so that
        # starting a row does not wait on a counter select and compare
        gfull = Signal(R)
        ly_ok = Signal(init=H > 0)
        ready_row = ly_ok & (gfull >> lslot)[0]
        # the read address depends on registers only (not on the PE array's ready):
        # k = 0 to start a row, else the next k; it matters only when grp.en
        m.d.comb += [grp.en.eq(0), grp.addr.eq(Cat(Mux(running, lrd[:kw], C(0, kw)), lslot))]
        clear_slot = Signal()
        with m.If(~running):
            with m.If(ready_row):
                m.d.comb += clear_slot.eq(1)
                if NG == 1:
                    m.d.sync += [ly.eq(ly + 1), ly_ok.eq(ly + 1 < H)]
                else:
                    m.d.comb += grp.en.eq(1)
                    m.d.sync += [running.eq(1), lk0.eq(1), lk_last.eq(0), lx.eq(0), lrd.eq(1)]
        with m.Else():
            advance = Signal()
            with m.If(lk0):
                m.d.comb += advance.eq(1)
            with m.Else():
                m.d.comb += self.seg.valid.eq(1)
                with m.If(self.seg.ready):
                    with m.If(lk_last):
                        m.d.sync += [running.eq(0), ly.eq(ly + 1), ly_ok.eq(ly + 1 < H)]
                    with m.Else():
                        m.d.comb += advance.eq(1)
            with m.If(advance):
                m.d.comb += grp.en.eq(1)
                m.d.sync += [
                    pc.eq(grp.data), px.eq(lx), lk0.eq(0), lk_last.eq(lrd == NG - 1),
                    lrd.eq(lrd + 1),
                    lx.eq(Mux(lrd == NG - 1, W - 1, lx + s)),
                ]
        sg = self.seg.payload
        m.d.comb += [sg.y.eq(ly), sg.x0.eq(px), sg.x1.eq(lx), sg.a.eq(pc), sg.b.eq(grp.data)]
        # a grid return increments; launch clears (never the same slot in the same
        # cycle: the launched row's grid is complete)
        for j in range(R):
            with m.If(clear_slot & (lslot == j)):
                m.d.sync += [gcount[j].eq(0), gfull[j].eq(0)]
            with m.Elif(self.grid.valid & (g.slot == j)):
                m.d.sync += [gcount[j].eq(gcount[j] + 1), gfull[j].eq(gcount[j] == NG - 1)]
        return m

    def _elaborate_staggered(self, m):
        """Grid store and walker for rows of ``NG(o_y)`` grid pixels."""
        p = self.p
        W, H, s, R, kw = p.width, p.height, p.step, p.rows, p.kw
        ow, sizes = offset_width(s), grid_sizes(p.width, p.step)
        g = self.grid.payload
        m.submodules.gstore = gstore = memory.Memory(shape=p.pixel_width, depth=p.grid_store_depth,
                                                  init=[])
        gwp = gstore.write_port()
        grp = gstore.read_port(domain="sync")
        m.d.comb += [gwp.addr.eq(Cat(g.k, g.slot)), gwp.data.eq(g.data), gwp.en.eq(self.grid.valid)]
        # grid pixels still to come per slot, from the size of the slot's row
        gleft = [Signal(range(p.ngrid + 1), init=sizes[row_offset(s, j)], name=f"gleft{j}")
                 for j in range(R)]
        gfull = Signal(R)
        ly = Signal(p.yw + 1)
        lslot = slot_of(ly, p.sw)
        lo = Signal(ow)                               # offset of row ly
        lo_next = Signal(ow, init=row_offset(s, R))   # offset of row ly + R
        lk0, lk_last, lrd = Signal(), Signal(), Signal(kw + 1)
        lx, px, pc, running = Signal(p.xw), Signal(p.xw), Signal(p.pixel_width), Signal()
        ly_ok = Signal(init=H > 0)
        ready_row = ly_ok & (gfull >> lslot)[0]
        m.d.comb += [grp.en.eq(0), grp.addr.eq(Cat(Mux(running, lrd[:kw], C(0, kw)), lslot))]
        f = [min(o if o else s, W - 1) for o in range(s)]
        near = lx >= W - 1 - s if W - 1 - s > 0 else C(1, 1)
        clear_slot = Signal()
        inc = offset_increment(s)
        with m.If(~running):
            with m.If(ready_row):
                m.d.comb += [clear_slot.eq(1), grp.en.eq(1)]
                m.d.sync += [running.eq(1), lk0.eq(1), lk_last.eq(0), lx.eq(0), lrd.eq(1)]
        with m.Else():
            advance = Signal()
            with m.If(lk0):
                m.d.comb += advance.eq(1)
            with m.Else():
                m.d.comb += self.seg.valid.eq(1)
                with m.If(self.seg.ready):
                    with m.If(lk_last):
                        m.d.sync += [running.eq(0), ly.eq(ly + 1), ly_ok.eq(ly + 1 < H),
                                     lo.eq(next_offset(lo, inc, s)),
                                     lo_next.eq(next_offset(lo_next, inc, s))]
                    with m.Else():
                        m.d.comb += advance.eq(1)
            with m.If(advance):
                m.d.comb += grp.en.eq(1)
                m.d.sync += [pc.eq(grp.data), px.eq(lx), lk0.eq(0), lrd.eq(lrd + 1)]
                with m.If(lk0):
                    m.d.sync += [lx.eq(constant_table(f, lo, p.xw)),
                                 lk_last.eq(constant_table([int(v == W - 1) for v in f], lo, 1))]
                with m.Else():
                    m.d.sync += [lx.eq(Mux(near, W - 1, lx + s)), lk_last.eq(near)]
        sg = self.seg.payload
        m.d.comb += [sg.y.eq(ly), sg.x0.eq(px), sg.x1.eq(lx), sg.a.eq(pc), sg.b.eq(grp.data)]
        reload = constant_table(sizes, lo_next, len(gleft[0]))
        for j in range(R):
            with m.If(clear_slot & (lslot == j)):
                m.d.sync += [gleft[j].eq(reload), gfull[j].eq(0)]
            with m.Elif(self.grid.valid & (g.slot == j)):
                m.d.sync += [gleft[j].eq(gleft[j] - 1), gfull[j].eq(gleft[j] == 1)]
        return m

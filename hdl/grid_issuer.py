"""Grid issuer: the grid pixels of every row, in raster order, as a request stream.

For rows ``y = 0..H-1`` it offers the grid pixels ``x = 0, s, 2s, ..., W-1`` of
CONTRACT 3, starting a row only when its line-buffer slot ``y mod R`` is free (the
frame-buffer writer has drained row ``y - R``: ``y < y_drain + R``). Whether the
next row may start is kept in a register (``room``), computed for the next
cycle's row with this cycle's ``y_drain``; since ``y_drain`` only grows, it is
never late to forbid a row and at most one cycle late to allow one.

With a staggered grid (:attr:`~hdl.params.UnitParams.staggered`) row ``y``
offers ``0, o_y, o_y + s, ..., W-1`` (:mod:`hdl.stagger`): the current row's
offset is a register updated once per row (``o_{y+1} = (o_y + s//2 + 1) mod s``),
and "this is the row's last pixel" and "the first" are registers too, so the
wrap and the next ``x`` are selected from registers and one constant compare.
Each row's offset is also written, when its pixel 0 is issued, into a table
per line-buffer slot (``offsets``, flat, ``offset_width`` bits per slot), from
which the return router reads the offset of a return's row.
"""

from amaranth import Module, Signal, Mux, Cat, C
from amaranth.lib import wiring, stream, data
from amaranth.lib.wiring import In, Out

from .params import slot_of
from .payloads import ray_layout
from .stagger import offset_width, offset_increment, next_offset, constant_table

__all__ = ["GridIssuer", "issue_position_layout"]


def issue_position_layout(p):
    """The issuer's position: row ``y`` (``H`` when done), next grid ``x`` and its index ``k``."""
    return data.StructLayout({"y": p.yw + 1, "x": p.xw, "k": p.kw + 1})


class GridIssuer(wiring.Component):
    """Grid-pixel requests of the frame, one row after another.

    Parameters
    ----------
    params : UnitParams

    Attributes
    ----------
    run : in
        A frame is in progress.
    y_drain : in
        Row the frame-buffer writer is draining.
    grid : Out(stream.Signature(ray_layout))
        The next grid pixel ``{y, x}``; it advances on ``valid & ready``.
    pos : Out(issue_position_layout)
        The position: every grid pixel of rows below ``pos.y``, and of row
        ``pos.y`` below ``pos.x`` (index below ``pos.k``), has been issued.
    offsets : Out(rows * offset_width)
        Staggered grid only: the grid offset of the row in each line-buffer slot
        (slot ``j`` in bits ``j*ow .. j*ow + ow - 1``), written when the row's pixel 0 is issued.
    """

    def __init__(self, params):
        self.p = params
        sig = {
            "run": In(1), "y_drain": In(params.yw + 1),
            "grid": Out(stream.Signature(ray_layout(params))),
            "pos": Out(issue_position_layout(params)),
        }
        if params.staggered:
            sig["offsets"] = Out(params.rows * offset_width(params.step))
        super().__init__(sig)

    def elaborate(self, platform):
        m = Module()
        p = self.p
        if p.tid_bits:      # every grid ray carries the reserved grid ID
            m.d.comb += self.grid.payload.tid.eq(p.grid_tid)
        if p.staggered:
            return self._elaborate_staggered(m)
        W, H, s, R, NG = p.width, p.height, p.step, p.rows, p.ngrid
        gy, gx, gk = self.pos.y, self.pos.x, self.pos.k
        room = Signal()          # room for row gy: gy < H and its slot drained
        m.d.comb += [self.grid.valid.eq(self.run & room),
                     self.grid.payload.y.eq(gy), self.grid.payload.x.eq(gx)]
        take = self.grid.valid & self.grid.ready
        wrap = take & (gk == NG - 1)
        m.d.sync += room.eq(Mux(wrap, (gy + 1 < H) & (gy + 1 < self.y_drain + R),
                                (gy < H) & (gy < self.y_drain + R)))
        with m.If(take):
            with m.If(gk == NG - 1):
                m.d.sync += [gy.eq(gy + 1), gx.eq(0), gk.eq(0)]
            with m.Else():
                m.d.sync += [gk.eq(gk + 1), gx.eq(Mux(gk == NG - 2, W - 1, gx + s))]
        return m

    def _elaborate_staggered(self, m):
        """The staggered grid: ``0, o_y, o_y + s, ..., W-1`` per row."""
        p = self.p
        W, H, s, R = p.width, p.height, p.step, p.rows
        ow = offset_width(s)
        gy, gx, gk = self.pos.y, self.pos.x, self.pos.k
        room = Signal()
        oy = Signal(ow)              # offset of row gy
        first = Signal(init=1)       # gx == 0
        last = Signal()              # gx == W-1
        offs = [Signal(ow, name=f"off{j}") for j in range(R)]
        m.d.comb += [self.grid.valid.eq(self.run & room), self.offsets.eq(Cat(*offs)),
                     self.grid.payload.y.eq(gy), self.grid.payload.x.eq(gx)]
        take = self.grid.valid & self.grid.ready
        wrap = take & last
        m.d.sync += room.eq(Mux(wrap, (gy + 1 < H) & (gy + 1 < self.y_drain + R),
                                (gy < H) & (gy < self.y_drain + R)))
        # the second pixel of a row: o (s when o = 0), at most W-1
        f = [min(o if o else s, W - 1) for o in range(s)]
        f_x = constant_table(f, oy, p.xw)
        f_last = constant_table([int(v == W - 1) for v in f], oy, 1)
        # later pixels: x + s, or W-1 once x + s >= W-1 (a constant compare)
        near = gx >= W - 1 - s if W - 1 - s > 0 else C(1, 1)
        gslot = slot_of(gy, p.sw)
        with m.If(take):
            with m.If(first):
                for j in range(R):
                    with m.If(gslot == j):
                        m.d.sync += offs[j].eq(oy)
            with m.If(last):
                m.d.sync += [gy.eq(gy + 1), gx.eq(0), gk.eq(0), first.eq(1), last.eq(0),
                             oy.eq(next_offset(oy, offset_increment(s), s))]
            with m.Else():
                m.d.sync += [gk.eq(gk + 1), first.eq(0)]
                with m.If(first):
                    m.d.sync += [gx.eq(f_x), last.eq(f_last)]
                with m.Else():
                    m.d.sync += [gx.eq(Mux(near, W - 1, gx + s)), last.eq(near)]
        return m

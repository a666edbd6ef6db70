"""Grid issuer: the grid pixels of every row, in raster order, as a request stream.

For rows ``y = 0..H-1`` it offers the grid pixels ``x = 0, s, 2s, ..., W-1`` of
CONTRACT 3, starting a row only when its line-buffer slot ``y mod R`` is free (the
frame-buffer writer has drained row ``y - R``: ``y < y_drain + R``). Whether the
next row may start is kept in a register (``room``), computed for the next
cycle's row with this cycle's ``y_drain``; since ``y_drain`` only grows, it is
never late to forbid a row and at most one cycle late to allow one.
"""

from amaranth import Module, Signal, Mux
from amaranth.lib import wiring, stream, data
from amaranth.lib.wiring import In, Out

from .payloads import ray_layout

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
    """

    def __init__(self, params):
        self.p = params
        super().__init__({
            "run": In(1), "y_drain": In(params.yw + 1),
            "grid": Out(stream.Signature(ray_layout(params))),
            "pos": Out(issue_position_layout(params)),
        })

    def elaborate(self, platform):
        m = Module()
        p = self.p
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

"""The fill engine of ``refine2d``: writes every untraced pixel of an OK cell.

A job is an OK cell (its corners' colours and its corners in band rows), or a 1D
span of a row shared by two bands (:mod:`hdl.cells.row_pass`). The engine walks the
cell's closed rectangle, one position per clock, and writes each position that is
not a corner, not traced (its request flag is read from the flag memory in the cycle
before the write) and, for a cell, not on a band's first or last row (those rows are
the row pass's):

- on the cell's top or bottom row: the 1D fill of that edge's two corners
  (``n = nx``, ``i = x - x0``);
- on its left or right column: the 1D fill of that edge (``n = ny``, ``i = y - y0``);
- inside: :class:`~hdl.cells.bilinear.Bilinear`.

Jobs are taken in order, so a deeper cell's writes come after a shallower one's
and win on the edges they share, as in ``golden.refine2d``. A position takes five
stages (the walk's register, the operands, the datapaths' three registers) to its write.
While ``stall`` is high (a return writes the band buffer) nothing advances. The
request flag of a write is read two cycles before it (one cycle to the block RAM's
output, one to a register after it): the address read is that of the position that
will be in the write stage two cycles later, chosen by this cycle's ``stall`` and the
next one's (``stall_next``, known a cycle ahead), so a pixel requested any cycle
until then (its return is written at least three cycles after its request) is never
overwritten by a fill.
"""

from amaranth import Array, C, Module, Signal, Mux
from amaranth.lib import wiring, data, stream
from amaranth.lib.wiring import In, Out

from ..interp_datapath import InterpDatapath
from ..params import bits_for
from .bilinear import Bilinear

__all__ = ["CellFill", "fill_job_layout"]


def fill_job_layout(geo):
    """Payload of a fill job: corners ``x0, x1, dy0, dy1`` (band rows), ``row`` (a
    row-pass span: its row is written even though it is a band boundary) and the
    corner colours ``a`` (x0, y0), ``b`` (x1, y0), ``c`` (x0, y1), ``d`` (x1, y1)."""
    return data.StructLayout({
        "x0": geo.xw, "x1": geo.xw, "dy0": geo.dyw, "dy1": geo.dyw, "row": 1,
        "a": 24, "b": 24, "c": 24, "d": 24,
    })


class CellFill(wiring.Component):
    """Fill engine (see the module docstring).

    Parameters
    ----------
    geo : BandGeometry
    cells : CellGeometry
    fill : str

    Attributes
    ----------
    job : In(stream.Signature(fill_job_layout))
    dbot : Signal, in
        The band's last row (band rows ``0..dbot``).
    ptop : Signal, in
        Physical row of the band's first row.
    stall, stall_next : Signal(1), in
        This cycle's stall, and the next cycle's.
    f_addr : Signal, out; f_req : Signal(1), in
        Flag memory read port (address this cycle, request flag the next).
    w_en, w_addr, w_data : out
        Band-buffer write.
    idle : Signal(1), out
        No job in progress.
    """

    def __init__(self, geo, cells, fill):
        self.geo, self.cells, self.fill = geo, cells, fill
        aw = bits_for(geo.depth - 1)
        super().__init__({
            "job": In(stream.Signature(fill_job_layout(geo))),
            "dbot": In(geo.dyw), "ptop": In(geo.prw), "stall": In(1),
            "stall_next": In(1), "f_addr": Out(aw), "f_req": In(1),
            "w_en": Out(1), "w_addr": Out(aw), "w_data": Out(24), "idle": Out(1),
        })

    def elaborate(self, platform):
        m = Module()
        geo = self.geo
        layout = fill_job_layout(self.geo)
        j, j1 = Signal(layout), Signal(layout)      # the walk's job, stage 1's job
        busy = Signal()
        x, dy = Signal(geo.xw), Signal(geo.dyw)
        yend = Signal(geo.dyw)
        # the walk's position within its cell, counted beside it so that no operand of
        # the datapaths waits on a subtraction: ``i = x - x0``, ``jj = dy - dy0`` and
        # their complements ``ri = x1 - x``, ``rj = dy1 - dy``; the cell's sides ``nx``,
        # ``ny`` (each up to ``max_n``)
        nw = bits_for(self.cells.max_n)
        walk = {n: Signal(nw, name=f"walk_{n}") for n in ("i", "jj", "ri", "rj", "nx", "ny")}
        # stage 1: a position of the walk and its job
        v1, x1_, dy1_ = Signal(), Signal(geo.xw), Signal(geo.dyw)
        pos1 = {n: Signal(nw, name=f"{n}1") for n in walk}
        go = ~self.stall
        row_end = walk["ri"] == 0                   # x == x1
        at_end = busy & row_end & (dy == yend)
        with m.If(go):
            m.d.sync += [v1.eq(busy), x1_.eq(x), dy1_.eq(dy), j1.eq(j)]
            m.d.sync += [pos1[n].eq(walk[n]) for n in walk]
            with m.If(busy):
                with m.If(row_end):
                    m.d.sync += [x.eq(j.x0), dy.eq(dy + 1), walk["i"].eq(0),
                                 walk["ri"].eq(walk["nx"]), walk["jj"].eq(walk["jj"] + 1),
                                 walk["rj"].eq(walk["rj"] - 1)]
                    with m.If(dy == yend):
                        m.d.sync += busy.eq(0)
                with m.Else():
                    m.d.sync += [x.eq(x + 1), walk["i"].eq(walk["i"] + 1),
                                 walk["ri"].eq(walk["ri"] - 1)]
        # the next job is taken in the cycle the walk's last position goes to stage 1
        m.d.comb += self.job.ready.eq(go & (~busy | at_end))
        self._load(m, j, busy, x, dy, yend, walk)
        p1 = geo.prow(m, self.ptop, dy1_, "p1")
        on_h = (pos1["jj"] == 0) | (pos1["rj"] == 0)
        on_v = (pos1["i"] == 0) | (pos1["ri"] == 0)
        # stages 2..5: the operands, the datapaths' three registers, and the position
        # moving along
        line, inside = self._datapaths(m, walk, j1, pos1, go)
        stages = []
        for n in (2, 3, 4, 5):
            st = {"v": Signal(name=f"v{n}"), "addr": Signal.like(self.w_addr, name=f"addr{n}"),
                  "corner": Signal(name=f"corner{n}"), "edge": Signal(name=f"edge{n}")}
            stages.append(st)
        src = {"v": v1, "addr": geo.addr(x1_, p1), "corner": on_h & on_v, "edge": on_h | on_v}
        with m.If(go):
            for st in stages:
                m.d.sync += [st[k].eq(src[k]) for k in st]
                src = st
        s2, s3, s4, s5 = stages
        # the flag of the position in the write stage two cycles from now: the one in
        # stage 3, 4 or 5 now, as this cycle and the next move or stall
        go_next = ~self.stall_next
        req = Signal()
        m.d.sync += req.eq(self.f_req)
        m.d.comb += [
            self.f_addr.eq(Mux(go & go_next, s3["addr"],
                               Mux(go | go_next, s4["addr"], s5["addr"]))),
            self.w_en.eq(s5["v"] & go & ~s5["corner"] & ~req),
            self.w_addr.eq(s5["addr"]), self.w_data.eq(Mux(s5["edge"], line, inside.out)),
            self.idle.eq(~busy & ~v1 & ~s2["v"] & ~s3["v"] & ~s4["v"] & ~s5["v"]),
        ]
        return m

    def _load(self, m, j, busy, x, dy, yend, walk):
        """Take a job: the rows to walk (a cell's band-boundary rows left out), the walk's
        position in the cell and the cell's sides."""
        job = self.job.payload
        skip_top = ~job.row & (job.dy0 == 0)
        skip_bot = ~job.row & (job.dy1 == self.dbot)
        ys = Signal(self.geo.dyw + 1)
        ye = Signal(self.geo.dyw + 1)
        nx, ny = Signal.like(walk["nx"]), Signal.like(walk["ny"])
        m.d.comb += [ys.eq(job.dy0 + skip_top), ye.eq(job.dy1 - skip_bot),
                     nx.eq(job.x1 - job.x0), ny.eq(job.dy1 - job.dy0)]
        with m.If(self.job.valid & self.job.ready):
            m.d.sync += [j.eq(job), x.eq(job.x0), dy.eq(ys), yend.eq(ye)]
            m.d.sync += [walk["nx"].eq(nx), walk["ny"].eq(ny), walk["i"].eq(0),
                         walk["ri"].eq(nx), walk["jj"].eq(skip_top),
                         walk["rj"].eq(ny - skip_top)]
            # nothing to walk when both rows are boundaries and no row lies between
            m.d.sync += busy.eq(~((skip_top | skip_bot) & (job.dy1 < ys + skip_bot)))

    def _datapaths(self, m, walk, j, pos, go):
        """The 1D fill of an edge pixel and the 2D fill of an inside pixel at stage 1's
        position (job ``j``, the position in the cell ``pos``), their operands registered
        into stage 2; their results are stage 5's (the 1D fill's, stage 4's combinational
        output, in a register). The cell's area halved and its reciprocal, which depend
        on the job only, are looked up by the cell's sides from the walk's (``walk``)
        into registers that move to stage 1 with it."""
        cells, fill = self.cells, self.fill
        nx, ny, i, jj, ri, rj = (pos[n] for n in ("nx", "ny", "i", "jj", "ri", "rj"))
        top, left = jj == 0, i == 0
        on_h = top | (rj == 0)

        def reg(value, name):
            r = Signal(len(value), name=name)
            with m.If(go):
                m.d.sync += r.eq(value)
            return r

        m.submodules.line = line = InterpDatapath(fill, cells.max_n, latency=2)
        m.d.comb += [
            line.en.eq(go),
            line.a.eq(reg(Mux(on_h, Mux(top, j.a, j.c), Mux(left, j.a, j.b)), "line_a")),
            line.b.eq(reg(Mux(on_h, Mux(top, j.b, j.d), Mux(left, j.c, j.d)), "line_b")),
        ]
        if fill == "linear":
            m.d.comb += [line.n.eq(reg(Mux(on_h, nx, ny), "line_n")),
                         line.i.eq(reg(Mux(on_h, i, jj), "line_i"))]
        table, shift = cells.area_reciprocals() if fill == "linear" else ({}, 0)
        ww = bits_for(cells.max_n ** 2)
        rw = max([r.bit_length() for r in table.values()] or [1])
        m.submodules.inside = ins = Bilinear(fill, ww, rw, shift, latency=3)
        m.d.comb += [ins.en.eq(go)]
        m.d.comb += [port.eq(reg(v, f"in_{n}")) for port, v, n in
                     ((ins.a, j.a, "a"), (ins.b, j.b, "b"), (ins.c, j.c, "c"), (ins.d, j.d, "d"))]
        if fill == "linear":
            # tables indexed by both sides, every code of them covered (a cell with no
            # inside, or a side that does not occur, reads 0): a flat lookup of the
            # walk's registers, no priority chain over the sizes
            codes = range(1 << len(walk["nx"]))
            sides = {(a, b) for a in cells.sizes_x for b in cells.sizes_y if a > 1 and b > 1}

            def lookup(value, width):
                return Array(Array(C(value(a * b) if (a, b) in sides else 0, width)
                                   for b in codes) for a in codes)[walk["nx"]][walk["ny"]]
            recip = reg(lookup(lambda area: table[area], rw), "recip1")
            half = reg(lookup(lambda area: area >> 1, ww), "half1")
            for port, v, n in ((ins.half, half, "half"), (ins.recip, recip, "recip"),
                               (ins.wa, ri * rj, "wa"), (ins.wb, i * rj, "wb"),
                               (ins.wc, ri * jj, "wc"), (ins.wd, i * jj, "wd")):
                m.d.comb += port.eq(reg(v[:len(port)], f"in_{n}"))
        return reg(line.c, "line_c"), ins

"""The band sequencer of ``refine2d``: memories, components and the phases of a band.

Per frame the flag memory is cleared; then band after band (rows ``top..bot`` of
the row grid ``grid_points(H, s_y)``):

1. ``INIT``: the grid pixels of the band's last row (and of its first, for the first
   band) become request candidates and the band's first-level cells are queued;
2. ``WAIT``/``TEST`` by level: once every ray asked for has returned, the level's cells
   are tested (:class:`~hdl.cells.cell_tester.CellTester`); failed cells queue their
   children for the next level;
3. ``ROWS``: when no cell is left, the fills are drained and the row pass
   (:class:`~hdl.cells.row_pass.RowPass`) runs on the band's first row (and its last,
   for the last band);
4. ``OUT``: the band's rows but its last (all, for the last band) are written out
   (:class:`~hdl.cells.band_output.BandOutput`), and the next band starts on the row
   kept.

Memories: the band buffer (pixels, one write and one read port, the read two cycles
deep: :class:`~hdl.cells.band_buffer.BandBuffer`) and the flags (requested, returned;
one write and three read ports), both ``R x 2**XW`` words.
"""

from enum import IntEnum
from types import SimpleNamespace

from amaranth import Module, Signal, Mux, unsigned
from amaranth.lib import wiring, fifo, stream
from amaranth.lib.memory import Memory
from amaranth.lib.wiring import In, Out

from ..stream_queue import StreamQueue
from .band_buffer import BandBuffer
from .band_geometry import BandGeometry
from .band_output import BandOutput, fb_beat_layout
from .cell_fill import CellFill, fill_job_layout
from .cell_tester import CellTester, cell_layout, live
from .geometry import CellGeometry
from .ray_requests import RayRequests, candidate_layout
from .return_port import ReturnPort
from .row_pass import RowPass

__all__ = ["BandControl", "Phase"]


class Phase(IntEnum):
    """The phases of :class:`BandControl` (the value of its ``phase`` register)."""
    START = 0
    CLEAR = 1
    INIT = 2
    WAIT = 3
    TEST = 4
    DRAIN = 5
    PASS_TOP = 6
    PASS_BOT = 7
    OUT = 8
    END = 9


class BandControl(wiring.Component):
    """Everything of a ``refine2d`` frame but the frame control (see the module docstring).

    Parameters
    ----------
    params : UnitParams

    Attributes
    ----------
    run : in
        A frame is running; its rising edge starts the frame (after a reset).
    need_clear : in
        The flags may hold something (after a reset, or a frame that did not end):
        clear them first. A frame that ended wrote out every row and so cleared them.
    eps : in (only with an ``eps`` port)
    ray : Out(stream.Signature({x, y}))
    pix_valid, pix_x, pix_y, pix_data, pix_pad_ok : in
        The return on ``s_pix``.
    fb : Out(stream.Signature(fb_beat_layout))
    frame_done : out
        The last pixel of the frame transferred.
    ok_inc, fail_inc, err : out
    """

    def __init__(self, params):
        p = self.p = params
        self.cells = CellGeometry(p.width, p.height, p.step, p.step_y)
        self.geo = BandGeometry(p, self.cells.rows)
        sig = {
            "run": In(1), "need_clear": In(1), "ray": Out(stream.Signature(RayRequests.ray_layout_of(p))),
            "pix_valid": In(1), "pix_x": In(p.xw), "pix_y": In(p.yw),
            "pix_data": In(p.pixel_width), "pix_pad_ok": In(1),
            "fb": Out(stream.Signature(fb_beat_layout(p))), "frame_done": Out(1),
            "ok_inc": Out(1), "fail_inc": Out(1), "err": Out(1),
        }
        if p.eps is None:
            sig["eps"] = In(9)
        super().__init__(sig)

    def elaborate(self, platform):
        m = Module()
        self.phase = Signal(range(len(Phase)))
        s = self._parts(m)
        self._memories(m, s)
        self._phases(m, s)
        return m

    def _parts(self, m):
        p, geo = self.p, self.geo
        s = SimpleNamespace()
        m.submodules.ret = s.ret = ReturnPort(geo)
        m.submodules.rays = s.rq = RayRequests(geo)
        m.submodules.tester = s.t = CellTester(geo)
        m.submodules.fill = s.f = CellFill(geo, self.cells, p.fill)
        m.submodules.rowpass = s.rp = RowPass(geo)
        m.submodules.out = s.o = BandOutput(geo)
        m.submodules.jobs = s.jq = StreamQueue(fill_job_layout(geo), 2)
        m.submodules.cands = s.cq = StreamQueue(candidate_layout(geo), 4)
        m.submodules.cellq = s.q = fifo.SyncFIFOBuffered(
            width=cell_layout(geo).size, depth=self.cells.queue_depth)
        # the tester's children reach the cell queue through a short queue whose ready is
        # a register (the tester's emit does not wait on the cell queue's level compare)
        m.submodules.childq = s.kq = StreamQueue(cell_layout(geo), 2)
        # returns are taken from the first band on: before (START, the flag clear) every
        # return is an error, as the flags may still hold an abandoned frame's requests
        s.taking = Signal()
        m.d.comb += s.ret.run.eq(self.run & s.taking)
        s.top, s.bot = Signal(p.yw), Signal(p.yw)
        s.ptop, s.pbot = Signal(geo.prw), Signal(geo.prw)
        s.dbot = Signal(geo.dyw)     # bot - top, a register loaded with them (a band switch)
        if p.eps is None:
            m.d.comb += s.t.eps.eq(self.eps)
        r = s.ret
        m.d.comb += [r.valid.eq(self.pix_valid), r.x.eq(self.pix_x), r.y.eq(self.pix_y),
                     r.data.eq(self.pix_data), r.pad_ok.eq(self.pix_pad_ok),
                     r.top.eq(s.top), r.bot.eq(s.bot), r.ptop.eq(s.ptop),
                     s.rq.top.eq(s.top), s.rq.ptop.eq(s.ptop), s.rq.stall.eq(r.busy),
                     s.rq.ret.eq(r.accept),
                     s.t.ptop.eq(s.ptop), s.f.ptop.eq(s.ptop), s.f.dbot.eq(s.dbot),
                     s.f.stall.eq(r.busy), s.f.stall_next.eq(r.busy_next),
                     s.rp.ptop.eq(s.ptop), s.o.ptop.eq(s.ptop),
                     s.o.stall.eq(r.busy),
                     self.ok_inc.eq(s.t.ok_inc), self.fail_inc.eq(s.t.fail_inc),
                     self.err.eq(r.err)]
        m.d.comb += [r.q_valid.eq(s.rq.ray.valid), r.q_x.eq(s.rq.ray.payload.x),
                     r.q_y.eq(s.rq.ray.payload.y)]
        wiring.connect(m, s.rq.ray, wiring.flipped(self.ray))
        wiring.connect(m, s.o.fb, wiring.flipped(self.fb))
        wiring.connect(m, s.jq.r, s.f.job)
        wiring.connect(m, s.cq.r, s.rq.cand)
        return s

    def _memories(self, m, s):
        """Band buffer and flags, and who drives their ports."""
        geo = self.geo
        m.submodules.pixels = s.buf = BandBuffer(geo)
        m.submodules.flags = flg = Memory(shape=unsigned(2), depth=geo.depth, init=[])
        s.fw = flg.write_port()
        s.fr_ret, s.fr_a, s.fr_fill = flg.read_port(), flg.read_port(), flg.read_port()
        r = s.ret
        # the write ports' users are chosen by registers: a return writes only while
        # ``busy``, when every other writer yields; the others by phase
        m.d.comb += [
            s.buf.w_en.eq(r.w_en | s.f.w_en), s.buf.w_addr.eq(Mux(r.busy, r.w_addr, s.f.w_addr)),
            s.buf.w_data.eq(Mux(r.busy, r.w_data, s.f.w_data)),
            s.fr_ret.addr.eq(r.f_addr), r.f_req.eq(s.fr_ret.data[0]), r.f_ret.eq(s.fr_ret.data[1]),
            s.fr_fill.addr.eq(s.f.f_addr), s.f.f_req.eq(s.fr_fill.data[0]),
            s.rq.f_req.eq(s.fr_a.data[0]), s.rp.req.eq(s.fr_a.data[0]),
            s.t.c_data.eq(s.buf.r_data), s.rp.pix.eq(s.buf.r_data), s.o.pix.eq(s.buf.r_data),
        ]
        s.clear = Signal()                       # the frame's flag clear
        s.clear_addr = Signal.like(s.fw.addr)
        with m.If(r.busy):
            m.d.comb += [s.fw.en.eq(r.w_en), s.fw.addr.eq(r.w_addr), s.fw.data.eq(0b11)]
        with m.Elif(self.phase == Phase.OUT):
            m.d.comb += [s.fw.en.eq(s.o.fw_en), s.fw.addr.eq(s.o.fw_addr), s.fw.data.eq(0)]
        with m.Elif(self.phase == Phase.CLEAR):
            m.d.comb += [s.fw.en.eq(s.clear), s.fw.addr.eq(s.clear_addr), s.fw.data.eq(0)]
        with m.Else():
            m.d.comb += [s.fw.en.eq(s.rq.fw_en), s.fw.addr.eq(s.rq.fw_addr),
                         s.fw.data.eq(0b01)]

    def _phases(self, m, s):
        p = self.p
        first = Signal(init=1)            # the first band (its first row is requested too)
        gx = Signal(p.xw)
        kstep = Signal(2)
        lvl_next, lvl_left = Signal(range(self.cells.queue_depth + 1)), \
            Signal(range(self.cells.queue_depth + 1))
        s.q_data = Signal(cell_layout(self.geo))
        m.d.comb += s.q_data.eq(s.q.r_data)
        last_band = s.bot == p.height - 1
        xn = Signal(p.xw)
        # the next grid x, a register (gx holds from INIT's step 0 to 2: xn is read at
        # steps 1 and 2 only)
        if p.width > 1:           # (W = 1: the one grid pixel; no compare with 0 for Verilator)
            m.d.sync += xn.eq(Mux(gx + p.step >= p.width - 1, p.width - 1, gx + p.step))
        is_last_x = gx == p.width - 1
        # children and INIT's cells go to the queue; each counts for the next level
        push_cell = Signal()
        m.d.comb += push_cell.eq(s.q.w_en & s.q.w_rdy)
        with m.If(push_cell):
            m.d.sync += lvl_next.eq(lvl_next + 1)
        # default readers: the dedupe reads the flags, the tester the pixels
        m.d.comb += [s.fr_a.addr.eq(s.rq.f_addr), s.fr_a.en.eq(s.rq.f_en),
                     s.buf.r_addr.eq(s.t.c_addr)]
        # the children's queue drains into the cell queue (INIT writes it instead, when
        # the children's queue is empty: WAIT waits for that)
        m.d.comb += [s.q.w_en.eq(s.kq.r.valid), s.q.w_data.eq(s.kq.r.payload),
                     s.kq.r.ready.eq(s.q.w_rdy)]
        # the next band's last row and its physical row, computed over three registered
        # steps from bot and pbot (they stay put for far longer: a band takes more than
        # three cycles), so that the band switch is a plain load
        nb_r, d_r = Signal(p.yw), Signal(self.geo.dyw)
        pbn_r, pb = Signal(self.geo.prw), Signal(self.geo.prw + 1)
        m.d.sync += nb_r.eq(Mux(s.bot + p.step_y >= p.height - 1, p.height - 1, s.bot + p.step_y)
                            if p.height > 1 else 0)
        m.d.sync += d_r.eq(nb_r - s.bot)
        m.d.comb += pb.eq(s.pbot + d_r)
        m.d.sync += pbn_r.eq(Mux(pb >= self.geo.rows, pb - self.geo.rows, pb))
        # an If chain ending in END (so every code of the register is covered, and
        # Verilator's CASEINCOMPLETE has nothing to say)
        phase = self.phase
        with m.If(phase == Phase.START):
            with m.If(self.run):
                m.d.sync += [s.top.eq(0), s.bot.eq(min(p.step_y, p.height - 1)),
                             s.dbot.eq(min(p.step_y, p.height - 1)),
                             s.ptop.eq(0), s.pbot.eq(min(p.step_y, p.height - 1)),
                             first.eq(1), s.clear_addr.eq(0), gx.eq(0), kstep.eq(0)]
                m.d.sync += self.phase.eq(Phase.CLEAR)
                with m.If(~self.need_clear):
                    m.d.sync += self.phase.eq(Phase.INIT)
                    m.d.sync += s.taking.eq(1)
        with m.Elif(phase == Phase.CLEAR):
            m.d.comb += s.clear.eq(~s.ret.busy)
            with m.If(~s.ret.busy):
                m.d.sync += s.clear_addr.eq(s.clear_addr + 1)
                with m.If(s.clear_addr == self.geo.depth - 1):
                    m.d.sync += [gx.eq(0), kstep.eq(0)]
                    m.d.sync += self.phase.eq(Phase.INIT)
                    m.d.sync += s.taking.eq(1)
        with m.Elif(phase == Phase.INIT):
            self._init(m, s, first, gx, kstep, xn, is_last_x)
        with m.Elif(phase == Phase.WAIT):
            with m.If(~s.cq.r.valid & ~s.kq.r.valid & s.rq.idle & (s.rq.outstanding == 0)):
                m.d.sync += [lvl_left.eq(lvl_next), lvl_next.eq(0)]
                with m.If(lvl_next == 0):
                    m.d.sync += self.phase.eq(Phase.DRAIN)
                with m.Else():
                    m.d.sync += self.phase.eq(Phase.TEST)
        with m.Elif(phase == Phase.TEST):
            self._test(m, s, lvl_left)
        with m.Elif(phase == Phase.DRAIN):
            with m.If(~s.jq.r.valid & s.f.idle):
                m.d.comb += [s.rp.go.eq(1), s.rp.dy.eq(0)]
                m.d.sync += self.phase.eq(Phase.PASS_TOP)
        with m.Elif(phase == Phase.PASS_TOP):
            self._pass(m, s, last_band)
        with m.Elif(phase == Phase.PASS_BOT):
            self._wire_pass(m, s)
            with m.If(s.rp.idle & ~s.jq.r.valid & s.f.idle):
                m.d.comb += [s.o.go.eq(1), s.o.last.eq(s.dbot)]
                m.d.sync += self.phase.eq(Phase.OUT)
        with m.Elif(phase == Phase.OUT):
            m.d.comb += [s.buf.r_addr.eq(s.o.addr), s.buf.r_en.eq(s.o.en)]
            with m.If(s.o.idle):
                with m.If(last_band):
                    m.d.comb += self.frame_done.eq(1)
                    m.d.sync += self.phase.eq(Phase.END)
                with m.Else():
                    m.d.sync += [s.top.eq(s.bot), s.ptop.eq(s.pbot), s.bot.eq(nb_r),
                                 s.dbot.eq(d_r), s.pbot.eq(pbn_r), first.eq(0), gx.eq(0),
                                 kstep.eq(0)]
                    m.d.sync += self.phase.eq(Phase.INIT)
        with m.Else():
            pass

    def _wire_pass(self, m, s):
        wiring.connect(m, s.rp.job, s.jq.w)
        m.d.comb += [s.buf.r_addr.eq(s.rp.addr), s.fr_a.addr.eq(s.rp.addr),
                     s.buf.r_en.eq(s.rp.en), s.fr_a.en.eq(s.rp.en)]

    def _pass(self, m, s, last_band):
        """Row pass on the first row; then on the last (last band), else the output."""
        self._wire_pass(m, s)
        with m.If(s.rp.idle):
            with m.If(last_band & (s.dbot != 0)):
                m.d.comb += [s.rp.go.eq(1), s.rp.dy.eq(s.dbot)]
                m.d.sync += self.phase.eq(Phase.PASS_BOT)
            with m.Elif(~s.jq.r.valid & s.f.idle):
                m.d.comb += [s.o.go.eq(1), s.o.last.eq(Mux(last_band, s.dbot, s.dbot - 1))]
                m.d.sync += self.phase.eq(Phase.OUT)

    def _init(self, m, s, first, gx, kstep, xn, is_last_x):
        """One grid pixel after another: its request candidates, then its cell."""
        p = self.p
        want = Mux(kstep == 0, first, Mux(kstep == 1, s.dbot != 0, 0))
        m.d.comb += [s.cq.w.valid.eq(want), s.cq.w.payload.x.eq(gx),
                     s.cq.w.payload.dy.eq(Mux(kstep == 0, 0, s.dbot))]
        x1 = Mux(is_last_x, gx, xn)
        cell = Signal(cell_layout(self.geo))
        m.d.comb += [cell.x0.eq(gx), cell.x1.eq(x1), cell.dy0.eq(0), cell.dy1.eq(s.dbot)]
        has_cell = (~is_last_x | (p.width == 1)) & live(cell.x0, cell.x1, cell.dy0, cell.dy1)
        # the cell and whether it has a pixel are registered (gx holds from step 0 to 2),
        # so the cell queue's write and level do not wait on the grid adder and compares
        cell_r, has_r, last_r = Signal.like(cell), Signal(), Signal()
        m.d.sync += [cell_r.eq(cell), has_r.eq(has_cell), last_r.eq(is_last_x)]
        m.d.comb += s.kq.r.ready.eq(0)
        with m.If(kstep == 2):
            m.d.comb += [s.q.w_en.eq(has_r), s.q.w_data.eq(cell_r)]
        with m.If((kstep != 2) & (~want | s.cq.w.ready) | (kstep == 2) & (~has_r | s.q.w_rdy)):
            m.d.sync += kstep.eq(kstep + 1)
            with m.If(kstep == 2):
                m.d.sync += [kstep.eq(0), gx.eq(xn)]
                with m.If(last_r):
                    m.d.sync += self.phase.eq(Phase.WAIT)

    def _test(self, m, s, lvl_left):
        """The level's cells through the tester; their children and candidates queued."""
        wiring.connect(m, s.t.cand, s.cq.w)
        wiring.connect(m, s.t.job, s.jq.w)
        wiring.connect(m, s.t.child, s.kq.w)
        m.d.comb += [s.t.cell.valid.eq(s.q.r_rdy & (lvl_left != 0)),
                     s.t.cell.payload.eq(s.q_data), s.q.r_en.eq(s.t.cell.ready & (lvl_left != 0))]
        with m.If(s.t.cell.valid & s.t.cell.ready):
            m.d.sync += lvl_left.eq(lvl_left - 1)
        with m.If((lvl_left == 0) & s.t.idle):
            m.d.sync += self.phase.eq(Phase.WAIT)

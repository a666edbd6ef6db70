"""Row and refinement control: grid requests, ray arbitration, return routing, row launcher.

- **Grid issuer**: for rows ``y = 0..H-1`` requests the grid pixels of SPEC 3,
  starting a row only when its line-buffer slot ``y mod R`` is free (the frame
  buffer writer has drained row ``y - R``).
- **Ray arbiter**: one registered ``m_ray`` output; centre-pixel refinements
  from the PE array have priority over grid requests.
- **Return router**: every return is registered twice (``s_pix_tready`` is
  always high, so the tracer is never blocked), then classified: the centre
  of a waiting PE entry, a requested grid pixel (written to the grid colour
  store and counted), or an error (never requested; counted and dropped).
  Traced colours of both kinds go to the line buffer (registered, one cycle later).
- **Row launcher**: once every grid pixel of row ``y`` has returned (rows are
  launched in order), walks the grid colour store and hands the PE array the
  row's grid segments, one per clock.
"""

from amaranth import Module, Signal, Mux, Array, Cat, C
from amaranth.lib import wiring, memory
from amaranth.lib.wiring import In, Out

from .const_arith import GridMap

__all__ = ["RowControl"]


class RowControl(wiring.Component):
    """Grid issue, ray arbitration, return routing and row launching.

    Parameters
    ----------
    params : UnitParams

    Attributes
    ----------
    run : in
        A frame is in progress (gates grid issue).
    y_drain : in
        Row the frame-buffer writer is draining (rows below are out).
    ray_valid, ray_ready, ray_y, ray_x
        The ray-request stream (registered; AXI4-Stream rules).
    ref_valid, ref_ready, ref_y, ref_x
        Refinement requests from the PE array.
    pix_valid, pix_ready, pix_y, pix_x, pix_data
        Returns from the tracer.
    pix_pad_ok : in
        The padding bits of the return's ``tuser`` are zero (else it is an error).
    pre_y, pre_x, pre_data : out
        A return as it arrived (stage A register), for the PE array's tag match.
    ret_valid, ret_y, ret_x, ret_data, ret_hit
        The return one cycle later (stage B), offered to the PE array (which
        answers ``ret_hit``).
    lbw_valid, lbw_slot, lbw_x, lbw_data : out
        Traced colour to write into the line buffer (registered).
    seg_valid, seg_ready, seg_y, seg_x0, seg_x1, seg_a, seg_b
        Grid segments to the PE array.
    err : out
        A return that was never requested was dropped this cycle.
    """

    def __init__(self, params):
        p = params
        self.p = p
        super().__init__({
            "run": In(1), "y_drain": In(p.yw + 1),
            "ray_valid": Out(1), "ray_ready": In(1), "ray_y": Out(p.yw), "ray_x": Out(p.xw),
            "ray_grid": Out(1),
            "ref_valid": In(1), "ref_ready": Out(1), "ref_y": In(p.yw), "ref_x": In(p.xw),
            "pix_valid": In(1), "pix_ready": Out(1), "pix_y": In(p.yw), "pix_x": In(p.xw),
            "pix_data": In(24), "pix_pad_ok": In(1),
            "pre_y": Out(p.yw), "pre_x": Out(p.xw), "pre_data": Out(24),
            "ret_valid": Out(1), "ret_y": Out(p.yw), "ret_x": Out(p.xw), "ret_data": Out(24),
            "ret_hit": In(1),
            "lbw_valid": Out(1), "lbw_slot": Out(p.sw), "lbw_x": Out(p.xw), "lbw_data": Out(24),
            "seg_valid": Out(1), "seg_ready": In(1), "seg_y": Out(p.yw),
            "seg_x0": Out(p.xw), "seg_x1": Out(p.xw), "seg_a": Out(24), "seg_b": Out(24),
            "err": Out(1),
        })

    def elaborate(self, platform):
        m = Module()
        p = self.p
        W, H, s, R, NG = p.width, p.height, p.step, p.rows, p.ngrid
        xw, yw, sw, kw = p.xw, p.yw, p.sw, p.kw

        def slot_of(y):
            ys = Signal(max(len(y), sw))
            m.d.comb += ys.eq(y)
            return ys[:sw]

        # ---- grid issuer ----------------------------------------------------
        gy = Signal(yw + 1)          # row being issued
        gx = Signal(xw)              # next grid x of that row
        gk = Signal(kw + 1)          # its grid index
        g_can = Signal()
        # room for row gy (gy < H and its slot drained: gy < y_drain + R), kept in a
        # register computed for next cycle's gy; with this cycle's y_drain, which
        # only grows, so it is never late to forbid and at most a cycle late to allow
        room = Signal()
        m.d.comb += g_can.eq(self.run & room)

        # ---- ray arbiter (registered output) -------------------------------
        load = ~self.ray_valid | self.ray_ready
        m.d.comb += self.ref_ready.eq(load)
        wrap = load & ~self.ref_valid & g_can & (gk == NG - 1)
        m.d.sync += room.eq(Mux(wrap, (gy + 1 < H) & (gy + 1 < self.y_drain + R),
                                (gy < H) & (gy < self.y_drain + R)))
        with m.If(load):
            with m.If(self.ref_valid):
                m.d.sync += [self.ray_valid.eq(1), self.ray_y.eq(self.ref_y),
                             self.ray_x.eq(self.ref_x), self.ray_grid.eq(0)]
            with m.Elif(g_can):
                m.d.sync += [self.ray_valid.eq(1), self.ray_y.eq(gy), self.ray_x.eq(gx),
                             self.ray_grid.eq(1)]
                with m.If(gk == NG - 1):
                    m.d.sync += [gy.eq(gy + 1), gx.eq(0), gk.eq(0)]
                with m.Else():
                    m.d.sync += [gk.eq(gk + 1),
                                 gx.eq(Mux(gk == NG - 2, W - 1, gx + s))]
            with m.Else():
                m.d.sync += self.ray_valid.eq(0)

        # ---- return router ---------------------------------------------------
        # A tag counts as requested from its m_ray *transfer* (a return in the very
        # cycle of the transfer is legal: a zero-latency tracer). A return goes
        # through two registers: stage A holds it as it arrived (cycle t); in cycle
        # t+1 its grid classification (GridMap), its place against the issue
        # counters and, in the PE array, its match against the waiting tags are
        # computed from stage A and registered into stage B; it is classified in
        # cycle t+2 from those. The request state sampled at t+1 holds every tag
        # *loaded* into m_ray up to cycle t; of those, the ones not transferred by
        # cycle t were on offer and stalled at t or (loaded at t) on offer at t+1:
        # both are checked against m_ray, and such a return is a stray.
        m.d.comb += self.pix_ready.eq(1)
        a_any = Signal()             # stage A: a return, good or bad
        a_pad_ok = Signal()
        a_stalled = Signal()         # its tag was on offer, not transferring, on arrival
        m.d.sync += [
            a_any.eq(self.pix_valid),
            a_pad_ok.eq(self.pix_pad_ok),
            a_stalled.eq(self.ray_valid & ~self.ray_ready
                         & (self.ray_y == self.pix_y) & (self.ray_x == self.pix_x)),
            self.pre_y.eq(self.pix_y), self.pre_x.eq(self.pix_x), self.pre_data.eq(self.pix_data),
        ]
        r_any = Signal()             # stage B
        r_pad_ok = Signal()
        r_stalled = Signal()
        r_req_cnt = Signal()         # row / column already issued (for a grid x)
        # GridMap takes the return as it arrives and answers for stage A
        m.submodules.gmap = gmap = GridMap(W, s, xw, kw, stages=1)
        r_is_grid = Signal()
        r_k = Signal(kw)
        m.d.comb += gmap.x.eq(self.pix_x)
        m.d.sync += [
            r_any.eq(a_any), r_pad_ok.eq(a_pad_ok),
            r_stalled.eq(a_stalled | (self.ray_valid & (self.ray_y == self.pre_y)
                                      & (self.ray_x == self.pre_x))),
            self.ret_y.eq(self.pre_y), self.ret_x.eq(self.pre_x), self.ret_data.eq(self.pre_data),
            r_is_grid.eq(gmap.is_grid), r_k.eq(gmap.k),
            # grid x of index k of row gy is below gx exactly when k < gk
            r_req_cnt.eq((self.pre_y >= self.y_drain)
                         & ((self.pre_y < gy) | ((self.pre_y == gy) & (self.pre_x < gx)))),
        ]
        m.d.comb += self.ret_valid.eq(r_any & r_pad_ok & ~r_stalled)
        ry = self.ret_y
        rslot = slot_of(ry)
        ret_addr = Cat(r_k, rslot)
        iss_addr = Cat(gk[:kw], slot_of(gy))

        # Returned-grid-pixel bitmap, without any clearing: two 1-bit LUT-RAMs of
        # rows * 2**KW entries. Issuing grid pixel a writes iss[a] = ~rtn[a]; its
        # first return writes rtn[a] = iss[a]; so a has returned iff iss[a] == rtn[a]
        # (whatever both held before the issue: stale contents never matter).
        m.submodules.g_iss = g_iss = memory.Memory(shape=1, depth=p.grid_store_depth, init=[])
        m.submodules.g_rtn = g_rtn = memory.Memory(shape=1, depth=p.grid_store_depth, init=[])
        iss_w = g_iss.write_port()
        iss_r = g_iss.read_port(domain="comb")
        rtn_w = g_rtn.write_port()
        rtn_r = g_rtn.read_port(domain="comb")      # at the return's address
        rtn_ri = g_rtn.read_port(domain="comb")     # at the issue address
        m.d.comb += [
            iss_r.addr.eq(ret_addr), rtn_r.addr.eq(ret_addr), rtn_ri.addr.eq(iss_addr),
            iss_w.addr.eq(iss_addr), iss_w.data.eq(~rtn_ri.data),
            iss_w.en.eq(load & ~self.ref_valid & g_can),
        ]
        returned = iss_r.data == rtn_r.data
        requested = self.ret_valid & r_is_grid & r_req_cnt & ~returned
        grid_ret = Signal()
        m.d.comb += [
            grid_ret.eq(self.ret_valid & ~self.ret_hit & requested),
            rtn_w.addr.eq(ret_addr), rtn_w.data.eq(iss_r.data), rtn_w.en.eq(grid_ret),
            self.err.eq(r_any & ~self.ret_hit & ~requested),
        ]
        # traced colours go to the line buffer one cycle after classification
        m.d.sync += [
            self.lbw_valid.eq(self.ret_valid & (self.ret_hit | requested)),
            self.lbw_slot.eq(slot_of(ry)),
            self.lbw_x.eq(self.ret_x),
            self.lbw_data.eq(self.ret_data),
        ]

        # grid colour store and per-slot grid counters
        m.submodules.gstore = gstore = memory.Memory(shape=24, depth=p.grid_store_depth, init=[])
        gwp = gstore.write_port()
        grp = gstore.read_port(domain="sync")
        m.d.comb += [
            gwp.addr.eq(ret_addr),
            gwp.data.eq(self.ret_data),
            gwp.en.eq(grid_ret),
        ]
        gcount = Array(Signal(range(NG + 1), name=f"gcount{j}") for j in range(R))

        # ---- row launcher ------------------------------------------------------
        ly = Signal(yw + 1)          # next row to launch
        lslot = slot_of(ly)
        lk = Signal(kw + 1)          # k of the colour on grp.data
        lrd = Signal(kw + 1)         # next k to read
        lx = Signal(xw)              # x of the colour on grp.data
        px = Signal(xw)              # previous grid x
        pc = Signal(24)              # previous grid colour
        running = Signal()
        ready_row = (ly < H) & (gcount[lslot] == NG)
        m.d.comb += grp.en.eq(0)

        clear_slot = Signal()
        with m.If(~running):
            with m.If(ready_row):
                m.d.comb += clear_slot.eq(1)
                if NG == 1:
                    m.d.sync += ly.eq(ly + 1)
                else:
                    m.d.comb += [grp.addr.eq(Cat(C(0, kw), lslot)), grp.en.eq(1)]
                    m.d.sync += [running.eq(1), lk.eq(0), lx.eq(0), lrd.eq(1)]
        with m.Else():
            advance = Signal()
            with m.If(lk == 0):
                m.d.comb += advance.eq(1)
            with m.Else():
                m.d.comb += self.seg_valid.eq(1)
                with m.If(self.seg_ready):
                    with m.If(lk == NG - 1):
                        m.d.sync += [running.eq(0), ly.eq(ly + 1)]
                    with m.Else():
                        m.d.comb += advance.eq(1)
            with m.If(advance):
                m.d.comb += [grp.addr.eq(Cat(lrd[:kw], lslot)), grp.en.eq(1)]
                m.d.sync += [
                    pc.eq(grp.data), px.eq(lx), lk.eq(lrd), lrd.eq(lrd + 1),
                    lx.eq(Mux(lrd == NG - 1, W - 1, lx + s)),
                ]
        m.d.comb += [
            self.seg_y.eq(ly), self.seg_x0.eq(px), self.seg_x1.eq(lx),
            self.seg_a.eq(pc), self.seg_b.eq(grp.data),
        ]

        # grid counters: a grid return increments; launch clears (never the same slot
        # in the same cycle: the launched row's grid is complete)
        for j in range(R):
            with m.If(clear_slot & (lslot == j)):
                m.d.sync += gcount[j].eq(0)
            with m.Elif(grid_ret & (rslot == j)):
                m.d.sync += gcount[j].eq(gcount[j] + 1)
        return m

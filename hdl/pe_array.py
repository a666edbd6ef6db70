"""PE array: the per-segment state of the rows in flight (Fig. 3-4).

Each entry is a virtual processing element holding one *failing* segment
``(y, x0, x1)`` whose end colours ``a, b`` are Fig. 3's Input Data Regs and
whose ``(y, m)`` tag, ``m = (x0 + x1) // 2``, is its Index Reg. An entry
is allocated when a segment fails its test, waits in the *need* queue until
its centre ray is loaded on ``m_ray``, waits (a ``wait`` bit) for the centre
colour ``cm``, goes through the *return* queue and is then split into its two
children ``(x0, m, a, cm)`` and ``(m, x1, cm, b)``; a failing child reuses the
entry, a second failing child takes a new one, and an entry with no failing
child goes back to the free list.

Storage, chosen so that nothing grows with the number of entries ``P`` but
memory depth and one comparator per entry:

- entry payloads ``(y, x0, x1, m, a, b)``: one LUT-RAM of ``P`` words (one
  write port, one asynchronous read port);
- need, return and free queues: LUT-RAM FIFOs of entry numbers (the need queue
  carries the request tag, the return queue the centre colour), and a counter
  handing out the numbers ``0..P-1`` once after a start;
- the centre tags ``(slot, m)`` of waiting entries in registers, compared with
  every return (``P`` comparators of ``SW + XW`` bits; the row is identified by
  its line-buffer slot, since the rows in flight ``y_drain .. y_drain + R - 1``
  have distinct slots, and the return's ``y`` is checked to be in that window).

The segment processor is a three-stage pipeline: *fetch* (a returned entry, or
a grid segment from the row launcher, with returned entries first; payload
read), *test* (``lanes`` comparators; 2 test both children of a returned entry
at once, 1 tests them in two consecutive items) and *act* (fill job, entry
write, need-queue push, free). One entry write per cycle: when both children
fail, the second is written in the next cycle.

Deadlock freedom: returns are always accepted (matching never waits, the
return queue holds every entry). The array keeps ``reserved`` = sum over live
entries of ``n_e >> 1`` plus ``s >> 1`` for every grid segment in the pipeline.
A failing segment of length ``n`` has at most ``n >> 1`` simultaneously failing
descendants (``(a >> 1) + (b >> 1) <= (a + b) >> 1``), so splitting an entry never
raises ``reserved``, and a grid segment is fetched only when
``reserved + (s >> 1) <= P`` (released at *act*, down to ``n >> 1`` if it fails).
Every live entry has ``n_e >> 1 >= 1``, hence live entries ``<= reserved <= P``
and a free entry always exists when a child needs one; a grid segment waiting
for room never blocks returned entries (they are fetched first, and the *act*
stage only waits on the fill queue). Requires ``P >= s // 2``.
"""

from amaranth import Module, Signal, Mux, Cat, C
from amaranth.lib import wiring, memory, fifo, data
from amaranth.lib.wiring import In, Out

from .colour_compare import ColourCompare

__all__ = ["PEArray"]


class PEArray(wiring.Component):
    """Pending-segment table, centre-ray requests, return matching and segment processor.

    Parameters
    ----------
    params : UnitParams
        Generation parameters (uses ``pending``, ``lanes``, ``eps``, ``rows``, widths).

    Attributes
    ----------
    grid_valid, grid_ready, grid_y, grid_x0, grid_x1, grid_a, grid_b
        Grid segments from the row launcher (consumed when valid & ready).
    y_drain : in
        Lowest row still in flight (the frame-buffer writer's drain row); a
        return's ``y`` must be in ``y_drain .. y_drain + rows - 1`` to match.
    pre_y, pre_x : in
        The tag of a return one cycle before it is offered on ``ret_*`` (the
        tags are compared with it then and the match registered).
    ret_valid, ret_y, ret_x, ret_data : in
        A returned colour (one cycle); ``ret_hit`` (out) tells whether it was
        the centre of a waiting entry (then it is taken here).
    req_valid, req_ready, req_y, req_x
        Centre-ray requests (``req_ready`` high: the request is taken).
    fill_valid, fill_ready, fill_slot, fill_x0, fill_n0, fill_n1, fill_c0, fill_c1, fill_c2, fill_en0, fill_en1
        Fill jobs: half 0 is ``(x0, x0+n0, c0, c1)``, half 1 is
        ``(x0+n0, x0+n0+n1, c1, c2)``; a half is filled when its ``en``.
    ok_inc, fail_inc : out
        OK / failed ``ok()`` tests performed this cycle.
    eps : in
        Tolerance (only with an eps port).
    idle : out
        No entry is live and the processor is empty.
    """

    def __init__(self, params):
        p = params
        self.p = p
        sig = {
            "grid_valid": In(1), "grid_ready": Out(1), "grid_y": In(p.yw),
            "grid_x0": In(p.xw), "grid_x1": In(p.xw), "grid_a": In(24), "grid_b": In(24),
            "y_drain": In(p.yw + 1),
            "pre_y": In(p.yw), "pre_x": In(p.xw),
            "ret_valid": In(1), "ret_y": In(p.yw), "ret_x": In(p.xw), "ret_data": In(24),
            "ret_hit": Out(1),
            "req_valid": Out(1), "req_ready": In(1), "req_y": Out(p.yw), "req_x": Out(p.xw),
            "fill_valid": Out(1), "fill_ready": In(1), "fill_slot": Out(p.sw),
            "fill_x0": Out(p.xw), "fill_n0": Out(p.nw), "fill_n1": Out(p.nw),
            "fill_c0": Out(24), "fill_c1": Out(24), "fill_c2": Out(24),
            "fill_en0": Out(1), "fill_en1": Out(1),
            "ok_inc": Out(2), "fail_inc": Out(2), "idle": Out(1),
        }
        if p.eps is None:
            sig["eps"] = In(9)
        super().__init__(sig)

    def elaborate(self, platform):
        m = Module()
        p = self.p
        P = p.pending
        iw = max(1, (P - 1).bit_length())
        xw, yw, sw, R = p.xw, p.yw, p.sw, p.rows
        half_s = p.step >> 1

        def slot_of(y):
            ys = Signal(max(len(y), sw, 1))
            m.d.comb += ys.eq(y)
            return ys[:sw]

        # ---- storage -----------------------------------------------------------
        pay_lay = data.StructLayout({"y": yw, "x0": xw, "x1": xw, "m": xw, "a": 24, "b": 24})
        m.submodules.pay = pay = memory.Memory(shape=pay_lay, depth=P, init=[])
        pay_w = pay.write_port()
        pay_r = pay.read_port(domain="comb")

        need_lay = data.StructLayout({"id": iw, "y": yw, "m": xw})
        m.submodules.need_q = need_q = fifo.SyncFIFO(width=need_lay.size, depth=P)
        ret_lay = data.StructLayout({"id": iw, "cm": 24})
        m.submodules.ret_q = ret_q = fifo.SyncFIFO(width=ret_lay.size, depth=P)
        m.submodules.free_q = free_q = fifo.SyncFIFO(width=iw, depth=P)
        fresh = Signal(range(P + 1))     # numbers 0..fresh-1 have been handed out
        live = Signal(range(P + 1))
        reserved = Signal(range(2 * P + 2 * p.step + 2))

        waiting = Signal(P)
        tag_x = [Signal(xw, name=f"tag_x{j}") for j in range(P)]
        tag_s = [Signal(sw, name=f"tag_s{j}") for j in range(P)] if sw else None

        # ---- centre-ray requests (head of the need queue) ------------------------
        nh = data.View(need_lay, need_q.r_data)
        req_fire = Signal()
        m.d.comb += [
            self.req_valid.eq(need_q.r_rdy),
            self.req_y.eq(nh.y), self.req_x.eq(nh.m),
            req_fire.eq(need_q.r_rdy & self.req_ready),
            need_q.r_en.eq(self.req_ready),
        ]
        req_slot = slot_of(nh.y)

        # ---- return matching (registered tags of waiting entries) ------------------
        # the tags are compared with the return as it arrived (``pre_*``, one cycle
        # before it is offered on ``ret_*``) and the match is registered, so an
        # entry that starts waiting in between does not match (its tag was not
        # transferred before the return arrived); one whose wait bit was cleared
        # in between (a duplicate) no longer matches
        pre_slot = slot_of(self.pre_y)
        hits_pre = Signal(P)
        for j in range(P):
            same = tag_x[j] == self.pre_x
            if sw:
                same = same & (tag_s[j] == pre_slot)
            m.d.comb += hits_pre[j].eq(waiting[j] & same)
        hits_r = Signal(P)
        m.d.sync += hits_r.eq(hits_pre)
        in_window = Signal()
        m.d.sync += in_window.eq((self.pre_y >= self.y_drain) & (self.pre_y < self.y_drain + R))
        hits = Signal(P)
        m.d.comb += hits.eq(hits_r & waiting)
        hit = Signal()
        m.d.comb += [hit.eq(self.ret_valid & in_window & hits.any()), self.ret_hit.eq(hit)]
        hit_id = Signal(iw)
        for b in range(iw):
            m.d.comb += hit_id[b].eq(Cat(*[hits[j] for j in range(P) if (j >> b) & 1]).any()
                                     if any((j >> b) & 1 for j in range(P)) else 0)
        # the return queue is written one cycle after the match (registered)
        push = Signal()
        push_id = Signal(iw)
        push_cm = Signal(24)
        m.d.sync += [push.eq(hit), push_id.eq(hit_id), push_cm.eq(self.ret_data)]
        rq = data.View(ret_lay, ret_q.w_data)
        m.d.comb += [rq.id.eq(push_id), rq.cm.eq(push_cm), ret_q.w_en.eq(push)]

        wait_set = Signal(P)
        wait_clr = Signal(P)
        for j in range(P):
            m.d.comb += [wait_set[j].eq(req_fire & (nh.id == j)),
                         wait_clr[j].eq(hit & hits[j])]
            with m.If(wait_set[j]):
                m.d.sync += tag_x[j].eq(nh.m)
                if sw:
                    m.d.sync += tag_s[j].eq(req_slot)
        m.d.sync += waiting.eq((waiting & ~wait_clr) | wait_set)

        # ---- comparators ---------------------------------------------------------
        cmps = []
        for k in range(p.lanes):
            cmp = ColourCompare(p.eps)
            m.submodules[f"cmp{k}"] = cmp
            if p.eps is None:
                m.d.comb += cmp.eps.eq(self.eps)
            cmps.append(cmp)

        # ---- pipeline registers ----------------------------------------------------
        # item: up to two adjacent segments (x0, x1 = x0 of seg 1, x2) with colours
        # (c0, c1, c2); seg 1 only for lanes = 2 returned entries.
        def item_regs(prefix):
            return {
                "valid": Signal(name=f"{prefix}_valid"),
                "ret": Signal(name=f"{prefix}_ret"),       # from a returned entry
                "last": Signal(name=f"{prefix}_last"),     # last item of that entry
                "two": Signal(name=f"{prefix}_two"),       # seg 1 present
                "id": Signal(iw, name=f"{prefix}_id"),
                "y": Signal(yw, name=f"{prefix}_y"),
                "x0": Signal(xw, name=f"{prefix}_x0"),
                "x1": Signal(xw, name=f"{prefix}_x1"),
                "x2": Signal(xw, name=f"{prefix}_x2"),
                "c0": Signal(24, name=f"{prefix}_c0"),
                "c1": Signal(24, name=f"{prefix}_c1"),
                "c2": Signal(24, name=f"{prefix}_c2"),
                "hn": Signal(range(p.step + 1), name=f"{prefix}_hn"),  # reservation to release
            }
        A = item_regs("fa")
        B = item_regs("tb")
        B["ok0"], B["ok1"] = Signal(name="tb_ok0"), Signal(name="tb_ok1")
        B["n0"], B["n1"] = Signal(p.nw, name="tb_n0"), Signal(p.nw, name="tb_n1")
        B["f0"], B["f1"] = Signal(name="tb_f0"), Signal(name="tb_f1")
        B["i0"], B["i1"] = Signal(name="tb_i0"), Signal(name="tb_i1")

        # ---- act stage (on B) ------------------------------------------------------
        ph = Signal()                # second cycle of a both-children-fail item
        reused = Signal()            # the returned entry already holds a failing child
        i0 = B["i0"]
        i1 = B["i1"] & B["two"]
        ok0, ok1 = B["ok0"], B["ok1"]
        f0, f1 = B["f0"], B["f1"] & B["two"]
        want_fill = (i0 & ok0) | (i1 & ok1)
        need2 = f0 & f1                                 # two entry writes
        b_done = Signal()
        m.d.comb += b_done.eq(B["valid"] & (ph | ~want_fill | self.fill_ready) & (ph | ~need2))
        with m.If(B["valid"] & need2 & ~ph & (~want_fill | self.fill_ready)):
            m.d.sync += ph.eq(1)
        with m.If(b_done):
            m.d.sync += ph.eq(0)

        m.d.comb += [
            self.fill_valid.eq(B["valid"] & ~ph & want_fill),
            self.fill_slot.eq(slot_of(B["y"])),
            self.fill_x0.eq(B["x0"]), self.fill_n0.eq(B["n0"]), self.fill_n1.eq(B["n1"]),
            self.fill_c0.eq(B["c0"]), self.fill_c1.eq(B["c1"]), self.fill_c2.eq(B["c2"]),
            self.fill_en0.eq(i0 & ok0), self.fill_en1.eq(i1 & ok1),
        ]
        first_fire = B["valid"] & ~ph & (~want_fill | self.fill_ready)
        m.d.comb += [
            self.ok_inc.eq(Mux(first_fire, (i0 & ok0) + (i1 & ok1), 0)),
            self.fail_inc.eq(Mux(first_fire, f0 + f1, 0)),
        ]

        # the segment written this cycle: seg 0 (phase 0, if it fails) or seg 1
        w_any = Signal()
        w_seg1 = Signal()
        m.d.comb += [
            w_any.eq(first_fire & (f0 | f1) | (B["valid"] & ph)),
            w_seg1.eq(ph | ~f0),
        ]
        use_e = B["ret"] & ~reused & ~ph     # the item's own entry takes it
        alloc = w_any & ~use_e
        from_fresh = fresh < P
        alloc_id = Mux(from_fresh, fresh, free_q.r_data)
        w_id = Mux(use_e, B["id"], alloc_id)
        wx0 = Mux(w_seg1, B["x1"], B["x0"])
        wx1 = Mux(w_seg1, B["x2"], B["x1"])
        wm = Signal(xw)
        m.d.comb += wm.eq((wx0 + wx1) >> 1)
        pw = data.View(pay_lay, pay_w.data)
        m.d.comb += [
            pay_w.addr.eq(w_id), pay_w.en.eq(w_any),
            pw.y.eq(B["y"]), pw.x0.eq(wx0), pw.x1.eq(wx1), pw.m.eq(wm),
            pw.a.eq(Mux(w_seg1, B["c1"], B["c0"])), pw.b.eq(Mux(w_seg1, B["c2"], B["c1"])),
        ]
        nq = data.View(need_lay, need_q.w_data)
        m.d.comb += [nq.id.eq(w_id), nq.y.eq(B["y"]), nq.m.eq(wm), need_q.w_en.eq(w_any)]
        m.d.comb += free_q.r_en.eq(alloc & ~from_fresh)
        with m.If(alloc & from_fresh):
            m.d.sync += fresh.eq(fresh + 1)
        with m.If(b_done):
            m.d.sync += reused.eq(B["ret"] & ~B["last"] & (reused | w_any))
        # the entry is freed when its last item leaves without a failing child in it
        free_e = b_done & B["ret"] & B["last"] & ~reused & ~w_any & ~ph
        m.d.comb += [free_q.w_data.eq(B["id"]), free_q.w_en.eq(free_e)]
        m.d.sync += live.eq(live + alloc - free_e)

        # reservation released and taken at act
        r_dec = Signal(range(2 * p.step + 2))
        r_inc = Signal(range(2 * p.step + 2))
        with m.If(first_fire):
            m.d.comb += [r_dec.eq(B["hn"]),
                         r_inc.eq(Mux(f0, B["n0"] >> 1, 0) + Mux(f1, B["n1"] >> 1, 0))]

        # ---- test stage (A -> B) ------------------------------------------------------
        b_take = ~B["valid"] | b_done
        n0 = Signal(xw + 1)
        n1 = Signal(xw + 1)
        m.d.comb += [n0.eq(A["x1"] - A["x0"]), n1.eq(A["x2"] - A["x1"]),
                     cmps[0].a.eq(A["c0"]), cmps[0].b.eq(A["c1"])]
        if p.lanes == 2:
            m.d.comb += [cmps[1].a.eq(A["c1"]), cmps[1].b.eq(A["c2"])]
            ok1_now = cmps[1].ok
        else:
            ok1_now = C(0, 1)
        with m.If(b_take):
            m.d.sync += B["valid"].eq(A["valid"])
            for k in ("ret", "last", "two", "id", "y", "x0", "x1", "x2", "c0", "c1", "c2", "hn"):
                m.d.sync += B[k].eq(A[k])
            m.d.sync += [
                B["n0"].eq(n0), B["n1"].eq(n1),
                B["i0"].eq(n0 >= 2), B["i1"].eq(n1 >= 2),
                B["ok0"].eq(cmps[0].ok), B["ok1"].eq(ok1_now),
                B["f0"].eq((n0 >= 2) & ~cmps[0].ok), B["f1"].eq((n1 >= 2) & ~ok1_now),
            ]

        # ---- fetch stage (-> A) ----------------------------------------------------------
        a_take = ~A["valid"] | b_take
        rh = data.View(ret_lay, ret_q.r_data)
        m.d.comb += pay_r.addr.eq(rh.id)
        e = data.View(pay_lay, pay_r.data)
        second = Signal()            # lanes = 1: the next item is child 1
        admit = reserved <= P - half_s
        take_ret = a_take & ret_q.r_rdy
        take_grid = a_take & ~ret_q.r_rdy & self.grid_valid & admit
        m.d.comb += self.grid_ready.eq(a_take & ~ret_q.r_rdy & admit)
        g_inc = Mux(take_grid, half_s, 0)
        m.d.sync += reserved.eq(reserved + g_inc + r_inc - r_dec)
        with m.If(a_take):
            m.d.sync += A["valid"].eq(take_ret | take_grid)
        with m.If(take_ret):
            m.d.sync += [A["ret"].eq(1), A["id"].eq(rh.id), A["y"].eq(e.y)]
            if p.lanes == 2:
                m.d.comb += ret_q.r_en.eq(1)
                m.d.sync += [
                    A["last"].eq(1), A["two"].eq(1), A["hn"].eq((e.x1 - e.x0) >> 1),
                    A["x0"].eq(e.x0), A["x1"].eq(e.m), A["x2"].eq(e.x1),
                    A["c0"].eq(e.a), A["c1"].eq(rh.cm), A["c2"].eq(e.b),
                ]
            else:
                m.d.comb += ret_q.r_en.eq(second)
                m.d.sync += [A["two"].eq(0), A["last"].eq(second), second.eq(~second)]
                with m.If(~second):
                    m.d.sync += [A["hn"].eq(0), A["x0"].eq(e.x0), A["x1"].eq(e.m),
                                 A["c0"].eq(e.a), A["c1"].eq(rh.cm)]
                with m.Else():
                    m.d.sync += [A["hn"].eq((e.x1 - e.x0) >> 1), A["x0"].eq(e.m),
                                 A["x1"].eq(e.x1), A["c0"].eq(rh.cm), A["c1"].eq(e.b)]
        with m.Elif(take_grid):
            m.d.sync += [
                A["ret"].eq(0), A["last"].eq(1), A["two"].eq(0), A["hn"].eq(half_s),
                A["y"].eq(self.grid_y), A["x0"].eq(self.grid_x0), A["x1"].eq(self.grid_x1),
                A["c0"].eq(self.grid_a), A["c1"].eq(self.grid_b),
            ]

        m.d.comb += self.idle.eq((live == 0) & ~A["valid"] & ~B["valid"])
        return m

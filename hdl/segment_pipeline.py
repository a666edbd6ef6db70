"""Segment pipeline of the PE array: fetch, test, act (Fig. 4's processor).

An *item* is up to two adjacent segments ``(x0, x1)``, ``(x1, x2)`` with
colours ``(c0, c1, c2)``; segment 1 only for returned entries with ``lanes = 2``.

- *fetch* (-> register ``A``): a returned entry (first) or a grid segment from
  the row launcher; a returned entry ``(x0, x1, m, a, b)`` with centre colour
  ``cm`` becomes its children ``(x0, m, a, cm)`` and ``(m, x1, cm, b)``, in one
  item (``lanes = 2``) or two consecutive ones (``lanes = 1``);
- *test* (``A`` -> ``B``): lengths ``n``, ``lanes`` colour comparators (with
  ``id_bits``, each also compares the ID bits kept with the colours);
- *act* (on ``B``): fill job for the OK children with interior pixels, entry
  write (re-using the returned entry, or a new number) and need-queue push for
  the failing ones (one entry write per cycle: when both fail, the second is
  written in the next cycle), entry freed when no child fails.

Both stage registers are ``data.Struct``\\ s (:func:`item_layout`,
:func:`tested_layout`).

With request IDs (``tid_bits``: :attr:`~hdl.params.UnitParams.grid_job_limit`) a grid
segment is fetched only while the fill engine's queued jobs (``job_level``) are below
``grid_job_limit`` (a register, a cycle behind): about half
of the fill-job queue is thereby kept for the jobs of returned entries, whose failing
children are the latency-critical work, so they are not held behind a queue full of grid
fills. It only delays a grid segment, never drops or reorders one.

Deadlock freedom: ``reserved`` = sum over live entries of ``n_e >> 1`` plus
``s >> 1`` for every grid segment in the pipeline. A failing segment of length
``n`` has at most ``n >> 1`` simultaneously failing descendants, so splitting an
entry never raises ``reserved``; a grid segment is fetched only when
``reserved + (s >> 1) <= P`` (released at *act*, down to ``n >> 1`` if it
fails). Hence live entries ``<= reserved <= P``: a child that needs an entry
always finds one. Requires ``P >= s // 2``.
"""

from amaranth import Module, Signal, Mux, C, signed
from amaranth.lib import wiring, stream, data
from amaranth.lib.wiring import In, Out

from .colour_compare import ColourCompare
from .params import slot_of, bits_for
from .payloads import (entry_id_bits, segment_layout, returned_entry_layout, fill_job_layout,
                       entry_write_layout, rgb_of)

__all__ = ["SegmentPipeline", "item_layout", "tested_layout", "delta_bits"]


def item_layout(p):
    """Fetch-stage register ``A``: an item and where it came from."""
    return data.StructLayout({
        "valid": 1, "ret": 1,        # from a returned entry
        "last": 1,                   # last item of that entry
        "two": 1,                    # segment 1 present
        "id": entry_id_bits(p), "y": p.yw,
        "x0": p.xw, "x1": p.xw, "x2": p.xw,
        "c0": p.pixel_width, "c1": p.pixel_width, "c2": p.pixel_width,   # colours (and ID bits)
        "hn": range(p.step + 1),     # reservation to release at act
    })


def tested_layout(p):
    """Test-stage register ``B``: the item, its lengths and test results."""
    return data.StructLayout({
        "item": item_layout(p), "n0": p.nw, "n1": p.nw,
        "ok0": 1, "ok1": 1,          # colour test passed
        "i0": 1, "i1": 1,            # segment has interior pixels (n >= 2)
        "f0": 1, "f1": 1,            # segment has interior pixels and failed
        "wf": 1,                     # a fill job (some segment OK with interior pixels)
        "n2": 1,                     # both segments fail (two entry writes)
        # the reservation change at act for each (f1, f0): (n0 >> 1 if f0) + (n1 >> 1 if f1) - hn
        "d": data.ArrayLayout(signed(delta_bits(p)), 4),
    })


def delta_bits(p):
    """Bits of the signed reservation change of one item (-s .. s)."""
    return bits_for(2 * p.step + 2) + 1


class SegmentPipeline(wiring.Component):
    """Three-stage segment processor.

    Parameters
    ----------
    params : UnitParams

    Attributes
    ----------
    seg : In(stream.Signature(segment_layout))
        Grid segments from the row launcher.
    fetch : In(stream.Signature(returned_entry_layout))
        Returned entries (taken before grid segments).
    job : Out(stream.Signature(fill_job_layout))
        Fill jobs.
    write : Out(stream.Signature(entry_write_layout, always_ready=True))
        Entry writes (each also queues the entry's centre request).
    alloc : out
        A new entry number ``alloc_id`` (in) is used this cycle.
    free : Out(stream.Signature(entry_id_bits, always_ready=True))
        An entry with no failing child is given back.
    ok_inc, fail_inc : out
        OK / failed ``ok()`` tests performed this cycle.
    busy : out
        An item is in the pipeline.
    eps : in
        Tolerance (only with an eps port).
    job_level : in
        With ``tid_bits``: fill jobs queued in the fill engine.
    """

    def __init__(self, params):
        p = self.p = params
        iw = entry_id_bits(p)
        sig = {
            "seg": In(stream.Signature(segment_layout(p))),
            "fetch": In(stream.Signature(returned_entry_layout(p))),
            "job": Out(stream.Signature(fill_job_layout(p))),
            "write": Out(stream.Signature(entry_write_layout(p), always_ready=True)),
            "alloc": Out(1), "alloc_id": In(iw),
            "free": Out(stream.Signature(iw, always_ready=True)),
            "ok_inc": Out(2), "fail_inc": Out(2), "busy": Out(1),
        }
        if p.eps is None:
            sig["eps"] = In(9)
        if p.grid_job_limit:
            sig["job_level"] = In(range(p.fill_fifo + 1))
        super().__init__(sig)

    def elaborate(self, platform):
        m = Module()
        p = self.p
        A = Signal(item_layout(p), name="fa")
        B = Signal(tested_layout(p), name="tb")
        reserved = Signal(range(2 * p.pending + 2 * p.step + 2))
        cmps = []
        for k in range(p.lanes):
            m.submodules[f"cmp{k}"] = cmp = ColourCompare(p.eps, p.id_bits)
            if p.eps is None:
                m.d.comb += cmp.eps.eq(self.eps)
            cmps.append(cmp)
        ph, first_fire, r_delta = self._act(m, B)
        # ~B.valid | b_done, written flat (b_done = valid & (ph | ~n2 & (~wf | job.ready)))
        b_take, a_take = Signal(), Signal()
        m.d.comb += [b_take.eq(~B.item.valid | ph | (~B.n2 & (~B.wf | self.job.ready))),
                     a_take.eq(~A.valid | b_take)]
        self._test(m, A, B, b_take, cmps)
        admit = Signal(init=1)
        room = self._grid_room(m)     # None without tid_bits: the logic as before them
        take_grid = self._fetch(m, A, a_take, admit if room is None else admit & room)
        self._reserve(m, reserved, admit, take_grid, first_fire, r_delta)
        m.d.comb += self.busy.eq(A.valid | B.item.valid)
        return m

    def _reserve(self, m, reserved, admit, take_grid, first_fire, r_delta):
        """``reserved`` += ``s >> 1`` per fetched grid segment and ``r_delta`` per acted item.

        ``admit`` (``reserved <= P - (s >> 1)``: room for a grid segment) is a register,
        computed for the next ``reserved`` from its four candidates, so the fetch stage's
        ready does not wait on the compare.
        """
        p = self.p
        half_s, lim = p.step >> 1, p.pending - (p.step >> 1)
        # the sum in one signed width (operands of equal width: lint-clean Verilog)
        rs = Signal(signed(len(reserved) + 1))
        g_grid, g_act = Signal.like(rs), Signal.like(rs)
        m.d.comb += [rs.eq(reserved), g_grid.eq(Mux(take_grid, half_s, 0)),
                     g_act.eq(Mux(first_fire, r_delta, 0))]
        m.d.sync += reserved.eq(rs + g_grid + g_act)
        # reserved + r_delta (+ half_s) <= lim as r_delta <= lim (- half_s) - reserved: the
        # subtractions wait on reserved only, the compares on r_delta's select
        m.d.sync += admit.eq(Mux(take_grid,
                                 Mux(first_fire, r_delta <= lim - half_s - rs, rs <= lim - half_s),
                                 Mux(first_fire, r_delta <= lim - rs, rs <= lim)))

    def _grid_room(self, m):
        """Room in the fill-job queue for a grid segment's job (``None``: always, without
        ``tid_bits``); with them a register, ``job_level`` below
        :attr:`~hdl.params.UnitParams.grid_job_limit` (a cycle behind, and the two grid
        segments ``A`` and ``B`` may hold are not counted: a bound kept within three jobs of
        the limit, not a condition of correctness)."""
        p = self.p
        if not p.grid_job_limit:
            return None
        room = Signal(init=1)
        m.d.sync += room.eq(self.job_level < p.grid_job_limit)
        return room

    def _act(self, m, B):
        """Act stage on ``B``; returns (``ph``, ``first_fire``, reservation change at it)."""
        p = self.p
        it = B.item
        ph = Signal()                # second cycle of a both-children-fail item
        reused = Signal()            # the returned entry already holds a failing child
        i0, i1 = B.i0, B.i1 & it.two
        ok0, ok1 = B.ok0, B.ok1
        f0, f1 = B.f0, B.f1 & it.two
        want_fill = B.wf             # (i0 & ok0) | (i1 & ok1), registered
        need2 = B.n2                 # f0 & f1: two entry writes, registered
        b_done = Signal()
        m.d.comb += b_done.eq(it.valid & (ph | ~want_fill | self.job.ready) & (ph | ~need2))
        first_fire = Signal()
        with m.If(it.valid & need2 & ~ph & (~want_fill | self.job.ready)):
            m.d.sync += ph.eq(1)
        with m.If(b_done):
            m.d.sync += ph.eq(0)
        jb = self.job.payload
        m.d.comb += [
            self.job.valid.eq(it.valid & ~ph & want_fill),
            jb.slot.eq(slot_of(it.y, p.sw)),
            jb.x0.eq(it.x0), jb.n0.eq(B.n0), jb.n1.eq(B.n1),
            jb.c0.eq(rgb_of(it.c0)), jb.c1.eq(rgb_of(it.c1)), jb.c2.eq(rgb_of(it.c2)),
            jb.en0.eq(i0 & ok0), jb.en1.eq(i1 & ok1),
        ]
        m.d.comb += first_fire.eq(it.valid & ~ph & (~want_fill | self.job.ready))
        m.d.comb += [
            self.ok_inc.eq(Mux(first_fire, (i0 & ok0) + (i1 & ok1), 0)),
            self.fail_inc.eq(Mux(first_fire, f0 + f1, 0)),
        ]
        # the segment written this cycle: seg 0 (phase 0, if it fails) or seg 1
        w_any = self.write.valid
        w_seg1 = Signal()
        m.d.comb += [w_any.eq(first_fire & (f0 | f1) | (it.valid & ph)), w_seg1.eq(ph | ~f0)]
        use_e = it.ret & ~reused & ~ph     # the item's own entry takes it
        m.d.comb += self.alloc.eq(w_any & ~use_e)
        wx0 = Mux(w_seg1, it.x1, it.x0)
        wx1 = Mux(w_seg1, it.x2, it.x1)
        wm = Signal(p.xw)
        m.d.comb += wm.eq((wx0 + wx1) >> 1)
        w = self.write.payload
        m.d.comb += [
            w.id.eq(Mux(use_e, it.id, self.alloc_id)),
            w.entry.y.eq(it.y), w.entry.x0.eq(wx0), w.entry.x1.eq(wx1), w.entry.m.eq(wm),
            w.entry.a.eq(Mux(w_seg1, it.c1, it.c0)), w.entry.b.eq(Mux(w_seg1, it.c2, it.c1)),
        ]
        with m.If(b_done):
            m.d.sync += reused.eq(it.ret & ~it.last & (reused | w_any))
        # the entry is freed when its last item leaves without a failing child in it
        m.d.comb += [self.free.payload.eq(it.id),
                     self.free.valid.eq(b_done & it.ret & it.last & ~reused & ~w_any & ~ph)]
        # at first_fire: the item's reservation is released, its failing segments' taken
        # (Mux(f0, n0 >> 1, 0) + Mux(f1, n1 >> 1, 0) - hn, precomputed at test)
        r_delta = Signal(signed(delta_bits(p)))
        m.d.comb += r_delta.eq(Mux(f1, Mux(f0, B.d[3], B.d[2]), Mux(f0, B.d[1], B.d[0])))
        return ph, first_fire, r_delta

    def _test(self, m, A, B, b_take, cmps):
        """Test stage: ``A`` -> ``B`` when ``b_take``."""
        # a segment is at most s long, so its length is the difference of the low
        # nw bits of its ends (no carry through the whole x)
        nw = self.p.nw
        n0 = Signal(nw)
        n1 = Signal(nw)
        m.d.comb += [n0.eq(A.x1[:nw] - A.x0[:nw]), n1.eq(A.x2[:nw] - A.x1[:nw]),
                     cmps[0].a.eq(A.c0), cmps[0].b.eq(A.c1)]
        if self.p.lanes == 2:
            m.d.comb += [cmps[1].a.eq(A.c1), cmps[1].b.eq(A.c2)]
            ok1_now = cmps[1].ok
        else:
            ok1_now = C(0, 1)
        with m.If(b_take):
            m.d.sync += [
                B.item.eq(A), B.n0.eq(n0), B.n1.eq(n1),
                B.i0.eq(n0 >= 2), B.i1.eq(n1 >= 2),
                B.ok0.eq(cmps[0].ok), B.ok1.eq(ok1_now),
                B.f0.eq((n0 >= 2) & ~cmps[0].ok), B.f1.eq((n1 >= 2) & ~ok1_now),
                # the act stage's hand-shake terms, precomputed here
                B.wf.eq(((n0 >= 2) & cmps[0].ok) | ((n1 >= 2) & A.two & ok1_now)),
                B.n2.eq((n0 >= 2) & ~cmps[0].ok & (n1 >= 2) & A.two & ~ok1_now),
            ]
            h0, h1 = n0 >> 1, n1 >> 1
            for k, v in enumerate((-A.hn, h0 - A.hn, h1 - A.hn, h0 + h1 - A.hn)):
                m.d.sync += B.d[k].eq(v)

    def _fetch(self, m, A, a_take, admit):
        """Fetch stage into ``A`` when ``a_take``; returns ``take_grid``."""
        p = self.p
        half_s = p.step >> 1
        rh = self.fetch.payload
        e = rh.entry
        g = self.seg.payload
        second = Signal()            # lanes = 1: the next item is child 1
        take_ret = a_take & self.fetch.valid
        take_grid = a_take & ~self.fetch.valid & self.seg.valid & admit
        m.d.comb += self.seg.ready.eq(a_take & ~self.fetch.valid & admit)
        with m.If(a_take):
            m.d.sync += A.valid.eq(take_ret | take_grid)
        with m.If(take_ret):
            m.d.sync += [A.ret.eq(1), A.id.eq(rh.id), A.y.eq(e.y)]
            if p.lanes == 2:
                m.d.comb += self.fetch.ready.eq(1)
                m.d.sync += [
                    A.last.eq(1), A.two.eq(1), A.hn.eq((e.x1 - e.x0) >> 1),
                    A.x0.eq(e.x0), A.x1.eq(e.m), A.x2.eq(e.x1),
                    A.c0.eq(e.a), A.c1.eq(rh.cm), A.c2.eq(e.b),
                ]
            else:
                m.d.comb += self.fetch.ready.eq(second)
                m.d.sync += [A.two.eq(0), A.last.eq(second), second.eq(~second)]
                with m.If(~second):
                    m.d.sync += [A.hn.eq(0), A.x0.eq(e.x0), A.x1.eq(e.m),
                                 A.c0.eq(e.a), A.c1.eq(rh.cm)]
                with m.Else():
                    m.d.sync += [A.hn.eq((e.x1 - e.x0) >> 1), A.x0.eq(e.m),
                                 A.x1.eq(e.x1), A.c0.eq(rh.cm), A.c1.eq(e.b)]
        with m.Elif(take_grid):
            m.d.sync += [
                A.ret.eq(0), A.last.eq(1), A.two.eq(0), A.hn.eq(half_s),
                A.y.eq(g.y), A.x0.eq(g.x0), A.x1.eq(g.x1), A.c0.eq(g.a), A.c1.eq(g.b),
            ]
        return take_grid

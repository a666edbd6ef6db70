"""PE array: the per-segment state of the rows in flight (Fig. 3-4).

Each entry is a virtual processing element holding one *failing* segment
``(y, x0, x1)`` whose end colours ``a, b`` are Fig. 3's Input Data Regs and
whose ``(y, m)`` tag, ``m = (x0 + x1) // 2``, is its Index Reg. An entry
moves ``FREE -> NEED`` (centre ray wanted) ``-> WAIT`` (requested) ``-> RET``
(centre colour ``cm`` returned) and is then split into its two children
``(x0, m, a, cm)`` and ``(m, x1, cm, b)``.

The segment processor takes, in priority order, a returned entry or a new
grid segment from the row launcher. Every segment with an interior (``n >= 2``)
is compared (``lanes`` comparators: 2 compares both children of a returned
entry in one cycle, 1 compares one child per cycle and parks the other as a
``SEG`` entry); an OK segment becomes a fill job, a failing one an entry.

Deadlock freedom: returns are always accepted (matching never waits). The
array keeps ``reserved = sum over live entries of (n_e >> 1)``; a failing
segment of length ``n`` has at most ``n >> 1`` simultaneously failing
descendants (``(a >> 1) + (b >> 1) <= (a + b) >> 1``), so splitting an entry
never raises ``reserved``, and a failing *grid* segment is admitted only
when ``reserved + (n >> 1) <= P``. Every live entry has ``n_e >> 1 >= 1``,
hence live entries ``<= reserved`` and a free entry always exists when a
child needs one. Requires ``P >= s // 2``.
"""

from amaranth import Module, Signal, Mux, Array, Cat, C
from amaranth.lib import wiring, enum
from amaranth.lib.wiring import In, Out

from .colour_compare import ColourCompare

__all__ = ["PEArray", "EntryState"]


class EntryState(enum.Enum, shape=3):
    """State of one PE-array entry."""
    FREE = 0
    NEED = 1
    WAIT = 2
    RET = 3
    SEG = 4


def _first(m, conds, width, name):
    """Priority encoder: (any, index of the first true condition)."""
    idx = Signal(width, name=f"{name}_idx")
    any_ = Signal(name=f"{name}_any")
    for j in reversed(range(len(conds))):
        with m.If(conds[j]):
            m.d.comb += [idx.eq(j), any_.eq(1)]
    return any_, idx


class PEArray(wiring.Component):
    """Pending-segment table, centre-ray requests, return matching and segment processor.

    Parameters
    ----------
    params : UnitParams
        Generation parameters (uses ``pending``, ``lanes``, ``eps``, widths).

    Attributes
    ----------
    grid_valid, grid_ready, grid_y, grid_x0, grid_x1, grid_a, grid_b
        Grid segments from the row launcher (consumed when valid & ready).
    ret_valid, ret_y, ret_x, ret_data : in
        A returned colour (one cycle); ``ret_hit`` (out) tells whether it was
        the centre of a waiting entry (then it is taken here).
    req_valid, req_ready, req_y, req_x
        Centre-ray requests.
    fill_valid, fill_ready, fill_slot, fill_x0, fill_n0, fill_n1, fill_c0, fill_c1, fill_c2, fill_en0, fill_en1
        Fill jobs: half 0 is ``(x0, x0+n0, c0, c1)``, half 1 is
        ``(x0+n0, x0+n0+n1, c1, c2)``; a half is filled when its ``en``.
    ok_inc, fail_inc : out
        OK / failed ``ok()`` tests performed this cycle.
    eps : in
        Tolerance (only with an eps port).
    idle : out
        No entry is live.
    """

    def __init__(self, params):
        p = params
        self.p = p
        sig = {
            "grid_valid": In(1), "grid_ready": Out(1), "grid_y": In(p.yw),
            "grid_x0": In(p.xw), "grid_x1": In(p.xw), "grid_a": In(24), "grid_b": In(24),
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
        xw, yw = p.xw, p.yw

        st = [Signal(EntryState, name=f"st{j}") for j in range(P)]
        ey = [Signal(yw, name=f"y{j}") for j in range(P)]
        ex0 = [Signal(xw, name=f"x0_{j}") for j in range(P)]
        ex1 = [Signal(xw, name=f"x1_{j}") for j in range(P)]
        em = [Signal(xw, name=f"m{j}") for j in range(P)]
        ea = [Signal(24, name=f"a{j}") for j in range(P)]
        eb = [Signal(24, name=f"b{j}") for j in range(P)]
        ec = [Signal(24, name=f"cm{j}") for j in range(P)]
        reserved = Signal(range(2 * P + 2))

        m.d.comb += self.idle.eq(Cat(*[s != EntryState.FREE for s in st]) == 0)

        def slot_of(y):
            ys = Signal(max(yw, p.sw))
            m.d.comb += ys.eq(y)
            return ys[:p.sw]

        # ---- centre-ray requests -------------------------------------------
        req_any, req_idx = _first(m, [s == EntryState.NEED for s in st], iw, "req")
        m.d.comb += [
            self.req_valid.eq(req_any),
            self.req_y.eq(Array(ey)[req_idx]),
            self.req_x.eq(Array(em)[req_idx]),
        ]
        req_fire = req_any & self.req_ready

        # ---- return matching --------------------------------------------------
        hits = [Signal(name=f"hit{j}") for j in range(P)]
        for j in range(P):
            m.d.comb += hits[j].eq(self.ret_valid & (st[j] == EntryState.WAIT)
                                   & (ey[j] == self.ret_y) & (em[j] == self.ret_x))
        m.d.comb += self.ret_hit.eq(Cat(*hits).any())

        # ---- work selection ---------------------------------------------------
        work_any, wi = _first(m, [(s == EntryState.RET) | (s == EntryState.SEG) for s in st],
                              iw, "work")
        free_any, fi = _first(m, [s == EntryState.FREE for s in st], iw, "free")
        w_st = Signal(EntryState)
        wy, wx0, wx1, wm = Signal(yw), Signal(xw), Signal(xw), Signal(xw)
        wa, wb, wc = Signal(24), Signal(24), Signal(24)
        m.d.comb += [
            w_st.eq(Array(st)[wi]), wy.eq(Array(ey)[wi]), wx0.eq(Array(ex0)[wi]),
            wx1.eq(Array(ex1)[wi]), wm.eq(Array(em)[wi]), wa.eq(Array(ea)[wi]),
            wb.eq(Array(eb)[wi]), wc.eq(Array(ec)[wi]),
        ]
        is_ret = work_any & (w_st == EntryState.RET)
        is_seg = work_any & (w_st == EntryState.SEG)
        is_grid = ~work_any & self.grid_valid

        # comparators
        cmps = []
        for k in range(p.lanes):
            cmp = ColourCompare(p.eps)
            m.submodules[f"cmp{k}"] = cmp
            if p.eps is None:
                m.d.comb += cmp.eps.eq(self.eps)
            cmps.append(cmp)

        # lane 0 segment: RET -> child 0; SEG -> itself; else the grid segment
        l0x0, l0x1, l0a, l0b = Signal(xw), Signal(xw), Signal(24), Signal(24)
        with m.If(is_ret):
            m.d.comb += [l0x0.eq(wx0), l0x1.eq(wm), l0a.eq(wa), l0b.eq(wc)]
        with m.Elif(is_seg):
            m.d.comb += [l0x0.eq(wx0), l0x1.eq(wx1), l0a.eq(wa), l0b.eq(wb)]
        with m.Else():
            m.d.comb += [l0x0.eq(self.grid_x0), l0x1.eq(self.grid_x1),
                         l0a.eq(self.grid_a), l0b.eq(self.grid_b)]
        l0y = Mux(work_any, wy, self.grid_y)
        n0 = Signal(xw + 1)
        m.d.comb += [n0.eq(l0x1 - l0x0), cmps[0].a.eq(l0a), cmps[0].b.eq(l0b)]
        int0 = n0 >= 2
        ok0 = int0 & cmps[0].ok
        fail0 = int0 & ~cmps[0].ok

        # child 1 of a returned entry
        n1 = Signal(xw + 1)
        nw_ = Signal(xw + 1)  # length of the work entry
        m.d.comb += [n1.eq(wx1 - wm), nw_.eq(wx1 - wx0)]
        int1 = n1 >= 2
        if p.lanes == 2:
            m.d.comb += [cmps[1].a.eq(wc), cmps[1].b.eq(wb)]
            ok1 = int1 & cmps[1].ok
            fail1 = int1 & ~cmps[1].ok
        else:
            ok1 = C(0, 1)
            fail1 = C(0, 1)

        # what this item needs
        want_fill = Signal()
        if p.lanes == 2:
            m.d.comb += want_fill.eq(Mux(is_ret, ok0 | ok1, ok0))
        else:
            m.d.comb += want_fill.eq(ok0 & (is_seg | is_grid | (is_ret & int1)))
        admit = (reserved + (n0 >> 1)) <= P
        can = Signal()
        m.d.comb += can.eq((~want_fill | self.fill_ready) & (~is_grid | ~fail0 | admit))
        fire = Signal()
        m.d.comb += fire.eq((work_any | self.grid_valid) & can)
        m.d.comb += self.grid_ready.eq(~work_any & can)

        # fill job
        m.d.comb += [
            self.fill_valid.eq((work_any | self.grid_valid) & want_fill
                               & (~is_grid | ~fail0 | admit)),
            self.fill_slot.eq(slot_of(l0y)),
            self.fill_x0.eq(l0x0),
            self.fill_n0.eq(n0),
            self.fill_n1.eq(n1),
            self.fill_c0.eq(l0a),
            self.fill_c1.eq(l0b),
            self.fill_c2.eq(wb),
            self.fill_en0.eq(ok0),
            self.fill_en1.eq(is_ret & ok1),
        ]
        # statistics
        if p.lanes == 2:
            m.d.comb += [
                self.ok_inc.eq(Mux(fire, ok0 + Mux(is_ret, ok1, 0), 0)),
                self.fail_inc.eq(Mux(fire, fail0 + Mux(is_ret, fail1, 0), 0)),
            ]
        else:
            lane0_used = ~is_ret | int1
            m.d.comb += [
                self.ok_inc.eq(Mux(fire & lane0_used, ok0, 0)),
                self.fail_inc.eq(Mux(fire & lane0_used, fail0, 0)),
            ]

        # entry writes: E (the work entry itself) and F (a newly allocated entry)
        wE = Signal()
        stE = Signal(EntryState)
        eX0, eX1, eA, eB = Signal(xw), Signal(xw), Signal(24), Signal(24)
        wF = Signal()
        fX0, fX1, fA, fB = Signal(xw), Signal(xw), Signal(24), Signal(24)
        fY = Signal(yw)
        r_inc = Signal(range(2 * P + 70))   # reservation added this cycle
        r_dec = Signal(range(2 * P + 70))   # reservation released this cycle
        half = lambda v: v >> 1  # noqa: E731

        with m.If(fire):
            with m.If(is_ret):
                m.d.comb += wE.eq(1)
                if p.lanes == 2:
                    with m.If(fail0):
                        m.d.comb += [stE.eq(EntryState.NEED), eX0.eq(wx0), eX1.eq(wm),
                                     eA.eq(wa), eB.eq(wc)]
                        with m.If(fail1):
                            m.d.comb += [wF.eq(1), fY.eq(wy), fX0.eq(wm), fX1.eq(wx1),
                                         fA.eq(wc), fB.eq(wb)]
                    with m.Elif(fail1):
                        m.d.comb += [stE.eq(EntryState.NEED), eX0.eq(wm), eX1.eq(wx1),
                                     eA.eq(wc), eB.eq(wb)]
                    with m.Else():
                        m.d.comb += stE.eq(EntryState.FREE)
                    m.d.comb += [r_inc.eq(Mux(fail0, half(n0), 0) + Mux(fail1, half(n1), 0)),
                                 r_dec.eq(half(nw_))]
                else:
                    with m.If(~int1):
                        m.d.comb += [stE.eq(EntryState.FREE), r_dec.eq(half(nw_))]
                    with m.Else():
                        m.d.comb += [stE.eq(EntryState.SEG), eX0.eq(wm), eX1.eq(wx1),
                                     eA.eq(wc), eB.eq(wb),
                                     r_inc.eq(half(n1) + Mux(fail0, half(n0), 0)),
                                     r_dec.eq(half(nw_))]
                        with m.If(fail0):
                            m.d.comb += [wF.eq(1), fY.eq(wy), fX0.eq(wx0), fX1.eq(wm),
                                         fA.eq(wa), fB.eq(wc)]
            with m.Elif(is_seg):
                m.d.comb += wE.eq(1)
                with m.If(fail0):
                    m.d.comb += [stE.eq(EntryState.NEED), eX0.eq(wx0), eX1.eq(wx1),
                                 eA.eq(wa), eB.eq(wb)]
                with m.Else():
                    m.d.comb += [stE.eq(EntryState.FREE), r_dec.eq(half(n0))]
            with m.Else():  # grid segment
                with m.If(fail0):
                    m.d.comb += [wF.eq(1), fY.eq(self.grid_y), fX0.eq(self.grid_x0),
                                 fX1.eq(self.grid_x1), fA.eq(self.grid_a), fB.eq(self.grid_b),
                                 r_inc.eq(half(n0))]
        m.d.sync += reserved.eq(reserved + r_inc - r_dec)

        eM = Signal(xw)
        fM = Signal(xw)
        m.d.comb += [eM.eq((eX0 + eX1) >> 1), fM.eq((fX0 + fX1) >> 1)]
        for j in range(P):
            with m.If(req_fire & (req_idx == j)):
                m.d.sync += st[j].eq(EntryState.WAIT)
            with m.If(hits[j]):
                m.d.sync += [st[j].eq(EntryState.RET), ec[j].eq(self.ret_data)]
            with m.If(wE & (wi == j)):
                m.d.sync += [st[j].eq(stE), ex0[j].eq(eX0), ex1[j].eq(eX1), em[j].eq(eM),
                             ea[j].eq(eA), eb[j].eq(eB)]
            with m.If(wF & (fi == j)):
                m.d.sync += [st[j].eq(EntryState.NEED), ey[j].eq(fY), ex0[j].eq(fX0),
                             ex1[j].eq(fX1), em[j].eq(fM), ea[j].eq(fA), eb[j].eq(fB)]
        return m

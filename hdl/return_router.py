"""Return router: every return registered twice, then classified and routed.

A return goes through two registers (``s_pix_tready`` is always high, so the
tracer is never blocked): stage A holds it as it arrived (cycle t); in cycle
t+1 its grid classification (:class:`~hdl.const_arith.GridMap`), its place
against the grid issuer's position and, in the PE array, its match against the
waiting tags (``pre``) are computed from stage A and registered into stage B;
in cycle t+2 it is offered to the PE array (``ret``) and classified:

- taken by the PE array (``ret.ready``): the centre of a waiting entry;
- else a requested, not yet returned grid pixel: to the grid colour store
  (``grid``) and the returned-grid bitmap;
- else an error (``err``): never requested, a duplicate, bad padding, or its
  tag still on offer on ``m_ray``.

A tag counts as requested from its ``m_ray`` *transfer* (a return in the very
cycle of the transfer is legal). The position sampled at t+1 counts every tag
*loaded* into ``m_ray`` up to cycle t; of those, the ones not transferred by t
were on offer and stalled at t, or (loaded at t) on offer at t+1: both are
checked against the ``m_ray`` register (``offer``), and such a return is a stray.
Traced colours of both good kinds go to the line buffer one cycle later
(``traced``, registered). With ``id_bits`` a return's ``data`` carries its ID
bits above the colour through both registers to the PE array and the grid
store; the line buffer gets the colour only. With ``tid_bits`` the echoed request
ID rides along (``pre.tid``, ``ret.tid``) to the PE array's
:class:`~hdl.id_match.IdMatch`, and a grid pixel's return counts as one only with
the grid ID ``UnitParams.grid_tid`` (any other ID there is an error).

Returned-grid bitmap, without any clearing: two 1-bit LUT-RAMs, ``iss`` and
``rtn``. Issuing grid pixel ``a`` writes ``iss[a] = ~rtn[a]``; its first return
writes ``rtn[a] = iss[a]``; so ``a`` has returned iff ``iss[a] == rtn[a]``
(whatever both held before the issue). The bitmap is addressed by
``{slot, x >> t}`` with ``2**t <= s`` (grid pixels other than ``W-1`` are ``s``
apart, so no two share an address); ``W-1`` has a flag pair per slot in
registers. The address is then known on stage A (no grid map needed), so the
bitmap is read there and the result registered with the classification's other
terms (``r_pre``); a grid return written on stage B in the same cycle is
forwarded (same tag). Whether a return on stage B is requested is then one
AND of two registers, off the PE array's hit: a grid pixel is never the centre
of a waiting entry (centres lie strictly inside a grid segment).

With a staggered grid (:attr:`~hdl.params.UnitParams.staggered`) the return's
row offset is read from the grid issuer's per-slot table as the return arrives
and registered on stage A; :class:`~hdl.stagger.StaggerGridMap` classifies
with it, and its index increment is added after stage B's register. Pixel 0 is
then not ``s`` from its neighbour either, so it has a flag pair per slot like
``W-1``; both column flags are registered on stage A from the arriving ``x``.
"""

from amaranth import Module, Signal, Cat, Mux
from amaranth.lib import wiring, memory, stream
from amaranth.lib.wiring import In, Out

from .const_arith import GridMap
from .grid_issuer import issue_position_layout
from .params import slot_of
from .payloads import ray_layout, return_layout, lb_write_layout, grid_return_layout, rgb_of
from .stagger import StaggerGridMap, offset_width

__all__ = ["ReturnRouter"]


class ReturnRouter(wiring.Component):
    """Return registers, classification, returned-grid bitmap.

    Parameters
    ----------
    params : UnitParams

    Attributes
    ----------
    pix : In(stream.Signature(return_layout, always_ready=True))
        Returns from the tracer.
    pix_pad_ok : in
        The padding bits of the return's ``tuser`` are zero (else it is an error).
    offer : In(ray_layout)
        The ``m_ray`` register's tag; ``offered``: it is valid; ``stalled``:
        valid and not transferring this cycle.
    pos : In(issue_position_layout)
        The grid issuer's position; ``issue``: its pixel is loaded into ``m_ray`` now.
    y_drain : in
        Row the frame-buffer writer is draining (rows below are out).
    pre : Out(ray_layout)
        Stage A's tag, for the PE array's tag match.
    ret : Out(stream.Signature(return_layout))
        Stage B offered to the PE array for one cycle; ``ready``: it was the
        centre of a waiting entry and is taken there (never held).
    traced : Out(stream.Signature(lb_write_layout, always_ready=True))
        Traced colour to write into the line buffer (registered).
    grid : Out(stream.Signature(grid_return_layout, always_ready=True))
        First return of a requested grid pixel.
    err : out
        A return was dropped this cycle.
    offsets : In(rows * offset_width)
        Staggered grid only: the grid issuer's per-slot row offsets.
    """

    def __init__(self, params):
        p = self.p = params
        super().__init__({
            "pix": In(stream.Signature(return_layout(p), always_ready=True)),
            "pix_pad_ok": In(1),
            "offer": In(ray_layout(p)), "offered": In(1), "stalled": In(1),
            "pos": In(issue_position_layout(p)), "issue": In(1),
            "y_drain": In(p.yw + 1),
            "pre": Out(ray_layout(p)),
            "ret": Out(stream.Signature(return_layout(p))),
            "traced": Out(stream.Signature(lb_write_layout(p), always_ready=True)),
            "grid": Out(stream.Signature(grid_return_layout(p), always_ready=True)),
            "err": Out(1),
            **({"offsets": In(p.rows * offset_width(p.step))} if p.staggered else {}),
        })

    def elaborate(self, platform):
        m = Module()
        p = self.p
        pix, pre, ret, offer, pos = self.pix.payload, self.pre, self.ret.payload, self.offer, self.pos
        # stage A: the return as it arrived
        # (a_data: the colour and, with id_bits, its ID bits)
        a_any, a_pad_ok, a_stalled, a_data = Signal(), Signal(), Signal(), Signal(p.pixel_width)
        self._a_any, self._a_pad_ok = a_any, a_pad_ok
        m.d.sync += [
            a_any.eq(self.pix.valid), a_pad_ok.eq(self.pix_pad_ok),
            a_stalled.eq(self.stalled & (offer.y == pix.y) & (offer.x == pix.x)),
            pre.y.eq(pix.y), pre.x.eq(pix.x), a_data.eq(pix.data),
        ]
        if p.tid_bits:
            m.d.sync += pre.tid.eq(pix.tid)
        # stage B: classified from what was computed on stage A
        r_any = Signal()
        r_is_grid, r_k = Signal(), Signal(p.kw)
        if p.staggered:
            gmap = self._stagger_map(m)
        else:
            m.submodules.gmap = gmap = GridMap(p.width, p.step, p.xw, p.kw, stages=1)
        m.d.comb += gmap.x.eq(pix.x)     # answers for stage A
        r_stalled_next = a_stalled | (self.offered & (offer.y == pre.y) & (offer.x == pre.x))
        # issued: row below pos.y, or row pos.y and x below pos.x (grid x of index k < pos.k)
        r_req_cnt_next = ((pre.y >= self.y_drain)
                          & ((pre.y < pos.y) | ((pre.y == pos.y) & (pre.x < pos.x))))
        # with request IDs a grid pixel's return must also echo the grid ID
        is_grid = gmap.is_grid & (pre.tid == p.grid_tid) if p.tid_bits else gmap.is_grid
        m.d.sync += [
            r_any.eq(a_any),
            ret.y.eq(pre.y), ret.x.eq(pre.x), ret.data.eq(a_data),
            r_is_grid.eq(is_grid), r_k.eq(gmap.k),
        ]
        if p.tid_bits:
            m.d.sync += ret.tid.eq(pre.tid)
        r_valid = Signal()           # r_any & r_pad_ok & ~r_stalled, one register
        m.d.sync += r_valid.eq(self._a_valid_next(r_stalled_next))
        m.d.comb += self.ret.valid.eq(r_valid)
        rslot = slot_of(ret.y, p.sw)
        requested = self._bitmap(m, r_stalled_next, r_req_cnt_next, rslot)
        hit = self.ret.ready
        grid_ret = self.grid.valid
        m.d.comb += [
            grid_ret.eq(r_is_grid & requested),
            self.grid.payload.k.eq(r_k + self._r_kinc if p.staggered else r_k),
            self.grid.payload.slot.eq(rslot),
            self.grid.payload.data.eq(ret.data),
            self.err.eq(r_any & ~hit & ~(r_is_grid & requested)),
        ]
        tr = self.traced.payload
        m.d.sync += [
            self.traced.valid.eq((self.ret.valid & hit) | grid_ret),
            tr.slot.eq(rslot), tr.x.eq(ret.x), tr.data.eq(rgb_of(ret.data)),
        ]
        return m

    def _stagger_map(self, m):
        """Stage A: the row offset of the arriving return and both column flags; the grid map."""
        p = self.p
        ow = offset_width(p.step)
        pix = self.pix.payload
        a_o, self._a_first, self._a_last = Signal(ow), Signal(), Signal()
        self._r_kinc = Signal()
        offs = [self.offsets[j * ow:(j + 1) * ow] for j in range(p.rows)]
        a_slot = slot_of(pix.y, p.sw)
        for j in range(p.rows):
            with m.If(a_slot == j):
                m.d.sync += a_o.eq(offs[j])
        m.d.sync += [self._a_first.eq(pix.x == 0), self._a_last.eq(pix.x == p.width - 1)]
        m.submodules.gmap = gmap = StaggerGridMap(p.width, p.step, p.xw, p.kw)
        m.d.comb += gmap.o.eq(a_o)
        m.d.sync += self._r_kinc.eq(gmap.k_inc)
        return gmap

    def _bitmap(self, m, stalled_next, req_cnt_next, rslot):
        """Returned-grid bitmap; returns ``requested`` of stage B (a register; with
        :attr:`~hdl.params.UnitParams.block_ram_entries` the AND of two).

        ``requested``: stage B is a valid return, already issued, not yet returned
        (whether it is a grid pixel at all is ANDed by the caller). Read on stage A
        at ``{slot, x >> t}``, or the last column's flags, and registered.
        """
        p = self.p
        W, R = p.width, p.rows
        pre, ret, pos = self.pre, self.ret.payload, self.pos
        t = min(p.step.bit_length() - 1, p.xw)
        depth = R << (p.xw - t)
        a_slot = slot_of(pre.y, p.sw)
        a_addr = Cat(pre.x[t:], a_slot)
        r_addr = Cat(ret.x[t:], rslot)
        i_addr = Cat(pos.x[t:], slot_of(pos.y, p.sw))
        m.submodules.g_iss = g_iss = memory.Memory(shape=1, depth=depth, init=[],
                                                   **self._bitmap_attrs())
        m.submodules.g_rtn = g_rtn = memory.Memory(shape=1, depth=depth, init=[],
                                                   **self._bitmap_attrs())
        if p.block_ram_entries:
            # block RAM: read at the arriving return's address (the word is in the
            # memory's output register on stage A), transparent for the write of the
            # same cycle; the issue's read of rtn lands a cycle later, so its iss write
            # is made a cycle after the issue (a return that early is a stray anyway, the
            # ray was not yet transferred; one in the cycle of the transfer reads it
            # through the transparency)
            pix = self.pix.payload
            read_addr = Cat(pix.x[t:], slot_of(pix.y, p.sw))
            iss_w = g_iss.write_port()
            iss_r = g_iss.read_port(domain="sync", transparent_for=(iss_w,))
            rtn_w = g_rtn.write_port()
            rtn_r = g_rtn.read_port(domain="sync", transparent_for=(rtn_w,))
            rtn_ri = g_rtn.read_port(domain="sync")     # at the issue address
            iss_issue = Signal()     # the issue writes iss (a cycle later)
            iss_addr, iss_write = Signal.like(i_addr), Signal()
            m.d.sync += [iss_addr.eq(i_addr), iss_write.eq(iss_issue)]
            m.d.comb += iss_w.en.eq(iss_write)
        else:
            read_addr, iss_addr = a_addr, i_addr
            iss_w = g_iss.write_port()
            iss_r = g_iss.read_port(domain="comb")      # at stage A's address
            rtn_w = g_rtn.write_port()
            rtn_r = g_rtn.read_port(domain="comb")      # at stage A's address
            rtn_ri = g_rtn.read_port(domain="comb")     # at the issue address
            iss_issue = iss_w.en     # the issue writes iss (not W-1, nor 0 when staggered)
        # the last column W-1 (not s from its neighbour): flag pairs per slot
        iss_l, rtn_l = Signal(R), Signal(R)
        a_last, i_last = pre.x == W - 1, pos.x == W - 1
        if p.staggered:
            a_last = self._a_last
        r_last = self._r_last = Signal()
        r_iss = Signal()             # iss at stage B's address, read on stage A
        grid_ret = self.grid.valid
        m.d.comb += [
            iss_r.addr.eq(read_addr), rtn_r.addr.eq(read_addr), rtn_ri.addr.eq(i_addr),
            iss_w.addr.eq(iss_addr), iss_w.data.eq(~rtn_ri.data),
            iss_issue.eq(self.issue & ~i_last),
            rtn_w.addr.eq(r_addr), rtn_w.data.eq(r_iss), rtn_w.en.eq(grid_ret & ~r_last),
        ]
        i_slot = slot_of(pos.y, p.sw)
        for j in range(R):
            with m.If(self.issue & i_last & (i_slot == j)):
                m.d.sync += iss_l[j].eq(~rtn_l[j])
            with m.If(grid_ret & r_last & (rslot == j)):
                m.d.sync += rtn_l[j].eq(r_iss)
        a_iss = Mux(a_last, (iss_l >> a_slot)[0], iss_r.data)
        a_rtn = Mux(a_last, (rtn_l >> a_slot)[0], rtn_r.data)
        if p.staggered:
            a_iss, a_rtn = self._first_column(m, a_iss, a_rtn, a_slot, i_slot, rslot, r_iss,
                                              iss_issue, rtn_w)
        # stage B's grid return this cycle writes the same address: forwarded
        fwd = grid_ret & (pre.x == ret.x) & (a_slot == rslot)
        m.d.sync += [r_last.eq(a_last), r_iss.eq(a_iss)]
        if p.block_ram_entries:
            # two registers: the bitmap pair, behind the block RAMs' outputs, apart from the
            # stall, issue and forwarding compares (the caller's AND takes one more input)
            not_returned, issued = Signal(), Signal()
            m.d.sync += [not_returned.eq(a_iss != a_rtn),
                         issued.eq(self._a_valid_next(stalled_next) & req_cnt_next & ~fwd)]
            return not_returned & issued
        requested = Signal()
        m.d.sync += requested.eq(self._a_valid_next(stalled_next) & req_cnt_next
                                 & ~fwd & (a_iss != a_rtn))
        return requested

    def _first_column(self, m, a_iss, a_rtn, a_slot, i_slot, rslot, r_iss, iss_issue, rtn_w):
        """Staggered grid: pixel 0's flag pair per slot (``o_y`` may be closer than ``2**t``)."""
        R, pos = self.p.rows, self.pos
        iss_f, rtn_f, r_first = Signal(R), Signal(R), Signal()
        i_first = pos.x == 0
        grid_ret = self.grid.valid
        m.d.sync += r_first.eq(self._a_first)
        m.d.comb += [iss_issue.eq(self.issue & ~(pos.x == self.p.width - 1) & ~i_first),
                     rtn_w.en.eq(grid_ret & ~self._r_last & ~r_first)]
        for j in range(R):
            with m.If(self.issue & i_first & (i_slot == j)):
                m.d.sync += iss_f[j].eq(~rtn_f[j])
            with m.If(grid_ret & r_first & (rslot == j)):
                m.d.sync += rtn_f[j].eq(r_iss)
        return (Mux(self._a_first, (iss_f >> a_slot)[0], a_iss),
                Mux(self._a_first, (rtn_f >> a_slot)[0], a_rtn))

    def _bitmap_attrs(self):
        """Memory arguments of a bitmap: in block RAM with :attr:`~hdl.params.UnitParams.
        block_ram_entries`, else none (LUT-RAM)."""
        return {"attrs": {"ram_style": "block"}} if self.p.block_ram_entries else {}

    def _a_valid_next(self, stalled_next):
        """Stage A becomes a valid return on stage B (``ret.valid`` one cycle early)."""
        return self._a_any & self._a_pad_ok & ~stalled_next

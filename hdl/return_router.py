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
(``traced``, registered).

Returned-grid bitmap, without any clearing: two 1-bit LUT-RAMs of
``rows * 2**KW`` entries. Issuing grid pixel ``a`` writes ``iss[a] = ~rtn[a]``;
its first return writes ``rtn[a] = iss[a]``; so ``a`` has returned iff
``iss[a] == rtn[a]`` (whatever both held before the issue).
"""

from amaranth import Module, Signal, Cat
from amaranth.lib import wiring, memory, stream
from amaranth.lib.wiring import In, Out

from .const_arith import GridMap
from .grid_issuer import issue_position_layout
from .params import slot_of
from .payloads import ray_layout, return_layout, lb_write_layout, grid_return_layout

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
        })

    def elaborate(self, platform):
        m = Module()
        p = self.p
        pix, pre, ret, offer, pos = self.pix.payload, self.pre, self.ret.payload, self.offer, self.pos
        # stage A: the return as it arrived
        a_any, a_pad_ok, a_stalled, a_data = Signal(), Signal(), Signal(), Signal(24)
        m.d.sync += [
            a_any.eq(self.pix.valid), a_pad_ok.eq(self.pix_pad_ok),
            a_stalled.eq(self.stalled & (offer.y == pix.y) & (offer.x == pix.x)),
            pre.y.eq(pix.y), pre.x.eq(pix.x), a_data.eq(pix.data),
        ]
        # stage B: classified from what was computed on stage A
        r_any, r_pad_ok, r_stalled = Signal(), Signal(), Signal()
        r_req_cnt = Signal()         # row / column already issued (for a grid x)
        r_is_grid, r_k = Signal(), Signal(p.kw)
        m.submodules.gmap = gmap = GridMap(p.width, p.step, p.xw, p.kw, stages=1)
        m.d.comb += gmap.x.eq(pix.x)     # answers for stage A
        m.d.sync += [
            r_any.eq(a_any), r_pad_ok.eq(a_pad_ok),
            r_stalled.eq(a_stalled | (self.offered & (offer.y == pre.y) & (offer.x == pre.x))),
            ret.y.eq(pre.y), ret.x.eq(pre.x), ret.data.eq(a_data),
            r_is_grid.eq(gmap.is_grid), r_k.eq(gmap.k),
            # grid x of index k of row pos.y is below pos.x exactly when k < pos.k
            r_req_cnt.eq((pre.y >= self.y_drain)
                         & ((pre.y < pos.y) | ((pre.y == pos.y) & (pre.x < pos.x)))),
        ]
        m.d.comb += self.ret.valid.eq(r_any & r_pad_ok & ~r_stalled)
        rslot = slot_of(ret.y, p.sw)
        ret_addr = Cat(r_k, rslot)
        iss_addr = Cat(pos.k[:p.kw], slot_of(pos.y, p.sw))

        m.submodules.g_iss = g_iss = memory.Memory(shape=1, depth=p.grid_store_depth, init=[])
        m.submodules.g_rtn = g_rtn = memory.Memory(shape=1, depth=p.grid_store_depth, init=[])
        iss_w = g_iss.write_port()
        iss_r = g_iss.read_port(domain="comb")
        rtn_w = g_rtn.write_port()
        rtn_r = g_rtn.read_port(domain="comb")      # at the return's address
        rtn_ri = g_rtn.read_port(domain="comb")     # at the issue address
        m.d.comb += [
            iss_r.addr.eq(ret_addr), rtn_r.addr.eq(ret_addr), rtn_ri.addr.eq(iss_addr),
            iss_w.addr.eq(iss_addr), iss_w.data.eq(~rtn_ri.data), iss_w.en.eq(self.issue),
        ]
        returned = iss_r.data == rtn_r.data
        hit = self.ret.ready
        requested = self.ret.valid & r_is_grid & r_req_cnt & ~returned
        grid_ret = self.grid.valid
        m.d.comb += [
            grid_ret.eq(self.ret.valid & ~hit & requested),
            self.grid.payload.k.eq(r_k), self.grid.payload.slot.eq(rslot),
            self.grid.payload.data.eq(ret.data),
            rtn_w.addr.eq(ret_addr), rtn_w.data.eq(iss_r.data), rtn_w.en.eq(grid_ret),
            self.err.eq(r_any & ~hit & ~requested),
        ]
        tr = self.traced.payload
        m.d.sync += [
            self.traced.valid.eq(self.ret.valid & (hit | requested)),
            tr.slot.eq(rslot), tr.x.eq(ret.x), tr.data.eq(ret.data),
        ]
        return m

"""Whole-frame simulation of :class:`~hdl.top.InterpUnit` in the Amaranth simulator.

:func:`simulate_frame` plays a tracer that answers every ray request from a
frame traced in advance (CONTRACT 5 allows this), after a random latency and in
random order (:mod:`sim.tracer_timing`), while a frame-buffer sink applies
random back-pressure. It checks the AXI4-Stream rules on ``m_ray`` and
``m_fb`` (payload holds while ``tvalid & ~tready``), the raster order,
``tuser``/``tlast`` and ``m_fb_addr`` on the fly, and returns what the unit
produced. Used by the tests and by :mod:`sim.cycle_bench`.
"""

import random
from dataclasses import dataclass, field

import numpy as np
from amaranth import Module, ClockDomain
from amaranth.sim import Simulator

from .tracer_timing import TracerTiming, ReturnQueue

__all__ = ["FrameRun", "TracerModel", "simulate_frame", "StreamRuleError"]

_STATS = ("stat_rays", "stat_ok_segments", "stat_failed_tests", "stat_cycles",
          "stat_errors", "error")


class StreamRuleError(AssertionError):
    """The unit broke an AXI4-Stream or frame-buffer ordering rule."""


@dataclass
class FrameRun:
    """Outcome of one simulated frame."""
    frame: np.ndarray
    requests: list
    cycles: int
    stats: dict
    done_cycle: int = -1
    fb_writes: int = 0
    errors: list = field(default_factory=list)
    request_cycles: list = field(default_factory=list)
    request_tids: list = field(default_factory=list)

    @property
    def traced(self):
        """Requested pixels as an (H, W) bool array."""
        h, w = self.frame.shape
        t = np.zeros((h, w), dtype=bool)
        for y, x in self.requests:
            t[y, x] = True
        return t


class TracerModel:
    """The Amaranth side of the tracer timing model: one return offered at a time.

    A request accepted in cycle ``t`` is due at ``t + 1 + latency``; from then
    it may be offered on ``s_pix`` (the oldest due one, or with ``reorder`` a
    random due one) and is held there until it transfers.

    Parameters
    ----------
    frame : ndarray (H, W) uint32
        The pre-traced scene.
    latency : int or (int, int)
        Fixed latency or a ``(lo, hi)`` range of random latencies, in cycles
        (a fixed one is drawn as the range ``(L, L)``, so the random sequence
        of a run does not depend on whether the latency is random).
    ray_rate : float
        Probability that ``m_ray_tready`` is high in a cycle (1.0: one ray/clock).
    reorder : bool
        Return any due colour, not the oldest one.
    rng : random.Random
    ids : ndarray (H, W) or None
        The tracer's 16-bit ID word of every pixel (units with ``id_bits``).
    """

    def __init__(self, frame, latency=0, ray_rate=1.0, reorder=True, rng=None, ids=None):
        self.frame = frame
        self.ids = ids
        lat = (latency, latency) if isinstance(latency, int) else tuple(latency)
        self.timing = TracerTiming(latency=lat, reorder=reorder)
        self.ray_rate = ray_rate
        self.rng = rng or random.Random(0)
        self.queue = ReturnQueue(self.rng)
        self.current = None  # (y, x) or (y, x, colour): the return being offered
        self.tids = {}       # (y, x) -> the request ID to echo (units with tid_bits)

    def accept_ray(self):
        """Whether ``m_ray_tready`` is high this cycle."""
        return self.ray_rate >= 1.0 or self.rng.random() < self.ray_rate

    def push(self, cycle, y, x, tid=0):
        """The request for ``(y, x)`` (with request ID ``tid``) was accepted in ``cycle``."""
        self.tids[(y, x)] = tid
        self.queue.push(cycle + 1 + self.timing.draw_latency(self.rng), (y, x))

    def tid(self, item):
        """The request ID a return echoes: an injected item's fourth field, else its request's."""
        return item[3] if len(item) > 3 else self.tids.get((item[0], item[1]), 0)

    def inject(self, cycle, item):
        """Offer ``item`` ``(y, x[, colour[, tid]])`` from ``cycle`` on, as if it had been
        requested (kept with its colour, so it is told apart from a request's ``(y, x)``)."""
        item = tuple(item)
        self.queue.push(cycle, item if len(item) > 2 else (*item, self.colour(item)))

    def offer(self, cycle):
        """The return on offer in ``cycle`` (``None``: ``s_pix_tvalid`` low)."""
        if self.current is None:
            self.current = self.queue.pop_one(cycle, self.timing.reorder)
        return self.current

    def colour(self, item):
        """The colour of a return: the frame's, an injected one, or a marker outside the frame."""
        if len(item) > 2:
            return item[2]
        h, w = self.frame.shape
        y, x = item[0], item[1]
        return int(self.frame[y, x]) if (y < h and x < w) else 0x5A5A5A

    def id_word(self, item):
        """The ID word of a return: the ``ids`` array's (0 outside the frame or without ids)."""
        if self.ids is None:
            return 0
        h, w = self.frame.shape
        y, x = item[0], item[1]
        return int(self.ids[y, x]) if (y < h and x < w) else 0


def simulate_frame(unit, frame, *, latency=0, ray_rate=1.0, fb_rate=1.0, reorder=True,
                   seed=0, eps=None, max_cycles=None, stale=(), before_start=None,
                   extra_starts=(), inject=(), start_return=None, ray_stall=(), ids=None):
    """Simulate one frame and return a :class:`FrameRun`.

    Parameters
    ----------
    unit : InterpUnit
    frame : ndarray (H, W) uint32
    latency : int or (int, int)
        Tracer latency (fixed or random range), cycles.
    ray_rate, fb_rate : float
        Probability of ``m_ray_tready`` / ``m_fb_tready`` per cycle.
    reorder : bool
        Out-of-order returns.
    seed : int
    eps : int or None
        Value for the ``eps`` port (units generated with ``eps=None``).
    max_cycles : int or None
        Give up after this many cycles (default ``50 * W * H + 5000``).
    stale : iterable of (y, x)
        Returns injected before the frame that were never requested (error tests).
    before_start : callable or None
        ``async f(ctx, dut, rst)`` run before the ``start`` pulse (e.g. a partial
        frame and a reset); ``rst`` is the unit's synchronous reset signal.
    extra_starts : iterable of int
        Cycles (after start) at which ``start`` is pulsed again while busy.
    inject : iterable of (int, int, int) or (int, int, int, int) or 5-tuples
        ``(cycle, y, x[, colour[, tid]])``: a return nobody requested, offered from that
        cycle on, with the frame's colour of ``(y, x)`` unless ``colour`` is given (and,
        on a unit with ``tid_bits``, the request ID ``tid``, else that of ``(y, x)``'s
        request if there was one, else 0).
    start_return : (int, int) or None
        ``(y, x)``: a return (colour ``0x777777``) transferred in the very cycle
        the frame's ``start`` is accepted.
    ray_stall : iterable of int
        Cycles (after start) in which ``m_ray_tready`` is held low.
    ids : ndarray (H, W) of int or None
        The tracer's ID word of every pixel; its ``id_bits`` low bits ride on
        ``s_pix_tuser`` above the coordinates (CONTRACT "Generation options").
        Needed by units with ``id_bits > 0`` (their ID bits are 0 without it).
    """
    p = unit.params
    if frame.shape != (p.height, p.width):
        raise ValueError(f"frame shape {frame.shape} does not match the unit's "
                         f"({p.height}, {p.width})")
    if ids is not None and np.shape(ids) != frame.shape:
        raise ValueError(f"ids shape {np.shape(ids)} does not match the frame's {frame.shape}")
    rng = random.Random(seed)
    bench = _FrameBench(unit, TracerModel(frame, latency, ray_rate, reorder, rng, ids), rng,
                        fb_rate=fb_rate, limit=max_cycles or (50 * p.width * p.height + 5000),
                        extra=set(extra_starts), stall=set(ray_stall), injections=sorted(inject))
    m = Module()
    m.domains.sync = cd = ClockDomain("sync")
    m.submodules.unit = unit

    async def run(ctx):
        await bench.start(ctx, cd.rst, eps=eps, before_start=before_start, stale=stale,
                          start_return=start_return)
        await bench.frame(ctx)

    sim = Simulator(m)
    sim.add_clock(1e-8)
    sim.add_testbench(run)
    sim.run()
    r = bench.result
    return FrameRun(frame=bench.out, requests=r["requests"], request_cycles=r["request_cycles"],
                    request_tids=r["request_tids"],
                    cycles=r["cycles"], stats=r["stats"], done_cycle=r["done_cycle"],
                    fb_writes=r["fb_writes"])


class _FrameBench:
    """The testbench of :func:`simulate_frame`: one method per port group and cycle."""

    def __init__(self, unit, tracer, rng, *, fb_rate, limit, extra, stall, injections):
        self.dut, self.p = unit, unit.params
        self.tracer, self.rng = tracer, rng
        self.fb_rate, self.limit = fb_rate, limit
        self.extra, self.stall, self.injections = extra, stall, injections
        self.xw = self.p.xw
        self.out = np.zeros((self.p.height, self.p.width), dtype=np.uint32)
        self.requests, self.request_cycles, self.request_tids = [], [], []
        self.fb_pos = 0
        self.prev_ray = self.prev_fb = None
        self.result = {}
        self.tids_in_flight = set()      # centre-ray IDs requested and not yet returned
        self._grid = set(self.p.grid)
        self._ctx = None

    def _set_return(self, ctx, y, x, colour, id_word=0, tid=0):
        p = self.p
        id_low = (id_word & ((1 << p.id_bits) - 1)) << p.coord_bytes_width
        if p.tid_bits:
            ctx.set(self.dut.s_pix_tid, tid)
        ctx.set(self.dut.s_pix_tvalid, 1)
        ctx.set(self.dut.s_pix_tuser, id_low | (y << self.xw) | x)
        ctx.set(self.dut.s_pix_tdata, colour)

    async def start(self, ctx, rst, *, eps, before_start, stale, start_return):
        """Stale returns, then the ``start`` pulse (with a return in its cycle, if asked)."""
        dut = self.dut
        if self.p.eps is None:
            ctx.set(dut.eps, eps)
        if before_start is not None:
            await before_start(ctx, dut, rst)
        for (y, x) in stale:
            self._set_return(ctx, y, x, 0xABCDEF)
            await ctx.tick()
        ctx.set(dut.s_pix_tvalid, 0)
        if start_return is not None:
            self._set_return(ctx, start_return[0], start_return[1], 0x777777)
        ctx.set(dut.start, 1)
        await ctx.tick()
        ctx.set(dut.start, 0)
        ctx.set(dut.s_pix_tvalid, 0)
        if ctx.get(dut.busy) != 1:
            raise StreamRuleError("busy did not rise after start")

    async def frame(self, ctx):
        """Run the frame to ``done`` (or the cycle limit), then check that nothing follows."""
        dut, cycle, done_cycle = self.dut, 0, -1
        while cycle < self.limit:
            ctx.set(dut.start, 1 if cycle in self.extra else 0)
            while self.injections and self.injections[0][0] <= cycle:
                self.tracer.inject(cycle, self.injections.pop(0)[1:])
            self._rays(ctx, cycle)
            self._returns(ctx, cycle)
            self._frame_buffer(ctx, cycle)
            await ctx.tick()
            cycle += 1
            if ctx.get(dut.done):
                done_cycle = cycle
                if ctx.get(dut.busy):
                    raise StreamRuleError("busy still high with done")
                break
            if self.fb_pos == self.p.height * self.p.width and not ctx.get(dut.busy):
                raise StreamRuleError("busy fell without done")
        ctx.set(dut.m_fb_tready, 0)
        ctx.set(dut.s_pix_tvalid, 0)
        await ctx.tick()             # settle one more cycle: nothing more may come out
        if ctx.get(dut.m_fb_tvalid) or ctx.get(dut.m_ray_tvalid):
            raise StreamRuleError("output valid after done")
        self.result.update(
            requests=self.requests, request_cycles=self.request_cycles,
            request_tids=self.request_tids, cycles=cycle,
            done_cycle=done_cycle, fb_writes=self.fb_pos,
            stats={k: ctx.get(getattr(dut, k)) for k in _STATS})

    def _rays(self, ctx, cycle):
        """``m_ray``: the tracer's ready, the hold rule, accepted requests."""
        dut, p = self.dut, self.p
        self._ctx = ctx
        rr = self.tracer.accept_ray() and cycle not in self.stall
        ctx.set(dut.m_ray_tready, rr)
        rv = ctx.get(dut.m_ray_tvalid)
        if self.prev_ray is not None and (not rv or self._ray_beat(ctx) != self.prev_ray):
            raise StreamRuleError(f"cycle {cycle}: m_ray payload/valid changed before transfer")
        self.prev_ray = None
        if not rv:
            return
        d = ctx.get(dut.m_ray_tdata)
        if not rr:
            self.prev_ray = self._ray_beat(ctx)
            return
        y, x = d >> self.xw, d & ((1 << self.xw) - 1)
        if not (0 <= y < p.height and 0 <= x < p.width):
            raise StreamRuleError(f"cycle {cycle}: ray request out of frame: {(y, x)}")
        self.requests.append((y, x))
        self.request_cycles.append(cycle)
        tid = self._request_tid(cycle, y, x)
        self.request_tids.append(tid)
        self.tracer.push(cycle, y, x, tid)

    def _ray_beat(self, ctx):
        """``m_ray``'s payload: ``tdata`` and, with ``tid_bits``, ``m_ray_tid``."""
        d = self.dut
        return (ctx.get(d.m_ray_tdata), ctx.get(d.m_ray_tid) if self.p.tid_bits else 0)

    def _request_tid(self, cycle, y, x):
        """``m_ray_tid`` of an accepted request, checked (``tid_bits``; else 0): the grid ID
        on a grid pixel, else an entry number ``0..pending-1`` not in flight."""
        p = self.p
        if not p.tid_bits:
            return 0
        tid = self._ctx.get(self.dut.m_ray_tid)
        if x in self._grid_of_row(y):
            if tid != p.grid_tid:
                raise StreamRuleError(f"cycle {cycle}: grid ray {(y, x)} with ID {tid}, "
                                      f"not the grid ID {p.grid_tid}")
            return tid
        if not 0 <= tid < p.pending or tid in self.tids_in_flight:
            raise StreamRuleError(f"cycle {cycle}: centre ray {(y, x)} with ID {tid}, not a free "
                                  f"entry number 0..{p.pending - 1} (in flight: "
                                  f"{sorted(self.tids_in_flight)})")
        self.tids_in_flight.add(tid)
        return tid

    def _grid_of_row(self, y):
        """The grid x positions of row ``y`` (its staggered grid with ``stagger``)."""
        p = self.p
        if p.staggered:
            from hdl.stagger import row_offset, stagger_grid_points
            return set(stagger_grid_points(p.width, p.step, row_offset(p.step, y)))
        return self._grid

    def _returns(self, ctx, cycle):
        """``s_pix``: the return on offer, held until it transfers."""
        cur = self.tracer.offer(cycle)
        if cur is None:
            ctx.set(self.dut.s_pix_tvalid, 0)
            return
        tid = self.tracer.tid(cur)
        self._set_return(ctx, cur[0], cur[1], self.tracer.colour(cur), self.tracer.id_word(cur),
                         tid)
        if ctx.get(self.dut.s_pix_tready):
            self.tracer.current = None
            if len(cur) == 2:        # a request's return (not an injected one)
                self.tids_in_flight.discard(tid)

    def _fb_beat(self, ctx):
        d = self.dut
        return (ctx.get(d.m_fb_tdata), ctx.get(d.m_fb_addr), ctx.get(d.m_fb_tuser),
                ctx.get(d.m_fb_tlast))

    def _frame_buffer(self, ctx, cycle):
        """``m_fb``: back-pressure, the hold rule, raster order, address, tuser, tlast."""
        dut, p = self.dut, self.p
        fr = self.fb_rate >= 1.0 or self.rng.random() < self.fb_rate
        ctx.set(dut.m_fb_tready, fr)
        fv = ctx.get(dut.m_fb_tvalid)
        if self.prev_fb is not None and (fv, *self._fb_beat(ctx)) != self.prev_fb:
            raise StreamRuleError(f"cycle {cycle}: m_fb payload/valid changed before transfer")
        self.prev_fb = None
        if not fv:
            return
        if not fr:
            self.prev_fb = (1, *self._fb_beat(ctx))
            return
        pos, W = self.fb_pos, p.width
        if pos >= p.height * W:
            raise StreamRuleError(f"cycle {cycle}: frame-buffer write beyond the frame")
        data, addr, first, last = self._fb_beat(ctx)
        if addr != p.base + pos:
            raise StreamRuleError(f"cycle {cycle}: m_fb_addr {addr} != {p.base + pos}")
        if first != (pos == 0):
            raise StreamRuleError(f"cycle {cycle}: m_fb_tuser wrong at pixel {pos}")
        if last != (pos % W == W - 1):
            raise StreamRuleError(f"cycle {cycle}: m_fb_tlast wrong at pixel {pos}")
        self.out[pos // W, pos % W] = data
        self.fb_pos += 1

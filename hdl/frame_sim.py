"""Whole-frame simulation of :class:`~hdl.top.InterpUnit` in the Amaranth simulator.

:func:`simulate_frame` plays a tracer that answers every ray request from a
frame traced in advance (SPEC 5 allows this), after a random latency and in
random order, while a frame-buffer sink applies random back-pressure. It
checks the AXI4-Stream rules on ``m_ray`` and ``m_fb`` (payload holds while
``tvalid & ~tready``), the raster order, ``tuser``/``tlast`` and
``m_fb_addr`` on the fly, and returns what the unit produced. Used by the
tests and by :mod:`hdl.cycle_bench`.
"""

import random
from dataclasses import dataclass, field

import numpy as np
from amaranth import Module, ClockDomain
from amaranth.sim import Simulator

__all__ = ["FrameRun", "TracerModel", "simulate_frame", "StreamRuleError"]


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

    @property
    def traced(self):
        """Requested pixels as an (H, W) bool array."""
        h, w = self.frame.shape
        t = np.zeros((h, w), dtype=bool)
        for y, x in self.requests:
            t[y, x] = True
        return t


class TracerModel:
    """Ray-request sink and colour-return source with latency and reordering.

    Parameters
    ----------
    frame : ndarray (H, W) uint32
        The pre-traced scene.
    latency : int or (int, int)
        Fixed latency or a ``(lo, hi)`` range of random latencies, in cycles.
    ray_rate : float
        Probability that ``m_ray_tready`` is high in a cycle (1.0: one ray/clock).
    reorder : bool
        Return any ready colour, not the oldest one.
    rng : random.Random
    """

    def __init__(self, frame, latency=0, ray_rate=1.0, reorder=True, rng=None):
        self.frame = frame
        self.lat = (latency, latency) if isinstance(latency, int) else tuple(latency)
        self.ray_rate = ray_rate
        self.reorder = reorder
        self.rng = rng or random.Random(0)
        self.queue = []      # (ready_cycle, y, x)
        self.current = None  # the return being offered

    def accept_ray(self):
        return self.ray_rate >= 1.0 or self.rng.random() < self.ray_rate

    def push(self, cycle, y, x):
        self.queue.append((cycle + 1 + self.rng.randint(*self.lat), y, x))

    def offer(self, cycle):
        if self.current is None:
            ready = [j for j, e in enumerate(self.queue) if e[0] <= cycle]
            if ready:
                j = self.rng.choice(ready) if self.reorder else ready[0]
                self.current = self.queue.pop(j)
        return self.current


def simulate_frame(unit, frame, *, latency=0, ray_rate=1.0, fb_rate=1.0, reorder=True,
                   seed=0, eps=None, max_cycles=None, stale=(), before_start=None,
                   extra_starts=(), inject=(), start_return=None, ray_stall=()):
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
    inject : iterable of (int, int, int) or (int, int, int, int)
        ``(cycle, y, x[, colour])``: a return nobody requested, offered from that
        cycle on, with the frame's colour of ``(y, x)`` unless ``colour`` is given.
    start_return : (int, int) or None
        ``(y, x)``: a return (colour ``0x777777``) transferred in the very cycle
        the frame's ``start`` is accepted.
    ray_stall : iterable of int
        Cycles (after start) in which ``m_ray_tready`` is held low.
    """
    p = unit.params
    H, W = p.height, p.width
    if frame.shape != (H, W):
        raise ValueError(f"frame shape {frame.shape} does not match the unit's ({H}, {W})")
    rng = random.Random(seed)
    tracer = TracerModel(frame, latency, ray_rate, reorder, rng)
    limit = max_cycles or (50 * W * H + 5000)
    xw = p.xw
    xmask = (1 << xw) - 1
    out = np.zeros((H, W), dtype=np.uint32)
    res = {}
    extra = set(extra_starts)
    stall = set(ray_stall)
    injections = sorted(inject)
    m = Module()
    m.domains.sync = cd = ClockDomain("sync")
    m.submodules.unit = unit

    async def bench(ctx):
        dut = unit
        if p.eps is None:
            ctx.set(dut.eps, eps)
        if before_start is not None:
            await before_start(ctx, dut, cd.rst)
        for (y, x) in stale:
            ctx.set(dut.s_pix_tvalid, 1)
            ctx.set(dut.s_pix_tuser, (y << xw) | x)
            ctx.set(dut.s_pix_tdata, 0xABCDEF)
            await ctx.tick()
        ctx.set(dut.s_pix_tvalid, 0)
        if start_return is not None:
            ctx.set(dut.s_pix_tvalid, 1)
            ctx.set(dut.s_pix_tuser, (start_return[0] << xw) | start_return[1])
            ctx.set(dut.s_pix_tdata, 0x777777)
        ctx.set(dut.start, 1)
        await ctx.tick()
        ctx.set(dut.start, 0)
        ctx.set(dut.s_pix_tvalid, 0)
        if ctx.get(dut.busy) != 1:
            raise StreamRuleError("busy did not rise after start")
        requests = []
        request_cycles = []
        fb_pos = 0
        prev_ray = None
        prev_fb = None
        cycle = 0
        done_cycle = -1
        while cycle < limit:
            ctx.set(dut.start, 1 if cycle in extra else 0)
            while injections and injections[0][0] <= cycle:
                inj = injections.pop(0)
                tracer.queue.append((cycle, *inj[1:]))
            # ray requests
            rr = tracer.accept_ray() and cycle not in stall
            ctx.set(dut.m_ray_tready, rr)
            rv = ctx.get(dut.m_ray_tvalid)
            if prev_ray is not None:
                if not rv or ctx.get(dut.m_ray_tdata) != prev_ray:
                    raise StreamRuleError(f"cycle {cycle}: m_ray payload/valid changed before transfer")
            prev_ray = None
            if rv:
                d = ctx.get(dut.m_ray_tdata)
                if rr:
                    y, x = d >> xw, d & xmask
                    if not (0 <= y < H and 0 <= x < W):
                        raise StreamRuleError(f"cycle {cycle}: ray request out of frame: {(y, x)}")
                    requests.append((y, x))
                    request_cycles.append(cycle)
                    tracer.push(cycle, y, x)
                else:
                    prev_ray = d
            # returns
            cur = tracer.offer(cycle)
            if cur is not None:
                y, x = cur[1], cur[2]
                if len(cur) > 3:
                    colour = cur[3]
                else:
                    colour = int(frame[y, x]) if (y < H and x < W) else 0x5A5A5A
                ctx.set(dut.s_pix_tvalid, 1)
                ctx.set(dut.s_pix_tuser, (y << xw) | x)
                ctx.set(dut.s_pix_tdata, colour)
                if ctx.get(dut.s_pix_tready):
                    tracer.current = None
            else:
                ctx.set(dut.s_pix_tvalid, 0)
            # frame-buffer sink
            fr = fb_rate >= 1.0 or rng.random() < fb_rate
            ctx.set(dut.m_fb_tready, fr)
            fv = ctx.get(dut.m_fb_tvalid)
            if prev_fb is not None:
                now = (fv, ctx.get(dut.m_fb_tdata), ctx.get(dut.m_fb_addr),
                       ctx.get(dut.m_fb_tuser), ctx.get(dut.m_fb_tlast))
                if now != prev_fb:
                    raise StreamRuleError(f"cycle {cycle}: m_fb payload/valid changed before transfer")
            prev_fb = None
            if fv:
                if fr:
                    if fb_pos >= H * W:
                        raise StreamRuleError(f"cycle {cycle}: frame-buffer write beyond the frame")
                    y, x = divmod(fb_pos, W)
                    addr = ctx.get(dut.m_fb_addr)
                    if addr != p.base + fb_pos:
                        raise StreamRuleError(f"cycle {cycle}: m_fb_addr {addr} != {p.base + fb_pos}")
                    if ctx.get(dut.m_fb_tuser) != (fb_pos == 0):
                        raise StreamRuleError(f"cycle {cycle}: m_fb_tuser wrong at pixel {fb_pos}")
                    if ctx.get(dut.m_fb_tlast) != (x == W - 1):
                        raise StreamRuleError(f"cycle {cycle}: m_fb_tlast wrong at pixel {fb_pos}")
                    out[y, x] = ctx.get(dut.m_fb_tdata)
                    fb_pos += 1
                else:
                    prev_fb = (1, ctx.get(dut.m_fb_tdata), ctx.get(dut.m_fb_addr),
                               ctx.get(dut.m_fb_tuser), ctx.get(dut.m_fb_tlast))
            await ctx.tick()
            cycle += 1
            if ctx.get(dut.done):
                done_cycle = cycle
                if ctx.get(dut.busy):
                    raise StreamRuleError("busy still high with done")
                break
            if fb_pos == H * W and not ctx.get(dut.busy):
                raise StreamRuleError("busy fell without done")
        ctx.set(dut.m_fb_tready, 0)
        ctx.set(dut.s_pix_tvalid, 0)
        # settle one more cycle: nothing more may come out
        await ctx.tick()
        if ctx.get(dut.m_fb_tvalid) or ctx.get(dut.m_ray_tvalid):
            raise StreamRuleError("output valid after done")
        res.update(
            requests=requests, request_cycles=request_cycles, cycles=cycle, done_cycle=done_cycle, fb_writes=fb_pos,
            stats={k: ctx.get(getattr(dut, k)) for k in (
                "stat_rays", "stat_ok_segments", "stat_failed_tests", "stat_cycles",
                "stat_errors", "error")},
        )

    sim = Simulator(m)
    sim.add_clock(1e-8)
    sim.add_testbench(bench)
    sim.run()
    return FrameRun(frame=out, requests=res["requests"], request_cycles=res["request_cycles"],
                    cycles=res["cycles"],
                    stats=res["stats"], done_cycle=res["done_cycle"], fb_writes=res["fb_writes"])

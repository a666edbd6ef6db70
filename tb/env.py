"""The cocotb test environment of the interpolation unit (``TB``): BFMs, clock, reset, scoreboard.

:class:`TB` holds what every cocotb test of :mod:`tb.cocotb_unit` needs, in the
manner of the verilog-axis testbenches: the clock and the reset, the tracer
model answering ``m_ray`` on ``s_pix`` (:mod:`tb.tracer_model`), an
AXI4-Stream sink on ``m_fb`` (``cocotbext-axi``), a monitor that checks the
AXI4-Stream hold rule, ``busy``/``done`` and X on the outputs every cycle, and
the scoreboard that compares each frame with the golden model
(:mod:`tb.scoreboard`). The test configuration comes from the JSON file named
by ``TB_CONFIG`` (written by :func:`tb.runner.run_tests`).
"""

from __future__ import annotations

import json
import logging
import os
import random
import warnings
from pathlib import Path

import cocotb
import numpy as np
from cocotb.clock import Clock
from cocotb.simtime import get_sim_time
from cocotb.triggers import Event, RisingEdge, with_timeout
from cocotbext.axi import AxiStreamBus, AxiStreamSink

from golden.refine import row_grid
from tb import coverage
from tb.band_monitor import BandMonitor
from tb.generator_adapter import unit_params
from tb.scoreboard import (FbBeat, cell_outcomes, check_frame_buffer, check_rays, check_returns,
                           check_stats, golden_result, segment_outcomes)
from tb.tracer_model import TracerModel, TracerTiming, pause_pattern

__all__ = ["TB", "FrameBufferBus", "load_config", "now_cycle", "PERIOD_NS", "OUTPUTS"]

warnings.filterwarnings("ignore", category=DeprecationWarning, module=r"cocotbext\..*")

PERIOD_NS = 10
_DROP_01 = str.maketrans("", "", "01")
OUTPUTS = ("busy", "done", "m_ray_tvalid", "m_ray_tdata", "s_pix_tready", "m_fb_tvalid",
           "m_fb_tdata", "m_fb_tuser", "m_fb_tlast", "m_fb_addr")
EXTRA_OUTPUTS = ("error", "m_ray_tid")
"""Outputs beyond docs/CONTRACT.md section 4, checked when present (``error``: a return was
dropped; ``m_ray_tid``: the request ID of a ``tid_bits`` unit, held with ``m_ray_tdata``)."""


def now_cycle() -> int:
    """The number of the clock edge now (simulation time over the period)."""
    return int(round(get_sim_time("ns") / PERIOD_NS))


def load_config() -> dict:
    """The test configuration written by the runner."""
    path = os.environ.get("TB_CONFIG")
    if not path:
        raise RuntimeError("TB_CONFIG is not set: run these tests through tb.runner.run_tests")
    return json.loads(Path(path).read_text())


class FrameBufferBus(AxiStreamBus):
    """The ``m_fb`` stream, with ``m_fb_addr`` carried as the beat's ``tdest``."""

    _signals = {"tdata": "tdata"}
    _optional_signals = {"tvalid": "tvalid", "tready": "tready", "tlast": "tlast",
                         "tuser": "tuser", "tdest": "addr"}


class TB:
    """The test environment of one unit: clock, reset, the tracer model (the ray/colour
    BFM), the frame-buffer sink, the per-cycle protocol monitor and the golden scoreboard."""

    def __init__(self, dut, cfg: dict):
        for name in ("cocotb.top", f"cocotb.{dut._name}"):
            logging.getLogger(name).setLevel(logging.WARNING)
        for stream in ("m_ray", "s_pix", "m_fb"):
            logging.getLogger(f"cocotb.{dut._name}.{stream}").setLevel(logging.WARNING)
        self.dut = dut
        self.cfg = cfg
        unit = cfg["unit"]
        self.width, self.height = unit["width"], unit["height"]
        self.step, self.fill, self.base = unit["step"], unit["fill"], unit["base"]
        self.eps_fixed = unit["eps"]
        # the unit as built (the JSON beside the Verilog): the scoreboard's golden model runs
        # its algorithm (UnitParams.golden_kwargs: refine + stagger, or refine2d + step_y)
        self.params = unit_params(cfg["info"])
        self.stagger, self.step_y = self.params.stagger, self.params.step_y
        self.xw, self.yw = int(cfg["info"]["XW"]), int(cfg["info"]["YW"])
        # id_bits: the tracer model puts the ID bits of its pixel words on s_pix_tuser
        self.id_bits = self.params.id_bits
        id_shift = int(cfg["info"].get("m_ray_tdata_width", 8 * ((self.xw + self.yw + 7) // 8)))
        self.rng = random.Random(cfg.get("seed", 1))
        self.log = logging.getLogger("cocotb.tb")
        self.log.setLevel(logging.INFO)
        self.stat_ports = sorted(name for name in self._port_names() if name.startswith("stat_"))
        self.outputs = [n for n in OUTPUTS + EXTRA_OUTPUTS if hasattr(dut, n)] + self.stat_ports
        missing = [n for n in OUTPUTS if not hasattr(dut, n)]
        if missing:
            raise AssertionError(f"the unit lacks the ports of docs/CONTRACT.md section 4: {missing}")
        if self.eps_fixed is None and not hasattr(dut, "eps"):
            raise AssertionError("the unit was generated with an eps port but has no 'eps' input")
        if self.eps_fixed is not None and hasattr(dut, "eps"):
            raise AssertionError(f"the unit has an 'eps' port although eps is fixed at {self.eps_fixed}")
        blank = np.zeros((self.height, self.width), dtype=np.uint32)
        self.tracer = TracerModel(dut, blank, self.xw, self.yw,
                                  TracerTiming.from_dict(cfg.get("timing")),
                                  idle=cfg.get("idle", "none"), rng=self.rng, period_ns=PERIOD_NS,
                                  id_bits=self.id_bits, id_shift=id_shift, params=self.params)
        self.fb_sink = AxiStreamSink(FrameBufferBus.from_prefix(dut, "m_fb"), dut.clk, dut.rst,
                                     byte_lanes=1)
        self.fb_sink.set_pause_generator(pause_pattern(cfg.get("backpressure", "none"), self.rng))
        self.cycle = 0
        self.frames_run = 0
        self.in_reset = True
        self.errors: list[str] = []
        self.done_event = Event()
        self.done_cycles: list[int] = []
        self.fb_transfers = 0
        self.last_fb_cycle = -1
        self.handshake_counts = {s: {b: 0 for b in coverage.HANDSHAKE_BINS} for s in coverage.STREAMS}
        # refine2d: the bands and band switches the unit went through (coverage only)
        self.bands = (BandMonitor(self.width, self.height, self.step, self.step_y, self.base)
                      if self.step_y else None)
        self._prev = {}
        dut.start.value = 0
        if hasattr(dut, "eps"):
            dut.eps.value = 0
        dut.rst.value = 1

    def _port_names(self):
        names = []
        try:
            for handle in self.dut:
                names.append(handle._name)
        except TypeError:
            pass
        return names

    async def start(self):
        """Start the clock, the tracer model and the monitor; apply a reset."""
        Clock(self.dut.clk, PERIOD_NS, unit="ns").start()
        self.tracer.start()
        cocotb.start_soon(self._monitor())
        await self.reset()

    async def reset(self, cycles: int = 4):
        """Hold ``rst`` for ``cycles`` clock edges and drop all in-flight stimulus."""
        if self.bands is not None and not self.in_reset:
            where = self.bands.reset(busy=self.read("busy") == 1)
            if where in coverage.CELL_POINTS["interpix.cells.reset"]:
                coverage.sample_cells("reset", where)
        self.in_reset = True
        self.dut.rst.value = 1
        self.dut.start.value = 0
        for _ in range(cycles):
            await RisingEdge(self.dut.clk)
        self.tracer.clear()
        while not self.fb_sink.empty():
            self.fb_sink.recv_nowait()
        self.dut.rst.value = 0
        await RisingEdge(self.dut.clk)
        self.in_reset = False
        self._prev = {}

    def read(self, name: str) -> int:
        value = getattr(self.dut, name).value
        if not value.is_resolvable:
            raise AssertionError(f"output {name} is {value} (not 0/1) at cycle {self.cycle}")
        return int(value)

    def unresolved_outputs(self) -> list[str]:
        """Outputs that are X or Z right now."""
        values = [(n, str(getattr(self.dut, n).value)) for n in self.outputs]
        return [f"{n}={v}" for n, v in values if v.translate(_DROP_01)]

    async def _monitor(self):
        dut = self.dut
        clk = RisingEdge(dut.clk)
        counts = self.handshake_counts
        watched = list(self.outputs) + ["m_fb_tready", "m_ray_tready", "s_pix_tvalid"]
        handles = [getattr(dut, n) for n in watched]
        index = {n: i for i, n in enumerate(watched)}
        i_busy, i_done = index["busy"], index["done"]
        i_fv, i_fr, i_rv, i_rr = (index[n] for n in ("m_fb_tvalid", "m_fb_tready", "m_ray_tvalid",
                                                        "m_ray_tready"))
        i_pv, i_pr = index["s_pix_tvalid"], index["s_pix_tready"]
        fb_payload = [index[n] for n in ("m_fb_tdata", "m_fb_addr", "m_fb_tuser", "m_fb_tlast")]
        i_ray, i_addr = index["m_ray_tdata"], index["m_fb_addr"]
        bands, xw, y_mask = self.bands, self.xw, (1 << self.yw) - 1
        i_ray_tid = index.get("m_ray_tid")
        rst = dut.rst
        while True:
            await clk
            self.cycle = now_cycle()
            if self.in_reset or str(rst.value) != "0":
                continue
            raw = [str(h.value) for h in handles]
            if any(v.translate(_DROP_01) for v in raw):
                bad = [f"{n}={v}" for n, v in zip(watched, raw) if v.translate(_DROP_01)]
                self.errors.append(f"cycle {self.cycle}: signals not 0/1 after reset: {bad}")
                continue
            busy, done = raw[i_busy] == "1", raw[i_done] == "1"
            fv, fr = raw[i_fv] == "1", raw[i_fr] == "1"
            rv, rr = raw[i_rv] == "1", raw[i_rr] == "1"
            if busy:
                counts["fb"][coverage.handshake_bin(fv, fr)] += 1
                counts["ray"][coverage.handshake_bin(rv, rr)] += 1
                counts["pix"][coverage.handshake_bin(raw[i_pv] == "1", raw[i_pr] == "1")] += 1
            fb = tuple(raw[i] for i in fb_payload)
            ray = raw[i_ray] if i_ray_tid is None else (raw[i_ray], raw[i_ray_tid])
            prev = self._prev
            if prev.get("fb_stall") and not (fv and fb == prev["fb"]):
                self.errors.append(f"cycle {self.cycle}: m_fb dropped tvalid or changed its payload "
                                   "before the transfer")
            if prev.get("ray_stall") and not (rv and ray == prev["ray"]):
                self.errors.append(f"cycle {self.cycle}: m_ray dropped tvalid or changed its payload "
                                   "before the transfer")
            if (fv or rv) and not busy:
                self.errors.append(f"cycle {self.cycle}: m_fb_tvalid={fv:d} m_ray_tvalid={rv:d} while idle")
            if fv and fr:
                self.fb_transfers += 1
                self.last_fb_cycle = self.cycle
            if bands is not None and busy:
                bands.cycle(self.cycle, not prev.get("busy"),
                            (int(ray, 2) >> xw) & y_mask if rv and rr else None, rv and not rr,
                            int(raw[i_addr], 2) if fv and fr else None, fv and not fr)
            if prev.get("busy") and not busy and not done:
                self.errors.append(f"cycle {self.cycle}: busy fell without done")
            if done:
                if prev.get("done"):
                    self.errors.append(f"cycle {self.cycle}: done high for more than one cycle")
                if busy:
                    self.errors.append(f"cycle {self.cycle}: done high while busy")
                self.done_cycles.append(self.cycle)
                if bands is not None:
                    bands.done()
                self.done_event.set()
            self._prev = {"fb_stall": fv and not fr, "fb": fb, "ray_stall": rv and not rr, "ray": ray,
                          "done": done, "busy": busy}

    def flush_coverage(self):
        """Move the per-cycle handshake counts into the coverage database."""
        for stream, bins in self.handshake_counts.items():
            for name, count in bins.items():
                if count and name in coverage.STREAM_BINS[stream]:
                    coverage.sample_handshake(stream, name, count)
                elif count:
                    self.log.info("%s: %d cycles in state %s (no coverage bin)", stream, count, name)
                bins[name] = 0

    def _dump(self, beats, golden, label: str) -> None:
        """Save the frame the unit wrote (by address; unwritten pixels 0) and the model's frame."""
        out = Path(self.cfg["out_dir"])
        hw = np.zeros(self.width * self.height, dtype=np.uint32)
        written = np.zeros(self.width * self.height, dtype=bool)
        for beat in beats:
            i = beat.addr - self.base
            if 0 <= i < hw.size:
                hw[i] = beat.data
                written[i] = True
        n = self.frames_run
        np.save(out / f"hw_frame_{n}.npy", hw.reshape(self.height, self.width))
        np.save(out / f"model_frame_{n}.npy", golden.frame.astype(np.uint32))
        meta = {"label": label, "writes": len(beats), "pixels_written": int(written.sum())}
        (out / f"frame_{n}.json").write_text(json.dumps(meta))

    def cycle_budget(self, rays: int) -> int:
        timing = self.tracer.timing
        rate = float(timing.rate_value)
        lat = timing.max_latency if timing.latency == "random" else int(timing.latency)
        return int(8 * (self.width * self.height + rays / rate) + 4 * (lat + 64) * self.height + 2000)

    async def pulse_start(self):
        self.dut.start.value = 1
        await RisingEdge(self.dut.clk)
        self.dut.start.value = 0

    def _set_eps(self, eps: int) -> None:
        if hasattr(self.dut, "eps"):
            self.dut.eps.value = eps

    def _begin(self, frame: np.ndarray, eps: int) -> dict:
        """Set up the tracer for ``frame``; the golden result and the counters now."""
        golden = golden_result(frame, self.params, eps)
        self.tracer.set_frame(frame)
        self.tracer.requests = []
        self.tracer.returned()
        self.done_event.clear()
        return {"golden": golden, "frame": frame, "eps": eps, "errors": len(self.errors),
                "transfers": self.fb_transfers, "dones": len(self.done_cycles),
                "rays": int(golden.traced.sum())}

    async def _await_done(self, ctx: dict, label: str) -> None:
        budget = self.cycle_budget(ctx["rays"])
        try:
            await with_timeout(self.done_event.wait(), budget * PERIOD_NS, "ns")
        except Exception as exc:
            if type(exc).__name__ != "SimTimeoutError":
                raise
            raise AssertionError(
                f"{label}: no done within {budget} cycles: {self.fb_transfers - ctx['transfers']} "
                f"writes, {len(self.tracer.requests)} requests of {ctx['rays']}, "
                f"{self.tracer.outstanding} colours outstanding") from None

    def _snapshot(self, ctx: dict) -> None:
        """Statistics, requests and returns of the frame, read in its ``done`` cycle."""
        ctx["done_cycle"] = self.done_cycles[-1]
        ctx["stats"] = {name: self.read(name) for name in self.stat_ports}
        ctx["requests"] = [(x, y) for _, x, y in self.tracer.requests]
        ctx["returned"] = self.tracer.returned()
        ctx["writes"] = self.fb_transfers - ctx["transfers"]
        ctx["dones_seen"] = len(self.done_cycles) - ctx["dones"]

    def _beats(self) -> list:
        beats = []
        while not self.fb_sink.empty():
            row = self.fb_sink.recv_nowait(compact=False)
            n = len(row.tdata)
            for i in range(n):
                beats.append(FbBeat(int(row.tdata[i]), int(row.tdest[i]), int(row.tuser[i]),
                                    int(i == n - 1)))
        return beats

    def _check(self, ctx: dict, beats: list, label: str) -> dict:
        """Compare one finished frame with the golden model; raise listing every discrepancy."""
        golden, requests = ctx["golden"], ctx["requests"]
        self.frames_run += 1
        if self.cfg.get("dump"):
            self._dump(beats, golden, label)
        errors = list(self.errors[ctx["errors"]:])
        errors += self.tracer.errors
        self.tracer.errors = []
        if ctx["writes"] != len(beats):
            errors.append(f"{ctx['writes']} writes transferred but {len(beats)} ended by tlast")
        errors += check_frame_buffer(beats, golden.frame, self.base)
        errors += check_rays(requests, golden.traced)
        errors += check_returns(ctx["returned"], requests)
        if ctx["dones_seen"] != 1:
            errors.append(f"done pulsed {ctx['dones_seen']} times for one frame")
        measured = ctx["done_cycle"] - ctx["start_cycle"]
        stat_errors, unchecked = check_stats(ctx["stats"], golden.accounting, measured)
        errors += stat_errors
        if hasattr(self.dut, "error") and self.read("error"):
            errors.append("the unit's sticky error output is set")
        if errors:
            raise AssertionError(f"{label}: {len(errors)} errors:\n  " + "\n  ".join(errors[:40]))
        if not self.step_y:     # segment coverage: the row unit's segments only
            for row in range(self.height):
                grid = row_grid(self.width, self.step, row, self.stagger).tolist()
                for _, _, outcome, depth in segment_outcomes(golden.traced[row], self.step, grid):
                    coverage.sample_segment(outcome, depth)
            coverage.sample_last_segment(self.width, self.step)
        else:
            self._sample_cells(ctx)
        self.flush_coverage()
        pixels = self.width * self.height
        self.log.info("%s: eps=%d %d cycles for %d pixels (%.2f per pixel), %d rays (%.1f%%)",
                      label, ctx["eps"], measured, pixels, measured / pixels, len(requests),
                      100.0 * len(requests) / pixels)
        return {"label": label, "eps": ctx["eps"], "cycles": measured, "pixels": pixels,
                "start_cycle": ctx["start_cycle"], "done_cycle": ctx["done_cycle"],
                "rays": len(requests), "stat": ctx["stats"], "unchecked_stats": unchecked}

    def _sample_cells(self, ctx: dict) -> None:
        """The ``refine2d`` coverage of a checked frame: its cells (from the rays the unit
        requested), the bands it wrote out and the stalls in its band switches."""
        requested = np.zeros((self.height, self.width), dtype=bool)
        for x, y in ctx["requests"]:
            requested[y, x] = True
        for *_, outcome, depth in cell_outcomes(ctx["frame"], self.params, ctx["eps"], requested):
            coverage.sample_cells("outcome", coverage.outcome_bin(outcome, depth))
        seen = self.bands.pop_frame()
        for band in seen.written:
            for position in self.bands.position(band):
                coverage.sample_cells("band", position)
            coverage.sample_cells("last_column", self.bands.last_column())
        for stall in sorted(seen.switch_stalls):
            coverage.sample_cells("band_switch", stall)

    async def _starts_while_busy(self) -> None:
        for _ in range(self.rng.randint(1, 3 * self.width)):
            await RisingEdge(self.dut.clk)
            if self.done_event.is_set():
                return
        await self.pulse_start()
        for _ in range(self.rng.randint(1, 10)):
            await RisingEdge(self.dut.clk)
            if not self.done_event.is_set():
                await self.pulse_start()

    async def run_frame(self, frame: np.ndarray, eps: int, *, label: str = "",
                        start_while_busy: bool = False, wait_idle: bool = True) -> dict:
        """Run one frame through the unit and check everything against the golden model.

        Returns a dictionary of measurements (cycles, rays, ...); raises
        AssertionError listing every discrepancy.
        """
        if wait_idle:
            while int(self.dut.busy.value):
                await RisingEdge(self.dut.clk)
        self._set_eps(eps)
        ctx = self._begin(frame, eps)
        await self.pulse_start()
        ctx["start_cycle"] = now_cycle()
        if start_while_busy:
            await self._starts_while_busy()
        await self._await_done(ctx, label)
        self._snapshot(ctx)
        for _ in range(8):  # nothing may follow done
            await RisingEdge(self.dut.clk)
        if self.last_fb_cycle > ctx["done_cycle"]:
            self.errors.append(f"a frame-buffer write at cycle {self.last_fb_cycle} after done "
                               f"at {ctx['done_cycle']}")
        return self._check(ctx, self._beats(), label)

    async def run_chained(self, frames: list, *, when) -> list[dict]:
        """Frames whose ``start`` comes at the previous frame's ``done``, checked like :meth:`run_frame`.

        ``when="done"``: ``start`` is held high from the cycle after the previous
        frame's start up to and including its ``done`` cycle: ignored while busy, and
        accepted in the ``done`` cycle, where ``busy`` is already low (docs/CONTRACT.md section 4).
        ``when="after_done"``: ``start`` is a one-cycle pulse in the cycle right after
        ``done``. Each such start must be accepted at once (``busy`` high in the next
        cycle) and every frame must be exact.

        Parameters
        ----------
        frames : list of (numpy.ndarray, int, str)
            Frame, eps and label of each frame.
        when : {"done", "after_done"} or sequence of them
            When each frame after the first starts (one entry per frame after the first,
            or one for all).
        """
        whens = [when] * (len(frames) - 1) if isinstance(when, str) else list(when)
        if len(whens) != len(frames) - 1 or any(w not in ("done", "after_done") for w in whens):
            raise ValueError(f"when = {when!r}; allowed: 'done', 'after_done', or one of them "
                             "per frame after the first")
        dut = self.dut
        while int(dut.busy.value):
            await RisingEdge(dut.clk)
        results = []
        self._set_eps(frames[0][1])
        ctx = self._begin(*frames[0][:2])
        await self.pulse_start()
        ctx["start_cycle"] = now_cycle()
        for i, (_, _, label) in enumerate(frames):
            last = i + 1 == len(frames)
            when = None if last else whens[i]
            if not last:
                self._set_eps(frames[i + 1][1])  # sampled only when a start is accepted
                if when == "done":
                    dut.start.value = 1
            await self._await_done(ctx, label)
            assert int(dut.done.value) == 1 and int(dut.busy.value) == 0, \
                f"{label}: not in the done cycle (done={dut.done.value}, busy={dut.busy.value})"
            self._snapshot(ctx)
            nxt = None if last else self._begin(*frames[i + 1][:2])
            if not last and when == "after_done":
                dut.start.value = 1
                await RisingEdge(dut.clk)
            dut.start.value = 0
            if nxt is not None:
                nxt["start_cycle"] = now_cycle()
            await RisingEdge(dut.clk)
            if nxt is not None:
                assert int(dut.busy.value) == 1, \
                    f"{frames[i + 1][2]}: the start at {when.replace('_', ' ')} was not accepted"
            results.append(self._check(ctx, self._beats(), label))
            ctx = nxt
        return results

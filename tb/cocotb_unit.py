"""cocotb tests of the interpolation unit (run inside the simulator by :mod:`tb.runner`).

The test configuration comes from the JSON file named by ``TB_CONFIG`` (written
by :func:`tb.runner.run_tests`): the unit's parameters, the generator's info
(``XW``, ``YW``), the frames to run (traced in advance or random rows), the
``eps`` values, the tracer timing and the stress patterns.

Every frame is checked against the golden model: the frame-buffer writes
(address, data, start of frame, end of line) bit-exact, every pixel once, in
raster order; the set of ray requests; the colours accepted; the statistics
ports; ``busy``/``done``; the AXI4-Stream hold rule on the outputs; and that no
output is X after reset.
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
from cocotb.triggers import Event, RisingEdge, Timer, with_timeout
from cocotbext.axi import AxiStreamBus, AxiStreamSink

from tb import coverage
from tb.frames import frame_source, load_frame
from tb.scoreboard import (FbBeat, check_frame_buffer, check_rays, check_returns, check_stats,
                           golden_result, segment_outcomes)
from tb.tracer_model import TracerModel, TracerTiming, pause_pattern

__all__ = ["FrameBufferBus", "UnitEnv", "load_config", "now_cycle"]

warnings.filterwarnings("ignore", category=DeprecationWarning, module=r"cocotbext\..*")

PERIOD_NS = 10
_DROP_01 = str.maketrans("", "", "01")
OUTPUTS = ("busy", "done", "m_ray_tvalid", "m_ray_tdata", "s_pix_tready", "m_fb_tvalid",
           "m_fb_tdata", "m_fb_tuser", "m_fb_tlast", "m_fb_addr")
EXTRA_OUTPUTS = ("error",)
"""Outputs beyond SPEC 4 that are checked when present (``error``: a return was dropped)."""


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


class UnitEnv:
    """Clock, reset, tracer model, frame-buffer sink and the per-cycle monitor."""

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
        self.xw, self.yw = int(cfg["info"]["XW"]), int(cfg["info"]["YW"])
        self.rng = random.Random(cfg.get("seed", 1))
        self.log = logging.getLogger("cocotb.tb")
        self.log.setLevel(logging.INFO)
        self.stat_ports = sorted(name for name in self._port_names() if name.startswith("stat_"))
        self.outputs = [n for n in OUTPUTS + EXTRA_OUTPUTS if hasattr(dut, n)] + self.stat_ports
        missing = [n for n in OUTPUTS if not hasattr(dut, n)]
        if missing:
            raise AssertionError(f"the unit lacks SPEC 4 ports {missing}")
        if self.eps_fixed is None and not hasattr(dut, "eps"):
            raise AssertionError("the unit was generated with an eps port but has no 'eps' input")
        if self.eps_fixed is not None and hasattr(dut, "eps"):
            raise AssertionError(f"the unit has an 'eps' port although eps is fixed at {self.eps_fixed}")
        blank = np.zeros((self.height, self.width), dtype=np.uint32)
        self.tracer = TracerModel(dut, blank, self.xw, self.yw,
                                  TracerTiming.from_dict(cfg.get("timing")),
                                  idle=cfg.get("idle", "none"), rng=self.rng, period_ns=PERIOD_NS)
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
        i_ray = index["m_ray_tdata"]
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
            ray = raw[i_ray]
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
            if prev.get("busy") and not busy and not done:
                self.errors.append(f"cycle {self.cycle}: busy fell without done")
            if done:
                if prev.get("done"):
                    self.errors.append(f"cycle {self.cycle}: done high for more than one cycle")
                if busy:
                    self.errors.append(f"cycle {self.cycle}: done high while busy")
                self.done_cycles.append(self.cycle)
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

    async def run_frame(self, frame: np.ndarray, eps: int, *, label: str = "",
                        start_while_busy: bool = False, wait_idle: bool = True) -> dict:
        """Run one frame through the unit and check everything against the golden model.

        Returns a dictionary of measurements (cycles, rays, ...); raises
        AssertionError listing every discrepancy.
        """
        dut = self.dut
        golden = golden_result(frame, self.step, eps, self.fill)
        self.tracer.set_frame(frame)
        self.tracer.requests = []
        self.tracer.returned()
        if hasattr(dut, "eps"):
            dut.eps.value = eps
        if wait_idle:
            while int(dut.busy.value):
                await RisingEdge(dut.clk)
        self.done_event.clear()
        errors_before = len(self.errors)
        transfers_before = self.fb_transfers
        dones_before = len(self.done_cycles)
        rays = int(golden.traced.sum())
        budget = self.cycle_budget(rays)
        await self.pulse_start()
        start_cycle = now_cycle()
        if start_while_busy:
            for _ in range(self.rng.randint(1, 3 * self.width)):
                await RisingEdge(dut.clk)
                if self.done_event.is_set():
                    break
            if not self.done_event.is_set():
                await self.pulse_start()
                for _ in range(self.rng.randint(1, 10)):
                    await RisingEdge(dut.clk)
                    if not self.done_event.is_set():
                        await self.pulse_start()
        try:
            await with_timeout(self.done_event.wait(), budget * PERIOD_NS, "ns")
        except Exception as exc:
            if type(exc).__name__ != "SimTimeoutError":
                raise
            raise AssertionError(
                f"{label}: no done within {budget} cycles: {self.fb_transfers - transfers_before} "
                f"writes, {len(self.tracer.requests)} requests of {rays}, "
                f"{self.tracer.outstanding} colours outstanding") from None
        done_cycle = self.done_cycles[-1]
        for _ in range(8):  # nothing may follow done
            await RisingEdge(dut.clk)
        stats = {name: self.read(name) for name in self.stat_ports}
        beats = []
        while not self.fb_sink.empty():
            row = self.fb_sink.recv_nowait(compact=False)
            n = len(row.tdata)
            for i in range(n):
                beats.append(FbBeat(int(row.tdata[i]), int(row.tdest[i]), int(row.tuser[i]), int(i == n - 1)))
        writes = self.fb_transfers - transfers_before
        requests = [(x, y) for _, x, y in self.tracer.requests]
        returned = self.tracer.returned()

        self.frames_run += 1
        if self.cfg.get("dump"):
            self._dump(beats, golden, label)

        errors = list(self.errors[errors_before:])
        errors += self.tracer.errors
        self.tracer.errors = []
        if writes != len(beats):
            errors.append(f"{writes} writes transferred but only {len(beats)} ended by tlast")
        errors += check_frame_buffer(beats, golden.frame, self.base)
        errors += check_rays(requests, golden.traced)
        errors += check_returns(returned, requests)
        dones = len(self.done_cycles) - dones_before
        if dones != 1:
            errors.append(f"done pulsed {dones} times for one frame")
        if self.last_fb_cycle > done_cycle:
            errors.append(f"a frame-buffer write at cycle {self.last_fb_cycle} after done at {done_cycle}")
        measured = done_cycle - start_cycle
        stat_errors, unchecked = check_stats(stats, golden.accounting, measured)
        errors += stat_errors
        if hasattr(dut, "error") and self.read("error"):
            errors.append("the unit's sticky error output is set")
        if errors:
            raise AssertionError(f"{label}: {len(errors)} errors:\n  " + "\n  ".join(errors[:40]))

        for row in range(self.height):
            for _, _, outcome, depth in segment_outcomes(golden.traced[row], self.step):
                coverage.sample_segment(outcome, depth)
        coverage.sample_last_segment(self.width, self.step)
        self.flush_coverage()
        result = {"label": label, "eps": eps, "cycles": measured, "pixels": self.width * self.height,
                  "rays": len(requests), "stat": stats, "unchecked_stats": unchecked}
        self.log.info("%s: eps=%d %d cycles for %d pixels (%.2f per pixel), %d rays (%.1f%%)",
                      label, eps, measured, self.width * self.height,
                      measured / (self.width * self.height), len(requests),
                      100.0 * len(requests) / (self.width * self.height))
        return result


_CFG = None


def _cfg() -> dict:
    global _CFG
    if _CFG is None:
        _CFG = load_config()
    return _CFG


def _frames(cfg: dict) -> list[tuple[str, np.ndarray]]:
    unit = cfg["unit"]
    out = []
    for i, spec in enumerate(cfg.get("frames", [{"source": "random"}])):
        if "path" in spec:
            frame = load_frame(spec["path"])
        else:
            frame = frame_source(spec["source"], unit["width"], unit["height"],
                                 seed=spec.get("seed", cfg.get("seed", 1) + i))
        out.append((spec.get("source", "?"), frame))
    return out


def _eps_values(cfg: dict) -> list[int]:
    fixed = cfg["unit"]["eps"]
    if fixed is not None:
        return [fixed]
    return list(cfg.get("eps_values", [16]))


def _record(cfg: dict, name: str, results: list[dict]) -> None:
    out = Path(cfg["out_dir"])
    coverage.export(out / "coverage.json")
    path = out / "measurements.json"
    data = json.loads(path.read_text()) if path.exists() else {}
    data[name] = results
    path.write_text(json.dumps(data, indent=1))


async def _env(dut, **override) -> UnitEnv:
    cfg = dict(_cfg())
    cfg.update(override)
    env = UnitEnv(dut, cfg)
    await env.start()
    return env


@cocotb.test()
async def test_outputs_defined(dut):
    """No output is X or Z at time zero (the Icarus fix) nor after reset, before any frame."""
    cfg = _cfg()
    dut.start.value = 0
    dut.rst.value = 1
    if hasattr(dut, "eps"):
        dut.eps.value = 0
    for name in ("m_ray_tready", "s_pix_tvalid", "s_pix_tdata", "s_pix_tuser", "m_fb_tready"):
        getattr(dut, name).value = 0
    await Timer(1, "ns")
    env_outputs = [n for n in OUTPUTS] + [h._name for h in dut if h._name.startswith("stat_")]
    bad = [f"{n}={getattr(dut, n).value}" for n in env_outputs if not getattr(dut, n).value.is_resolvable]
    assert not bad, f"outputs not 0/1 at time zero, before any clock edge: {bad}"
    env = UnitEnv(dut, cfg)
    await env.start()
    for _ in range(20):
        await RisingEdge(dut.clk)
        bad = env.unresolved_outputs()
        assert not bad, f"outputs not 0/1 after reset: {bad}"
    assert int(dut.busy.value) == 0, "busy after reset"
    assert int(dut.done.value) == 0, "done after reset"
    assert int(dut.m_fb_tvalid.value) == 0 and int(dut.m_ray_tvalid.value) == 0, "output valid while idle"
    assert not env.errors, env.errors


@cocotb.test()
async def test_frames(dut):
    """Each configured frame and eps value, one after the other, bit-exact against the model."""
    cfg = _cfg()
    env = await _env(dut)
    results = []
    for source, frame in _frames(cfg):
        for eps in _eps_values(cfg):
            results.append(await env.run_frame(frame, eps, label=f"{source} eps={eps}"))
    _record(cfg, "frames", results)


@cocotb.test()
async def test_back_to_back(dut):
    """Frames started in the cycle after ``done``, changing scene and eps each time."""
    cfg = _cfg()
    env = await _env(dut)
    frames = _frames(cfg)
    eps_values = _eps_values(cfg)
    results = []
    n = max(3, len(frames))
    for i in range(n):
        source, frame = frames[i % len(frames)]
        eps = eps_values[i % len(eps_values)]
        results.append(await env.run_frame(frame, eps, label=f"b2b {i} {source} eps={eps}",
                                           wait_idle=False))
    gaps = [b - a for a, b in zip(env.done_cycles, env.done_cycles[1:])]
    assert all(g > 0 for g in gaps), gaps
    _record(cfg, "back_to_back", results)


@cocotb.test()
async def test_start_while_busy(dut):
    """``start`` pulses while busy are ignored: one frame, one done, the same output."""
    cfg = _cfg()
    env = await _env(dut)
    source, frame = _frames(cfg)[0]
    eps = _eps_values(cfg)[-1]
    results = [await env.run_frame(frame, eps, label=f"start while busy {source}", start_while_busy=True)]
    results.append(await env.run_frame(frame, eps, label=f"after start while busy {source}"))
    assert results[0]["rays"] == results[1]["rays"]
    _record(cfg, "start_while_busy", results)


@cocotb.test()
async def test_reset_mid_frame(dut):
    """Reset at a random cycle mid-frame: idle with no stale output, then a clean frame."""
    cfg = _cfg()
    env = await _env(dut)
    frames = _frames(cfg)
    eps = _eps_values(cfg)[0]
    results = []
    for trial in range(3):
        source, frame = frames[trial % len(frames)]
        golden = golden_result(frame, env.step, eps, env.fill)
        env.tracer.set_frame(frame)
        if hasattr(dut, "eps"):
            dut.eps.value = eps
        await env.pulse_start()
        expected = env.width * env.height + int(golden.traced.sum())
        for _ in range(env.rng.randint(2, max(3, expected // 2))):
            await RisingEdge(dut.clk)
        await env.reset(cycles=env.rng.randint(1, 4))
        for _ in range(3 * env.width + 20):
            await RisingEdge(dut.clk)
            assert int(dut.busy.value) == 0, f"busy after reset (trial {trial})"
            assert int(dut.m_fb_tvalid.value) == 0, f"stale frame-buffer write after reset (trial {trial})"
            assert int(dut.m_ray_tvalid.value) == 0, f"stale ray request after reset (trial {trial})"
            assert int(dut.done.value) == 0, f"done after reset (trial {trial})"
        assert env.fb_sink.empty(), "frame-buffer writes after reset"
        env.tracer.requests = []
        results.append(await env.run_frame(frame, eps, label=f"after reset {trial} {source}"))
    _record(cfg, "reset_mid_frame", results)


STRESS = ("none", "cycle", "random")


@cocotb.test()
@cocotb.parametrize(idle=STRESS, backpressure=STRESS)
async def test_stress(dut, idle, backpressure):
    """Idle cycles on the input crossed with back-pressure on the frame-buffer output."""
    cfg = _cfg()
    env = await _env(dut, idle=idle, backpressure=backpressure)
    source, frame = _frames(cfg)[-1]
    eps = _eps_values(cfg)[len(_eps_values(cfg)) // 2]
    results = [await env.run_frame(frame, eps, label=f"stress idle={idle} bp={backpressure} {source}")]
    _record(cfg, f"stress_{idle}_{backpressure}", results)


TIMINGS = {
    "lat0_r1": {"latency": 0, "rate": "1"},
    "lat64_r1": {"latency": 64, "rate": "1"},
    "lat256_r1": {"latency": 256, "rate": "1"},
    "lat0_r1-2": {"latency": 0, "rate": "1/2"},
    "lat64_r1-2": {"latency": 64, "rate": "1/2"},
    "lat256_r1-2": {"latency": 256, "rate": "1/2"},
    "lat0_r1-8": {"latency": 0, "rate": "1/8"},
    "lat64_r1-8": {"latency": 64, "rate": "1/8"},
    "lat256_r1-8": {"latency": 256, "rate": "1/8"},
    "random_r1_reorder": {"latency": "random", "rate": "1", "reorder": True},
    "random_rrandom_reorder": {"latency": "random", "rate": "random", "reorder": True},
    "lat0_r1_reorder": {"latency": 0, "rate": "1", "reorder": True},
}
"""Tracer timings of :func:`test_tracer_timing` by name (rate ``1-2`` is 1/2)."""


@cocotb.test()
@cocotb.parametrize(timing=[cocotb.Param(value=name, name=name) for name in TIMINGS])
async def test_tracer_timing(dut, timing):
    """Tracer latency 0, 64, 256 and random, rate 1, 1/2, 1/8 and random, with reordering."""
    cfg = _cfg()
    name, timing = timing, TIMINGS[timing]
    env = await _env(dut, timing=timing)
    source, frame = _frames(cfg)[0]
    eps = _eps_values(cfg)[len(_eps_values(cfg)) // 2]
    result = await env.run_frame(frame, eps, label=f"timing {timing} {source}")
    result["timing"] = timing
    _record(cfg, f"timing_{name}", [result])

"""cocotb tests of the interpolation unit (run inside the simulator by :mod:`tb.runner`).

Each test builds a :class:`tb.env.TB` (clock, reset, tracer model, frame-buffer
sink, monitor, scoreboard) and runs frames through it. Every frame is checked
against the golden model: the frame-buffer writes (address, data, start of
frame, end of line) bit-exact, every pixel once, in raster order; the set of
ray requests; the colours accepted; the statistics ports; ``busy``/``done``;
the AXI4-Stream hold rule on the outputs; and that no output is X after reset.

The regression (:mod:`tb.regression_cases`) takes the list of tests from this
module: every function decorated with ``cocotb.test``.
"""

from __future__ import annotations

import json
from pathlib import Path

import cocotb
import numpy as np
from cocotb.triggers import RisingEdge, Timer

from tb import coverage
from tb.env import OUTPUTS, TB, load_config
from tb.frames import frame_source, load_frame, pixel_words, random_ids
from tb.scoreboard import golden_result

__all__ = []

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
        # a unit with id_bits: pixel words colour | id << 24 (the tracer's Embree IDs)
        if "ids_path" in spec:
            frame = pixel_words(frame, np.load(spec["ids_path"]))
        elif "ids_seed" in spec:
            frame = pixel_words(frame, random_ids(unit["width"], unit["height"], spec["ids_seed"]))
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


async def _env(dut, **override) -> TB:
    cfg = dict(_cfg())
    cfg.update(override)
    env = TB(dut, cfg)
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
    env = TB(dut, cfg)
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
    """Frames started at the previous ``done``, alternately by a start held through the
    ``done`` cycle (accepted there, busy being already low) and by a pulse in the cycle
    right after it, changing scene and eps each time; every frame exact, every start
    accepted at once."""
    cfg = _cfg()
    env = await _env(dut)
    frames = _frames(cfg)
    eps_values = _eps_values(cfg)
    n = max(3, len(frames))
    chain = []
    for i in range(n):
        source, frame = frames[i % len(frames)]
        eps = eps_values[i % len(eps_values)]
        chain.append((frame, eps, f"b2b {i} {source} eps={eps}"))
    whens = [("done", "after_done")[i % 2] for i in range(n - 1)]
    results = await env.run_chained(chain, when=whens)
    starts = [r["start_cycle"] for r in results[1:]]
    dones = [r["done_cycle"] for r in results[:-1]]
    lags = [0 if w == "done" else 1 for w in whens]
    assert starts == [d + lag for d, lag in zip(dones, lags)], (whens, dones, starts)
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
    """Reset at a random cycle mid-frame: idle with no stale output, then a clean frame.
    On a ``refine2d`` unit the second and third resets come a few cycles after a random
    number of ray requests (the first one, in its first cycles, hits its flag clear), so
    that they fall inside a band."""
    cfg = _cfg()
    env = await _env(dut)
    frames = _frames(cfg)
    eps = _eps_values(cfg)[0]
    results = []
    for trial in range(3):
        source, frame = frames[trial % len(frames)]
        golden = golden_result(frame, env.params, eps)
        env.tracer.set_frame(frame)
        if hasattr(dut, "eps"):
            dut.eps.value = eps
        await env.pulse_start()
        rays = int(golden.traced.sum())
        if env.step_y and trial:
            env.tracer.requests = []      # (the frame before left its requests there)
            wanted = env.rng.randint(1, rays)
            while len(env.tracer.requests) < wanted:
                await RisingEdge(dut.clk)
            delay = env.rng.randint(0, 3)
        else:
            delay = env.rng.randint(2, max(3, (env.width * env.height + rays) // 2))
        for _ in range(delay):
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

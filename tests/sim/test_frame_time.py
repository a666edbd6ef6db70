"""The frame-time model of both units (sim.frame_time) against co-simulation.

The model is checked within 5% on frames it was not fitted to (``sim.frame_time_fit`` fits
cornell 64x17, 128x17, 64x33 and spheres 128x17 at latencies 0 and 128): spheres 64x17 at
latency 32, in the Amaranth simulator at tracer rates 1, 1/5 and 1/20 for both units, and
the same frame co-simulated from the generated Verilog (cocotb) at rate 1/20 for both units,
in the simulator ``make sim`` uses: Icarus, or Verilator with ``SIM=verilator`` (a Verilator
build takes about 55 s of CPU per unit, over the budget of ``make test``; ``make bench-frame``
is the Verilator measurement). Each simulated frame is also checked bit-exact against the
golden model.
"""

import pytest

from hdl.cells.geometry import CellGeometry
from hdl.params import UnitParams
from sim.frame_time import CELLS_UNIT, ROW_UNIT, cells_geometry, frame_cycles
from sim.tracer_timing import rate_of

#: The two units: the paper's row unit (s = 5) and the 2D unit (s = 8, cells 8 x 8).
UNITS = {"row": {"step": 5}, "cells": {"step": 8, "step_y": 8}}
SCENE, WIDTH, HEIGHT, LATENCY = "spheres", 64, 17, 32
TOLERANCE = 0.05


@pytest.mark.parametrize("width, height, step, step_y", [
    (64, 17, 8, 8), (64, 9, 5, 8), (40, 6, 4, 3), (1024, 768, 5, 4), (13, 7, 4, 3), (9, 3, 2, 2)])
def test_cells_geometry_is_the_units(width, height, step, step_y):
    """Levels and the clear's length as the hardware's own geometry has them."""
    geo = cells_geometry(width, height, step, step_y)
    cells = CellGeometry(width, height, step, step_y)
    params = UnitParams(width=width, height=height, step=step, eps=8, fill="linear",
                        step_y=step_y)
    assert geo["levels"] == cells.levels
    assert geo["clear"] == cells.rows << params.xw
    assert geo["bands"] == len(range(0, height - 1, step_y))


def test_frame_cycles_bounds_and_errors():
    """The row unit is never faster than its frame-buffer writes or its tracer; the 2D unit
    writes every pixel after its tests, so it is slower at equal rays; more rays or a slower
    tracer never shorten a frame; bad parameters are refused by name."""
    w, h = 256, 33
    for rays in (1, 1000, 5000):
        for rate in (1.0, 0.2, 0.05):
            row = frame_cycles(w, h, rays, rate, 64)
            assert row >= max(w * h, rays / rate)
            cells = frame_cycles(w, h, rays, rate, 64, step=8, step_y=8)
            assert cells >= w * h + rays / rate and cells > row
            assert frame_cycles(w, h, rays, rate / 2, 64, step=8, step_y=8) > cells
            assert frame_cycles(w, h, rays + 100, rate, 64, step=8, step_y=8) > cells
    assert frame_cycles(w, h, 900, 1.0, 0, step=8, step_y=8, after_reset=False) == \
        frame_cycles(w, h, 900, 1.0, 0, step=8, step_y=8) - cells_geometry(w, h, 8, 8)["clear"]
    for kw, name in (({"rays": w * h + 1}, "rays"), ({"rate": 0.0}, "rate"),
                     ({"rate": 1.5}, "rate"), ({"latency": -1}, "latency"),
                     ({"step_y": 17}, "step_y")):
        args = {"width": w, "height": h, "rays": 10, "rate": 1.0, **kw}
        with pytest.raises(ValueError, match=name):
            frame_cycles(**args)
    with pytest.raises(TypeError, match="width"):
        frame_cycles(64.0, 8, 10, 1.0)


def _check(unit, measured, rays, rate):
    model = frame_cycles(WIDTH, HEIGHT, rays, float(rate_of(rate)), LATENCY, **UNITS[unit])
    error = model / measured - 1
    assert abs(error) <= TOLERANCE, (
        f"{unit} unit at rate {rate}: model {model} cycles, measured {measured} "
        f"({100 * error:+.1f}%; constants {ROW_UNIT if unit == 'row' else CELLS_UNIT})")


@pytest.mark.parametrize("rate", ["1", "1/5", "1/20"])
@pytest.mark.parametrize("unit", sorted(UNITS))
def test_model_against_amaranth(unit, rate, spheres_frame):
    from sim.cycle_bench import measure
    run = measure(WIDTH, HEIGHT, LATENCY, scene=SCENE, frame=spheres_frame, rate=rate,
                  **UNITS[unit])
    assert run["exact"]
    _check(unit, run["cycles"], run["rays"], rate)


@pytest.fixture(scope="module")
def spheres_frame():
    from sim.cycle_bench import scene_frame
    return scene_frame(SCENE, WIDTH, HEIGHT)


@pytest.mark.parametrize("unit", sorted(UNITS))
def test_model_against_cocotb(unit):
    """One frame per unit from the generated Verilog (cocotb, bit-exact against golden) at
    rate 1/20, in ``SIM`` (Icarus by default, ``SIM=verilator``)."""
    from tb.bench_frame import run_frame
    from tb.regression_cases import selected_sim
    from tb.runner import UnitConfig
    opts = dict(UNITS[unit])
    step = opts.pop("step")
    config = UnitConfig(WIDTH, HEIGHT, step, None, "linear", extra=opts)
    run = run_frame(config, SCENE, LATENCY, selected_sim(), 8, "1/20")
    assert run["exact"], run["message"]
    _check(unit, run["cycles"], run["rays"], "1/20")

"""The largest frame, W = 8192 (issue 7): widths and counters at their maximum.

Always run: the derived widths of a unit at W = H = 8192 hold every value they
must carry (coordinates, addresses with the largest base, ray and segment
counters), and the unit elaborates. With ``STABILITY_LONG=1``: a whole W = 8192
row in the Amaranth simulator and a W = 8192 frame co-simulated in Verilator
(no output X, frame bit-exact against the golden model); these take minutes.
"""

import os
import re
from pathlib import Path

import numpy as np
import pytest

from hdl import InterpUnit
from hdl.params import UnitParams

REPO = Path(__file__).resolve().parents[2]
LONG = os.environ.get("STABILITY_LONG") == "1"
long_only = pytest.mark.skipif(not LONG, reason="minutes long: set STABILITY_LONG=1")


def test_widths_hold_their_largest_values_at_8192():
    p = UnitParams(8192, 8192, 64, eps=None, fill="linear", base=2**32 - 1)
    W = H = 8192
    assert (p.xw, p.yw) == (13, 13)
    assert (1 << p.xw) >= W and (1 << p.yw) >= H
    assert p.coord_bytes_width == 32 and p.coord_width == 26
    assert (1 << p.addr_width) > p.base + W * H - 1               # the last address fits
    assert (1 << p.count_width) > W * H                          # rays <= W*H fit
    assert (1 << p.cycle_width) > 64 * W * H                      # a frame far slower than 1/clk
    assert (1 << p.nw) > 64 and (1 << p.kw) >= p.ngrid
    assert p.ngrid == 8192 // 64 + 1                              # 0, 64, ..., 8128, 8191
    assert p.lb_depth == p.rows << 13


def test_unit_elaborates_at_the_largest_frame():
    from amaranth.back import rtlil
    unit = InterpUnit(8192, 8192, 64, 8, "average")
    text = rtlil.convert(unit)
    widths = {m.group(2): int(m.group(1))
              for m in re.finditer(r"wire width (\d+) output \d+\s+\\(\w+)", text)}
    assert widths["m_fb_addr"] == unit.params.addr_width == 26
    assert widths["stat_rays"] == unit.params.count_width == 27
    assert widths["m_ray_tdata"] == 32


@long_only
def test_row_of_8192_in_the_amaranth_simulator():
    from sim.amaranth_frame import simulate_frame
    import golden
    W = 8192
    x = np.arange(W)
    ramp = ((x * 255) // (W - 1)).astype(np.uint32)
    frame = ((ramp << 16) | ((255 - ramp) << 8) | 128)[None, :].astype(np.uint32)
    frame[0, 4000:4003] = 0xFFFFFF                                 # a feature on the grid
    unit = InterpUnit(W, 1, 64, 8, "linear")
    run = simulate_frame(unit, frame, latency=(0, 4), seed=1)
    ref = golden.interpolate(frame, golden.Params(W, 1, 64, 8, "linear"))
    assert run.fb_writes == W and np.array_equal(run.frame, ref.frame)
    assert run.stats["stat_rays"] == ref.accounting.rays == len(run.requests)


@long_only
def test_frame_of_8192_cosimulated_in_verilator():
    from tb.runner import UnitConfig, build_unit, run_tests
    build = build_unit(UnitConfig(8192, 2, 64, 8, "linear"), "verilator")
    out = run_tests(build, {"frames": [{"source": "random", "seed": 5}], "eps_values": [8],
                            "timing": {}},
                    testcases=["test_outputs_defined", "test_frames"], run_name="run_stability")
    assert [o.name for o in out] == ["test_outputs_defined", "test_frames"]
    assert all(o.passed for o in out)

"""Frame time of either interpolation unit: cycles from start to done, as the hardware runs.

One function, :func:`frame_cycles`, gives the cycles of a frame of ``W x H`` pixels that
traces ``rays`` rays, with a tracer that takes ``rate`` rays per clock and answers after
``latency`` cycles, for the paper's row unit (``step_y = 0``) or the 2D unit (``step_y > 0``,
``hdl/cells/``). It imports nothing of the hardware, so the report and the benches can use it.
The constants are fitted to Amaranth co-simulation by ``python -m sim.frame_time_fit`` and live
in :data:`ROW_UNIT` and :data:`CELLS_UNIT` only; ``tests/sim/test_frame_time.py`` checks the
model within 5% against the Amaranth simulation at rates 1, 1/5 and 1/20 and against cocotb on
the generated Verilog at 1/20 (Icarus in ``make test``, Verilator with ``SIM=verilator``).

**Row unit.** It writes one frame-buffer pixel per clock and issues at most one ray per clock,
and the two streams overlap, so the frame is bound by the slower of them::

    cycles = max(W*H + out_start + out_per_width * W + out_per_latency * latency,
                 rays / rate + ray_tail + ray_per_width * W + ray_per_latency * latency)

The first branch (output-bound) carries the first rows' refinement round trips before the
first write in raster order; the second (tracer-bound) the drain after the last ray: its
return, the last rows' fills and their write-out. Valid at the default ``rows`` and
``pending`` (a unit with fewer PE entries than latency x refinement-ray rate is slower at
``rate = 1``; ``hdl/ARCHITECTURE.md``, "Measured cycles per frame").

**2D unit** as built today: per band, the grid rays of its new row are issued (``INIT``),
then level after level the cells are tested and filled (``TEST``) while the rays of the
failed ones go out, with a barrier that waits for every ray before the next level, then the
row pass and the write-out of the band (``OUT``, one pixel per clock). Only ``TEST`` and the
ray issue overlap; everything else runs one after the other::

    cycles = clear + W*H + serial_per_row_pass * W * (bands + 1) + serial_per_band * bands
             + grid_rays / rate
             + smooth_fill * max(0, W*H - smooth_rays * level_rays)
             + ((test_per_ray * level_rays)**overlap + issue**overlap) ** (1 / overlap)
             + waits * bands * (levels + 1) * latency
    level_rays = rays - grid_rays,   issue = level_rays / rate

``clear = R * 2**XW`` (the flag clear, ``R = min(step_y + 1, H)``) runs only on the first frame
after a reset (``after_reset``); ``grid_rays`` are the grid points of the band rows, which
every band asks for before its first test. The fill of the cells that pass at the first level,
the smooth part of the frame (the pixels less those that refinement claims, ``smooth_rays``
per ray), has nearly no rays to overlap with. The tests and fills of the deeper levels
(``test_per_ray`` per ray) and their ray issue overlap, but a level ends only when both have
(a barrier per level), and the levels differ, so together they take between the larger of
the two and their sum: the ``overlap``-norm, 1 (the sum) to infinity (the max), fitted.
``waits`` is the share of the ``bands * (levels + 1)`` barriers that wait a whole round trip,
``(waits_test_bound * tests + waits_issue_bound * issue) / (tests + issue)``: one share for the
levels the tests bind and one for those the tracer binds (both fitted; about 0.8 each at this
revision).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from contract import MAX_SIDE, MAX_STEP, check_fraction, check_int
from contract.limits import MAX_STEP_Y

__all__ = ["RowUnitCycles", "CellsUnitCycles", "ROW_UNIT", "CELLS_UNIT", "frame_cycles",
           "cells_geometry", "grid_points"]

#: The longest tracer latency the model is fitted for, cycles.
MAX_LATENCY = 4096


@dataclass(frozen=True)
class RowUnitCycles:
    """Constants of the row unit's branch formula (module docstring), cycles."""
    out_start: float
    out_per_width: float
    out_per_latency: float
    ray_tail: float
    ray_per_width: float
    ray_per_latency: float

    def cycles(self, width, height, rays, rate, latency):
        out = width * height + self.out_start + self.out_per_width * width \
            + self.out_per_latency * latency
        traced = rays / rate + self.ray_tail + self.ray_per_width * width \
            + self.ray_per_latency * latency
        return max(out, traced)


@dataclass(frozen=True)
class CellsUnitCycles:
    """Constants of the 2D unit's formula (module docstring), cycles."""
    serial_per_band: float
    serial_per_row_pass: float
    smooth_fill: float
    smooth_rays: float
    test_per_ray: float
    overlap: float
    waits_test_bound: float
    waits_issue_bound: float

    def cycles(self, width, height, rays, rate, latency, *, step, step_y, after_reset):
        geo = cells_geometry(width, height, step, step_y)
        grid_rays = min(rays, geo["grid_rays"])
        level_rays = rays - grid_rays
        pixels = width * height
        smooth = self.smooth_fill * max(0.0, pixels - self.smooth_rays * level_rays)
        tests, issue = self.test_per_ray * level_rays, level_rays / rate
        both = (tests**self.overlap + issue**self.overlap) ** (1 / self.overlap)
        waits = ((self.waits_test_bound * (smooth + tests) + self.waits_issue_bound * issue)
                 / (smooth + tests + issue)) if smooth + tests + issue > 0 \
            else self.waits_test_bound
        return ((geo["clear"] if after_reset else 0) + pixels
                + self.serial_per_row_pass * width * (geo["bands"] + 1)
                + self.serial_per_band * geo["bands"] + grid_rays / rate + smooth + both
                + waits * geo["bands"] * (geo["levels"] + 1) * latency)


#: The row unit at its default rows and pending (``python -m sim.frame_time_fit``).
ROW_UNIT = RowUnitCycles(out_start=97.399, out_per_width=3.163, out_per_latency=3.606,
                         ray_tail=20.002, ray_per_width=1.032, ray_per_latency=3.008)

#: The 2D unit of ``hdl/cells/`` (``python -m sim.frame_time_fit``); refit when its cycles
#: change.
CELLS_UNIT = CellsUnitCycles(serial_per_band=25.746, serial_per_row_pass=0.867,
                             smooth_fill=0.871, smooth_rays=1.808, test_per_ray=3.024,
                             overlap=3.632, waits_test_bound=0.78, waits_issue_bound=0.788)


def grid_points(n, step):
    """The grid of CONTRACT section 3 along a side of ``n``: ``0, s, 2s, ...`` and ``n - 1``."""
    pts = list(range(0, n, step))
    if pts[-1] != n - 1:
        pts.append(n - 1)
    return pts


def _depth(n):
    """Levels of the quadtree cut of a side of ``n`` pixels until it is 1 (the longer half)."""
    return 0 if n <= 1 else 1 + _depth(n - n // 2)


def cells_geometry(width, height, step, step_y):
    """The 2D unit's figures the model needs: ``bands``, ``levels`` (as
    ``hdl.cells.geometry.CellGeometry.levels``), ``grid_rays`` (grid points of the band rows)
    and ``clear`` (cycles of the flag clear, ``R * 2**XW``)."""
    gx, gy = grid_points(width, step), grid_points(height, step_y)
    sides_x = [b - a for a, b in zip(gx, gx[1:])] or [0]
    sides_y = [b - a for a, b in zip(gy, gy[1:])] or [0]
    levels = max(1, max(max(_depth(nx), _depth(ny)) for nx in sides_x for ny in sides_y))
    xw = max(1, (width - 1).bit_length())
    return {"bands": max(1, len(gy) - 1), "levels": levels, "grid_rays": len(gx) * len(gy),
            "clear": min(step_y + 1, height) << xw}


def frame_cycles(width, height, rays, rate, latency=0, *, step=5, step_y=0, after_reset=True,
                 row_unit=None, cells_unit=None):
    """Cycles from ``start`` to ``done`` of one frame (the module docstring gives the model).

    Parameters
    ----------
    width, height : int
        Frame size, 1..8192 each.
    rays : int
        Rays the frame traces, ``0..W*H``.
    rate : float
        Rays the tracer takes per clock, ``(0, 1]``.
    latency : int
        Tracer latency, cycles, 0..4096.
    step, step_y : int
        Generation options: the grid step and the 2D unit's cell height (0: the row unit).
    after_reset : bool
        The first frame after a reset (the 2D unit clears its flags first; no effect on the
        row unit).
    row_unit, cells_unit : RowUnitCycles, CellsUnitCycles or None
        Other constants (a fit); default :data:`ROW_UNIT`, :data:`CELLS_UNIT`.

    Returns
    -------
    int

    Raises
    ------
    TypeError, ValueError
        A parameter is of the wrong type or out of range (the message names it).
    """
    check_int("width", width, 1, MAX_SIDE)
    check_int("height", height, 1, MAX_SIDE)
    check_int("rays", rays, 0, width * height)
    check_int("latency", latency, 0, MAX_LATENCY)
    check_int("step", step, 1, MAX_STEP)
    check_int("step_y", step_y, 0, MAX_STEP_Y)
    rate = check_fraction("rate", rate, 0.0, 1.0)
    if rate == 0.0:
        raise ValueError("rate must be in (0, 1] rays per clock, got 0.0")
    if step_y:
        body = (cells_unit or CELLS_UNIT).cycles(width, height, rays, rate, latency, step=step,
                                                 step_y=step_y, after_reset=after_reset)
    else:
        body = (row_unit or ROW_UNIT).cycles(width, height, rays, rate, latency)
    return int(math.ceil(body))

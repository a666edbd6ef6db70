"""Estimated hardware frame time of the interpolation unit (CONTRACT 4).

The unit writes one frame-buffer pixel per clock and issues at most one ray
request per clock; with a tracer that accepts ``r`` rays per clock it takes

    cycles = max(W * H, ceil(rays / r)) + startup(W)

where ``startup(W) = c0 + c1 * W`` covers filling the pipeline and the
rows in flight before the first frame-buffer write and draining after the
last ray. :class:`CycleModel` holds ``c0``, ``c1``; the defaults were fitted
to Amaranth simulations of :class:`hdl.top.InterpUnit` (``sim.amaranth_frame``,
cornell, ``s = 5``, ``eps = 8``, linear, tracer latency 16 cycles, no
frame-buffer back-pressure) by :meth:`CycleModel.fit`:

======  =====  ====  ==========  ======
W x H   r      rays  simulated   model
======  =====  ====  ==========  ======
64x16   1      419   1342        1294
64x16   1/4    419   1819        1946
128x16  1      598   2602        2475
128x16  1/4    598   2692        2819
64x32   1      962   2374        2318
64x32   1/4    962   4142        4118
======  =====  ====  ==========  ======

so the model is within about 7% on these small frames, where the startup
term is a large share; at 512x512 it is under 1% of the frame.

The 2D adaptive step (``refine2d``, generation option ``step_y``, :mod:`hdl.cells`) is
not one pixel per clock: it writes ``W * H`` pixels in about
:data:`CELLS_CYCLES_PER_PIXEL` ``* W * H`` cycles, so for it the model is
``max(CELLS_CYCLES_PER_PIXEL * W * H, ceil(rays / r)) + startup(W)``.
:func:`simulate_cycles` runs such a simulation again, so the report can show
the model against fresh measurements.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

__all__ = ["CLOCK_HZ", "DEFAULT_TRACER_RATE", "CELLS_CYCLES_PER_PIXEL", "CycleModel",
           "pixel_cycles_of", "simulate_cycles"]

#: SaarCOR's clock (the paper): 90 MHz.
CLOCK_HZ: float = 90e6

#: Default tracer rate, rays accepted per clock. An assumption of the
#: report (not a figure of the paper): a SaarCOR-class tracer delivering
#: about 4.5 M rays/s at 90 MHz.
DEFAULT_TRACER_RATE: float = 0.05


#: Cycles per frame-buffer pixel of the refine2d unit (``hdl.cells``): the slope ``a`` of
#: ``cycles = a * W*H + c`` measured with ``python -m sim.cycle_bench --scene cornell
#: --sizes 1024x17 --latencies 0,128 --fill linear --step-y 8 --fit`` (s = 5, eps 8;
#: bit-exact runs: a = 2.434 at latency 0, 2.498 at 128; hdl/ARCHITECTURE.md, "The 2D
#: adaptive step").
CELLS_CYCLES_PER_PIXEL: float = 2.5


def pixel_cycles_of(method: str) -> float:
    """Cycles per frame-buffer pixel of the unit that runs ``method`` (1 for the row unit)."""
    return CELLS_CYCLES_PER_PIXEL if method == "refine2d" else 1.0


def _check_rate(rate: float) -> float:
    if isinstance(rate, bool) or not isinstance(rate, (int, float)) or math.isnan(rate):
        raise TypeError(f"tracer rate must be a real number in (0, 1], got {rate!r}")
    if not 0.0 < float(rate) <= 1.0:
        raise ValueError(f"tracer rate must be in (0, 1] rays per clock, got {rate!r}")
    return float(rate)


@dataclass(frozen=True)
class CycleModel:
    """``cycles = max(W*H, ceil(rays / r)) + c0 + c1 * W``.

    Parameters
    ----------
    c0 : float
        Constant startup cycles, ``>= 0``.
    c1 : float
        Startup cycles per pixel of row width, ``>= 0``.
    clock_hz : float
        Clock frequency (default 90 MHz).
    """

    c0: float = 113.5
    c1: float = 2.45
    clock_hz: float = CLOCK_HZ

    def __post_init__(self) -> None:
        for name in ("c0", "c1"):
            v = getattr(self, name)
            if not isinstance(v, (int, float)) or math.isnan(v) or v < 0:
                raise ValueError(f"{name} must be a real number >= 0, got {v!r}")
        if not isinstance(self.clock_hz, (int, float)) or not self.clock_hz > 0:
            raise ValueError(f"clock_hz must be > 0, got {self.clock_hz!r}")

    def cycles(self, width: int, height: int, rays: int, rate: float,
               pixel_cycles: float = 1.0) -> int:
        """Estimated cycles of one frame.

        Parameters
        ----------
        width, height : int
            Frame size, 1..8192 each.
        rays : int
            Rays the frame traces, ``0..W*H``.
        rate : float
            Rays the tracer accepts per clock, ``(0, 1]``.
        pixel_cycles : float
            Cycles per frame-buffer pixel of the unit, ``>= 1`` (:func:`pixel_cycles_of`).
        """
        if not isinstance(pixel_cycles, (int, float)) or not pixel_cycles >= 1:
            raise ValueError(f"pixel_cycles must be a real number >= 1, got {pixel_cycles!r}")
        for name, v in (("width", width), ("height", height)):
            if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or not 1 <= v <= 8192:
                raise ValueError(f"{name} must be an integer in 1..8192, got {v!r}")
        if not 0 <= int(rays) <= width * height:
            raise ValueError(f"rays must be in 0..W*H = 0..{width * height}, got {rays}")
        r = _check_rate(rate)
        body = max(math.ceil(pixel_cycles * width * height), math.ceil(int(rays) / r))
        return int(round(body + self.c0 + self.c1 * width))

    def seconds(self, width: int, height: int, rays: int, rate: float,
                pixel_cycles: float = 1.0) -> float:
        """Estimated frame time in seconds at :attr:`clock_hz`."""
        return self.cycles(width, height, rays, rate, pixel_cycles) / self.clock_hz

    @classmethod
    def fit(cls, runs: list, clock_hz: float = CLOCK_HZ) -> "CycleModel":
        """Fit ``c0``, ``c1`` (least squares, clipped at 0) to simulated runs.

        Parameters
        ----------
        runs : list of dict
            Each with ``width``, ``height``, ``rays``, ``rate`` and the
            simulated ``cycles``; at least one.
        """
        if not runs:
            raise ValueError("runs must hold at least one simulated run, got none")
        w = np.array([r["width"] for r in runs], dtype=np.float64)
        over = np.array([r["cycles"] - max(r["width"] * r["height"], math.ceil(r["rays"] / r["rate"]))
                         for r in runs], dtype=np.float64)
        if len(set(w.tolist())) < 2:
            return cls(max(0.0, float(over.mean())), 0.0, clock_hz)
        A = np.stack([np.ones_like(w), w], axis=1)
        (c0, c1), *_ = np.linalg.lstsq(A, over, rcond=None)
        return cls(max(0.0, float(c0)), max(0.0, float(c1)), clock_hz)


def simulate_cycles(frame: np.ndarray, step: int, eps: int, fill: str, rate: float,
                    latency: int = 16) -> dict:
    """Simulate one frame of the unit (Amaranth) and return its cycle count.

    Parameters
    ----------
    frame : numpy.ndarray of uint32, shape (H, W)
        The traced frame the simulated tracer answers from.
    step, eps, fill
        Generation parameters.
    rate : float
        Probability per clock that the tracer accepts a ray, ``(0, 1]``.
    latency : int
        Tracer latency in cycles.

    Returns
    -------
    dict
        ``width``, ``height``, ``rays``, ``rate``, ``latency``, ``cycles``
        (the unit's ``stat_cycles``), ``exact`` (frame and ray set equal
        the golden model's) and ``seconds`` (wall time of the simulation).
    """
    import golden
    from sim.amaranth_frame import simulate_frame
    from hdl.top import InterpUnit

    r = _check_rate(rate)
    h, w = frame.shape
    t0 = time.perf_counter()
    unit = InterpUnit(w, h, step, eps, fill)
    run = simulate_frame(unit, frame, latency=latency, ray_rate=r, reorder=False)
    ref = golden.interpolate(frame, golden.Params(width=w, height=h, step=step, eps=eps, fill=fill))
    return {"width": w, "height": h, "rays": int(run.stats["stat_rays"]), "rate": r,
            "latency": latency, "cycles": int(run.stats["stat_cycles"]),
            "exact": bool(np.array_equal(run.frame, ref.frame) and np.array_equal(run.traced, ref.traced)),
            "seconds": time.perf_counter() - t0}

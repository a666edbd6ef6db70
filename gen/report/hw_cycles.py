"""Estimated hardware frame time of a report row (CONTRACT 4).

The cycles of a frame come from the one frame-time model of both units,
:func:`sim.frame_time.frame_cycles`: the paper's row unit for every row but ``refine2d``
ones, which run on the 2D unit (``hdl/cells/``) with their cell height ``step_y``. That
model is fitted to and checked against co-simulation (``python -m sim.frame_time_fit``,
``tests/sim/test_frame_time.py``): the row unit takes the larger of its output-bound and its
tracer-bound time, the 2D unit the *sum* of its own serial phases (the flag clear, row
passes and the band write-out) and of the overlap of its tests with the ray issue. The
report assumes a tracer of :data:`DEFAULT_TRACER_RATE` rays per clock and
:data:`DEFAULT_TRACER_LATENCY` cycles of latency, a frame in a stream of frames (the 2D
unit's flag clear after a reset is left out), at SaarCOR's clock :data:`CLOCK_HZ`.
:func:`simulate_cycles` runs an Amaranth simulation again, so the report can show the
model against fresh measurements.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from sim.frame_time import frame_cycles

__all__ = ["CLOCK_HZ", "DEFAULT_TRACER_RATE", "DEFAULT_TRACER_LATENCY", "CycleModel",
           "unit_of_row", "CHECKED_UNITS", "unit_flags", "simulate_cycles"]

#: SaarCOR's clock (the paper): 90 MHz.
CLOCK_HZ: float = 90e6

#: Default tracer rate, rays accepted per clock. An assumption of the
#: report (not a figure of the paper): a SaarCOR-class tracer delivering
#: about 4.5 M rays/s at 90 MHz.
DEFAULT_TRACER_RATE: float = 0.05

#: Tracer latency the report assumes, cycles (an assumption, as the rate).
DEFAULT_TRACER_LATENCY: int = 128


def unit_of_row(row: dict) -> dict:
    """``step`` and ``step_y`` of the unit that runs a report row (``step_y = 0``: the row
    unit; a ``refine2d`` row: its cell height, :func:`gen.hw_builds.cell_height`)."""
    from gen.hw_builds import cell_height
    step_y = cell_height(row) if row.get("method") == "refine2d" else 0
    return {"step": int(row["step"]), "step_y": int(step_y)}


def _check_rate(rate: float) -> float:
    from contract import check_fraction
    rate = check_fraction("tracer rate", rate, 0.0, 1.0)
    if rate == 0.0:
        raise ValueError("tracer rate must be in (0, 1] rays per clock, got 0.0")
    return rate


@dataclass(frozen=True)
class CycleModel:
    """Frame cycles and seconds of :func:`sim.frame_time.frame_cycles` at a tracer latency
    and a clock.

    Parameters
    ----------
    latency : int
        Tracer latency, cycles (default :data:`DEFAULT_TRACER_LATENCY`).
    clock_hz : float
        Clock frequency (default 90 MHz).
    """

    latency: int = DEFAULT_TRACER_LATENCY
    clock_hz: float = CLOCK_HZ

    def __post_init__(self) -> None:
        if not isinstance(self.clock_hz, (int, float)) or not self.clock_hz > 0:
            raise ValueError(f"clock_hz must be > 0, got {self.clock_hz!r}")

    def cycles(self, width: int, height: int, rays: int, rate: float, *, step: int = 5,
               step_y: int = 0) -> int:
        """Estimated cycles of one frame (of a stream of frames) of the unit with ``step``
        and ``step_y`` (0: the row unit), ``rate`` rays per clock in ``(0, 1]``."""
        return frame_cycles(width, height, int(rays), _check_rate(rate), self.latency,
                            step=step, step_y=step_y, after_reset=False)

    def seconds(self, width: int, height: int, rays: int, rate: float, *, step: int = 5,
                step_y: int = 0) -> float:
        """Estimated frame time in seconds at :attr:`clock_hz`."""
        return self.cycles(width, height, rays, rate, step=step, step_y=step_y) / self.clock_hz

    def row_cycles(self, row: dict, width: int, height: int, rate: float) -> int:
        """Estimated cycles of a report row's frame on its unit (:func:`unit_of_row`)."""
        return self.cycles(width, height, row["rays"], rate, **unit_of_row(row))


#: The unit builds whose frame-time model the report checks against fresh simulation: the
#: paper's row unit, the lean row unit (``--tid-bits``: returns name their entry, the same
#: frames and cycles) and the 2D unit (``--step-y``), each with the step the report's
#: hardware entries use most (``name``, ``step``, generation options).
CHECKED_UNITS: tuple = (
    ("row unit", 5, {}),
    ("lean row unit", 5, {"tid_bits": 8}),
    ("2D unit", 8, {"step_y": 8}),
)


def unit_flags(options: dict) -> str:
    """The ``gen.verilog`` flags of generation options (``--tid-bits 8``), or ``-``."""
    return " ".join(f"--{k.replace('_', '-')} {v}" for k, v in sorted(options.items())) or "-"


def simulate_cycles(frame: np.ndarray, step: int, eps: int, fill: str, rate: float,
                    latency: int = 16, *, step_y: int = 0, tid_bits: int = 0) -> dict:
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
    step_y, tid_bits : int
        Generation options: the 2D unit's cell height (0: the row unit), the ray IDs' width
        (the lean row unit; 0: none).

    Returns
    -------
    dict
        ``width``, ``height``, ``rays``, ``rate``, ``latency``, ``step``, ``step_y``,
        ``tid_bits``, ``cycles`` (the unit's ``stat_cycles``), ``model_cycles``
        (:func:`sim.frame_time.frame_cycles` of the same frame), ``exact`` (frame and ray set
        equal the golden model's at the unit's parameters, ``UnitParams.golden_kwargs``) and
        ``seconds`` (wall time of the simulation). A rate ``1/N`` is played as a tracer
        ready one cycle in ``N``, any other as a probability per clock.
    """
    import golden
    from sim.amaranth_frame import simulate_frame
    from hdl.top import InterpUnit

    r = _check_rate(rate)
    h, w = frame.shape
    t0 = time.perf_counter()
    unit = InterpUnit(w, h, step, eps, fill, step_y=step_y, tid_bits=tid_bits)
    divisor = round(1 / r)
    fixed = math.isclose(r * divisor, 1.0) and divisor <= 1024
    run = simulate_frame(unit, frame, latency=latency, reorder=False,
                         ray_rate=("1" if divisor == 1 else f"1/{divisor}") if fixed else r)
    ref = golden.interpolate(frame, golden.Params(**unit.params.golden_kwargs()))
    rays = int(run.stats["stat_rays"])
    return {"width": w, "height": h, "rays": rays, "rate": r, "latency": latency,
            "step": step, "step_y": step_y, "tid_bits": tid_bits,
            "cycles": int(run.stats["stat_cycles"]),
            "model_cycles": frame_cycles(w, h, rays, r, latency, step=step, step_y=step_y),
            "exact": bool(np.array_equal(run.frame, ref.frame) and np.array_equal(run.traced, ref.traced)),
            "seconds": time.perf_counter() - t0}

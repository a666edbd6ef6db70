"""The bit-exact golden model of interpixel interpolation (CONTRACT section 3).

This package is the single definition of the algorithm; the hardware and
its testbenches are checked against it.

Examples
--------
>>> import numpy as np
>>> from golden import Params, interpolate
>>> frame = np.full((4, 9), 0x102030, dtype=np.uint32)
>>> result = interpolate(frame, Params(width=9, height=4, step=4, eps=8))
>>> result.accounting.rays          # only the grid 0, 4, 8 of each row
12
"""

from __future__ import annotations

# a Ctrl-C while `python -m` imports this package: one line, exit 130 (cmdline.starting)
from cmdline.starting import quiet_interrupt_while_starting

quiet_interrupt_while_starting()

import numpy as np

from .colour import fill_average, fill_linear, max_channel_diff, ok, pack, unpack
from .coherent import run_coherent
from .fixed import run_fixed
from .params import FILLS, MODES, Params
from .refine import depth_levels, grid_positions, refine_row, run_refine
from .refine2d import run_refine2d
from .result import Accounting, Result
from .trace_source import DuplicateTraceError, FrameSource, Trace
from .variable import next_step, run_variable

__all__ = [
    "Params",
    "FILLS",
    "MODES",
    "Result",
    "Accounting",
    "Trace",
    "FrameSource",
    "DuplicateTraceError",
    "pack",
    "unpack",
    "ok",
    "max_channel_diff",
    "fill_average",
    "fill_linear",
    "grid_positions",
    "depth_levels",
    "refine_row",
    "next_step",
    "run",
    "interpolate",
    "run_refine2d",
]

def _run_refine_mode(trace: Trace, params: Params) -> Result:
    """The ``refine`` mode: rows one after another with ``coherence``, else all at once."""
    return (run_coherent if params.coherence else run_refine)(trace, params)


_RUNNERS = {"refine": _run_refine_mode, "fixed": run_fixed, "variable": run_variable,
            "refine2d": run_refine2d}


def run(trace: Trace, params: Params) -> Result:
    """Run the algorithm ``params.mode`` with the trace callback ``trace``.

    Parameters
    ----------
    trace : Trace
        ``trace(xs, ys) -> colours`` (see :mod:`golden.trace_source`).
    params : Params
        The run's parameters.

    Returns
    -------
    Result
        Frame, ray set and accounting.

    Raises
    ------
    TypeError
        If ``params`` is not a :class:`Params`.
    """
    if not isinstance(params, Params):
        raise TypeError(f"params must be a golden.Params, got {type(params).__name__}")
    return _RUNNERS[params.mode](trace, params)


def interpolate(frame: object, params: Params, ids: object = None) -> Result:
    """Run on a frame traced in advance (through a :class:`FrameSource`).

    Parameters
    ----------
    frame : array_like of int, shape (H, W)
        Packed colours of every pixel; only the ray set is read.
    params : Params
        Parameters; ``width`` and ``height`` must match the frame.
    ids : array_like of int, shape (H, W), optional
        Per-pixel ID words (``0..0xFFFF``), needed when ``params.id_bits > 0``
        (``docs/METHODS.md`` section 4).

    Returns
    -------
    Result

    Raises
    ------
    ValueError
        If the frame's shape is not ``(params.height, params.width)``.
    """
    if not isinstance(params, Params):
        raise TypeError(f"params must be a golden.Params, got {type(params).__name__}")
    shape = np.shape(frame)
    if shape != (params.height, params.width):
        raise ValueError(
            f"frame shape {shape} does not match params (height, width) = "
            f"({params.height}, {params.width})"
        )
    if params.id_bits and ids is None:
        raise ValueError(f"id_bits = {params.id_bits} needs the per-pixel ids: "
                         f"interpolate(frame, params, ids=...)")
    return run(FrameSource(frame, ids), params)

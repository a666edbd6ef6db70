"""Turn a finished run (ray cache + OK segments) into a :class:`Result`."""

from __future__ import annotations

import numpy as np

from .pairs import pair_statistics
from .params import Params
from .result import Accounting, Result
from .segment_fill import segment_interiors
from .trace_state import TraceState

__all__ = ["assemble_result", "UNWRITTEN"]

#: Marks a pixel not written yet; not a valid 24-bit colour.
UNWRITTEN = np.uint32(0xFFFFFFFF)


def assemble_result(
    params: Params,
    state: TraceState,
    ok_row_offset: np.ndarray,
    ok_x0: np.ndarray,
    ok_x1: np.ndarray,
    ok_segments: int,
    failed_tests: int,
    depth_histogram: tuple[int, ...] | None = None,
    failed_depth_histogram: tuple[int, ...] | None = None,
    steps_per_row: tuple[int, ...] | None = None,
    filled: np.ndarray | None = None,
) -> Result:
    """Write the frame and compute the accounting.

    Traced pixels keep their traced colour; the interior pixels of every OK
    segment that were not traced get the segment's fill.

    Parameters
    ----------
    params : Params
        The run's parameters.
    state : TraceState
        The ray cache after the run.
    ok_row_offset, ok_x0, ok_x1 : numpy.ndarray of int64
        The OK segments (flat offset of their row, end pixels).
    ok_segments, failed_tests : int
        Test counts (see :class:`golden.result.Accounting`).
    depth_histogram, failed_depth_histogram, steps_per_row : tuple of int, optional
        Mode-specific accounting.
    filled : numpy.ndarray of uint32, optional
        Flat fill of every pixel not traced, made by the caller (``refine2d``,
        the compiled row walks; :data:`UNWRITTEN` where it wrote nothing), an
        array of the caller's that becomes the result's frame (the traced colours
        are written into it); then the ``ok_*`` segments are not used (pass ``None``).

    Returns
    -------
    Result

    Raises
    ------
    RuntimeError
        If a pixel is left unwritten (an internal error of the model).
    """
    W, H = params.width, params.height
    state.flush()
    if filled is not None:
        frame = filled                 # the caller's own array: finished in place
    else:
        frame = np.full(W * H, UNWRITTEN, dtype=np.uint32)
        index, values = segment_interiors(state.colours, ok_row_offset, ok_x0, ok_x1, params.fill)
        frame[index] = values
    # Traced pixels keep their traced colour, also inside a filled segment.
    np.copyto(frame, state.colours, where=state.traced)
    if (frame == UNWRITTEN).any():
        k = int(np.flatnonzero(frame == UNWRITTEN)[0])
        raise RuntimeError(f"internal error: pixel (x={k % W}, y={k // W}) was never written")
    rays = int(state.traced.sum())
    pairs, below, above = pair_statistics(state.colours, state.traced, W)
    accounting = Accounting(
        pixels=W * H,
        rays=rays,
        ray_fraction=rays / (W * H),
        ok_segments=int(ok_segments),
        failed_tests=int(failed_tests),
        pairs=pairs,
        pairs_below_1pct=below,
        pairs_above_25pct=above,
        share_below_1pct=below / pairs if pairs else None,
        share_above_25pct=above / pairs if pairs else None,
        depth_histogram=depth_histogram,
        failed_depth_histogram=failed_depth_histogram,
        steps_per_row=steps_per_row,
    )
    return Result(
        frame=frame.reshape(H, W),
        traced=state.traced.reshape(H, W).copy(),
        accounting=accounting,
        params=params,
    )

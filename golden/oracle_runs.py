"""Runs of ``fixed``, ``variable`` and ``refine`` with options from a frame known in advance.

When the trace callback is a :class:`~golden.trace_source.FrameSource`
(``TraceState.oracle``), these call the compiled scalar walks of
:mod:`golden.kernels` on the whole frame and then ask the source for exactly
the ray set, in one call. The result is the same as tracing on demand (the
tests run both paths against the scalar references).
"""

from __future__ import annotations

import numpy as np

from .assemble import UNWRITTEN, assemble_result
from .grid import depth_levels
from .kernels import coherent_kernel, walk_rows_kernel
from .params import Params
from .result import Result
from .row_walk import RowWalk
from .trace_state import TraceState

__all__ = ["oracle_walk", "oracle_coherent", "oracle_refine_result"]


def _frame(state: TraceState):
    W = state.width
    c = state.oracle_colours().reshape(-1, W)
    ids = state.oracle_ids()
    ids = np.zeros((1, 1), dtype=np.uint16) if ids is None else ids.reshape(-1, W)
    return c, ids, np.int64(state.id_mask)


def _segments(seg_x: np.ndarray, seg_n: np.ndarray):
    """Rows and x0 of the per-row segment lists ``seg_x[y, :seg_n[y]]``, row-major."""
    keep = np.arange(seg_x.shape[1])[None, :] < seg_n[:, None]
    rows = np.repeat(np.arange(seg_x.shape[0], dtype=np.int64), seg_n)
    return rows, seg_x[keep]


def oracle_walk(state: TraceState, params: Params, variable: bool) -> tuple[RowWalk, np.ndarray]:
    """The walk of every row (``variable``: with the step rule) and the steps used.

    Returns
    -------
    walk : RowWalk
    steps : numpy.ndarray of int64, shape (H,)
    """
    W, H = state.width, state.height
    c, ids, mask = _frame(state)
    traced = np.zeros((H, W), dtype=np.bool_)
    seg_x = np.zeros((H, W), dtype=np.int64)
    seg_n = np.zeros(H, dtype=np.int64)
    fails = np.zeros(H, dtype=np.int64)
    steps = np.full(H, params.step, dtype=np.int64)
    walk_rows_kernel(c, ids, mask, np.int64(params.eps), steps, bool(variable),
                     float(params.p_hi), float(params.p_lo), np.int64(params.s_min),
                     np.int64(params.s_max), traced, seg_x, seg_n, fails)
    state.request_mask(traced)
    rows, x0 = _segments(seg_x, seg_n)
    return RowWalk(rows * W, x0, x0 + steps[rows], seg_n, fails), steps


def oracle_coherent(state: TraceState, params: Params):
    """``refine`` (with ``params.coherence``: coherence across rows; ``params.stagger``)
    compiled: the flat filled frame (every pixel not traced: its OK segment's fill; the
    traced ones are written by :func:`golden.assemble.assemble_result`) and the depth
    histograms."""
    W, H = state.width, state.height
    c, ids, mask = _frame(state)
    levels = depth_levels(params.step)
    traced = np.zeros((H, W), dtype=np.bool_)
    filled = np.full((H, W), UNWRITTEN, dtype=np.uint32)
    ok_hist = np.zeros(levels + 1, dtype=np.int64)
    fail_hist = np.zeros(levels + 1, dtype=np.int64)
    coherent_kernel(c, ids, mask, np.int64(params.eps), np.int64(params.step),
                    bool(params.stagger), bool(params.coherence), traced, filled,
                    params.fill == "linear", ok_hist, fail_hist, params.test == "contrast")
    if ok_hist[levels] or fail_hist[levels]:  # pragma: no cover - segments are at most s long
        raise RuntimeError(f"internal error: a segment was tested at depth {levels}")
    state.request_mask(traced)
    return filled.ravel(), tuple(ok_hist[:levels].tolist()), tuple(fail_hist[:levels].tolist())


def oracle_refine_result(state: TraceState, params: Params) -> Result:
    """The :class:`~golden.result.Result` of :func:`oracle_coherent`."""
    filled, ok_hist, fail_hist = oracle_coherent(state, params)
    return assemble_result(
        params, state, None, None, None, ok_segments=sum(ok_hist),
        failed_tests=sum(fail_hist), depth_histogram=ok_hist, failed_depth_histogram=fail_hist,
        filled=filled,
    )

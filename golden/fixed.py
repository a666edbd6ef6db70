"""The ``fixed`` algorithm (the paper's Fig. 1).

Per row (CONTRACT section 3)::

    x = 0; trace x
    while x < W-1:
        xt = x + s
        if xt <= W-1:                       # skipflag = 1
            trace xt                        # traced once; later uses read the cache
            if ok(c[x], c[xt]): fill x < p < xt; x = xt; continue
        x = x + 1; trace x                  # failure, or no room left

A segment with ``xt - x <= 1`` (only when ``s = 1``) has no interior and is
never tested; both branches then lead to ``x + 1`` anyway. Traced pixels
inside a filled segment (an earlier ``xt`` whose test failed) keep their
traced colour.

The walk is inherently sequential along a row, but rows are independent, so
:func:`walk_rows` keeps one cursor per row and advances every unfinished row
by one loop iteration per step, with one trace call per iteration for all
rows. To make that one call, the pixel ``x + 1`` traced after a failure is
asked for together with the next iteration's ``xt`` (it is always needed:
it becomes the cursor), and a row with no room left traces its whole tail
``x..W-1`` at once (the loop would trace it pixel by pixel without testing).
The ray set is exactly the pseudo-code's.
"""

from __future__ import annotations

import numpy as np

from .assemble import assemble_result
from .params import Params
from .result import Result
from .trace_source import Trace
from .row_walk import RowWalk
from .trace_state import TraceState

__all__ = ["RowWalk", "walk_rows", "run_fixed"]


def _ranges(start: np.ndarray, stop: np.ndarray) -> np.ndarray:
    """Concatenate ``arange(start[k], stop[k])`` for every ``k``."""
    count = stop - start
    total = int(count.sum())
    first = np.cumsum(count) - count
    return np.arange(total, dtype=np.int64) - np.repeat(first - start, count)


def walk_rows(state: TraceState, rows: np.ndarray, steps: np.ndarray, eps: int) -> RowWalk:
    """Run the fixed-step walk on several rows at once, each with its step.

    (``variable`` mode walks one row at a time with the scalar
    :func:`golden.variable.walk_row`; both are checked against the scalar
    reference.)

    Parameters
    ----------
    state : TraceState
        The ray cache (rows already walked must not be walked again).
    rows : numpy.ndarray of int64
        Distinct row indices.
    steps : numpy.ndarray of int64
        Step of each row, ``>= 1``.
    eps : int
        Tolerance.

    Returns
    -------
    RowWalk
    """
    W = state.width
    rows = np.asarray(rows, dtype=np.int64)
    steps = np.asarray(steps, dtype=np.int64)
    off = rows * W
    x = np.zeros(rows.size, dtype=np.int64)
    ok_count = np.zeros(rows.size, dtype=np.int64)
    fail_count = np.zeros(rows.size, dtype=np.int64)
    seg_off: list[np.ndarray] = []
    seg_x0: list[np.ndarray] = []
    seg_x1: list[np.ndarray] = []
    last = W - 1
    active = np.flatnonzero(x < last)
    while active.size:
        xt = x[active] + steps[active]
        room = xt <= last
        walk = active[room]  # rows that trace xt (and test if s > 1)
        tail = active[~room]  # rows that step to the end one pixel at a time
        xw, xtw = x[walk], xt[room]
        req_y = [rows[walk], rows[walk]]
        req_x = [xw, xtw]
        if tail.size:
            req_y.append(np.repeat(rows[tail], W - x[tail]))
            req_x.append(_ranges(x[tail], np.full(tail.size, W)))
        state.request_missing(np.concatenate(req_y), np.concatenate(req_x))
        x[tail] = last

        testable = xtw - xw > 1
        good = np.zeros(walk.size, dtype=bool)
        if testable.any():
            t = np.flatnonzero(testable)
            ow = off[walk[t]]
            good[t] = state.test(ow + xw[t], ow + xtw[t], eps)
        failed = testable & ~good
        ok_count[walk[good]] += 1
        fail_count[walk[failed]] += 1
        if good.any():
            seg_off.append(off[walk[good]])
            seg_x0.append(xw[good])
            seg_x1.append(xtw[good])
        # OK: jump to xt. Failure: x + 1. Untestable (s = 1): xt == x + 1.
        x[walk] = np.where(good, xtw, xw + 1)
        active = walk[x[walk] < last]
    # The cursor of every row is now W - 1; after a failure it is not traced yet.
    state.request_missing(rows, x)

    def cat(parts: list[np.ndarray]) -> np.ndarray:
        return np.concatenate(parts) if parts else np.zeros(0, dtype=np.int64)

    return RowWalk(cat(seg_off), cat(seg_x0), cat(seg_x1), ok_count, fail_count)


def run_fixed(trace: Trace, params: Params) -> Result:
    """Run the ``fixed`` algorithm on a whole frame (all rows at once).

    Parameters
    ----------
    trace : Trace
        The trace callback.
    params : Params
        Parameters (``params.mode`` is not consulted).

    Returns
    -------
    Result
    """
    W, H = params.width, params.height
    state = TraceState(trace, W, H, params.id_bits)
    rows, steps = np.arange(H, dtype=np.int64), np.full(H, params.step, dtype=np.int64)
    if state.oracle is not None:
        from .oracle_runs import oracle_walk

        walk, _ = oracle_walk(state, params, variable=False)
    else:
        walk = walk_rows(state, rows, steps, params.eps)
    return assemble_result(
        params,
        state,
        walk.ok_row_offset,
        walk.ok_x0,
        walk.ok_x1,
        ok_segments=int(walk.ok_per_row.sum()),
        failed_tests=int(walk.failed_per_row.sum()),
    )

"""The ``variable`` algorithm (the paper's Fig. 2): ``fixed`` with a step per row.

Row 0 uses ``s = params.step``. After row ``y`` has been walked with step
``s_y`` (exactly as in :mod:`golden.fixed`)::

    mx  = max(1, (W - 1) // s_y)     # most OK segments a row can have
    pct = eff / mx                   # eff: OK segments of row y
    s_{y+1} = min(s_y + 1, s_max)    if pct >= p_hi
              max(s_y - 1, s_min)    if pct <  p_lo
              s_y                    otherwise

**This update rule is ours, not the paper's**: Fig. 2 has an "Update
skipmult" step driven by ``interp_percent = eff_interpl / mx_interpl`` but
the paper gives no rule. ``pct`` is the IEEE double quotient ``eff / mx``
(Python ``/``) compared with the double ``p_hi`` / ``p_lo``, so ``9 / 10 >=
0.9`` holds. The rule moves the step one unit per row and only towards
``s_min..s_max``; a ``step`` outside that range is not clamped, it drifts in.
A row walked with ``s_y = 1`` makes no test (no segment has an interior), so
``pct = 0``: with ``s_min = 1`` a step of 1 stays 1 unless ``p_hi = 0``.

Because each row's step depends on the previous row, rows are walked one
after another, and inside a row each loop iteration's request depends on the
previous test, so :func:`walk_row` is a scalar loop making one trace call per
iteration (at most two pixels: the cursor, if the previous test failed, and
``xt``; a tail with no room left is traced in one call). Nothing is traced
speculatively. It is the same walk as :func:`golden.fixed.walk_rows` (both
are checked against the scalar reference in the tests); given the steps,
rows are still independent.
"""

from __future__ import annotations

import numpy as np

from .assemble import assemble_result
from .colour import _ok_int
from .params import Params
from .result import Result
from .trace_source import Trace
from .trace_state import TraceState

__all__ = ["next_step", "walk_row", "run_variable"]


def next_step(step: int, eff: int, params: Params) -> int:
    """The step of the next row (the update rule above, which is ours).

    Parameters
    ----------
    step : int
        ``s_y``, the step row ``y`` was walked with.
    eff : int
        Number of OK segments of row ``y``.
    params : Params
        Supplies ``width``, ``p_hi``, ``p_lo``, ``s_min`` and ``s_max``.

    Returns
    -------
    int
        ``s_{y+1}``.
    """
    mx = max(1, (params.width - 1) // step)
    pct = eff / mx
    if pct >= params.p_hi:
        return min(step + 1, params.s_max)
    if pct < params.p_lo:
        return max(step - 1, params.s_min)
    return step


def walk_row(state: TraceState, y: int, step: int, eps: int) -> tuple[list[int], list[int], int]:
    """Walk row ``y`` with the fixed-step loop (see :mod:`golden.fixed`).

    Parameters
    ----------
    state : TraceState
        The ray cache; row ``y`` must not have been walked.
    y, step, eps : int
        Row, its step ``s_y >= 1`` and the tolerance.

    Returns
    -------
    ok_x0, ok_x1 : list of int
        End pixels of the row's OK (filled) segments.
    failed : int
        Failed tests of the row.
    """
    W = state.width
    last = W - 1
    known: dict[int, int] = {}  # colours of the row's traced pixels

    def trace(xs: list[int]) -> None:
        for x, c in zip(xs, state.request_few(y, xs)):
            known[x] = c

    ok_x0: list[int] = []
    ok_x1: list[int] = []
    failed = 0
    x = 0
    while x < last:
        xt = x + step
        if xt > last:  # no room left: the loop traces x..W-1 one by one
            state.request_missing(np.full(W - x, y, dtype=np.int64), np.arange(x, W, dtype=np.int64))
            x = last
            break
        need = [p for p in (x, xt) if p not in known]
        if need:
            trace(need)
        if xt - x > 1:  # a segment without interior is never tested
            if _ok_int(known[x], known[xt], eps) and (
                    not state.id_bits or not (int(state.ids[y * W + x] ^ state.ids[y * W + xt]) & state.id_mask)):
                ok_x0.append(x)
                ok_x1.append(xt)
                x = xt
                continue
            failed += 1
        x += 1
    if x not in known and not state.traced[y * W + x]:  # the cursor W - 1 after a failure
        trace([x])
    return ok_x0, ok_x1, failed


def run_variable(trace: Trace, params: Params) -> Result:
    """Run the ``variable`` algorithm on a whole frame, row after row.

    With an :attr:`~golden.trace_state.TraceState.oracle` (a frame known in
    advance) the compiled walk :func:`golden.oracle_runs.oracle_walk` runs
    every row and the step rule; otherwise row after row with
    :func:`walk_row`. Both give the same result (tested).

    Parameters
    ----------
    trace : Trace
        The trace callback.
    params : Params
        Parameters (``params.mode`` is not consulted).

    Returns
    -------
    Result
        With ``steps_per_row`` set.
    """
    W, H = params.width, params.height
    state = TraceState(trace, W, H, params.id_bits)
    if state.oracle is not None:
        return _run_variable_oracle(state, params)
    step = params.step
    steps: list[int] = []
    ok_y: list[int] = []
    ok_x0: list[int] = []
    ok_x1: list[int] = []
    failed = 0
    for y in range(H):
        steps.append(step)
        x0s, x1s, row_failed = walk_row(state, y, step, params.eps)
        ok_y.extend([y] * len(x0s))
        ok_x0.extend(x0s)
        ok_x1.extend(x1s)
        failed += row_failed
        step = next_step(step, len(x0s), params)
    return assemble_result(
        params,
        state,
        np.array(ok_y, dtype=np.int64) * W,
        np.array(ok_x0, dtype=np.int64),
        np.array(ok_x1, dtype=np.int64),
        ok_segments=len(ok_x0),
        failed_tests=failed,
        steps_per_row=tuple(steps),
    )


def _run_variable_oracle(state: TraceState, params: Params) -> Result:
    """``variable`` from a frame known in advance (see :func:`run_variable`)."""
    from .oracle_runs import oracle_walk

    walk, steps = oracle_walk(state, params, variable=True)
    return assemble_result(
        params, state, walk.ok_row_offset, walk.ok_x0, walk.ok_x1,
        ok_segments=int(walk.ok_per_row.sum()), failed_tests=int(walk.failed_per_row.sum()),
        steps_per_row=tuple(int(v) for v in steps),
    )

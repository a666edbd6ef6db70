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
after another (``W`` loop iterations at most per row, each one trace call);
given the steps, rows are still independent.
"""

from __future__ import annotations

import numpy as np

from .assemble import assemble_result
from .fixed import walk_rows
from .params import Params
from .result import Result
from .trace_source import Trace
from .trace_state import TraceState

__all__ = ["next_step", "run_variable"]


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


def run_variable(trace: Trace, params: Params) -> Result:
    """Run the ``variable`` algorithm on a whole frame, row after row.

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
    state = TraceState(trace, W, H)
    step = params.step
    steps: list[int] = []
    ok_parts, fail_total = [], 0
    for y in range(H):
        steps.append(step)
        walk = walk_rows(state, np.array([y], dtype=np.int64), np.array([step], dtype=np.int64), params.eps)
        eff = int(walk.ok_per_row[0])
        fail_total += int(walk.failed_per_row[0])
        ok_parts.append((walk.ok_row_offset, walk.ok_x0, walk.ok_x1))
        step = next_step(step, eff, params)
    ok_off, ok_x0, ok_x1 = (np.concatenate(p) for p in zip(*ok_parts))
    return assemble_result(
        params,
        state,
        ok_off,
        ok_x0,
        ok_x1,
        ok_segments=int(ok_off.size),
        failed_tests=fail_total,
        steps_per_row=tuple(steps),
    )

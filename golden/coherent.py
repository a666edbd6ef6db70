"""Coherence across rows: ``refine`` whose grid inherits the failures of the row above.

With ``Params.coherence = 1`` (``docs/METHODS.md`` section 3), row ``y``
starts from the positions::

    P_y = row_grid(W, s, y, stagger)  |  F_{y-1}          (F_{-1} = {})

where ``F_{y-1}`` holds both end pixels of every failed test of row ``y-1``
(at every depth). Every pixel of ``P_y`` is traced, and ``process(x0, x1)``
of CONTRACT section 3 runs on each pair of neighbours of ``P_y``. So a segment
whose neighbour in the row above failed is cut where that failure was, even
when its own ends agree: thin features and edges that run across rows are
followed down. Row ``y`` depends on row ``y - 1``, so rows are run one after
another; inside a row the refinement is breadth first as in
:mod:`golden.refine`.
"""

from __future__ import annotations

import numpy as np

from .assemble import assemble_result
from .params import Params
from .refine import SegmentRun, depth_levels, refine_segments, row_grid
from .result import Result
from .trace_source import Trace
from .trace_state import TraceState

__all__ = ["run_coherent"]


def run_coherent(trace: Trace, params: Params) -> Result:
    """Run ``refine`` with coherence across rows (and ``stagger`` if set).

    Parameters
    ----------
    trace : Trace
        The trace callback.
    params : Params
        Parameters, ``coherence = 1``.

    Returns
    -------
    Result
        With ``depth_histogram`` and ``failed_depth_histogram`` set.
    """
    W, H, s, eps = params.width, params.height, params.step, params.eps
    state = TraceState(trace, W, H, params.id_bits, params.test)
    if state.oracle is not None:
        from .oracle_runs import oracle_refine_result

        return oracle_refine_result(state, params)
    run = SegmentRun(depth_levels(s))
    inherited = np.zeros(0, dtype=np.int64)
    grids = {}
    for y in range(H):
        key = ((s // 2 + 1) * y) % s if params.stagger else 0
        grid = grids.get(key)
        if grid is None:
            grid = grids[key] = row_grid(W, s, y, params.stagger)
        pos = np.union1d(grid, inherited) if inherited.size else grid
        row = np.full(pos.size, y, dtype=np.int64)
        state.request(row, pos)
        before = len(run.fail_parts)
        refine_segments(state, row[1:], pos[:-1], pos[1:], eps, run, keep_failed=True)
        fails = run.fail_parts[before:]
        inherited = (np.concatenate([np.concatenate([p[1], p[2]]) for p in fails])
                     if fails else np.zeros(0, dtype=np.int64))
    ok_off, ok_x0, ok_x1 = run.ok_arrays()
    return assemble_result(
        params, state, ok_off, ok_x0, ok_x1,
        ok_segments=sum(run.ok_hist), failed_tests=sum(run.fail_hist),
        depth_histogram=tuple(run.ok_hist), failed_depth_histogram=tuple(run.fail_hist),
    )

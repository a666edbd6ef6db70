"""The ``refine`` algorithm: the paper's hardware algorithm (Fig. 3-4).

Per row (CONTRACT section 3)::

    grid = [0, s, 2s, ..., k*s] (all k*s <= W-1), plus W-1 if not already there
    trace every grid pixel
    for each neighbouring pair (x0, x1) of grid:  process(x0, x1)

    process(x0, x1):
        if x1 - x0 <= 1:            return            # no interior, no test
        if ok(c[x0], c[x1]):        fill x0 < x < x1 ; return
        m = (x0 + x1) // 2
        trace m
        process(x0, m); process(m, x1)

The recursion is run breadth first over the whole frame: level ``d`` holds
every depth-``d`` segment of every row, tested together; the centre pixels
of all failed segments of the level are traced in one callback call. So a
frame costs at most ``1 + (s - 1).bit_length()`` trace calls. The segments of
one level are disjoint and their interiors untraced, so no pixel is asked
twice. The order of evaluation does not change the result (the recursion's
branches touch disjoint pixels).
"""

from __future__ import annotations

import numpy as np

from .assemble import assemble_result
from .grid import depth_levels, grid_positions
from .params import Params
from .result import Accounting, Result
from .trace_source import FrameSource, Trace
from .trace_state import TraceState

__all__ = ["grid_positions", "row_grid", "depth_levels", "SegmentRun", "refine_segments",
           "run_refine", "refine_row"]


def row_grid(width: int, step: int, y: int, stagger: int) -> np.ndarray:
    """The grid of row ``y``: :func:`grid_positions`, shifted when ``stagger`` is 1.

    With ``stagger = 1`` and ``o = ((s // 2 + 1) * y) mod s`` the grid is
    ``{0} | {o + k*s <= W-1} | {W-1}`` (``docs/METHODS.md`` section 3).
    """
    if not stagger:
        return grid_positions(width, step)
    o = ((step // 2 + 1) * y) % step
    if o == 0:
        return grid_positions(width, step)
    pos = np.arange(o, width, step, dtype=np.int64)
    grid = np.concatenate([[0], pos])
    if grid[-1] != width - 1:
        grid = np.append(grid, np.int64(width - 1))
    return grid


class SegmentRun:
    """Outcome of :func:`refine_segments`: OK segments, histograms, failed tests."""

    def __init__(self, levels: int) -> None:
        self.ok_hist = [0] * levels
        self.fail_hist = [0] * levels
        self.ok_parts: list[tuple[np.ndarray, np.ndarray, np.ndarray]] = []
        self.fail_parts: list[tuple[np.ndarray, np.ndarray, np.ndarray]] = []

    def ok_arrays(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Concatenated ``(row_offset, x0, x1)`` of the OK segments."""
        if self.ok_parts:
            return tuple(np.concatenate(p) for p in zip(*self.ok_parts))
        empty = np.zeros(0, dtype=np.int64)
        return empty, empty, empty


def refine_segments(state: TraceState, y: np.ndarray, x0: np.ndarray, x1: np.ndarray, eps: int,
                    out: SegmentRun, keep_failed: bool = False) -> SegmentRun:
    """Run ``process(x0, x1)`` breadth first on segments of any rows (ends traced).

    Level ``d`` tests every depth-``d`` segment together; the centres of the
    failed ones are traced in one call. Segments with ``x1 - x0 <= 1`` are
    dropped untested. With ``keep_failed`` the failed tests ``(row offset,
    x0, x1)`` are kept in ``out.fail_parts``.
    """
    W = state.width
    inner = x1 - x0 > 1
    y, x0, x1 = y[inner], x0[inner], x1[inner]
    levels = len(out.ok_hist)
    depth = 0
    while y.size:
        if depth >= levels:  # pragma: no cover - excluded by depth_levels()
            raise RuntimeError(f"internal error: segment tested at depth {depth} >= {levels}")
        off = y * W
        good = state.test(off + x0, off + x1, eps)
        n_good = int(np.count_nonzero(good))
        out.ok_hist[depth] += n_good
        out.fail_hist[depth] += int(good.size - n_good)
        if n_good:
            out.ok_parts.append((off[good], x0[good], x1[good]))
        if n_good == good.size:
            break
        bad = ~good
        y, x0, x1 = y[bad], x0[bad], x1[bad]
        if keep_failed:
            out.fail_parts.append((y, x0, x1))
        mid = (x0 + x1) // 2
        state.request(y, mid)
        left = mid - x0 > 1
        right = x1 - mid > 1
        y = np.concatenate([y[left], y[right]])
        x0, x1 = np.concatenate([x0[left], mid[right]]), np.concatenate([mid[left], x1[right]])
        depth += 1
    return out


def run_refine(trace: Trace, params: Params) -> Result:
    """Run the ``refine`` algorithm on a whole frame, all rows at once (``coherence = 1``,
    rows one after another, is :func:`golden.coherent.run_coherent`, which
    :func:`golden.run` chooses for it).

    From a :class:`~golden.trace_source.FrameSource`, ``refine`` with an option
    beyond the paper (``id_bits``, ``stagger``, the contrast test) runs the
    compiled row walk :func:`golden.oracle_runs.oracle_coherent` (coherence
    off; the same ray set, frame and accounting, tested); the paper's own
    ``refine`` keeps this level walk, the plain definition the benchmark
    measures every mode against.

    Parameters
    ----------
    trace : Trace
        The trace callback.
    params : Params
        Parameters (``params.mode`` and ``params.coherence`` are not consulted).

    Returns
    -------
    Result
        With ``depth_histogram`` and ``failed_depth_histogram`` set.
    """
    W, H, s, eps = params.width, params.height, params.step, params.eps
    state = TraceState(trace, W, H, params.id_bits, params.test)
    if state.oracle is not None and (params.id_bits or params.stagger or params.test != "abs"):
        from .oracle_runs import oracle_refine_result

        return oracle_refine_result(state, params)   # compiled; the paper's refine stays here
    if params.stagger:
        grids = [row_grid(W, s, y, 1) for y in range(H)]
        sizes = np.array([g.size for g in grids], dtype=np.int64)
        gy = np.repeat(np.arange(H, dtype=np.int64), sizes)
        gx = np.concatenate(grids)
        same_row = gy[1:] == gy[:-1]
        y, x0, x1 = gy[:-1][same_row], gx[:-1][same_row], gx[1:][same_row]
    else:
        grid = grid_positions(W, s)
        gy, gx = np.repeat(np.arange(H, dtype=np.int64), grid.size), np.tile(grid, H)
        y = np.repeat(np.arange(H, dtype=np.int64), grid.size - 1)
        x0, x1 = np.tile(grid[:-1], H), np.tile(grid[1:], H)
    state.request(gy, gx)
    run = refine_segments(state, y, x0, x1, eps, SegmentRun(depth_levels(s)))
    ok_off, ok_x0, ok_x1 = run.ok_arrays()
    return assemble_result(
        params,
        state,
        ok_off,
        ok_x0,
        ok_x1,
        ok_segments=sum(run.ok_hist),
        failed_tests=sum(run.fail_hist),
        depth_histogram=tuple(run.ok_hist),
        failed_depth_histogram=tuple(run.fail_hist),
    )


def refine_row(
    colours_row: object, step: int, eps: int, fill: str
) -> tuple[np.ndarray, np.ndarray, Accounting]:
    """Run ``refine`` on one fully traced row.

    The row is given in full, but only the pixels the algorithm traces are
    read (through a :class:`~golden.trace_source.FrameSource`), so the result
    is what the hardware must produce for that row.

    Parameters
    ----------
    colours_row : array_like of int, shape (W,)
        Packed colours of every pixel of the row, ``1 <= W <= 8192``.
    step, eps : int
        Step ``s`` (1..64) and tolerance (0..256).
    fill : {'average', 'linear'}
        The fill rule.

    Returns
    -------
    row_out : numpy.ndarray of uint32, shape (W,)
        The interpolated row.
    traced_mask : numpy.ndarray of bool, shape (W,)
        The pixels traced.
    stats : Accounting
        The row's accounting (``depth_histogram`` included).
    """
    row = np.asarray(colours_row)
    if row.ndim != 1:
        raise ValueError(f"colours_row must be 1-D, got shape {row.shape}")
    params = Params(width=row.size, height=1, step=step, eps=eps, fill=fill, mode="refine")
    result = run_refine(FrameSource(row[None, :]), params)
    return result.frame[0], result.traced[0], result.accounting

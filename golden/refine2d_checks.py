"""``refine2d`` with checks of what the grid skipped: ``probe`` and ``recheck`` (``docs/METHODS.md`` section 6).

* ``probe = k`` (1..6): a cell of depth ``< k`` that passes its corner test
  also traces its centre and stays OK only if the centre agrees with the
  cell's fill (every channel within ``eps``, same ID bits). A feature that
  falls between the corners but covers the centre is found at one ray per
  probed cell; when it is found the centre is the cell's cut point, so the
  ray is not wasted.
* ``recheck = 1``: a cell is OK only if *every* traced pixel of its closed
  area (the probes and the cut points its neighbours traced on its edges)
  agrees with its fill. Where a neighbour's refinement has found a thin line
  crossing the shared edge, the cell fails and follows the line: a feature
  found once is followed along its length with no extra probe.

The run is the least fixpoint of the definition: passes over the grid cells
(:func:`golden.check_kernels.checked2d_pass`) repeat until one traces nothing
new (after the first, a pass walks only the grid cells holding a pixel traced
since, and a last full pass that traces nothing collects the OK cells); the
traced set only grows, and a cell that fails stays failed, so the result does
not depend on the order the cells are visited in. From any trace callback but
a frame source every pass asks for the pixels it found missing in one call
(:func:`checked_cells_by_passes`). From a
:class:`~golden.trace_source.FrameSource` the walks read the frame directly,
the same fixpoint is reached with a queue of grid cells
(:func:`golden.check_fixpoint.checked2d_fixpoint`: each walked once, and again
only when a pixel marked since changes one of its OK cells' verdicts) and the
source is asked for the ray set once.
"""

from __future__ import annotations

import numpy as np

from .check_fixpoint import checked2d_fixpoint
from .check_kernels import checked2d_pass
from .params import Params
from .refine import grid_positions
from .trace_state import TraceState

__all__ = ["checked_cells", "checked_cells_by_passes"]


def _cells_holding(xs, ys, gx, gy, shape) -> np.ndarray:
    """Mask of grid cells that covers every grid cell whose closed area holds a pixel
    ``(xs, ys)``: the cell each pixel falls in and its neighbours to the left and above
    (a pixel on a grid line belongs to the cells on both sides; one more is harmless)."""
    out = np.zeros(shape, dtype=np.bool_)
    i = np.searchsorted(gx, xs, side="right") - 1
    j = np.searchsorted(gy, ys, side="right") - 1
    for di in (0, 1):
        for dj in (0, 1):
            out[np.clip(j - dj, 0, shape[0] - 1), np.clip(i - di, 0, shape[1] - 1)] = True
    return out


def _frame_arrays(state: TraceState, params: Params):
    """Colours and ID words (H, W) the walks read, the grid and the traced mask (grid marked)."""
    W, H = params.width, params.height
    gx, gy = grid_positions(W, params.step), grid_positions(H, params.cell_height)
    if state.oracle is not None:
        colours = state.oracle_colours().reshape(H, W)
        ids = state.oracle_ids()
    else:
        state.request(np.repeat(gy, gx.size), np.tile(gx, gy.size))
        colours = state.colours.reshape(H, W)
        ids = state.ids
    ids = np.zeros((1, 1), dtype=np.uint16) if ids is None else ids.reshape(H, W)
    traced = np.zeros((H, W), dtype=np.bool_)
    traced[np.ix_(gy, gx)] = True
    return colours, ids, gx, gy, traced


def _by_depth(cells, ok_hist, fail_hist, levels, ordered=False):
    """OK cells per depth (deeper after shallower, each depth in walk order; ``ordered``:
    ``cells`` are so already), histograms."""
    if ok_hist[levels] or fail_hist[levels]:  # pragma: no cover - cells are at most s long
        raise RuntimeError(f"internal error: a cell was tested at depth {levels}")
    if not ordered:
        cells = cells[:, np.argsort(cells[4], kind="stable")]
    cuts = np.searchsorted(cells[4], np.arange(levels + 1))
    ok_cells = [tuple(cells[k, cuts[d]:cuts[d + 1]] for k in range(4)) for d in range(levels)]
    return ok_cells, ok_hist[:levels].tolist(), fail_hist[:levels].tolist()


def checked_cells(state: TraceState, params: Params, levels: int):
    """OK cells per depth and the OK / failed histograms of the checked ``refine2d``.

    From a :class:`~golden.trace_source.FrameSource` the fixpoint is
    :func:`golden.check_fixpoint.checked2d_fixpoint` (a queue of grid cells);
    otherwise :func:`checked_cells_by_passes`. Both give the same result (tested).
    """
    if state.oracle is None:
        return checked_cells_by_passes(state, params, levels)
    colours, ids, gx, gy, traced = _frame_arrays(state, params)
    cells, ok_hist, fail_hist = checked2d_fixpoint(
        colours, ids, np.int64(state.id_mask), np.int64(params.eps), params.test == "contrast",
        params.fill == "linear", np.int64(params.probe), bool(params.recheck), gx, gy, traced,
        np.int64(levels))
    state.request_mask(traced)
    return _by_depth(cells, ok_hist, fail_hist, levels, ordered=True)


def checked_cells_by_passes(state: TraceState, params: Params, levels: int):
    """:func:`checked_cells` by passes over the grid cells (module docstring): the on-demand
    path, and from a frame source the reference of the fixpoint's queue."""
    W, H = params.width, params.height
    oracle = state.oracle is not None
    colours, ids, gx, gy, traced = _frame_arrays(state, params)
    cells = np.empty((6, W * H + 8), dtype=np.int64)
    shape = (max(gy.size - 1, 1), max(gx.size - 1, 1))
    dirty = np.ones(shape, dtype=np.bool_)
    while True:
        known = traced.copy()
        ok_hist = np.zeros(levels + 1, dtype=np.int64)
        fail_hist = np.zeros(levels + 1, dtype=np.int64)
        n, fresh, _ = checked2d_pass(colours, known, oracle, ids, np.int64(state.id_mask),
                                     np.int64(params.eps), params.test == "contrast",
                                     params.fill == "linear", np.int64(params.probe),
                                     bool(params.recheck), gx, gy, dirty, traced, cells,
                                     ok_hist, fail_hist)
        if dirty.all() and (not fresh or (oracle and not params.recheck)):
            break                          # a full pass that is final (one pass without recheck)
        new = np.flatnonzero(traced.ravel() & ~known.ravel())
        if not oracle and new.size:
            state.request_flat(new)
        # next: the grid cells holding a new pixel; once none, one full pass collects the cells
        if new.size and new.size < dirty.size:
            dirty = _cells_holding(new % W, new // W, gx, gy, shape)
        else:                              # none new: the last, full pass; many: walk them all
            dirty = np.ones_like(dirty)
    if oracle:
        state.request_mask(traced)
    return _by_depth(cells[:5, :n], ok_hist, fail_hist, levels)

"""The 2D adaptive step ``refine2d`` (beyond the paper, ``docs/METHODS.md`` section 2).

Cells of ``s_x x s_y`` pixels (``s_x = step``, ``s_y = Params.cell_height``)
on the grid ``grid_positions(W, s_x) x grid_positions(H, s_y)``. A cell is
tested on its four corners; a cell that fails is cut through its centre and
its edge midpoints (quadtree-like; only along an axis longer than 1), the new
pixels are traced and the four (or two) children are processed. The cells of
one depth are processed together for the whole frame, so a frame costs at
most ``1 + max(levels(s_x), levels(s_y))`` trace calls. From a
:class:`~golden.trace_source.FrameSource` the walk is compiled
(:func:`golden.check_kernels.checked2d_pass`, each grid cell's quadtree depth first)
and the source is asked for the ray set in one call; the OK cells and rays are
the same (a cell's fate depends only on its corners).

Every pixel that is not traced takes the fill of the deepest OK cell that
contains it (cells are closed): on a cell's edge the 1D fill of the edge's two
end pixels (CONTRACT section 3), inside the cell the 2D fill of its four corners
(bilinear for ``linear``, the floor of the mean for ``average``). Two cells of
the same depth sharing an edge share its end pixels, so they give it the same
fill.
"""

from __future__ import annotations

import numpy as np

from .assemble import UNWRITTEN, assemble_result
from .check_kernels import fill_cells
from .contrast import contrast_ok_bytes
from .edge_cells import EDGE_MIN_SIDE, edge_cells, latest_fill
from .edge_recheck import edge_recheck_cells
from .params import Params
from .refine import depth_levels, grid_positions
from .result import Result
from .trace_source import Trace
from .trace_state import TraceState

__all__ = ["run_refine2d", "cell_fill", "grid_cells"]


def _pairs(grid: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Neighbouring pairs of a grid; ``[(0, 0)]`` for a one-pixel side."""
    if grid.size == 1:
        return grid, grid
    return grid[:-1], grid[1:]


def _test_cells(state: TraceState, x0, x1, y0, y1, eps) -> np.ndarray:
    """Corner test: the six pairs of the four corners all pass.

    Computed as: for every channel, the largest minus the smallest of the
    four corners is below ``eps`` (on the bytes of the packed colours), or
    with ``test = 'contrast'`` the contrast test of those extremes (which is
    the same as all six pairs passing it, ``docs/METHODS.md`` section 5),
    and the four ID words agree in their low ``id_bits`` bits.
    """
    W = state.width
    corners = np.stack([y0 * W + x0, y0 * W + x1, y1 * W + x0, y1 * W + x1])
    if eps <= 0:
        return np.zeros(x0.size, dtype=bool)
    good = np.ones(x0.size, dtype=bool)
    if state.contrast:
        col = np.ascontiguousarray(state.colours[corners], dtype="<u4")
        b = col.view(np.uint8).reshape(4, x0.size, 4)
        good = contrast_ok_bytes(b.max(axis=0), b.min(axis=0), eps)
    elif eps <= 255:
        col = np.ascontiguousarray(state.colours[corners], dtype="<u4")
        b = col.view(np.uint8).reshape(4, x0.size, 4)
        spread = b.max(axis=0) - b.min(axis=0)
        good = (spread[:, :3] < eps).all(axis=1)
    if state.id_bits:
        ids = state.ids[corners].astype(np.int64)
        diff = (ids[0] ^ ids[1]) | (ids[0] ^ ids[2]) | (ids[0] ^ ids[3])
        good &= (diff & state.id_mask) == 0
    return good


def _split(x0: np.ndarray, x1: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Centre of each range, whether it is cut (longer than 1)."""
    cut = x1 - x0 > 1
    return (x0 + x1) // 2, cut, ~cut


def _children(x0, x1, y0, y1):
    """The cut points of failed cells and their children (two or four each)."""
    xm, xcut, _ = _split(x0, x1)
    ym, ycut, _ = _split(y0, y1)
    lo_x = [x0, np.where(xcut, xm, x0)]
    hi_x = [np.where(xcut, xm, x1), x1]
    lo_y = [y0, np.where(ycut, ym, y0)]
    hi_y = [np.where(ycut, ym, y1), y1]
    cx0, cx1, cy0, cy1 = [], [], [], []
    for a in range(2):
        for b in range(2):
            keep = (xcut | (a == 0)) & (ycut | (b == 0))
            cx0.append(lo_x[a][keep]); cx1.append(hi_x[a][keep])
            cy0.append(lo_y[b][keep]); cy1.append(hi_y[b][keep])
    new_x = [xm[xcut], xm[xcut], x0[ycut], x1[ycut], xm[xcut & ycut]]
    new_y = [y0[xcut], y1[xcut], ym[ycut], ym[ycut], ym[xcut & ycut]]
    return ([np.concatenate(v) for v in (cx0, cx1, cy0, cy1)],
            np.concatenate(new_x), np.concatenate(new_y))


def grid_cells(params: Params):
    """The cells of depth 0: the grid's, row after row (``x0, x1, y0, y1``)."""
    gx, gy = grid_positions(params.width, params.step), grid_positions(params.height,
                                                                        params.cell_height)
    ax0, ax1 = _pairs(gx)
    ay0, ay1 = _pairs(gy)
    return (np.tile(ax0, ay0.size), np.tile(ax1, ay0.size),
            np.repeat(ay0, ax0.size), np.repeat(ay1, ax0.size))


def _levels_numpy(state: TraceState, params: Params, levels: int, edge_fills=None, cells=None,
                  agree=None, failed=None):
    """The level-by-level walk (any trace callback): OK cells per depth, histograms.

    With ``edge_fills`` (a list; ``edges``), the fills of the edge cells of each depth are
    appended to it (one ``(flat, values, key)`` per depth, :func:`golden.edge_cells.edge_cells`).
    ``cells``: walk these grid cells (``x0, x1, y0, y1``; their corners traced) instead of
    tracing the grid and walking all of it. ``agree(x0, x1, y0, y1)``: a further condition
    on the cells that pass the corner test (``recheck``, :mod:`golden.edge_recheck`).
    ``failed`` (a list): the top-left corners ``(x0, y0)`` of each depth's failed cells.
    """
    W, H, eps = params.width, params.height, params.eps
    if cells is None:
        gx, gy = grid_positions(W, params.step), grid_positions(H, params.cell_height)
        state.request(np.repeat(gy, gx.size), np.tile(gx, gy.size))
        cells = grid_cells(params)
    x0, x1, y0, y1 = cells
    ok_hist, fail_hist, ok_cells = [0] * levels, [0] * levels, []
    depth = 0
    while True:
        live = (x1 - x0 > 1) | (y1 - y0 > 1)
        x0, x1, y0, y1 = x0[live], x1[live], y0[live], y1[live]
        if not x0.size:
            break
        good = _test_cells(state, x0, x1, y0, y1, eps)
        if agree is not None:
            passed = np.flatnonzero(good)
            good[passed] = agree(x0[passed], x1[passed], y0[passed], y1[passed])
        ok_cells.append((x0[good], x1[good], y0[good], y1[good]))
        if edge_fills is not None:       # section 7: a failed cell across one edge is OK
            bad = np.flatnonzero(~good)
            is_edge, *fills = edge_cells(state, eps, x0[bad], x1[bad], y0[bad], y1[bad])
            good[bad[is_edge]] = True
            edge_fills.append(tuple(fills))
        ok_hist[depth] = int(np.count_nonzero(good))
        fail_hist[depth] = int(good.size - ok_hist[depth])
        bad = ~good
        if failed is not None:
            failed.append((x0[bad], y0[bad]))
        (x0, x1, y0, y1), nx, ny = _children(x0[bad], x1[bad], y0[bad], y1[bad])
        mark = np.zeros(W * H, dtype=bool)
        mark[ny * W + nx] = True
        mark &= ~state.traced
        flat = np.flatnonzero(mark)
        state.request(flat // W, flat % W)
        depth += 1
    return ok_cells, ok_hist, fail_hist


def run_refine2d(trace: Trace, params: Params) -> Result:
    """Run the 2D adaptive step on a whole frame.

    From a :class:`~golden.trace_source.FrameSource` the walk is the compiled
    :func:`golden.check_fixpoint.checked2d_fixpoint`; otherwise the level-by-level
    numpy walk (one trace call per depth). Both give the same ray set, OK
    cells and accounting (tested). With ``edges`` the walk is the level walk
    with the edge rule (:func:`golden.edge_cells.edge_cells`), and with ``recheck``
    too its fixpoint (:func:`golden.edge_recheck.edge_recheck_cells`), unless no cell
    can be an edge cell (``eps = 0``, or a grid cell side below
    ``EDGE_MIN_SIDE``): then it is the walk without edges, the same run.

    Returns
    -------
    Result
        ``ok_segments`` / ``failed_tests`` count OK / failed cells; the depth
        histograms count them by depth.
    """
    W, H = params.width, params.height
    state = TraceState(trace, W, H, params.id_bits, params.test)
    levels = max(depth_levels(params.step), depth_levels(params.cell_height))
    if params.probe or params.recheck or state.oracle is not None:
        from .refine2d_checks import checked_cells as walk
    else:
        walk = _levels_numpy
    edge_fills = []
    can_edge = params.eps > 0 and min(params.step, params.cell_height) >= EDGE_MIN_SIDE
    if params.edges and can_edge and params.recheck:
        ok_cells, ok_hist, fail_hist, edge_fills = edge_recheck_cells(
            state, params, levels, _levels_numpy, grid_cells)
    elif params.edges and can_edge:
        ok_cells, ok_hist, fail_hist = _levels_numpy(state, params, levels, edge_fills)
    else:
        ok_cells, ok_hist, fail_hist = walk(state, params, levels)
    state.flush()
    frame = np.full((H, W), UNWRITTEN, dtype=np.uint32)
    if edge_fills:                     # depth by depth: the plain cells, then the edge cells
        for (x0, x1, y0, y1), fills in zip(ok_cells, edge_fills):
            fill_cells(state.colours.reshape(H, W), x0, x1, y0, y1, params.fill == "linear",
                       frame)
            index, values = latest_fill(*fills)
            frame.ravel()[index] = values
    else:
        x0, x1, y0, y1 = (np.concatenate([c[k] for c in ok_cells] or [np.zeros(0, np.int64)])
                          for k in range(4))     # by depth: deeper cells overwrite shallower ones
        fill_cells(state.colours.reshape(H, W), x0, x1, y0, y1, params.fill == "linear", frame)
    frame = frame.ravel()
    return assemble_result(
        params, state, None, None, None,
        ok_segments=sum(ok_hist), failed_tests=sum(fail_hist),
        depth_histogram=tuple(ok_hist), failed_depth_histogram=tuple(fail_hist),
        filled=frame,
    )


def cell_fill(colours: np.ndarray, width: int, x0, x1, y0, y1, fill: str):
    """Flat indices and fill colours of the untraced-able pixels of OK cells.

    Every pixel of each cell but its four corners: edges by the 1D fill of
    their end pixels, the inside by the 2D fill of the four corners
    (:func:`golden.check_kernels.fill_cells`, cell by cell; cells of one
    depth that share an edge give it the same fill).

    Returns
    -------
    index : numpy.ndarray of int64
    values : numpy.ndarray of uint32
    """
    x0, x1, y0, y1 = (np.asarray(v, dtype=np.int64) for v in (x0, x1, y0, y1))
    if not x0.size:
        return np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.uint32)
    height = int(y1.max()) + 1
    frame = np.zeros((height, width), dtype=np.uint32)
    fill_cells(np.asarray(colours, dtype=np.uint32)[:height * width].reshape(height, width),
               x0, x1, y0, y1, fill == "linear", frame)
    parts = []
    for a0, a1, b0, b1 in zip(x0.tolist(), x1.tolist(), y0.tolist(), y1.tolist()):
        yy, xx = np.mgrid[b0:b1 + 1, a0:a1 + 1]
        inner = ~(((xx == a0) | (xx == a1)) & ((yy == b0) | (yy == b1)))
        parts.append((yy * width + xx)[inner])
    index = np.concatenate(parts).astype(np.int64)
    return index, frame.ravel()[index]

"""The 2D adaptive step ``refine2d`` (beyond the paper, ``docs/METHODS.md`` section 2).

Cells of ``s_x x s_y`` pixels (``s_x = step``, ``s_y = Params.cell_height``)
on the grid ``grid_positions(W, s_x) x grid_positions(H, s_y)``. A cell is
tested on its four corners; a cell that fails is cut through its centre and
its edge midpoints (quadtree-like; only along an axis longer than 1), the new
pixels are traced and the four (or two) children are processed. The cells of
one depth are processed together for the whole frame, so a frame costs at
most ``1 + max(levels(s_x), levels(s_y))`` trace calls. From a
:class:`~golden.trace_source.FrameSource` the walk is compiled
(:func:`golden.kernels.refine2d_kernel`, each grid cell's quadtree depth first)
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

from .assemble import assemble_result
from .colour import _channels, _join
from .contrast import contrast_ok_bytes
from .params import Params
from .refine import depth_levels, grid_positions
from .result import Result
from .trace_source import Trace
from .trace_state import TraceState

__all__ = ["run_refine2d", "cell_fill"]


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


def _levels_numpy(state: TraceState, params: Params, levels: int):
    """The level-by-level walk (any trace callback): OK cells per depth, histograms."""
    W, H, eps = params.width, params.height, params.eps
    gx, gy = grid_positions(W, params.step), grid_positions(H, params.cell_height)
    state.request(np.repeat(gy, gx.size), np.tile(gx, gy.size))
    ax0, ax1 = _pairs(gx)
    ay0, ay1 = _pairs(gy)
    x0, x1 = np.tile(ax0, ay0.size), np.tile(ax1, ay0.size)
    y0, y1 = np.repeat(ay0, ax0.size), np.repeat(ay1, ax0.size)
    ok_hist, fail_hist, ok_cells = [0] * levels, [0] * levels, []
    depth = 0
    while True:
        live = (x1 - x0 > 1) | (y1 - y0 > 1)
        x0, x1, y0, y1 = x0[live], x1[live], y0[live], y1[live]
        if not x0.size:
            break
        good = _test_cells(state, x0, x1, y0, y1, eps)
        ok_hist[depth] = int(np.count_nonzero(good))
        fail_hist[depth] = int(good.size - ok_hist[depth])
        ok_cells.append((x0[good], x1[good], y0[good], y1[good]))
        bad = ~good
        (x0, x1, y0, y1), nx, ny = _children(x0[bad], x1[bad], y0[bad], y1[bad])
        mark = np.zeros(W * H, dtype=bool)
        mark[ny * W + nx] = True
        mark &= ~state.traced
        flat = np.flatnonzero(mark)
        state.request(flat // W, flat % W)
        depth += 1
    return ok_cells, ok_hist, fail_hist


def _levels_oracle(state: TraceState, params: Params, levels: int):
    """:func:`_levels_numpy` from a frame known in advance (``kernels.refine2d_kernel``)."""
    from .kernels import refine2d_kernel

    W, H = params.width, params.height
    c = state.oracle_colours().reshape(H, W)
    ids = state.oracle_ids()
    ids = np.zeros((1, 1), dtype=np.uint16) if ids is None else ids.reshape(H, W)
    traced = np.zeros((H, W), dtype=np.bool_)
    cells = np.empty((5, W * H + 8), dtype=np.int64)   # OK cells are leaves of area >= 1
    ok_hist = np.zeros(levels + 1, dtype=np.int64)
    fail_hist = np.zeros(levels + 1, dtype=np.int64)
    n = refine2d_kernel(c, ids, np.int64(state.id_mask), np.int64(params.eps),
                        params.test == "contrast", grid_positions(W, params.step),
                        grid_positions(H, params.cell_height), traced, cells, ok_hist, fail_hist)
    if ok_hist[levels] or fail_hist[levels]:  # pragma: no cover - cells are at most s long
        raise RuntimeError(f"internal error: a cell was tested at depth {levels}")
    state.request_flat(np.flatnonzero(traced))
    cells = cells[:, :n]
    order = np.argsort(cells[4], kind="stable")
    cells = cells[:, order]
    cuts = np.searchsorted(cells[4], np.arange(levels + 1))
    ok_cells = [tuple(cells[k, cuts[d]:cuts[d + 1]] for k in range(4)) for d in range(levels)]
    return ok_cells, ok_hist[:levels].tolist(), fail_hist[:levels].tolist()


def run_refine2d(trace: Trace, params: Params) -> Result:
    """Run the 2D adaptive step on a whole frame.

    From a :class:`~golden.trace_source.FrameSource` the walk is the compiled
    :func:`golden.kernels.refine2d_kernel`; otherwise the level-by-level
    numpy walk (one trace call per depth). Both give the same ray set, OK
    cells and accounting (tested).

    Returns
    -------
    Result
        ``ok_segments`` / ``failed_tests`` count OK / failed cells; the depth
        histograms count them by depth.
    """
    W, H = params.width, params.height
    state = TraceState(trace, W, H, params.id_bits, params.test)
    levels = max(depth_levels(params.step), depth_levels(params.cell_height))
    if params.probe or params.recheck:
        from .refine2d_checks import checked_cells as walk
    else:
        walk = _levels_oracle if state.oracle is not None else _levels_numpy
    ok_cells, ok_hist, fail_hist = walk(state, params, levels)
    state.flush()
    frame = np.zeros(W * H, dtype=np.uint32)
    for cells in ok_cells:              # deeper cells overwrite shallower ones
        if cells[0].size:
            index, values = cell_fill(state.colours, W, *cells, params.fill)
            frame[index] = values
    return assemble_result(
        params, state, None, None, None,
        ok_segments=sum(ok_hist), failed_tests=sum(fail_hist),
        depth_histogram=tuple(ok_hist), failed_depth_histogram=tuple(fail_hist),
        filled=frame,
    )


def _fill1d(a, b, n, i, fill):
    """CONTRACT section 3 fill, per channel arrays (int32), ``n >= 1``."""
    if fill == "average":
        return (a + b) >> 1
    return (a * (n - i) + b * i + n // 2) // n


def _edge(colours, width, p, q, offsets, n, fill):
    """1D fill of the pixels ``p + offsets * step`` between corners ``p`` and ``q`` (flat)."""
    ca, cb = _channels(colours[p]), _channels(colours[q])
    i = np.arange(1, n, dtype=np.int32)[:, None]
    index = p[None, :] + i * offsets
    vals = [np.broadcast_to(_fill1d(x[None, :], y[None, :], n, i, fill), index.shape)
            for x, y in zip(ca, cb)]
    return index.ravel(), _join(*(v.ravel() for v in vals))


def _inside(colours, width, corner, nx, ny, fill):
    """2D fill of the pixels strictly inside cells of size ``nx x ny``."""
    j, i = np.mgrid[1:ny, 1:nx]
    i = i.ravel()[:, None].astype(np.int32)
    j = j.ravel()[:, None].astype(np.int32)
    chans = [_channels(colours[c]) for c in corner]          # A, B, C, D
    out = []
    for k in range(3):
        a, b, c, d = (ch[k][None, :] for ch in chans)
        if fill == "average":
            out.append((a + b + c + d) >> 2)
        else:
            out.append((a * ((nx - i) * (ny - j)) + b * (i * (ny - j)) + c * ((nx - i) * j)
                        + d * (i * j) + (nx * ny) // 2) // (nx * ny))
    index = corner[0][None, :] + j * width + i
    return index.ravel(), _join(*(np.broadcast_to(o, index.shape).ravel() for o in out))


def cell_fill(colours: np.ndarray, width: int, x0, x1, y0, y1, fill: str):
    """Flat indices and fill colours of the untraced-able pixels of OK cells.

    Every pixel of each cell but its four corners: edges by the 1D fill of
    their end pixels, the inside by the 2D fill of the four corners.

    Returns
    -------
    index : numpy.ndarray of int64
    values : numpy.ndarray of uint32
    """
    parts_i, parts_v = [], []
    nx_all, ny_all = x1 - x0, y1 - y0
    key = nx_all * 65536 + ny_all
    for k in np.unique(key).tolist():
        nx, ny = k // 65536, k % 65536
        sel = key == k
        cx0, cx1, cy0, cy1 = x0[sel], x1[sel], y0[sel], y1[sel]
        A, B = cy0 * width + cx0, cy0 * width + cx1
        C, D = cy1 * width + cx0, cy1 * width + cx1
        if nx > 1:
            for p, q in ((A, B), (C, D)) if ny > 0 else ((A, B),):
                parts = _edge(colours, width, p, q, 1, nx, fill)
                parts_i.append(parts[0]); parts_v.append(parts[1])
        if ny > 1:
            for p, q in ((A, C), (B, D)) if nx > 0 else ((A, C),):
                parts = _edge(colours, width, p, q, width, ny, fill)
                parts_i.append(parts[0]); parts_v.append(parts[1])
        if nx > 1 and ny > 1:
            parts = _inside(colours, width, (A, B, C, D), nx, ny, fill)
            parts_i.append(parts[0]); parts_v.append(parts[1])
    if not parts_i:
        return np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.uint32)
    return np.concatenate(parts_i), np.concatenate(parts_v)

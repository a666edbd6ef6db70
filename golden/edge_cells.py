"""Edge cells of ``refine2d`` with ``edges = 1`` (``docs/METHODS.md`` section 7).

A failed cell whose four corners fall into two classes, each on one side of a single
edge, is not cut into four: the edge's crossings of the cell's boundary are found by
bisection along the two sides whose ends differ, the pixels within 3/4 of a pixel of the
straight line through the two crossings are traced, and every other pixel of the cell
takes the class of its side of the line, filled by the least-squares plane through the
traced samples of that class in the cell (exact integers, clamped to their range). The cell is an edge
cell only when what was traced confirms the line: every traced pixel belongs to one of
the two classes, the two pixels at each crossing differ, and the traced pixels more than
half a pixel from the line lie on their predicted side. Otherwise it fails as in section
2; what it traced stays traced. This is directional coherence in the spirit of Guo
(1998): trace along an edge, interpolate along it, rather than refine around it.

All of it is vectorised over the failed cells of one depth: one tracer call per
bisection step and one for the bands.
"""

from __future__ import annotations

import numpy as np

from .edge_kernels import band_pixels, fill_edge_cells
from .trace_state import TraceState

__all__ = ["EDGE_MIN_SIDE", "edge_cells", "latest_fill"]

#: Cells with both sides ``x1 - x0``, ``y1 - y0`` at least this long try the edge rule.
EDGE_MIN_SIDE = 4

# Corners in ring order: top-left, top-right, bottom-right, bottom-left. Side ``k`` runs
# from corner ``k`` to corner ``k + 1`` (top, right, bottom, left).
_RING = 4


def _channels(colours: np.ndarray) -> np.ndarray:
    """``(..., 3)`` int64 channels (R, G, B) of packed 24-bit colours."""
    c = np.asarray(colours, dtype=np.int64)
    return np.stack([(c >> 16) & 255, (c >> 8) & 255, c & 255], axis=-1)


def _agree(a: np.ndarray, b: np.ndarray, eps: int) -> np.ndarray:
    """The paper's pair test on channel arrays: every channel differs by less than ``eps``
    (the three channels compared one by one: faster than a reduction over the last axis)."""
    d = np.abs(a - b) < eps
    return d[..., 0] & d[..., 1] & d[..., 2]


def _corner_classes(corner_rgb: np.ndarray, eps: int):
    """Which cells have two-class corners, and the class (0/1) of each corner.

    ``corner_rgb`` is ``(n, 4, 3)`` in ring order. A cell qualifies when exactly two of
    its sides fail the pair test and every one of the six corner pairs passes exactly
    when its two corners are of the same class (the top-left corner is class 0).
    """
    side_ok = np.stack([_agree(corner_rgb[:, k], corner_rgb[:, (k + 1) % _RING], eps)
                        for k in range(_RING)], axis=1)
    cls = np.zeros((corner_rgb.shape[0], _RING), dtype=np.int64)
    for k in range(1, _RING):
        cls[:, k] = cls[:, k - 1] ^ (~side_ok[:, k - 1]).astype(np.int64)
    two = (~side_ok).sum(axis=1) == 2
    for a in range(_RING):
        for b in range(a + 1, _RING):
            two &= _agree(corner_rgb[:, a], corner_rgb[:, b], eps) == (cls[:, a] == cls[:, b])
    return two, cls, side_ok


def _class_of(rgb: np.ndarray, corner_rgb: np.ndarray, cls: np.ndarray, eps: int) -> np.ndarray:
    """Class of each colour: 0 or 1 when it passes the pair test with a corner of that
    class and with none of the other, else -1. Shapes ``(m, 3)``, ``(m, 4, 3)``, ``(m, 4)``."""
    hit = _agree(rgb[:, None, :], corner_rgb, eps)
    one = cls == 1
    in0 = np.zeros(hit.shape[0], dtype=bool)
    in1 = np.zeros(hit.shape[0], dtype=bool)
    for k in range(_RING):                # the four corners one by one (not a reduction)
        in0 |= hit[:, k] & ~one[:, k]
        in1 |= hit[:, k] & one[:, k]
    return np.where(in0 & ~in1, 0, np.where(in1 & ~in0, 1, -1))


def _trace(state: TraceState, flat: np.ndarray) -> None:
    """Trace the distinct pixels of ``flat`` not traced yet, in one call."""
    flat = np.unique(flat)
    new = flat[~state.traced[flat]]
    state.request(new // state.width, new % state.width)


def _side_geometry(x0, x1, y0, y1, side):
    """Start pixel, unit step and length of side ``side`` (0 top, 1 right, 2 bottom, 3 left)."""
    sx = np.choose(side, [x0, x1, x1, x0])
    sy = np.choose(side, [y0, y0, y1, y1])
    dx = np.choose(side, [1, 0, -1, 0])
    dy = np.choose(side, [0, 1, 0, -1])
    n = np.where(side % 2 == 0, x1 - x0, y1 - y0)
    return sx, sy, dx, dy, n


def _crossings(state, eps, x0, x1, y0, y1, corner_rgb, cls, side_ok):
    """Bisect the two failing sides of each cell; crossings in doubled coordinates.

    Returns ``(ok, px2, py2, qx2, qy2)``: whether both bisections found a sharp step
    between two neighbouring pixels of the two classes, and the two crossing points
    (twice their coordinates: the midpoints between those neighbouring pixels).
    """
    n_cells = x0.size
    sides = np.argsort(side_ok, axis=1, kind="stable")[:, :2]          # the two failing sides
    cell = np.repeat(np.arange(n_cells), 2)
    side = sides.ravel()
    sx, sy, dx, dy, length = _side_geometry(x0[cell], x1[cell], y0[cell], y1[cell], side)
    start_cls = cls[cell, side]
    lo, hi = np.zeros_like(length), length.copy()
    ok = np.ones(cell.size, dtype=bool)
    W = state.width
    while True:
        live = ok & (hi - lo > 1)
        if not live.any():
            break
        m = (lo + hi) // 2
        flat = (sy + dy * m) * W + (sx + dx * m)
        _trace(state, flat[live])
        k = _class_of(_channels(state.colours[flat[live]]), corner_rgb[cell[live]],
                      cls[cell[live]], eps)
        idx = np.flatnonzero(live)
        ok[idx[k < 0]] = False
        at_start = k == start_cls[idx]
        lo[idx[at_start]] = m[idx[at_start]]
        hi[idx[~at_start & (k >= 0)]] = m[idx[~at_start & (k >= 0)]]
    lo_rgb = _channels(state.colours[(sy + dy * lo) * W + (sx + dx * lo)])
    hi_rgb = _channels(state.colours[(sy + dy * hi) * W + (sx + dx * hi)])
    ok &= ~_agree(lo_rgb, hi_rgb, eps)                                   # a step, not a ramp
    cx2 = 2 * (sx + dx * lo) + dx
    cy2 = 2 * (sy + dy * lo) + dy
    ok = ok.reshape(n_cells, 2).all(axis=1)
    cx2, cy2 = cx2.reshape(n_cells, 2), cy2.reshape(n_cells, 2)
    return ok, cx2[:, 0], cy2[:, 0], cx2[:, 1], cy2[:, 1]


def edge_cells(state: TraceState, eps: int, x0, x1, y0, y1):
    """Try the edge rule on failed cells of one depth.

    Parameters
    ----------
    state : TraceState
        The ray cache; the bisections and bands are traced into it.
    eps : int
        The run's tolerance (the pair test of the corners, bisection and bands).
    x0, x1, y0, y1 : numpy.ndarray of int64
        The failed cells.

    Returns
    -------
    is_edge : numpy.ndarray of bool
        Which cells are edge cells (OK at this depth; the others are cut as usual).
    flat, values, key : numpy.ndarray
        Every pixel of every edge cell: its flat index, packed fill colour and the cell's
        key ``y0 * W + x0``; a pixel on a side two edge cells share comes twice, and the
        later cell in raster order (the larger key) wins (:func:`latest_fill`).
    """
    n = x0.size
    is_edge = np.zeros(n, dtype=bool)
    empty = (is_edge, np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.uint32),
             np.zeros(0, dtype=np.int64))
    big = (x1 - x0 >= EDGE_MIN_SIDE) & (y1 - y0 >= EDGE_MIN_SIDE)
    if eps <= 0 or not big.any():
        return empty
    W = state.width
    corners = np.stack([y0 * W + x0, y0 * W + x1, y1 * W + x1, y1 * W + x0], axis=1)
    corner_rgb = _channels(state.colours[corners])
    two, cls, side_ok = _corner_classes(corner_rgb, eps)
    cand = np.flatnonzero(big & two)
    if not cand.size:
        return empty
    cx0, cx1, cy0, cy1 = x0[cand], x1[cand], y0[cand], y1[cand]
    c_rgb, c_cls = corner_rgb[cand], cls[cand]
    ok, px, py, qx, qy = _crossings(state, eps, cx0, cx1, cy0, cy1, c_rgb, c_cls,
                                    side_ok[cand])
    # The line through the crossings, doubled coordinates: D = (2x - px) nx + (2y - py) ny
    # is 2 |n| times a pixel's signed distance from it.
    nx, ny = py - qy, qx - px
    nn = nx * nx + ny * ny
    d_tl = (2 * cx0 - px) * nx + (2 * cy0 - py) * ny          # the top-left corner: class 0
    d_c1 = np.choose(np.argmax(c_cls, axis=1),
                     [d_tl, (2 * cx1 - px) * nx + (2 * cy0 - py) * ny,
                      (2 * cx1 - px) * nx + (2 * cy1 - py) * ny,
                      (2 * cx0 - px) * nx + (2 * cy1 - py) * ny])
    ok &= (nn > 0) & (np.sign(d_tl) * np.sign(d_c1) < 0)        # the classes on either side
    live = np.flatnonzero(ok)      # only these trace their bands and may be edge cells
    cand = cand[live]
    cx0, cx1, cy0, cy1, px, py = cx0[live], cx1[live], cy0[live], cy1[live], px[live], py[live]
    c_cls, nx, ny, nn, d_tl = c_cls[live], nx[live], ny[live], nn[live], d_tl[live]
    _trace(state, band_pixels(cx0, cx1, cy0, cy1, px, py, nx, ny, nn, W))
    order = np.lexsort((cx0, cy0))          # raster order of the cells: a later one wins
    c_packed = state.colours[corners[cand][order]].astype(np.int64)
    edge, flat, values, cell = fill_edge_cells(
        state.colours, state.traced, *(v[order] for v in (cx0, cx1, cy0, cy1, px, py, nx, ny,
                                                          nn, d_tl)),
        c_packed, c_cls[order], np.int64(eps), np.int64(W))
    is_edge[cand[order[edge]]] = True
    key = (cy0[order] * W + cx0[order])[cell]
    return is_edge, flat, values.astype(np.uint32), key


def latest_fill(flat, values, key):
    """Each pixel once, with the value of the edge cell with the largest ``key`` (the last in
    raster order of their top-left corners) among those that fill it; sorted by pixel."""
    if not flat.size:
        return flat, values
    order = np.lexsort((key, flat))
    last = np.flatnonzero(np.append(flat[order][1:] != flat[order][:-1], True))
    return flat[order][last], values[order][last]

"""Compiled (numba) per-pixel work of the edge cells (``docs/METHODS.md`` section 7).

:func:`golden.edge_cells.edge_cells` finds the crossings of each candidate cell's edge
(bisection, vectorised over the cells) and then hands the cells, with the line through
their crossings, to these kernels, which walk each cell's pixels:

* :func:`band_pixels` lists the pixels within 3/4 of a pixel of the line (to be traced);
* :func:`fill_edge_cells` checks what was traced against the line, and fills the cells
  that pass with the least-squares plane of each side's samples.

The line is held in doubled coordinates: ``D = (2x - px) nx + (2y - py) ny`` is ``2 |n|``
times a pixel's signed distance from it, ``nn = |n|**2``. All of it is integer arithmetic,
the same as section 7 defines it (``tests/golden/test_golden_edges.py`` checks the result
against a plain-Python reference, cell by cell in exact fractions).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .check_kernels import _agrees as _agrees_with_fill

__all__ = ["band_pixels", "fill_edge_cells", "cells_agree"]


@njit(cache=True, inline="always")
def _distance(x, y, px, py, nx, ny):
    return (2 * x - px) * nx + (2 * y - py) * ny


@njit(cache=True, inline="always")
def _in_band(d, nn):
    return 4 * d * d < 9 * nn                                   # within 3/4 pixel


@njit(cache=True)
def band_pixels(x0, x1, y0, y1, px, py, nx, ny, nn, width):
    """Flat indices of the pixels of every cell within 3/4 of a pixel of its line."""
    total = 0
    for c in range(x0.size):
        total += (x1[c] - x0[c] + 1) * (y1[c] - y0[c] + 1)
    out = np.empty(total, dtype=np.int64)
    n = 0
    for c in range(x0.size):
        for y in range(y0[c], y1[c] + 1):
            for x in range(x0[c], x1[c] + 1):
                if _in_band(_distance(x, y, px[c], py[c], nx[c], ny[c]), nn[c]):
                    out[n] = y * width + x
                    n += 1
    return out[:n]


@njit(cache=True, inline="always")
def _agrees(colour, other, eps):
    """The paper's pair test of two packed colours: every channel differs by less than eps."""
    a, b = np.int64(colour), np.int64(other)
    for shift in (16, 8, 0):
        if abs(((a >> shift) & 255) - ((b >> shift) & 255)) >= eps:
            return False
    return True


@njit(cache=True, inline="always")
def _class_of(colour, corners, classes, eps):
    """0 or 1 when the colour passes the pair test with a corner of that class and with
    none of the other, else -1."""
    in0 = False
    in1 = False
    for k in range(4):
        if _agrees(colour, corners[k], eps):
            if classes[k] == 1:
                in1 = True
            else:
                in0 = True
    if in0 and not in1:
        return 0
    if in1 and not in0:
        return 1
    return -1


@njit(cache=True, inline="always")
def _add_sample(geo, col, lo, hi, k, u, v, packed):
    """Add a sample of class ``k`` at ``(u, v)``: count, u, v, uu, uv, vv, and per channel
    its sum, its sums times u and v, and its range."""
    geo[k, 0] += 1
    geo[k, 1] += u
    geo[k, 2] += v
    geo[k, 3] += u * u
    geo[k, 4] += u * v
    geo[k, 5] += v * v
    for ch in range(3):
        value = (packed >> (16 - 8 * ch)) & 255
        col[k, ch, 0] += value
        col[k, ch, 1] += value * u
        col[k, ch, 2] += value * v
        lo[k, ch] = min(lo[k, ch], value)
        hi[k, ch] = max(hi[k, ch], value)


@njit(cache=True)
def _planes(geo, col):
    """The plane ``a + b u + e v`` of each class by Cramer's rule (section 7), per channel:
    the numerators ``coef[k, ch] = (a', b', e')`` and the denominator ``den[k]`` (``det``,
    or the sample count when ``det = 0``: then the mean)."""
    coef = np.zeros((2, 3, 3), dtype=np.int64)
    den = np.zeros(2, dtype=np.int64)
    for k in range(2):
        n, su, sv, suu, suv, svv = geo[k, 0], geo[k, 1], geo[k, 2], geo[k, 3], geo[k, 4], geo[k, 5]
        m_uu = suu * svv - suv * suv
        m_u = su * svv - suv * sv
        m_v = su * suv - suu * sv
        det = n * m_uu - su * m_u + sv * m_v
        plane = det > 0
        den[k] = det if plane else max(n, 1)
        for ch in range(3):
            sc, scu, scv = col[k, ch, 0], col[k, ch, 1], col[k, ch, 2]
            if plane:
                coef[k, ch, 0] = sc * m_uu - su * (scu * svv - suv * scv) \
                    + sv * (scu * suv - suu * scv)
                coef[k, ch, 1] = n * (scu * svv - suv * scv) - sc * m_u + sv * (su * scv - scu * sv)
                coef[k, ch, 2] = n * (suu * scv - scu * suv) - su * (su * scv - scu * sv) + sc * m_v
            else:
                coef[k, ch, 0] = sc
    return coef, den


@njit(cache=True)
def _edge_cell(c, colours, traced, x0, x1, y0, y1, px, py, nx, ny, nn, d_tl, corners,
               classes, eps, width, out_flat, out_value, n_out):
    """One cell: check its traced pixels against its line; if they confirm it, append its
    pixels' fills to ``out_flat`` / ``out_value`` from ``n_out``. Returns the new count, or
    -1 when the cell is not an edge cell."""
    geo = np.zeros((2, 6), dtype=np.int64)
    col = np.zeros((2, 3, 3), dtype=np.int64)
    lo = np.full((2, 3), np.iinfo(np.int64).max, dtype=np.int64)
    hi = np.full((2, 3), -1, dtype=np.int64)
    side_tl = np.sign(d_tl[c])
    for y in range(y0[c], y1[c] + 1):                 # the check, and the samples
        for x in range(x0[c], x1[c] + 1):
            d = _distance(x, y, px[c], py[c], nx[c], ny[c])
            band = _in_band(d, nn[c])
            corner = (x == x0[c] or x == x1[c]) and (y == y0[c] or y == y1[c])
            if not (band or corner):
                continue
            flat = y * width + x
            k = _class_of(colours[flat], corners[c], classes[c], eps) if traced[flat] else -1
            if band and (k < 0 or (d * d >= nn[c] and k != (0 if np.sign(d) == side_tl else 1))):
                return -1                             # unclassed, or off the line on the wrong side
            if k >= 0:
                _add_sample(geo, col, lo, hi, k, x - x0[c], y - y0[c], np.int64(colours[flat]))
    coef, den = _planes(geo, col)
    for y in range(y0[c], y1[c] + 1):                 # the fill
        for x in range(x0[c], x1[c] + 1):
            d = _distance(x, y, px[c], py[c], nx[c], ny[c])
            flat = y * width + x
            corner = (x == x0[c] or x == x1[c]) and (y == y0[c] or y == y1[c])
            if _in_band(d, nn[c]) or corner:
                k = 0
                if traced[flat]:
                    k = max(_class_of(colours[flat], corners[c], classes[c], eps), 0)
            else:
                k = 0 if np.sign(d) == side_tl else 1
            u, v = x - x0[c], y - y0[c]
            packed = 0
            for ch in range(3):
                num = coef[k, ch, 0] + coef[k, ch, 1] * u + coef[k, ch, 2] * v
                value = (2 * num + den[k]) // (2 * den[k])
                packed = (packed << 8) | min(max(value, lo[k, ch]), hi[k, ch])
            out_flat[n_out] = flat
            out_value[n_out] = packed
            n_out += 1
    return n_out


@njit(cache=True)
def fill_edge_cells(colours, traced, x0, x1, y0, y1, px, py, nx, ny, nn, d_tl, corners,
                    classes, eps, width):
    """Which cells the traced pixels confirm as edge cells, and their fills.

    Parameters
    ----------
    colours : uint32 array (W*H), traced : bool array (W*H)
        The ray cache (every band pixel traced).
    x0, x1, y0, y1 : int64 arrays
        The cells, in the order their fills are to be written (a later cell wins on a side
        two of them share).
    px, py, nx, ny, nn, d_tl : int64 arrays
        Each cell's line (module docstring) and ``D`` of its top-left corner (class 0).
    corners : int64 array (n, 4), classes : int64 array (n, 4)
        The corners' colours and classes, in ring order.

    Returns
    -------
    is_edge : bool array (n)
    flat, values, cell : int64 arrays
        Every pixel of every edge cell, its packed fill and its cell, cell after cell.
    """
    total = 0
    for c in range(x0.size):
        total += (x1[c] - x0[c] + 1) * (y1[c] - y0[c] + 1)
    out_flat = np.empty(total, dtype=np.int64)
    out_value = np.empty(total, dtype=np.int64)
    out_cell = np.empty(total, dtype=np.int64)
    is_edge = np.zeros(x0.size, dtype=np.bool_)
    n_out = 0
    for c in range(x0.size):
        n_new = _edge_cell(c, colours, traced, x0, x1, y0, y1, px, py, nx, ny, nn, d_tl,
                           corners, classes, eps, width, out_flat, out_value, n_out)
        if n_new >= 0:
            is_edge[c] = True
            out_cell[n_out:n_new] = c
            n_out = n_new
    return is_edge, out_flat[:n_out], out_value[:n_out], out_cell[:n_out]


@njit(cache=True, error_model="numpy")
def cells_agree(colours, traced_at, walk, x0, x1, y0, y1, eps, linear):
    """``recheck`` of plain cells (``docs/METHODS.md`` section 6): whether every pixel of each
    closed cell but its corners traced before the walk ``walk`` (``traced_at`` (H, W): the
    walk that traced each pixel) is within ``eps`` of the cell's fill in every channel
    (``golden.check_kernels._agrees``, without IDs)."""
    out = np.ones(x0.size, dtype=np.bool_)
    no_ids = np.zeros((1, 1), dtype=np.uint16)
    for k in range(x0.size):
        for y in range(y0[k], y1[k] + 1):
            for x in range(x0[k], x1[k] + 1):
                if (x == x0[k] or x == x1[k]) and (y == y0[k] or y == y1[k]):
                    continue                        # a corner: the fill's own end
                if traced_at[y, x] < walk and not _agrees_with_fill(
                        colours, no_ids, 0, eps, linear, x0[k], x1[k], y0[k], y1[k], x, y):
                    out[k] = False
                    break
            if not out[k]:
                break
    return out

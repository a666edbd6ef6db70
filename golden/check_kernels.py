"""Compiled walk of ``refine2d`` with the checks of what the grid skipped (``probe``, ``recheck``).

``docs/METHODS.md`` section 6 is the definition (section 2 with ``probe = 0``,
``recheck = 0``: then one pass is the whole ``refine2d`` walk); this is its pseudo-code as
plain loops compiled with numba. One call is one *pass* over every grid
cell's quadtree, depth first; :func:`golden.refine2d_checks.run_checked` repeats
passes until one traces nothing new (the least fixpoint of the definition).

A pass reads the colour of a pixel only when it is *available*: traced
before the pass (``known``), or, with ``oracle`` (every colour of the frame is
known in advance), traced at all. A cell that needs a pixel not available yet
(a corner, its probe, a cut point it must test its children on) is left
*open*: the pass marks the missing pixels and goes no deeper there, the
caller traces them and runs the next pass.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .kernels import _cell_ok

__all__ = ["checked2d_pass"]


@njit(cache=True, inline="always")
def _chan(c, y, x, sh):
    return (np.int64(c[y, x]) >> sh) & 255


@njit(cache=True, inline="always")
def _fill_1d(p, q, n, i, linear):
    """CONTRACT section 3's fill of one channel at offset ``i`` of ``n``."""
    if linear:
        return (p * (n - i) + q * i + n // 2) // n
    return (p + q) >> 1


@njit(cache=True, inline="always")
def _fill_value(c, linear, x0, x1, y0, y1, x, y, sh):
    """The ``refine2d`` fill of channel ``sh`` of cell ``(x0..x1, y0..y1)`` at ``(x, y)``."""
    nx = x1 - x0
    ny = y1 - y0
    i = x - x0
    j = y - y0
    if j == 0 or j == ny:
        yy = y0 if j == 0 else y1
        return _fill_1d(_chan(c, yy, x0, sh), _chan(c, yy, x1, sh), nx, i, linear)
    if i == 0 or i == nx:
        xx = x0 if i == 0 else x1
        return _fill_1d(_chan(c, y0, xx, sh), _chan(c, y1, xx, sh), ny, j, linear)
    a = _chan(c, y0, x0, sh)
    b = _chan(c, y0, x1, sh)
    cc = _chan(c, y1, x0, sh)
    d = _chan(c, y1, x1, sh)
    if linear:
        return (a * ((nx - i) * (ny - j)) + b * (i * (ny - j)) + cc * ((nx - i) * j)
                + d * (i * j) + (nx * ny) // 2) // (nx * ny)
    return (a + b + cc + d) >> 2


@njit(cache=True, inline="always")
def _agrees(c, ids, mask, eps, linear, x0, x1, y0, y1, x, y):
    """Traced pixel ``(x, y)`` is within ``eps`` of the cell's fill in every channel, same ID bits."""
    if mask != 0 and ((np.int64(ids[y, x]) ^ np.int64(ids[y0, x0])) & mask) != 0:
        return False
    for k in range(3):
        sh = 16 - 8 * k
        diff = _chan(c, y, x, sh) - _fill_value(c, linear, x0, x1, y0, y1, x, y, sh)
        if diff >= eps or -diff >= eps:
            return False
    return True


@njit(cache=True)
def _edges_agree(c, ids, mask, eps, linear, x0, x1, y0, y1, traced, known, oracle):
    """Every available traced pixel on the cell's four edges (corners aside) agrees with it."""
    for x in range(x0 + 1, x1):
        for y in (y0, y1):
            if (traced[y, x] and (oracle or known[y, x])
                    and not _agrees(c, ids, mask, eps, linear, x0, x1, y0, y1, x, y)):
                return False
    for y in range(y0 + 1, y1):
        for x in (x0, x1):
            if (traced[y, x] and (oracle or known[y, x])
                    and not _agrees(c, ids, mask, eps, linear, x0, x1, y0, y1, x, y)):
                return False
    return True


@njit(cache=True, inline="always")
def _need(traced, known, oracle, y, x):
    """Mark ``(x, y)`` traced; return (newly marked, available to read in this pass)."""
    new = not traced[y, x]
    if new:
        traced[y, x] = True
    if oracle:
        return new, True
    return new, known[y, x]


@njit(cache=True, inline="always")
def _cell_verdict(c, ids, mask, eps, contrast, linear, probe, recheck, traced, known, oracle,
                  x0, x1, y0, y1, d):
    """The verdict on a cell whose corners are available: its corner test, then (at a depth
    below ``probe``) the probe of its centre, then (``recheck``) its traced edge pixels.
    Returns ``(verdict, newly marked)``: 1 OK, 0 failed, -1 waiting for the probe's ray."""
    good = _cell_ok(c, ids, mask, eps, contrast, x0, x1, y0, y1)
    fresh = 0
    if good and d < probe:
        px = (x0 + x1) // 2 if x1 - x0 > 1 else x0
        py = (y0 + y1) // 2 if y1 - y0 > 1 else y0
        fresh, avail = _need(traced, known, oracle, py, px)
        if not avail:
            return -1, fresh
        good = _agrees(c, ids, mask, eps, linear, x0, x1, y0, y1, px, py)
    if good and recheck:
        # Only the edges can hold traced pixels besides the probe (checked above): a
        # pixel strictly inside a cell is traced only by the cell's own probe or its
        # children, and a cell with children failed for good.
        good = _edges_agree(c, ids, mask, eps, linear, x0, x1, y0, y1, traced, known, oracle)
    return (1 if good else 0), fresh


@njit(cache=True, inline="always")
def _need_split(traced, known, oracle, x0, x1, y0, y1):
    """Marks the pixels the children of a failed cell need: the midpoints of the edges
    it splits and its centre. Returns ``(newly marked, all of them available)``."""
    xcut = x1 - x0 > 1
    ycut = y1 - y0 > 1
    xm = (x0 + x1) // 2
    ym = (y0 + y1) // 2
    fresh = 0
    ready = True
    if xcut:
        for yy in (y0, y1):
            new, avail = _need(traced, known, oracle, yy, xm)
            fresh += new
            ready &= avail
    if ycut:
        for xx in (x0, x1):
            new, avail = _need(traced, known, oracle, ym, xx)
            fresh += new
            ready &= avail
    if xcut and ycut:
        new, avail = _need(traced, known, oracle, ym, xm)
        fresh += new
        ready &= avail
    return fresh, ready


@njit(cache=True)
def checked2d_pass(c, known, oracle, ids, mask, eps, contrast, linear, probe, recheck, gx, gy,
                   dirty, traced, cells, ok_hist, fail_hist):
    """One pass of ``refine2d`` with ``probe`` and ``recheck`` (``docs/METHODS.md`` section 6).

    Inputs: colours ``c`` (H, W), readable where available; ``known`` (H, W)
    the pixels traced before the pass (ignored with ``oracle``); ``contrast``:
    the corner test is Mitchell's (section 5; ``refine2d`` alone); ``probe``
    the number of depths whose corner-OK cells are probed at their centre;
    ``recheck``: a cell is OK only if every available traced pixel of its
    closed area agrees with its fill. In/out: ``traced`` (the grid must be
    marked). ``dirty`` (grid rows, grid columns) says which grid cells the
    pass walks (a grid cell none of whose pixels was traced since its last
    walk would mark nothing new). Outputs: ``cells`` (5, capacity) x0, x1,
    y0, y1, depth of the OK cells of the walked grid cells; their OK and
    failed cells by depth. Returns ``(OK cells, pixels
    newly marked, open cells)``.
    """
    nyr = max(gy.size - 1, 1)
    nxr = max(gx.size - 1, 1)
    st = np.zeros((5, 4 * 64 + 8), dtype=np.int64)
    n = 0
    fresh = 0
    opened = 0
    for j in range(nyr):
        for i in range(nxr):
            if not dirty[j, i]:
                continue
            st[0, 0] = gx[i]
            st[1, 0] = gx[min(i + 1, gx.size - 1)]
            st[2, 0] = gy[j]
            st[3, 0] = gy[min(j + 1, gy.size - 1)]
            st[4, 0] = 0
            top = 1
            while top > 0:
                top -= 1
                x0 = st[0, top]
                x1 = st[1, top]
                y0 = st[2, top]
                y1 = st[3, top]
                d = st[4, top]
                xcut = x1 - x0 > 1
                ycut = y1 - y0 > 1
                if not xcut and not ycut:
                    continue
                if not oracle and not (known[y0, x0] and known[y0, x1] and known[y1, x0]
                                       and known[y1, x1]):
                    opened += 1
                    continue
                xm = (x0 + x1) // 2
                ym = (y0 + y1) // 2
                verdict, new = _cell_verdict(c, ids, mask, eps, contrast, linear, probe, recheck,
                                             traced, known, oracle, x0, x1, y0, y1, d)
                fresh += new
                if verdict < 0:
                    opened += 1
                    continue
                if verdict:
                    ok_hist[d] += 1
                    cells[0, n] = x0
                    cells[1, n] = x1
                    cells[2, n] = y0
                    cells[3, n] = y1
                    cells[4, n] = d
                    n += 1
                    continue
                fail_hist[d] += 1
                new, ready = _need_split(traced, known, oracle, x0, x1, y0, y1)
                fresh += new
                if not ready:
                    opened += 1
                    continue
                for b in range(2 if ycut else 1):
                    for a in range(2 if xcut else 1):
                        st[0, top] = x0 if a == 0 else xm
                        st[1, top] = (xm if xcut else x1) if a == 0 else x1
                        st[2, top] = y0 if b == 0 else ym
                        st[3, top] = (ym if ycut else y1) if b == 0 else y1
                        st[4, top] = d + 1
                        top += 1
    return n, fresh, opened


@njit(cache=True)
def fill_cells(c, x0, x1, y0, y1, linear, out):
    """Write the ``refine2d`` fill of cells into ``out`` (H, W), every pixel but the corners.

    Cells are written in the order given (deeper cells after shallower ones,
    so the deepest OK cell's fill is what remains, ``docs/METHODS.md``
    section 2); ``c`` (H, W) holds the traced colours.
    """
    for k in range(x0.size):
        a0, a1, b0, b1 = x0[k], x1[k], y0[k], y1[k]
        for y in range(b0, b1 + 1):
            for x in range(a0, a1 + 1):
                if (x == a0 or x == a1) and (y == b0 or y == b1):
                    continue
                v = np.int64(0)
                for sh in (16, 8, 0):
                    v |= _fill_value(c, linear, a0, a1, b0, b1, x, y, sh) << sh
                out[y, x] = v

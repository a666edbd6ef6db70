"""Compiled walk of ``refine2d`` with the checks of what the grid skipped (``probe``, ``recheck``).

``docs/METHODS.md`` section 6 is the definition (section 2 with ``probe = 0``,
``recheck = 0``: then one pass is the whole ``refine2d`` walk); this is its pseudo-code as
plain loops compiled with numba. :func:`checked2d_pass` is one *pass* over every grid
cell's quadtree, depth first; :func:`golden.refine2d_checks.checked_cells_by_passes` repeats
passes until one traces nothing new (the least fixpoint of the definition). With every
colour known in advance, :func:`golden.check_fixpoint.checked2d_fixpoint` reaches the same
fixpoint with a queue of grid cells, walking again only those whose verdicts a new pixel
changes.

A pass reads the colour of a pixel only when it is *available*: traced
before the pass (``known``), or, with ``oracle`` (every colour of the frame is
known in advance), traced at all. A cell that needs a pixel not available yet
(a corner, its probe, a cut point it must test its children on) is left
*open*: the pass marks the missing pixels and goes no deeper there, the
caller traces them and runs the next pass.

The kernels are compiled with numba's ``error_model="numpy"`` (no check for a
division by zero, which none of them can make: every divisor is a cell's side or
area, at least 1), which makes them about a tenth faster.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .fill_kernels import fill_run, reciprocal
from .kernels import _cell_ok

__all__ = ["checked2d_pass", "fill_cells"]

#: Room of a walk's stack: a cell's children replace it, so at most 3 more per depth (<= 6).
_STACK = 4 * 64 + 8


@njit(cache=True, inline="always", error_model="numpy")
def _chan(c, y, x, sh):
    return (np.int64(c[y, x]) >> sh) & 255


@njit(cache=True, inline="always", error_model="numpy")
def _fill_1d(p, q, n, i, linear):
    """CONTRACT section 3's fill of one channel at offset ``i`` of ``n`` (``n <= 64``; the
    division by :func:`golden.fill_kernels.reciprocal`)."""
    if linear:
        return ((p * (n - i) + q * i + n // 2) * reciprocal(n)) >> 32
    return (p + q) >> 1


@njit(cache=True, inline="always", error_model="numpy")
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
    if linear:                            # nx ny <= 64 x 16: by reciprocal
        return ((a * ((nx - i) * (ny - j)) + b * (i * (ny - j)) + cc * ((nx - i) * j)
                 + d * (i * j) + (nx * ny) // 2) * reciprocal(nx * ny)) >> 32
    return (a + b + cc + d) >> 2


@njit(cache=True, inline="always", error_model="numpy")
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


@njit(cache=True, inline="always", error_model="numpy")
def _edge_agrees(c, ids, mask, eps, linear, traced, known, oracle, xa, ya, dx, dy, n, id0):
    """Every available traced pixel strictly between the end pixels ``(xa, ya)`` and ``(xa + n
    dx, ya + n dy)`` of a cell's edge agrees with the edge's fill (:func:`_agrees`: the 1D
    fill of those ends, here with the division by a reciprocal) and has the ID bits ``id0``."""
    if n < 2:
        return True
    p = np.int64(c[ya, xa])
    q = np.int64(c[ya + n * dy, xa + n * dx])
    inv = reciprocal(n)
    half = n // 2
    for k in range(1, n):
        x = xa + k * dx
        y = ya + k * dy
        if not traced[y, x] or not (oracle or known[y, x]):
            continue
        if mask != 0 and ((np.int64(ids[y, x]) ^ id0) & mask) != 0:
            return False
        v = np.int64(c[y, x])
        for sh in (16, 8, 0):
            a = (p >> sh) & 255
            b = (q >> sh) & 255
            want = ((a * (n - k) + b * k + half) * inv) >> 32 if linear else (a + b) >> 1
            diff = ((v >> sh) & 255) - want
            if diff >= eps or -diff >= eps:
                return False
    return True


@njit(cache=True, error_model="numpy")
def _edges_agree(c, ids, mask, eps, linear, x0, x1, y0, y1, traced, known, oracle):
    """Every available traced pixel on the cell's four edges (corners aside) agrees with it
    (:func:`_agrees`)."""
    nx = x1 - x0
    ny = y1 - y0
    id0 = np.int64(ids[y0, x0]) if mask != 0 else np.int64(0)
    return (_edge_agrees(c, ids, mask, eps, linear, traced, known, oracle, x0, y0, 1, 0, nx, id0)
            and _edge_agrees(c, ids, mask, eps, linear, traced, known, oracle, x0, y1, 1, 0, nx,
                             id0)
            and _edge_agrees(c, ids, mask, eps, linear, traced, known, oracle, x0, y0, 0, 1, ny,
                             id0)
            and _edge_agrees(c, ids, mask, eps, linear, traced, known, oracle, x1, y0, 0, 1, ny,
                             id0))


@njit(cache=True, inline="always", error_model="numpy")
def _need(traced, known, oracle, y, x):
    """Mark ``(x, y)`` traced; return (newly marked, available to read in this pass)."""
    new = not traced[y, x]
    if new:
        traced[y, x] = True
    if oracle:
        return new, True
    return new, known[y, x]


@njit(cache=True, inline="always", error_model="numpy")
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


@njit(cache=True, inline="always", error_model="numpy")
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


@njit(cache=True, inline="always", error_model="numpy")
def _push_children(st, top, x0, x1, y0, y1, d):
    """Push the two or four children of a failed cell on the walk's stack; the new top."""
    xcut = x1 - x0 > 1
    ycut = y1 - y0 > 1
    xm = (x0 + x1) // 2
    ym = (y0 + y1) // 2
    for b in range(2 if ycut else 1):
        for a in range(2 if xcut else 1):
            st[0, top] = x0 if a == 0 else xm
            st[1, top] = (xm if xcut else x1) if a == 0 else x1
            st[2, top] = y0 if b == 0 else ym
            st[3, top] = (ym if ycut else y1) if b == 0 else y1
            st[4, top] = d + 1
            top += 1
    return top


@njit(cache=True, inline="always", error_model="numpy")
def _pop(st, top):
    """Take the top cell off the walk's stack: ``(top, x0, x1, y0, y1, depth)``."""
    top -= 1
    return top, st[0, top], st[1, top], st[2, top], st[3, top], st[4, top]


@njit(cache=True, inline="always", error_model="numpy")
def _push_root(st, gx, gy, i, j):
    """Put grid cell ``(i, j)`` (column, row) alone on the walk's stack."""
    st[0, 0] = gx[i]
    st[1, 0] = gx[min(i + 1, gx.size - 1)]
    st[2, 0] = gy[j]
    st[3, 0] = gy[min(j + 1, gy.size - 1)]
    st[4, 0] = 0


@njit(cache=True, error_model="numpy")
def _mark_log(levels):
    """An empty log of the cells that mark pixels in one grid cell's walks (each cell
    of its quadtree at most once: a cell that fails stays failed): column 0 row 0 the
    count, then per cell x0, x1, y0, y1 and the clock after its marks."""
    most = 1
    for _ in range(levels + 1):
        most = 4 * most + 1
    return np.zeros((5, most + 1), dtype=np.int64)


@njit(cache=True, inline="always", error_model="numpy")
def _log_marks(log, x0, x1, y0, y1, clock):
    """Log that the cell ``x0..x1, y0..y1`` marked pixels (in its closed area), the clock
    ``clock`` after them."""
    k = log[0, 0] + 1
    log[0, k] = x0
    log[1, k] = x1
    log[2, k] = y0
    log[3, k] = y1
    log[4, k] = clock
    log[0, 0] = k


@njit(cache=True, inline="always", error_model="numpy")
def _marked_near(log, since, x0, x1, y0, y1):
    """A cell logged after the clock ``since`` (so marking after it) touches the closed area
    ``x0..x1, y0..y1``: only then can a pixel of its edges have been marked since."""
    for k in range(log[0, 0], 0, -1):
        if log[4, k] <= since:
            return False
        if log[0, k] <= x1 and x0 <= log[1, k] and log[2, k] <= y1 and y0 <= log[3, k]:
            return True
    return False


@njit(cache=True, inline="always", error_model="numpy")
def _walk(c, ids, mask, eps, contrast, linear, probe, recheck, traced, known, oracle, clock, st,
          top, left, right, upper, lower, cells, n, ok_hist, fail_hist, log):
    """Walk the cells on the stack ``st`` (``top`` of them: a grid cell, or the children of
    a cell of the grid cell ``left..right, upper..lower``) and below them, depth first.

    Appends its OK cells (x0, x1, y0, y1, depth, clock at the verdict) to
    ``cells`` from column ``n``; counts OK and failed cells by depth; marks
    the pixels it needs, counting them on ``clock``. Returns ``(n, clock,
    open cells, sides)``: bit 0, 1, 2, 3 of ``sides`` set when a pixel may
    have been marked on the grid cell's top, bottom, left, right side (by
    a cell on that side). Each cell that marks is logged (:func:`_log_marks`).
    """
    opened = 0
    sides = 0
    while top > 0:
        top, x0, x1, y0, y1, d = _pop(st, top)
        if x1 - x0 <= 1 and y1 - y0 <= 1:
            continue
        if not oracle and not (known[y0, x0] and known[y0, x1] and known[y1, x0]
                               and known[y1, x1]):
            opened += 1
            continue
        verdict, new = _cell_verdict(c, ids, mask, eps, contrast, linear, probe, recheck, traced,
                                     known, oracle, x0, x1, y0, y1, d)
        clock += new
        if new:                          # the probe: on a side only where the cell is thin
            px = (x0 + x1) // 2 if x1 - x0 > 1 else x0
            py = (y0 + y1) // 2 if y1 - y0 > 1 else y0
            sides |= _sides_of(px, px, py, py, left, right, upper, lower)
            _log_marks(log, x0, x1, y0, y1, clock)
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
            cells[5, n] = clock
            n += 1
            continue
        fail_hist[d] += 1
        new, ready = _need_split(traced, known, oracle, x0, x1, y0, y1)
        clock += new
        if new:                          # the cut points lie on the cell's edges
            sides |= _sides_of(x0, x1, y0, y1, left, right, upper, lower)
            _log_marks(log, x0, x1, y0, y1, clock)
        if not ready:
            opened += 1
            continue
        top = _push_children(st, top, x0, x1, y0, y1, d)
    return n, clock, opened, sides


@njit(cache=True, inline="always", error_model="numpy")
def _sides_of(x0, x1, y0, y1, left, right, upper, lower):
    """Bits of the sides (top, bottom, left, right) of a grid cell that the area
    ``x0..x1, y0..y1`` touches."""
    return ((1 if y0 == upper else 0) | (2 if y1 == lower else 0) | (4 if x0 == left else 0)
            | (8 if x1 == right else 0))


@njit(cache=True, inline="always", error_model="numpy")
def _bounds(gx, gy, i, j):
    """The closed area ``x_lo, x_hi, y_lo, y_hi`` of grid cell ``(i, j)``."""
    return gx[i], gx[min(i + 1, gx.size - 1)], gy[j], gy[min(j + 1, gy.size - 1)]


@njit(cache=True, error_model="numpy")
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
    walk would mark nothing new). Outputs: ``cells`` (6, capacity) x0, x1,
    y0, y1, depth of the OK cells of the walked grid cells (row 5 is scratch);
    their OK and failed cells by depth. Returns ``(OK cells, pixels newly
    marked, open cells)``.
    """
    st = np.zeros((5, _STACK), dtype=np.int64)
    log = _mark_log(ok_hist.size - 1)
    n = 0
    fresh = 0
    opened = 0
    for j in range(max(gy.size - 1, 1)):
        for i in range(max(gx.size - 1, 1)):
            if not dirty[j, i]:
                continue
            _push_root(st, gx, gy, i, j)
            x_lo, x_hi, y_lo, y_hi = _bounds(gx, gy, i, j)
            log[0, 0] = 0
            n, fresh, op, _ = _walk(c, ids, mask, eps, contrast, linear, probe, recheck, traced,
                                    known, oracle, fresh, st, 1, x_lo, x_hi, y_lo, y_hi, cells, n,
                                    ok_hist, fail_hist, log)
            opened += op
    return n, fresh, opened


@njit(cache=True, error_model="numpy")
def fill_cells(c, x0, x1, y0, y1, linear, out):
    """Write the ``refine2d`` fill of cells into ``out`` (H, W), every pixel but the corners.

    Cells are written in the order given (deeper cells after shallower ones,
    so the deepest OK cell's fill is what remains, ``docs/METHODS.md``
    section 2); ``c`` (H, W) holds the traced colours. The values are those
    of :func:`_fill_value` at every pixel (tested), computed a run of pixels
    at a time: an edge by the 1D fill of its end pixels, each inner row by
    blend of ``A = a (ny - j) + c j`` and ``B = b (ny - j) + d j`` over
    ``nx`` divided by ``nx ny`` (the bilinear fill's sum regrouped), the
    average fill a constant per run.
    """
    for k in range(x0.size):
        a0, a1, b0, b1 = x0[k], x1[k], y0[k], y1[k]
        nx = a1 - a0
        ny = b1 - b0
        tl = np.int64(c[b0, a0])
        tr = np.int64(c[b0, a1])
        bl = np.int64(c[b1, a0])
        br = np.int64(c[b1, a1])
        pa = (tl >> 16) & 255, (tl >> 8) & 255, tl & 255
        pb = (tr >> 16) & 255, (tr >> 8) & 255, tr & 255
        pc = (bl >> 16) & 255, (bl >> 8) & 255, bl & 255
        pd = (br >> 16) & 255, (br >> 8) & 255, br & 255
        if nx > 1:                        # the top and bottom edges
            fill_run(out, b0, a0 + 1, 0, 1, nx - 1, pa[0], pa[1], pa[2], pb[0], pb[1], pb[2],
                      nx, 1, nx, linear)
            if ny > 0:
                fill_run(out, b1, a0 + 1, 0, 1, nx - 1, pc[0], pc[1], pc[2], pd[0], pd[1],
                          pd[2], nx, 1, nx, linear)
        if ny > 1:                        # the left and right edges
            fill_run(out, b0 + 1, a0, 1, 0, ny - 1, pa[0], pa[1], pa[2], pc[0], pc[1], pc[2],
                      ny, 1, ny, linear)
            if nx > 0:
                fill_run(out, b0 + 1, a1, 1, 0, ny - 1, pb[0], pb[1], pb[2], pd[0], pd[1],
                          pd[2], ny, 1, ny, linear)
        if nx < 2 or ny < 2:
            continue
        if not linear:                    # the inside: the floor of the mean of the corners
            v = np.int64(0)
            for m in range(3):
                v = (v << 8) | ((pa[m] + pb[m] + pc[m] + pd[m]) >> 2)
            for y in range(b0 + 1, b1):
                for x in range(a0 + 1, a1):
                    out[y, x] = v
            continue
        for j in range(1, ny):           # the inside: bilinear, a row at a time
            u = ny - j
            fill_run(out, b0 + j, a0 + 1, 0, 1, nx - 1,
                      pa[0] * u + pc[0] * j, pa[1] * u + pc[1] * j, pa[2] * u + pc[2] * j,
                      pb[0] * u + pd[0] * j, pb[1] * u + pd[1] * j, pb[2] * u + pd[2] * j,
                      nx, 1, nx * ny, True)

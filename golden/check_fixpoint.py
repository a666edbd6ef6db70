"""``refine2d`` with ``probe`` and ``recheck`` to its fixpoint by a queue of grid cells.

With every colour known in advance, :func:`checked2d_fixpoint` gives what repeating
:func:`golden.check_kernels.checked2d_pass` until a pass marks nothing new gives
(``docs/METHODS.md`` section 6), walking again only the grid cells whose verdicts a new
pixel changes. Compiled with numba, ``error_model="numpy"`` as the walk it builds on.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .check_kernels import (_STACK, _bounds, _edges_agree, _log_marks, _mark_log, _marked_near,
                            _need_split, _pop, _push_children, _push_root, _sides_of, _walk)

__all__ = ["checked2d_fixpoint"]


@njit(cache=True, error_model="numpy")
def _walk_again(c, ids, mask, eps, contrast, linear, probe, traced, st, cells, old, old_end, n,
                clock, before, dirty, left, right, upper, lower, scratch, log):
    """Walk a grid cell again (``recheck``, every colour known) from its last walk's OK cells
    ``cells[:, old:old_end]``: the walk's cells that failed fail again (more traced pixels
    never pass a cell; their cut points are traced), and an OK cell's corners and probe
    pass again, so only its edges are judged again, and only where they can hold a pixel
    marked since its verdict: OK cells judged before the clock ``before`` (a later mark of
    the grid cell's own walk), and those on a side of the grid cell in the bits ``dirty``
    (a neighbour's marks; ``before = 0``: the walk's clock starts again, so the cells not
    judged again count as judged before all of its marks). The OK cells that still pass
    are copied, each that fails now is replaced by the walk of its children, in place:
    the walk's order is kept. Appends from column ``n``; returns ``(n, clock, sides)``
    (:func:`_walk`)."""
    sides = 0
    for e in range(old, old_end):
        x0 = cells[0, e]
        x1 = cells[1, e]
        y0 = cells[2, e]
        y1 = cells[3, e]
        d = cells[4, e]
        judged = cells[5, e]
        if judged >= before and not _sides_of(x0, x1, y0, y1, left, right, upper, lower) & dirty:
            cells[:, n] = cells[:, e]    # not judged again: as judged then (this walk's
            cells[5, n] = judged if before else 0    # clock), or before all of this walk
            n += 1
            continue
        if _edges_agree(c, ids, mask, eps, linear, x0, x1, y0, y1, traced, traced, True):
            cells[:, n] = cells[:, e]
            cells[5, n] = clock          # still agrees now
            n += 1
            continue
        new, _ = _need_split(traced, traced, True, x0, x1, y0, y1)
        clock += new
        if new:
            sides |= _sides_of(x0, x1, y0, y1, left, right, upper, lower)
            _log_marks(log, x0, x1, y0, y1, clock)
        top = _push_children(st, 0, x0, x1, y0, y1, d)
        n, clock, _, more = _walk(c, ids, mask, eps, contrast, linear, probe, True, traced, traced,
                                  True, clock, st, top, left, right, upper, lower, cells, n,
                                  scratch, scratch, log)
        sides |= more
    return n, clock, sides


@njit(cache=True, error_model="numpy")
def _compact(pool, first, count, room):
    """A pool holding only each grid cell's live range of OK cells, with ``room`` free columns."""
    live = 0
    for g in range(count.size):
        live += count[g]
    out = np.empty((pool.shape[0], 2 * (live + room)), dtype=np.int64)
    n = 0
    for g in range(count.size):
        out[:, n:n + count[g]] = pool[:, first[g]:first[g] + count[g]]
        first[g] = n
        n += count[g]
    return out, n


@njit(cache=True, inline="always", error_model="numpy")
def _enqueue(queue, queued, head, waiting, g):
    """Put grid cell ``g`` (not queued) at the back of the ring ``queue``; the new length."""
    queued[g] = True
    queue[(head + waiting) % queue.size] = g
    return waiting + 1


@njit(cache=True, error_model="numpy")
def _fails_on_side(c, ids, mask, eps, linear, traced, pool, first, count, side, line):
    """One of a grid cell's OK cells ``first .. first + count - 1`` with an edge on ``line``
    (its bottom, top, right or left one for ``side`` 0, 1, 2, 3) no longer agrees with
    every traced pixel of its edges."""
    row = 3 if side == 0 else 2 if side == 1 else 1 if side == 2 else 0
    for e in range(first, first + count):
        if pool[row, e] == line and not _edges_agree(c, ids, mask, eps, linear, pool[0, e],
                                                     pool[1, e], pool[2, e], pool[3, e],
                                                     traced, traced, True):
            return True
    return False


@njit(cache=True, error_model="numpy")
def _notify_neighbours(c, ids, mask, eps, linear, traced, pool, first, count, walked, queue,
                       queued, head, waiting, dirty, sides, g, i, j, nxr, nyr, x_lo, x_hi, y_lo,
                       y_hi):
    """After grid cell ``g`` marked pixels on the sides in ``sides``: the walked neighbour
    across each such side is told (``dirty``), and queued again when one of its OK cells on
    that side no longer agrees. Returns the new count of waiting grid cells."""
    for side in range(4):            # the neighbour across each side that got a mark
        if not sides & (1 << side):
            continue
        if side < 2:
            jj = j - 1 if side == 0 else j + 1
            h = -1 if jj < 0 or jj >= nyr else g + (jj - j) * nxr
            line = y_lo if side == 0 else y_hi
        else:
            ii = i - 1 if side == 2 else i + 1
            h = -1 if ii < 0 or ii >= nxr else g + ii - i
            line = x_lo if side == 2 else x_hi
        if h < 0 or not walked[h]:    # not walked yet: its first walk sees every mark
            continue
        facing = 1 << (side ^ 1)        # top <-> bottom, left <-> right
        if queued[h]:
            dirty[h] |= facing
        elif _fails_on_side(c, ids, mask, eps, linear, traced, pool, first[h], count[h],
                            side, line):
            dirty[h] |= facing
            waiting = _enqueue(queue, queued, head, waiting, h)
    return waiting


@njit(cache=True, error_model="numpy")
def _gather(gx, gy, st, pool, first, count, ncell, nxr, levels):
    """The fixpoint's result from each grid cell's last walk: the OK cells by depth (grid
    cells in raster order within one), and the OK and failed cells by depth, the failed ones
    counted by replaying each walk along its OK cells."""
    ok_hist = np.zeros(levels + 1, dtype=np.int64)
    fail_hist = np.zeros(levels + 1, dtype=np.int64)
    for g in range(ncell):                # each walk replayed
        j = g // nxr
        _push_root(st, gx, gy, g - j * nxr, j)
        e = first[g]
        end = e + count[g]
        top = 1
        while top > 0:
            top, x0, x1, y0, y1, d = _pop(st, top)
            if x1 - x0 <= 1 and y1 - y0 <= 1:
                continue
            if (e < end and pool[0, e] == x0 and pool[1, e] == x1 and pool[2, e] == y0
                    and pool[3, e] == y1 and pool[4, e] == d):
                ok_hist[d] += 1
                e += 1
                continue
            fail_hist[d] += 1
            top = _push_children(st, top, x0, x1, y0, y1, d)
    at = np.zeros(levels + 2, dtype=np.int64)   # the cells by depth, each depth in that order
    for d in range(levels + 1):
        at[d + 1] = at[d] + ok_hist[d]
    cells = np.empty((5, at[levels + 1]), dtype=np.int64)
    for g in range(ncell):
        for e in range(first[g], first[g] + count[g]):
            d = pool[4, e]
            cells[:, at[d]] = pool[:5, e]
            at[d] += 1
    return cells, ok_hist, fail_hist


@njit(cache=True, error_model="numpy")
def checked2d_fixpoint(c, ids, mask, eps, contrast, linear, probe, recheck, gx, gy, traced,
                       levels):
    """``refine2d`` with ``probe`` and ``recheck`` to its fixpoint, every colour known in advance.

    The same definition as repeating :func:`checked2d_pass` (with ``oracle``)
    until a pass marks nothing new, computed with a queue of grid cells
    instead of passes. Every grid cell is walked once; it is walked again
    only when an OK cell of its last walk no longer agrees with the traced
    pixels of its edges (more traced pixels only fail more cells, and an OK
    cell's verdict reads only its corners, its probe and the traced pixels of
    its edges, so otherwise a walk would repeat the last one exactly). That
    is checked, after a walk that marked pixels, on its own OK cells judged
    before the last mark, and on the neighbours' OK cells on each side of the
    grid cell that a marking cell touches. When the queue is empty, each grid cell's last
    walk is what a last full pass would give, so its OK cells (in the walk's
    order, grid cells in raster order) are the result; the failed cells are
    counted by replaying the walks along them. Without ``recheck`` no
    verdict reads marks, so each grid cell is walked once.

    In/out: ``traced`` (H, W), the grid marked. Returns ``(cells, ok_hist,
    fail_hist)``: the OK cells (5, n) x0, x1, y0, y1, depth, by depth (in
    the order above within one), and the OK and failed cells by depth
    (``levels + 1`` entries).
    """
    nyr = max(gy.size - 1, 1)
    nxr = max(gx.size - 1, 1)
    ncell = nyr * nxr
    st = np.zeros((5, _STACK), dtype=np.int64)
    walked = np.zeros(ncell, dtype=np.bool_)
    most = 1                               # OK cells one walk can give: a full quadtree
    for _ in range(levels + 1):
        most = 4 * most + 1
    pool = np.empty((6, 2 * (ncell + most)), dtype=np.int64)
    pn = 0
    first = np.zeros(ncell, dtype=np.int64)
    count = np.zeros(ncell, dtype=np.int64)
    queue = np.arange(ncell + 1, dtype=np.int64)   # a ring of the grid cells to walk
    queued = np.ones(ncell, dtype=np.bool_)
    head = 0
    waiting = ncell
    dirty = np.zeros(ncell, dtype=np.int64)      # sides a neighbour marked since the last walk
    log = _mark_log(levels)
    scratch = np.zeros(levels + 1, dtype=np.int64)
    while waiting:
        g = queue[head]
        head = head + 1 if head < ncell else 0
        waiting -= 1
        queued[g] = False
        j = g // nxr
        i = g - j * nxr
        x_lo, x_hi, y_lo, y_hi = _bounds(gx, gy, i, j)
        clock = 0
        sides = 0
        again = walked[g]
        log[0, 0] = 0
        before = 0
        marked = dirty[g]
        dirty[g] = 0
        while True:                      # its walk, then again while its own marks fail cells
            if pn + count[g] + most > pool.shape[1]:
                pool, pn = _compact(pool, first, count, count[g] + most)
            start = pn
            if again:
                pn, clock, more = _walk_again(c, ids, mask, eps, contrast, linear, probe, traced,
                                              st, pool, first[g], first[g] + count[g], pn,
                                              clock, before, marked, x_lo, x_hi, y_lo, y_hi,
                                              scratch, log)
                marked = 0
            else:
                _push_root(st, gx, gy, i, j)
                pn, clock, _, more = _walk(c, ids, mask, eps, contrast, linear, probe, recheck,
                                           traced, traced, True, clock, st, 1, x_lo, x_hi, y_lo,
                                           y_hi, pool, pn, scratch, scratch, log)
                walked[g] = True
            first[g] = start
            count[g] = pn - start
            sides |= more
            again = False
            if recheck:
                for e in range(start, pn):   # an OK cell judged before a later mark fails now?
                    if pool[5, e] < clock and _marked_near(
                            log, pool[5, e], pool[0, e], pool[1, e], pool[2, e], pool[3, e]
                    ) and not _edges_agree(c, ids, mask, eps, linear, pool[0, e], pool[1, e],
                                           pool[2, e], pool[3, e], traced, traced, True):
                        again = True
                        before = clock
                        break
            if not again:
                break
        if not recheck or clock == 0:
            continue
        waiting = _notify_neighbours(c, ids, mask, eps, linear, traced, pool, first, count,
                                     walked, queue, queued, head, waiting, dirty, sides, g, i, j,
                                     nxr, nyr, x_lo, x_hi, y_lo, y_hi)
    return _gather(gx, gy, st, pool, first, count, ncell, nxr, levels)

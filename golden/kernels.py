"""Compiled (numba) scalar walks over a frame known in advance.

These are the pseudo-code of CONTRACT section 3 and ``docs/METHODS.md`` written
as plain loops, compiled with numba, for the modes whose rows depend on each
other or whose walk depends on every test (``fixed``, ``variable``, the
coherent ``refine``), and the corner test of ``refine2d`` (its walk is
:mod:`golden.check_kernels`). They read colours (and ID words) from the whole frame,
which the model may do when the trace callback is a
:class:`~golden.trace_source.FrameSource` (``TraceState.oracle``); the
caller then asks the source for exactly the pixels they mark as traced. The
tests check them against the scalar references and the on-demand paths.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from contract.limits import CONTRAST_FLOOR, CONTRAST_SCALE, CONTRAST_WEIGHTS

from .fill_kernels import fill_run

__all__ = ["walk_rows_kernel", "coherent_kernel"]

CONTRAST_W = CONTRAST_WEIGHTS  # R, G, B (a global tuple: a compile-time constant to numba)


@njit(cache=True, inline="always")
def _test(c, ids, mask, y, a, b, eps, contrast=False):
    """ok(c[y, a], c[y, b]) (``contrast``: the contrast test) and equal low ID bits.

    ``mask = 0``: colours only.
    """
    p = np.int64(c[y, a])
    q = np.int64(c[y, b])
    for k in range(3):
        sh = 16 - 8 * k
        u = (p >> sh) & 255
        v = (q >> sh) & 255
        if contrast:
            hi = max(u, v)
            lo = min(u, v)
            w = CONTRAST_W[k]
            if CONTRAST_SCALE * (hi - lo) >= w * eps * (hi + lo + CONTRAST_FLOOR):
                return False
            continue
        d = u - v
        if d < 0:
            d = -d
        if d >= eps:
            return False
    if mask != 0 and ((np.int64(ids[y, a]) ^ np.int64(ids[y, b])) & mask) != 0:
        return False
    return True


@njit(cache=True)
def walk_rows_kernel(c, ids, mask, eps, steps, variable, p_hi, p_lo, s_min, s_max,
                     traced, seg_x, seg_n, fails):
    """The fixed-step walk of every row (``variable``: with the step rule between rows).

    ``steps[0]`` is row 0's step; with ``variable`` the kernel writes each
    row's step into ``steps``. Outputs: ``traced`` (H, W) bool, ``seg_x``
    (H, W) the x0 of each row's OK segments (``seg_n`` of them), ``fails``
    the failed tests per row.
    """
    H, W = c.shape
    last = W - 1
    s = steps[0]
    for y in range(H):
        steps[y] = s
        x = 0
        traced[y, 0] = True
        n = 0
        f = 0
        while x < last:
            xt = x + s
            if xt <= last:
                traced[y, xt] = True
                if xt - x > 1:
                    if _test(c, ids, mask, y, x, xt, eps):
                        seg_x[y, n] = x
                        n += 1
                        x = xt
                        continue
                    f += 1
            x += 1
            traced[y, x] = True
        seg_n[y] = n
        fails[y] = f
        if variable:
            mx = (W - 1) // s
            if mx < 1:
                mx = 1
            pct = n / mx
            if pct >= p_hi:
                s = min(s + 1, s_max)
            elif pct < p_lo:
                s = max(s - 1, s_min)


@njit(cache=True)
def coherent_kernel(c, ids, mask, eps, s, stagger, coherence, traced, out, linear,
                    ok_hist, fail_hist, contrast):
    """``refine`` with coherence across rows (``docs/METHODS.md`` section 3).

    ``coherence`` false: the rows are independent, the paper's ``refine``
    (with ``stagger``, section 3's grid). ``contrast``: the contrast test
    (section 5) in place of the paper's. Outputs: ``traced`` (H, W) bool;
    ``out`` (H, W) gets the fill (CONTRACT section 3, ``linear`` or
    average) of the interior of every OK segment; OK and failed tests by
    depth.
    """
    H, W = c.shape
    last = W - 1
    inherit = np.zeros(W, dtype=np.bool_)
    nxt = np.zeros(W, dtype=np.bool_)
    pos = np.zeros(W, dtype=np.int64)
    stack0 = np.zeros(4 * W + 8, dtype=np.int64)
    stack1 = np.zeros(4 * W + 8, dtype=np.int64)
    stackd = np.zeros(4 * W + 8, dtype=np.int64)
    for y in range(H):
        o = ((s // 2 + 1) * y) % s if stagger else 0
        np_ = 0
        for x in range(W):
            on = x == 0 or x == last or (coherence and inherit[x])
            if not on:
                if o == 0:
                    on = x % s == 0
                else:
                    on = x >= o and (x - o) % s == 0
            if on:
                pos[np_] = x
                np_ += 1
                traced[y, x] = True
            nxt[x] = False
        for k in range(np_ - 1):
            top = 0
            stack0[0] = pos[k]
            stack1[0] = pos[k + 1]
            stackd[0] = 0
            top = 1
            while top > 0:
                top -= 1
                a = stack0[top]
                b = stack1[top]
                d = stackd[top]
                if b - a <= 1:
                    continue
                if _test(c, ids, mask, y, a, b, eps, contrast):
                    ok_hist[d] += 1
                    p = np.int64(c[y, a])
                    q = np.int64(c[y, b])
                    fill_run(out, y, a + 1, 0, 1, b - a - 1, (p >> 16) & 255, (p >> 8) & 255,
                             p & 255, (q >> 16) & 255, (q >> 8) & 255, q & 255, b - a, 1, b - a,
                             linear)
                    continue
                fail_hist[d] += 1
                nxt[a] = True
                nxt[b] = True
                m = (a + b) // 2
                traced[y, m] = True
                stack0[top] = m
                stack1[top] = b
                stackd[top] = d + 1
                stack0[top + 1] = a
                stack1[top + 1] = m
                stackd[top + 1] = d + 1
                top += 2
        for x in range(W):
            inherit[x] = nxt[x]


@njit(cache=True, inline="always")
def _cell_ok(c, ids, mask, eps, contrast, x0, x1, y0, y1):
    """The corner test of ``refine2d`` (``docs/METHODS.md`` sections 2, 4, 5)."""
    if eps <= 0:
        return False
    p0 = np.int64(c[y0, x0])
    p1 = np.int64(c[y0, x1])
    p2 = np.int64(c[y1, x0])
    p3 = np.int64(c[y1, x1])
    for k in range(3):
        sh = 16 - 8 * k
        a = (p0 >> sh) & 255
        b = (p1 >> sh) & 255
        d = (p2 >> sh) & 255
        e = (p3 >> sh) & 255
        hi = max(max(a, b), max(d, e))
        lo = min(min(a, b), min(d, e))
        if contrast:
            if CONTRAST_SCALE * (hi - lo) >= CONTRAST_W[k] * eps * (hi + lo + CONTRAST_FLOOR):
                return False
        elif hi - lo >= eps:
            return False
    if mask != 0:
        i0 = np.int64(ids[y0, x0])
        diff = ((i0 ^ np.int64(ids[y0, x1])) | (i0 ^ np.int64(ids[y1, x0]))
                | (i0 ^ np.int64(ids[y1, x1])))
        if (diff & mask) != 0:
            return False
    return True

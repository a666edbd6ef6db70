"""Compiled (numba) writing of the linear and average fills of runs of pixels.

One run is a line of pixels (a row or column of a cell's edge, an inner row of
a cell, a row segment) whose channels follow one 1D ramp: the fills of
CONTRACT section 3 and ``docs/METHODS.md`` section 2, exactly, without a
division per pixel.
"""

from __future__ import annotations

import numpy as np
from numba import njit

__all__ = ["MAX_DIV", "RECIPROCALS", "reciprocal", "fill_run"]

#: Largest divisor the fills divide by a reciprocal (:func:`reciprocal`): ``256 d**2 <= 2**32``.
#: The model's cells have ``nx ny <= 64 x 16``; larger ones (``cell_fill`` of any cell) divide.
MAX_DIV = 1 << 12


def _reciprocals():
    return np.array([0] + [((1 << 32) + d - 1) // d for d in range(1, MAX_DIV + 1)],
                    dtype=np.int64)


#: ``ceil(2**32 / d)`` for ``d = 1..MAX_DIV`` (entry 0 unused): a constant of the compiled code.
RECIPROCALS = _reciprocals()


@njit(cache=True, inline="always")
def reciprocal(div):
    """``ceil(2**32 / div)`` for ``1 <= div <= MAX_DIV``: for ``0 <= num <= 256 div``,
    ``(num * it) >> 32 == num // div`` (the error ``num (it div - 2**32) / (div 2**32)`` is
    below ``num / 2**32 <= 1 / div`` when ``num div <= 2**32``, i.e. ``256 div**2 <= 2**32``)."""
    return RECIPROCALS[div]


@njit(cache=True, inline="always")
def fill_run(out, y, x, dy, dx, count, p0, p1, p2, q0, q1, q2, n, i, div, linear):
    """Write ``count`` pixels from ``(x, y)`` in steps of ``(dx, dy)``: channel ``k`` is
    ``(p_k (n - i) + q_k i + div // 2) // div`` at offsets ``i, i + 1, ...`` (with ``div =
    n`` CONTRACT section 3's linear fill), exactly (up to ``MAX_DIV`` the division by
    :func:`reciprocal`; ``p_k, q_k <= 255 div / n``); ``average``: the floor of the mean
    of the 8-bit ``p_k``, ``q_k``."""
    if not linear:
        v = (((p0 + q0) >> 1) << 16) | (((p1 + q1) >> 1) << 8) | ((p2 + q2) >> 1)
        for t in range(count):
            out[y + dy * t, x + dx * t] = v
        return
    half = div // 2
    b0 = p0 * n + half
    b1 = p1 * n + half
    b2 = p2 * n + half
    if div > MAX_DIV:
        for t in range(count):
            k = i + t
            out[y + dy * t, x + dx * t] = (((b0 + (q0 - p0) * k) // div) << 16
                                           | ((b1 + (q1 - p1) * k) // div) << 8
                                           | ((b2 + (q2 - p2) * k) // div))
        return
    inv = reciprocal(div)
    for t in range(count):
        k = i + t
        out[y + dy * t, x + dx * t] = ((((b0 + (q0 - p0) * k) * inv) >> 32) << 16
                                       | (((b1 + (q1 - p1) * k) * inv) >> 32) << 8
                                       | (((b2 + (q2 - p2) * k) * inv) >> 32))

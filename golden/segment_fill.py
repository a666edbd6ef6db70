"""Fill of the interiors of OK segments, vectorised over many segments."""

from __future__ import annotations

import numpy as np

from .colour import _fill_average, _fill_linear

__all__ = ["segment_interiors"]


def segment_interiors(
    colours: np.ndarray,
    row_offset: np.ndarray,
    x0: np.ndarray,
    x1: np.ndarray,
    fill: str,
) -> tuple[np.ndarray, np.ndarray]:
    """Interior pixels of segments and their fill colours (SPEC section 3).

    Segment ``k`` spans pixels ``x0[k]..x1[k]`` of the row whose first pixel
    has flat index ``row_offset[k]``; its interior is ``x0 < x < x1`` with
    ``n = x1 - x0`` and ``i = x - x0``.

    Parameters
    ----------
    colours : numpy.ndarray of uint32
        Flat colours; the end pixels of every segment must be traced.
    row_offset, x0, x1 : numpy.ndarray of int64
        One entry per segment, ``x1 >= x0 + 1``.
    fill : {'average', 'linear'}
        The fill rule.

    Returns
    -------
    index : numpy.ndarray of int64
        Flat indices of all interior pixels, segment after segment.
    values : numpy.ndarray of uint32
        Their fill colours.
    """
    inner = x1 - x0 - 1
    total = int(inner.sum())
    if total == 0:
        return np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.uint32)
    first = row_offset + x0
    a = colours[first]
    b = colours[row_offset + x1]
    # Position of each interior pixel within its segment, 1..n-1.
    start = np.cumsum(inner) - inner
    i = np.arange(1, total + 1, dtype=np.int64) - np.repeat(start, inner)
    index = np.repeat(first, inner) + i
    if fill == "average":
        values = np.repeat(_fill_average(a, b), inner)
    else:
        values = _fill_linear(a, b, x1 - x0, i, repeats=inner)
    return index, values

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
    """Interior pixels of segments and their fill colours (CONTRACT section 3).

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
        Flat indices of all interior pixels (grouped by segment length).
    values : numpy.ndarray of uint32
        Their fill colours.
    """
    n = x1 - x0
    parts_index: list[np.ndarray] = []
    parts_value: list[np.ndarray] = []
    # Segments are handled in groups of equal length n (few distinct lengths
    # occur: the step, its halves, the short last segment of a row), so that
    # each group is a 2-D broadcast (segments x interior offsets) rather than
    # a per-pixel expansion.
    for length in np.flatnonzero(np.bincount(n) if n.size else np.zeros(0, dtype=np.int64)):
        if length < 2:
            continue
        group = n == length
        first = (row_offset + x0)[group]
        a = colours[first]
        b = colours[(row_offset + x1)[group]]
        # offsets on the first axis, segments on the last (long, contiguous) one
        i = np.arange(1, length, dtype=np.int64)[:, None]
        parts_index.append((first[None, :] + i).ravel())
        if fill == "average":
            parts_value.append(np.tile(_fill_average(a, b), length - 1))
        else:
            parts_value.append(_fill_linear(a[None, :], b[None, :], length, i).ravel())
    if not parts_index:
        return np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.uint32)
    return np.concatenate(parts_index), np.concatenate(parts_value)

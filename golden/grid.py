"""The grid of the walks: a row's grid pixels, and the depths a step's segments reach."""

from __future__ import annotations

import numpy as np

__all__ = ["grid_positions", "depth_levels"]


def grid_positions(width: int, step: int) -> np.ndarray:
    """The grid of one row: ``0, s, 2s, ...`` up to ``W - 1``, plus ``W - 1``.

    Parameters
    ----------
    width : int
        Row width ``W >= 1``.
    step : int
        Step ``s >= 1``.

    Returns
    -------
    numpy.ndarray of int64
        Increasing grid pixel positions; ``[0]`` when ``W = 1``.
    """
    if width < 1 or step < 1:
        raise ValueError(f"width and step must be >= 1, got width={width}, step={step}")
    grid = np.arange(0, width, step, dtype=np.int64)
    if grid[-1] != width - 1:
        grid = np.append(grid, np.int64(width - 1))
    return grid


def depth_levels(step: int) -> int:
    """Number of depths at which a segment of a step-``s`` grid can be tested.

    A depth-``d`` segment is at most ``ceil(s / 2**d)`` long and is tested
    only if longer than 1, so depths ``0 .. (s-1).bit_length() - 1`` occur.

    Parameters
    ----------
    step : int
        Step ``s >= 1``.

    Returns
    -------
    int
        ``(s - 1).bit_length()`` (0 for ``s = 1``, 6 for ``s = 64``).
    """
    return (int(step) - 1).bit_length()

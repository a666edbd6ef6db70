"""Pareto front of sweep points: fewest rays (or least time) for the least error."""

from __future__ import annotations

import numpy as np

__all__ = ["pareto_mask"]


def pareto_mask(cost: object, error: object) -> np.ndarray:
    """Mark the points no other point beats in both ``cost`` and ``error``.

    A point is on the front when no other point has ``cost <=`` and
    ``error <=`` its own with at least one strictly smaller. Both are
    minimised (pass ``-psnr`` to maximise PSNR). Points with a NaN in either
    value are never on the front; points equal in both values are on it
    together or not at all.

    Parameters
    ----------
    cost, error : array_like of float, shape (N,)

    Returns
    -------
    numpy.ndarray of bool, shape (N,)

    Raises
    ------
    ValueError
        If the two arrays are not 1-D of equal length.
    """
    c = np.asarray(cost, dtype=np.float64)
    e = np.asarray(error, dtype=np.float64)
    if c.ndim != 1 or c.shape != e.shape:
        raise ValueError(f"cost and error must be 1-D of equal length, got shapes {c.shape} and {e.shape}")
    valid = ~(np.isnan(c) | np.isnan(e))
    out = np.zeros(c.size, dtype=bool)
    idx = np.flatnonzero(valid)
    # Sort by cost, then error; sweep keeping the best error seen so far.
    order = idx[np.lexsort((e[idx], c[idx]))]
    best = np.inf
    k = 0
    while k < order.size:
        # Points of equal cost: only those with the group's least error can be on the front.
        j = k
        while j < order.size and c[order[j]] == c[order[k]]:
            j += 1
        group = order[k:j]
        g_min = e[group].min()
        if g_min < best:
            out[group[e[group] == g_min]] = True
            best = g_min
        k = j
    return out

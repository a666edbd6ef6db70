"""The paper's statistic over neighbouring traced pairs (CONTRACT section 3).

A *pair* is two traced pixels of one row with no traced pixel between them
(consecutive in the row's traced mask), whatever their distance. Its
difference is the largest channel difference of their traced colours. The
paper's thresholds are 1% and 25% of full scale (255): a pair is *below 1%*
when its difference is < 2.55, i.e. ``<= 2``, and *above 25%* when it is
> 63.75, i.e. ``>= 64``.
"""

from __future__ import annotations

import numpy as np

from .colour import _max_channel_diff

__all__ = ["BELOW_1PCT_MAX", "ABOVE_25PCT_MIN", "pair_statistics"]

#: Largest integer channel difference below 1% of 255 (``2 < 2.55 < 3``).
BELOW_1PCT_MAX: int = 2
#: Smallest integer channel difference above 25% of 255 (``63 < 63.75 < 64``).
ABOVE_25PCT_MIN: int = 64


def pair_statistics(colours: np.ndarray, traced: np.ndarray, width: int) -> tuple[int, int, int]:
    """Count neighbouring traced pairs and those below 1% / above 25%.

    Parameters
    ----------
    colours : numpy.ndarray of uint32
        Flat colours (``y * W + x``); only traced entries are read.
    traced : numpy.ndarray of bool
        Flat ray set.
    width : int
        Frame width ``W``.

    Returns
    -------
    pairs, below, above : int
        Number of pairs, of pairs with difference ``<= 2`` and of pairs with
        difference ``>= 64``.
    """
    where = np.flatnonzero(traced)
    if where.size < 2:
        return 0, 0, 0
    # where[k], where[k + 1] form a pair unless where[k + 1] is the first
    # traced pixel of its row.
    per_row = np.count_nonzero(traced.reshape(-1, width), axis=1)
    per_row = per_row[per_row > 0]
    row_start = np.cumsum(per_row) - per_row
    same_row = np.ones(where.size - 1, dtype=bool)
    same_row[row_start[1:] - 1] = False
    c = colours[where]
    diff = _max_channel_diff(c[1:][same_row], c[:-1][same_row])
    return (
        int(diff.size),
        int(np.count_nonzero(diff <= BELOW_1PCT_MAX)),
        int(np.count_nonzero(diff >= ABOVE_25PCT_MIN)),
    )

"""The outcome of a fixed or variable row walk (:func:`golden.fixed.walk_rows` and the
compiled walks of :mod:`golden.oracle_runs`): its OK segments and test counts."""

from __future__ import annotations

__all__ = ["RowWalk"]


class RowWalk:
    """Outcome of :func:`walk_rows`.

    Attributes
    ----------
    ok_row_offset, ok_x0, ok_x1 : numpy.ndarray of int64
        The OK (filled) segments: flat offset ``y * W`` of their row, ends.
    ok_per_row, failed_per_row : numpy.ndarray of int64
        OK and failed tests of each walked row (in the order given).
    """

    def __init__(self, ok_row_offset, ok_x0, ok_x1, ok_per_row, failed_per_row) -> None:
        self.ok_row_offset = ok_row_offset
        self.ok_x0 = ok_x0
        self.ok_x1 = ok_x1
        self.ok_per_row = ok_per_row
        self.failed_per_row = failed_per_row

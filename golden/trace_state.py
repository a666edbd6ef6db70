"""The model's ray cache: which pixels were traced and their colours."""

from __future__ import annotations

import numpy as np

from .trace_source import Trace, call_trace

__all__ = ["TraceState"]


class TraceState:
    """Colours of the traced pixels of one frame, addressed by flat index.

    Pixel ``(x, y)`` is at flat index ``y * W + x``. Every ray the model
    traces goes through :meth:`request`, so :attr:`traced` is exactly the ray
    set and :attr:`colours` holds the traced colours (zero elsewhere).

    Parameters
    ----------
    trace : Trace
        The trace callback (see :mod:`golden.trace_source`).
    width, height : int
        Frame size (already validated by :class:`golden.params.Params`).
    """

    def __init__(self, trace: Trace, width: int, height: int) -> None:
        self.trace = trace
        self.width = width
        self.height = height
        self.colours = np.zeros(width * height, dtype=np.uint32)
        self.traced = np.zeros(width * height, dtype=bool)

    def request(self, ys: np.ndarray, xs: np.ndarray) -> None:
        """Trace the pixels ``(xs[k], ys[k])`` in one callback call.

        Parameters
        ----------
        ys, xs : numpy.ndarray of int64
            Coordinates of distinct pixels not traced yet. An empty batch
            makes no call.

        Raises
        ------
        RuntimeError
            If a pixel was traced already (an internal error of the model:
            it must trace each pixel at most once).
        """
        if xs.size == 0:
            return
        flat = ys * self.width + xs
        before = self.traced[flat]
        if any(before.tolist()) if before.size <= 32 else before.any():
            raise RuntimeError("internal error: the model asked to trace a pixel twice")
        self.colours[flat] = call_trace(self.trace, xs, ys)
        self.traced[flat] = True

    def request_missing(self, ys: np.ndarray, xs: np.ndarray) -> None:
        """Trace those of the distinct pixels ``(xs, ys)`` not traced yet."""
        new = ~self.traced[ys * self.width + xs]
        self.request(ys[new], xs[new])

    def request_few(self, y: int, xs: list[int]) -> list[int]:
        """Trace a few pixels ``xs`` of row ``y`` in one call; scalar fast path.

        Parameters
        ----------
        y : int
            Row.
        xs : list of int
            Distinct columns of pixels not traced yet (a handful; the walks
            of ``fixed``/``variable`` ask for one or two at a time).

        Returns
        -------
        list of int
            Their colours.
        """
        base = y * self.width
        traced = self.traced
        for x in xs:
            if traced[base + x]:
                raise RuntimeError("internal error: the model asked to trace a pixel twice")
        col = call_trace(
            self.trace, np.array(xs, dtype=np.int64), np.full(len(xs), y, dtype=np.int64)
        ).tolist()
        colours = self.colours
        for x, c in zip(xs, col):
            colours[base + x] = c
            traced[base + x] = True
        return col

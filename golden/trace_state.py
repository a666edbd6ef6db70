"""The model's ray cache: which pixels were traced, their colours and ID words."""

from __future__ import annotations

import numpy as np

from .colour import _bytes, _ok
from .contrast import contrast_ok_bytes
from .trace_source import FrameSource, Trace, call_trace, call_trace_ids

__all__ = ["TraceState"]


class TraceState:
    """Colours (and ID words) of the traced pixels of one frame, by flat index.

    Pixel ``(x, y)`` is at flat index ``y * W + x``. Every ray the model
    traces goes through :meth:`request`, so :attr:`traced` is exactly the ray
    set and :attr:`colours` holds the traced colours (zero elsewhere).

    Parameters
    ----------
    trace : Trace
        The trace callback (see :mod:`golden.trace_source`).
    width, height : int
        Frame size (already validated by :class:`golden.params.Params`).
    id_bits : int
        Low bits of the ID words the test compares (``docs/METHODS.md``
        section 4); ``0``: colours only, the paper's test.
    test : {'abs', 'contrast'}
        The colour test: the paper's, or Mitchell's contrast test
        (``docs/METHODS.md`` section 5).

    Attributes
    ----------
    oracle : FrameSource or None
        The trace callback when it is a :class:`FrameSource`: every colour is
        known in advance, so the walks of ``fixed``, ``variable`` and the
        coherent ``refine`` may compute the ray set from
        :meth:`oracle_colours` and then :meth:`request` exactly that set.
        The result is the same as tracing on demand (tested).
    """

    def __init__(self, trace: Trace, width: int, height: int, id_bits: int = 0,
                 test: str = "abs") -> None:
        self.trace = trace
        self.contrast = test == "contrast"
        self.width = width
        self.height = height
        self.id_bits = int(id_bits)
        self.id_mask = (1 << self.id_bits) - 1
        self.colours = np.zeros(width * height, dtype=np.uint32)
        self.traced = np.zeros(width * height, dtype=bool)
        self.ids = np.zeros(width * height, dtype=np.uint16) if self.id_bits else None
        self.oracle = trace if isinstance(trace, FrameSource) else None
        if self.oracle is not None and self.id_bits and self.oracle.flat_ids is None:
            raise TypeError("id_bits > 0 needs a FrameSource made with ids "
                            "(golden.interpolate(frame, params, ids=...))")
        self._pending: list[np.ndarray] = []
        #: When a list, :meth:`request` appends the flat indices of every batch it traces.
        self.log: list[np.ndarray] | None = None

    def flush(self) -> None:
        """Ask the :attr:`oracle` for every pixel read from it since the last flush, in one call.

        With an oracle, :meth:`request` reads the colours straight from the
        frame and defers the call; this makes it, so the source is asked for
        exactly the ray set, each pixel once, and its answer is checked
        against what was read. Without an oracle it does nothing.
        """
        if not self._pending:
            return
        flat = np.concatenate(self._pending)
        self._pending = []
        ys, xs = flat // self.width, flat % self.width
        if self.id_bits:
            col, ids = call_trace_ids(self.trace, xs, ys)
            same = np.array_equal(col, self.colours[flat]) and np.array_equal(ids, self.ids[flat])
        else:
            col = call_trace(self.trace, xs, ys)
            same = np.array_equal(col, self.colours[flat])
        if not same:  # pragma: no cover - a FrameSource answers from its frame
            raise RuntimeError("internal error: the frame source answered other colours than its frame")

    def oracle_colours(self) -> np.ndarray:
        """All colours of the frame (flat) from the :attr:`oracle`."""
        return self.oracle.flat_colours

    def oracle_ids(self) -> np.ndarray | None:
        """All ID words (flat) from the :attr:`oracle`, ``None`` without ``id_bits``."""
        return self.oracle.flat_ids if self.id_bits else None

    def test(self, fa: np.ndarray, fb: np.ndarray, eps: int) -> np.ndarray:
        """The test of pixel pairs ``(fa[k], fb[k])`` (flat indices, both traced).

        ``ok`` of their colours (or the contrast test) and, with ``id_bits >
        0``, equal low ``id_bits`` bits of their ID words.
        """
        if self.contrast and eps <= 0:     # the right side is 0: nothing passes
            good = np.zeros(np.shape(fa), dtype=bool)
        elif self.contrast:
            ab, bb = _bytes(self.colours[fa]), _bytes(self.colours[fb])
            good = contrast_ok_bytes(np.maximum(ab, bb), np.minimum(ab, bb), eps)
        else:
            good = _ok(self.colours[fa], self.colours[fb], eps)
        if self.id_bits:
            good &= ((self.ids[fa] ^ self.ids[fb]) & self.id_mask) == 0
        return good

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
        if self.oracle is not None:
            self.colours[flat] = self.oracle.flat_colours[flat]
            if self.id_bits:
                self.ids[flat] = self.oracle.flat_ids[flat]
            self._pending.append(flat)
        elif self.id_bits:
            self.colours[flat], self.ids[flat] = call_trace_ids(self.trace, xs, ys)
        else:
            self.colours[flat] = call_trace(self.trace, xs, ys)
        self.traced[flat] = True
        if self.log is not None:
            self.log.append(flat)

    def request_mask(self, mask: np.ndarray) -> None:
        """:meth:`request` of every pixel of ``mask`` (H, W) bool, none traced yet.

        The walks compiled over a frame known in advance (:attr:`oracle`) end
        with their ray set as a mask: then, while nothing is traced yet, the
        ray cache is filled from the frame with whole-frame copies (the same
        cache and deferred call to the source as :meth:`request`).
        """
        flat_mask = np.asarray(mask, dtype=bool).ravel()
        if self.oracle is None or self._pending or self.traced.any():
            self.request_flat(np.flatnonzero(flat_mask))
            return
        np.copyto(self.colours, self.oracle.flat_colours, where=flat_mask)
        if self.id_bits:
            np.copyto(self.ids, self.oracle.flat_ids, where=flat_mask)
        self.traced[:] = flat_mask
        flat = np.flatnonzero(flat_mask)
        if flat.size:
            self._pending.append(flat)

    def request_flat(self, flat: np.ndarray) -> None:
        """:meth:`request` of distinct flat indices."""
        flat = np.asarray(flat, dtype=np.int64)
        self.request(flat // self.width, flat % self.width)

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
        if self.id_bits or self.oracle is not None:
            xa = np.array(xs, dtype=np.int64)
            self.request(np.full(xa.size, y, dtype=np.int64), xa)
            return self.colours[y * self.width + xa].tolist()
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

"""The trace callback contract and a source answering from a traced frame.

The model never traces by itself: it asks a *trace callback* for colours.

``trace(xs, ys) -> colours``
    ``xs``, ``ys`` are ``int64`` numpy arrays of equal shape (the model passes
    1-D arrays) holding pixel coordinates, ``0 <= x < W``, ``0 <= y < H``;
    the callback returns an integer array of the same shape with the packed
    ``0xRRGGBB`` colour of each pixel. A pixel's colour depends only on the
    scene and the pixel (CONTRACT section 5), so the model may ask in any order
    and in batches of any size. The model asks for each pixel at most once,
    never calls with an empty batch, and the union of all the pixels it asks
    for is exactly the ray set of the algorithm.

:class:`FrameSource` implements the callback from a frame traced in advance
and enforces the at-most-once rule; :func:`call_trace` is how the model calls
any callback (it validates the answer).

With ``Params.id_bits > 0`` (the geometry-aware test, ``docs/METHODS.md``
section 4) the model asks for colours and per-pixel ID words together, with
``trace.trace_ids(xs, ys) -> (colours, ids)``: the callback object must have
that method (a :class:`FrameSource` made with ``ids``, a ``tracer.Tracer``);
``ids`` are integers in ``0..2**16 - 1``. It counts as one request per pixel.
"""

from __future__ import annotations

from typing import Protocol

import numpy as np

from .colour import MAX_COLOUR

__all__ = ["Trace", "FrameSource", "DuplicateTraceError", "call_trace", "call_trace_ids",
           "MAX_ID"]

#: Largest per-pixel ID word (16 bits, ``contract.limits.ID_WORD_BITS``).
MAX_ID: int = 0xFFFF


def _is_int(arr: np.ndarray) -> bool:
    """Whether ``arr`` has a (signed or unsigned) integer dtype, not bool."""
    return arr.dtype.kind in "iu"


def _range(arr: np.ndarray) -> tuple[int, int]:
    """``(min, max)`` of a non-empty integer array, fast for tiny arrays."""
    if arr.size <= 32:
        values = arr.ravel().tolist()
        return min(values), max(values)
    return int(arr.min()), int(arr.max())


class Trace(Protocol):
    """The trace callback: packed colours of the pixels ``(xs, ys)``."""

    def __call__(self, xs: np.ndarray, ys: np.ndarray) -> np.ndarray:  # pragma: no cover
        """Return the ``0xRRGGBB`` colours of pixels ``(xs[k], ys[k])``."""
        ...


class DuplicateTraceError(RuntimeError):
    """A pixel was requested from a :class:`FrameSource` more than once."""


def call_trace(trace: Trace, xs: np.ndarray, ys: np.ndarray) -> np.ndarray:
    """Call a trace callback and validate its answer.

    Parameters
    ----------
    trace : Trace
        The callback.
    xs, ys : numpy.ndarray of int64
        Pixel coordinates, equal shapes.

    Returns
    -------
    numpy.ndarray of uint32
        The colours, same shape as ``xs``.

    Raises
    ------
    TypeError
        If the callback returns a non-integer array.
    ValueError
        If the answer has the wrong shape or a colour outside 0..0xFFFFFF.
    """
    col = np.asarray(trace(xs, ys))
    if col.size <= 8 and col.shape == xs.shape and _is_int(col):
        values = col.ravel().tolist()
        if values and (min(values) < 0 or max(values) > MAX_COLOUR):
            raise ValueError(
                f"trace callback returned colours outside 0..0x{MAX_COLOUR:06X} "
                f"(range {min(values)}..{max(values)})"
            )
        return col.astype(np.uint32, copy=False)
    if col.shape != xs.shape:
        raise ValueError(
            f"trace callback returned shape {col.shape}, expected {xs.shape} "
            f"(one colour per requested pixel)"
        )
    if not _is_int(col):
        raise TypeError(
            f"trace callback must return packed colours of an integer dtype, got {col.dtype}"
        )
    if col.size:
        lo, hi = _range(col)
        if lo < 0 or hi > MAX_COLOUR:
            raise ValueError(
                f"trace callback returned colours outside 0..0x{MAX_COLOUR:06X} (range {lo}..{hi})"
            )
    return col.astype(np.uint32, copy=False)


def call_trace_ids(trace: Trace, xs: np.ndarray, ys: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Call ``trace.trace_ids`` and validate its answer (colours and ID words).

    Raises
    ------
    TypeError
        If ``trace`` has no ``trace_ids`` method or returns no pair of integer arrays.
    ValueError
        If a shape is wrong or a colour or ID is out of range.
    """
    method = getattr(trace, "trace_ids", None)
    if not callable(method):
        raise TypeError("id_bits > 0 needs a trace callback with a method trace_ids(xs, ys) -> "
                        f"(colours, ids), got {type(trace).__name__}")
    answer = method(xs, ys)
    if not isinstance(answer, tuple) or len(answer) != 2:
        raise TypeError("trace_ids must return a pair (colours, ids)")
    col = call_trace(lambda _x, _y: answer[0], xs, ys)
    ids = np.asarray(answer[1])
    if ids.shape != xs.shape or not _is_int(ids):
        raise ValueError(f"trace_ids returned ids of shape {ids.shape} dtype {ids.dtype}, "
                         f"expected integers of shape {xs.shape}")
    if ids.size:
        lo, hi = _range(ids)
        if lo < 0 or hi > MAX_ID:
            raise ValueError(f"trace_ids returned ids outside 0..{MAX_ID} (range {lo}..{hi})")
    return col, ids.astype(np.uint16, copy=False)


class FrameSource:
    """A trace callback answering from a frame traced in advance.

    Parameters
    ----------
    frame : array_like of int, shape (H, W)
        Packed ``0xRRGGBB`` colours of every pixel. Copied.
    ids : array_like of int, shape (H, W), optional
        Per-pixel ID words (``0..0xFFFF``) answered by :meth:`trace_ids`.

    Attributes
    ----------
    calls : int
        Number of calls made so far (an empty batch counts too).
    pixels : int
        Number of pixels requested so far (each at most once, so this is
        also the number of distinct pixels requested).

    Raises
    ------
    ValueError
        If ``frame`` is not 2-D, is empty, is larger than 8192 x 8192, or
        holds a value outside 0..0xFFFFFF.
    TypeError
        If ``frame`` is not of an integer dtype.

    Notes
    -----
    A call requesting a pixel that an earlier call requested, or the same
    pixel twice in one batch, raises :class:`DuplicateTraceError` and leaves
    the source unchanged: the model must trace each pixel at most once.
    """

    def __init__(self, frame: object, ids: object = None) -> None:
        arr = np.asarray(frame)
        if arr.ndim != 2 or arr.size == 0:
            raise ValueError(f"frame must be a non-empty 2-D (H, W) array, got shape {arr.shape}")
        if not (1 <= arr.shape[0] <= 8192 and 1 <= arr.shape[1] <= 8192):
            raise ValueError(f"frame height and width must be in 1..8192, got shape {arr.shape}")
        if arr.dtype == np.bool_ or not np.issubdtype(arr.dtype, np.integer):
            raise TypeError(f"frame must hold packed colours of an integer dtype, got {arr.dtype}")
        if int(arr.min()) < 0 or int(arr.max()) > MAX_COLOUR:
            raise ValueError(
                f"frame colours must be in 0..0x{MAX_COLOUR:06X}, "
                f"got range {int(arr.min())}..{int(arr.max())}"
            )
        self._frame = np.ascontiguousarray(arr, dtype=np.uint32).copy()
        self._frame.setflags(write=False)
        self.height, self.width = self._frame.shape
        self._flat = self._frame.ravel()
        self._requested = np.zeros(self._flat.size, dtype=bool)
        self.calls = 0
        self.pixels = 0
        self._ids = None
        if ids is not None:
            ida = np.asarray(ids)
            if ida.shape != arr.shape or not _is_int(ida):
                raise ValueError(f"ids must be integers of the frame's shape {arr.shape}, "
                                 f"got shape {ida.shape} dtype {ida.dtype}")
            if int(ida.min()) < 0 or int(ida.max()) > MAX_ID:
                raise ValueError(f"ids must be in 0..{MAX_ID}, got range "
                                 f"{int(ida.min())}..{int(ida.max())}")
            self._ids = np.ascontiguousarray(ida, dtype=np.uint16).ravel().copy()
            self._ids.setflags(write=False)

    @property
    def flat_colours(self) -> np.ndarray:
        """All colours, flat (``y * W + x``), read-only; the model's fast walks read them."""
        return self._flat

    @property
    def flat_ids(self) -> np.ndarray | None:
        """All ID words, flat and read-only, or ``None`` when made without ``ids``."""
        return self._ids

    def trace_ids(self, xs: object, ys: object) -> tuple[np.ndarray, np.ndarray]:
        """Colours and ID words of pixels ``(xs[k], ys[k])`` (one request per pixel).

        Raises
        ------
        TypeError
            If the source was made without ``ids``.
        """
        if self._ids is None:
            raise TypeError("this FrameSource was made without ids: give FrameSource(frame, ids) "
                            "for a run with id_bits > 0")
        colours = self(xs, ys)
        flat = (np.asarray(ys, dtype=np.int64) * self.width + np.asarray(xs, dtype=np.int64))
        return colours, self._ids[flat.ravel()].reshape(np.shape(xs))

    @property
    def frame(self) -> np.ndarray:
        """The frame answered from, read-only ``(H, W)`` ``uint32``."""
        return self._frame

    @property
    def requested(self) -> np.ndarray:
        """Mask of the pixels requested so far, a copy, ``(H, W)`` bool."""
        return self._requested.reshape(self.height, self.width).copy()

    def __call__(self, xs: object, ys: object) -> np.ndarray:
        """Return the colours of pixels ``(xs[k], ys[k])``.

        Parameters
        ----------
        xs, ys : array_like of int
            Coordinates, equal shapes, ``0 <= x < W``, ``0 <= y < H``.

        Returns
        -------
        numpy.ndarray of uint32
            Packed colours, same shape as ``xs``.

        Raises
        ------
        ValueError
            On unequal shapes or a coordinate out of the frame.
        TypeError
            On non-integer coordinates.
        DuplicateTraceError
            If a pixel is requested a second time.
        """
        xs = np.asarray(xs)
        ys = np.asarray(ys)
        if xs.shape != ys.shape:
            raise ValueError(f"xs and ys must have equal shapes, got {xs.shape} and {ys.shape}")
        for name, arr in (("xs", xs), ("ys", ys)):
            if arr.size and not _is_int(arr):
                raise TypeError(f"{name} must be of an integer dtype, got {arr.dtype}")
        if xs.size <= 8:
            return self._answer_few(xs, ys)
        xs = xs.astype(np.int64, copy=False)
        ys = ys.astype(np.int64, copy=False)
        if xs.size:
            for name, arr, size in (("xs", xs, self.width), ("ys", ys, self.height)):
                lo, hi = _range(arr)
                if lo < 0 or hi >= size:
                    raise ValueError(f"{name} must be in 0..{size - 1}, got range {lo}..{hi}")
        flat = (ys * self.width + xs).ravel()
        again = self._requested[flat]
        if again.any():
            k = int(np.flatnonzero(again)[0])
            raise DuplicateTraceError(
                f"pixel (x={int(xs.flat[k])}, y={int(ys.flat[k])}) requested again "
                f"(each pixel may be traced at most once)"
            )
        if flat.size <= self._flat.size // 64:
            twice = np.unique(flat).size != flat.size
            if not twice:
                self._requested[flat] = True
        else:
            # Large batch: none of it was requested before, so it adds
            # exactly flat.size requested pixels unless one occurs twice.
            self._requested[flat] = True
            twice = int(np.count_nonzero(self._requested)) != self.pixels + flat.size
            if twice:
                self._requested[flat] = False
        if twice:
            values, counts = np.unique(flat, return_counts=True)
            k = int(values[counts > 1][0])
            raise DuplicateTraceError(
                f"pixel (x={k % self.width}, y={k // self.width}) requested twice in one batch "
                f"(each pixel may be traced at most once)"
            )
        self.calls += 1
        self.pixels += int(flat.size)
        return self._flat[flat].reshape(xs.shape)

    def _answer_few(self, xs: np.ndarray, ys: np.ndarray) -> np.ndarray:
        """:meth:`__call__` for batches of at most 8 pixels, in plain Python.

        The same checks in the same order, without the fixed cost of a dozen
        numpy calls (the ``fixed``/``variable`` walks ask for one or two
        pixels at a time).
        """
        xl = xs.ravel().tolist()
        yl = ys.ravel().tolist()
        for name, values, size in (("xs", xl, self.width), ("ys", yl, self.height)):
            if values and (min(values) < 0 or max(values) >= size):
                raise ValueError(f"{name} must be in 0..{size - 1}, got range {min(values)}..{max(values)}")
        flat = [y * self.width + x for x, y in zip(xl, yl)]
        requested = self._requested
        for k, f in enumerate(flat):
            if requested[f]:
                raise DuplicateTraceError(
                    f"pixel (x={xl[k]}, y={yl[k]}) requested again "
                    f"(each pixel may be traced at most once)"
                )
        if len(set(flat)) != len(flat):
            k = next(f for f in flat if flat.count(f) > 1)
            raise DuplicateTraceError(
                f"pixel (x={k % self.width}, y={k // self.width}) requested twice in one batch "
                f"(each pixel may be traced at most once)"
            )
        frame = self._flat
        colours = []
        for f in flat:
            requested[f] = True
            colours.append(frame[f])
        self.calls += 1
        self.pixels += len(flat)
        return np.array(colours, dtype=np.uint32).reshape(xs.shape)

"""Baselines of the report: naive subsampling and the paper's literal Fig. 1 fill.

These are **baselines for comparison, not algorithm definitions**; the
algorithms are defined once, in :mod:`golden`. Both baselines take their
ray sets from the golden model:

* **naive subsampling** traces every ``s``-th pixel of a row (and the last
  one) and fills every segment linearly, without any test. That is exactly
  the golden ``refine`` mode at ``eps = 256`` (CONTRACT 1: "256: everything is
  OK", so every grid segment is filled and no centre pixel is traced), with
  ``fill='linear'``; :func:`naive_params` returns those parameters.
* **Fig. 1 literal** is the fixed-step walk of the golden ``fixed`` mode
  (same tests, same rays) with the fill written the way the paper's flow
  chart writes it: ``ColAvrg = (col + col_add) / 2`` over all
  ``num_to_write = skipmult + 1`` pixels of an OK segment, the traced end
  pixels included. The walk moves left to right, so the last write to a
  pixel wins: the left end pixel and every pixel inside an OK segment
  (traced ones too) end with the segment's ``ColAvrg``; the right end pixel
  is rewritten by the next segment, or as traced when the walk's next test
  fails or the row ends; every other pixel is a cursor of a failed test
  and is written as traced. CONTRACT 3 keeps the traced pixels instead, which
  costs no ray and is strictly better; this baseline shows by how much.
"""

from __future__ import annotations

import numpy as np

__all__ = ["naive_params", "fig1_literal_frame"]


def naive_params(width: int, height: int, step: int):
    """Golden parameters that make naive subsampling (see the module docstring).

    Parameters
    ----------
    width, height : int
        Frame size, 1..8192 each.
    step : int
        ``s``, 1..64.

    Returns
    -------
    golden.Params
        ``refine`` mode, ``eps = 256``, ``fill = 'linear'``.
    """
    import golden

    return golden.Params(width=width, height=height, step=step, eps=256,
                         fill="linear", mode="refine")


def fig1_literal_frame(fixed_average_frame: np.ndarray, colours: np.ndarray,
                       ok_row_offset: np.ndarray, ok_x0: np.ndarray,
                       ok_x1: np.ndarray) -> np.ndarray:
    """The frame the literal Fig. 1 flow chart writes.

    Parameters
    ----------
    fixed_average_frame : numpy.ndarray of uint32, shape (H, W)
        The golden ``fixed`` mode's frame with ``fill='average'`` for the
        same step and tolerance (its interior pixels already hold
        ``ColAvrg``; its traced pixels hold their traced colour).
    colours : numpy.ndarray of uint32, shape (H * W,)
        Flat traced colours (valid at least at every segment end pixel).
    ok_row_offset, ok_x0, ok_x1 : numpy.ndarray of int64
        The OK segments of the walk (flat offset ``y * W`` of the row, end
        pixels), as :func:`golden.fixed.walk_rows` returns them.

    Returns
    -------
    numpy.ndarray of uint32, shape (H, W)
        A new frame: ``fixed_average_frame`` with ``ColAvrg`` written over
        ``x0 <= x < x1`` of every OK segment.

    Raises
    ------
    ValueError
        If the segment arrays differ in length, a segment is empty, or two
        segments of a row overlap (the walk never makes such segments).
    """
    from golden.colour import fill_average

    frame = np.array(fixed_average_frame, dtype=np.uint32, copy=True)
    off = np.asarray(ok_row_offset, dtype=np.int64)
    x0 = np.asarray(ok_x0, dtype=np.int64)
    x1 = np.asarray(ok_x1, dtype=np.int64)
    if not off.shape == x0.shape == x1.shape:
        raise ValueError(
            f"ok_row_offset, ok_x0, ok_x1 must have equal lengths, got {off.shape}, {x0.shape}, {x1.shape}"
        )
    if off.size == 0:
        return frame
    if np.any(x1 <= x0):
        raise ValueError("every OK segment must have x1 > x0")
    flat = frame.reshape(-1)
    length = x1 - x0  # pixels x0 .. x1 - 1
    start = off + x0
    order = np.argsort(start, kind="stable")
    s_sorted, l_sorted = start[order], length[order]
    if np.any(s_sorted[1:] < s_sorted[:-1] + l_sorted[:-1]):
        raise ValueError("OK segments of a row must not overlap (x0 <= x < x1 ranges)")
    avg = fill_average(colours[off + x0], colours[off + x1])
    first = np.cumsum(length) - length
    index = np.arange(int(length.sum()), dtype=np.int64) - np.repeat(first - start, length)
    flat[index] = np.repeat(np.asarray(avg, dtype=np.uint32), length)
    return frame

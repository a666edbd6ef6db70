"""Mitchell's (1987) contrast test, integer-only (``docs/METHODS.md`` section 5).

Over a set of traced pixels (the two ends of a ``refine`` segment, the four
corners of a ``refine2d`` cell), per channel ``k`` with largest value ``M_k``
and smallest ``m_k``, the test passes when, for every channel::

    CONTRAST_SCALE * (M_k - m_k)  <  CONTRAST_WEIGHTS[k] * eps * (M_k + m_k + CONTRAST_FLOOR)

that is Mitchell's contrast ``(M - m) / (M + m)`` below ``T_k = w_k * eps /
320`` (``eps = 32``: his thresholds R 0.4, G 0.3, B 0.6), with no division
and the ``0 / 0`` at black defined by the floor. ``eps = 0`` passes nothing
and ``eps = 256`` everything, as the paper's test.
"""

from __future__ import annotations

import numpy as np

from contract.limits import CONTRAST_FLOOR, CONTRAST_SCALE, CONTRAST_WEIGHTS

from .colour import _bytes, _packed

__all__ = ["contrast_ok", "contrast_ok_bytes", "BYTE_WEIGHTS"]

#: :data:`contract.limits.CONTRAST_WEIGHTS` in the byte order of a packed colour (B, G, R).
BYTE_WEIGHTS: np.ndarray = np.array(CONTRAST_WEIGHTS[::-1], dtype=np.int32)


def contrast_ok_bytes(hi: np.ndarray, lo: np.ndarray, eps: int) -> np.ndarray:
    """The contrast test from the per-channel extremes, as bytes of packed colours.

    Parameters
    ----------
    hi, lo : numpy.ndarray of uint8, shape (..., 4)
        Per-channel largest and smallest values, on the last axis B, G, R
        and the (ignored) top byte, as :func:`golden.colour._bytes` gives.
    eps : int
        Tolerance ``0..256``.

    Returns
    -------
    numpy.ndarray of bool, shape (...)
    """
    h = hi[..., :3].astype(np.int32)
    m = lo[..., :3].astype(np.int32)
    left = (h - m) * CONTRAST_SCALE
    right = (h + m + CONTRAST_FLOOR) * (BYTE_WEIGHTS * np.int32(eps))
    return (left < right).all(axis=-1)


def contrast_ok(a: object, b: object, eps: int) -> np.ndarray:
    """The contrast test of pairs of packed colours (broadcast against each other).

    Parameters
    ----------
    a, b : array_like of int
        Packed colours in ``0..0xFFFFFF``.
    eps : int
        Tolerance ``0..256``.

    Returns
    -------
    numpy.ndarray of bool
    """
    a, b = np.broadcast_arrays(_packed(a, "a"), _packed(b, "b"))
    ab, bb = _bytes(a.astype(np.uint32)), _bytes(b.astype(np.uint32))
    return contrast_ok_bytes(np.maximum(ab, bb), np.minimum(ab, bb), int(eps))

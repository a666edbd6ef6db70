"""Packed RGB888 colours, the OK test and the two fills (CONTRACT sections 2-3).

A colour is an unsigned integer ``0xRRGGBB``: R in bits 23:16, G in 15:8,
B in 7:0. Every function here is vectorised over numpy arrays (scalars work
too) and broadcasts its arguments. The public functions validate their
inputs; the model's inner loops use the unchecked ``_``-prefixed variants on
data it has already validated.
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "MAX_COLOUR",
    "CHANNEL_SHIFTS",
    "pack",
    "unpack",
    "ok",
    "max_channel_diff",
    "fill_average",
    "fill_linear",
]

#: Largest packed colour, ``0xFFFFFF``.
MAX_COLOUR: int = 0xFFFFFF
#: Bit position of the R, G and B channels in a packed colour.
CHANNEL_SHIFTS: tuple[int, int, int] = (16, 8, 0)


def _packed(value: object, name: str) -> np.ndarray:
    """Validate packed colours and return them as an ``int32`` array.

    Raises
    ------
    TypeError
        If ``value`` is not of an integer dtype.
    ValueError
        If a value lies outside ``0..0xFFFFFF``.
    """
    arr = np.asarray(value)
    if arr.dtype == np.bool_ or not np.issubdtype(arr.dtype, np.integer):
        raise TypeError(
            f"{name} must hold packed colours of an integer dtype, got dtype {arr.dtype}"
        )
    if arr.size and (int(arr.min()) < 0 or int(arr.max()) > MAX_COLOUR):
        bad = arr[(arr < 0) | (arr > MAX_COLOUR)].flat[0]
        raise ValueError(
            f"{name} must hold packed colours in 0..0x{MAX_COLOUR:06X}, got {int(bad):#x}"
        )
    return arr.astype(np.int32, copy=False)


def _channels(a: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Split packed colours (already valid) into ``int32`` R, G, B arrays."""
    a = np.asarray(a)
    a = a.view(np.int32) if a.dtype == np.uint32 else a.astype(np.int32)
    return a >> 16, (a >> 8) & 0xFF, a & 0xFF


def _bytes(a: np.ndarray) -> np.ndarray:
    """View packed colours (already valid) as ``uint8`` ``(..., 4)``: B, G, R, 0."""
    a = np.asarray(a, dtype="<u4")
    if not a.flags.c_contiguous:
        a = a.copy()
    return a.reshape(-1).view(np.uint8).reshape(a.shape + (4,))


def _join(r: np.ndarray, g: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Join channel arrays (each already in 0..255) into packed ``uint32``."""
    out = (np.asarray(r, dtype=np.uint32) << 16) | (np.asarray(g, dtype=np.uint32) << 8)
    return out | np.asarray(b, dtype=np.uint32)


def pack(rgb: object) -> np.ndarray:
    """Pack RGB888 channel triples into ``0xRRGGBB`` colours.

    Parameters
    ----------
    rgb : array_like of int, shape (..., 3)
        Channel values R, G, B, each in ``0..255`` (any integer dtype).

    Returns
    -------
    numpy.ndarray of uint32, shape (...)
        Packed colours.

    Raises
    ------
    ValueError
        If the last axis is not of length 3 or a channel is outside 0..255.
    TypeError
        If ``rgb`` is not of an integer dtype.
    """
    arr = np.asarray(rgb)
    if arr.ndim == 0 or arr.shape[-1] != 3:
        raise ValueError(f"rgb must have a last axis of length 3, got shape {arr.shape}")
    if arr.dtype == np.bool_ or not np.issubdtype(arr.dtype, np.integer):
        raise TypeError(f"rgb must be of an integer dtype, got dtype {arr.dtype}")
    if arr.size and (int(arr.min()) < 0 or int(arr.max()) > 255):
        raise ValueError(
            f"rgb channels must be in 0..255, got values in "
            f"{int(arr.min())}..{int(arr.max())}"
        )
    return _join(arr[..., 0], arr[..., 1], arr[..., 2])


def unpack(colours: object) -> np.ndarray:
    """Unpack ``0xRRGGBB`` colours into RGB888 channel triples.

    Parameters
    ----------
    colours : array_like of int
        Packed colours in ``0..0xFFFFFF``.

    Returns
    -------
    numpy.ndarray of uint8, shape (..., 3)
        Channels R, G, B on the last axis.
    """
    r, g, b = _channels(_packed(colours, "colours"))
    return np.stack([r, g, b], axis=-1).astype(np.uint8)


def _max_channel_diff(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Unchecked :func:`max_channel_diff`.

    Works on the bytes of the packed colours: ``max(a, b) - min(a, b)`` per
    ``uint8`` channel is ``|a_k - b_k|`` without overflow, and the top byte
    is zero in both.
    """
    a, b = np.broadcast_arrays(np.asarray(a), np.asarray(b))
    ab, bb = _bytes(a), _bytes(b)
    d = np.maximum(ab, bb)
    d -= np.minimum(ab, bb)
    return np.maximum(np.maximum(d[..., 0], d[..., 1]), d[..., 2]).astype(np.int32)


def max_channel_diff(a: object, b: object) -> np.ndarray:
    """Largest per-channel absolute difference of two colours.

    Parameters
    ----------
    a, b : array_like of int
        Packed colours (broadcast against each other).

    Returns
    -------
    numpy.ndarray of int32
        ``max_k |a_k - b_k|``, in ``0..255``.
    """
    return _max_channel_diff(_packed(a, "a"), _packed(b, "b"))


def _ok(a: np.ndarray, b: np.ndarray, eps: int) -> np.ndarray:
    """Unchecked :func:`ok`."""
    return _max_channel_diff(a, b) < eps


def _ok_int(a: int, b: int, eps: int) -> bool:
    """Unchecked :func:`ok` of two Python ``int`` colours (scalar loops)."""
    return (
        abs((a >> 16) - (b >> 16)) < eps
        and abs(((a >> 8) & 0xFF) - ((b >> 8) & 0xFF)) < eps
        and abs((a & 0xFF) - (b & 0xFF)) < eps
    )


def ok(a: object, b: object, eps: int) -> np.ndarray:
    """The OK test: every channel differs by strictly less than ``eps``.

    Parameters
    ----------
    a, b : array_like of int
        Packed colours (broadcast against each other).
    eps : int
        Tolerance in ``0..256``. ``eps = 0``: nothing is OK; ``eps = 256``:
        everything is OK.

    Returns
    -------
    numpy.ndarray of bool
        ``|a_k - b_k| < eps`` for every channel ``k``.

    Raises
    ------
    ValueError
        If ``eps`` is outside 0..256.
    """
    if isinstance(eps, bool) or not isinstance(eps, (int, np.integer)):
        raise TypeError(f"eps must be an integer in 0..256, got {eps!r}")
    if not 0 <= eps <= 256:
        raise ValueError(f"eps must be in 0..256, got {eps}")
    return _ok(_packed(a, "a"), _packed(b, "b"), int(eps))


def _fill_average(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Unchecked :func:`fill_average`.

    Per channel ``a_k + b_k = 2 * (a_k & b_k) + (a_k ^ b_k)``, so ``(a_k +
    b_k) >> 1 = (a_k & b_k) + ((a_k ^ b_k) >> 1)``, which never exceeds 255:
    done on all three channels of the packed word at once, with the low bit
    of every channel masked off before the shift so that none leaks into
    its neighbour.
    """
    a = np.asarray(a).astype(np.uint32, copy=False)
    b = np.asarray(b).astype(np.uint32, copy=False)
    return (a & b) + (((a ^ b) & np.uint32(0xFEFEFE)) >> np.uint32(1))


def fill_average(a: object, b: object) -> np.ndarray:
    """The ``average`` fill: per channel ``(a + b) >> 1`` (floor).

    Parameters
    ----------
    a, b : array_like of int
        Packed colours of the segment's end pixels (broadcast).

    Returns
    -------
    numpy.ndarray of uint32
        Packed fill colour, the same for every interior pixel.
    """
    return _fill_average(_packed(a, "a"), _packed(b, "b"))


def _fill_linear(
    a: np.ndarray,
    b: np.ndarray,
    n: np.ndarray,
    i: np.ndarray,
    repeats: np.ndarray | None = None,
) -> np.ndarray:
    """Unchecked :func:`fill_linear`; ``n`` in ``1..8192``, ``i`` in ``0..n``.

    With ``repeats``, ``a``, ``b`` and ``n`` are given once per segment and
    stand for ``np.repeat(x, repeats)`` (one entry per pixel of ``i``); this
    saves expanding the packed colours before splitting them.

    Notes
    -----
    Computed in float32, which numpy vectorises best, and exact. Per channel
    the value ``t = (a*(n-i) + b*i + n//2 + 0.5) / n`` has ``floor(t)`` equal
    to the contract's ``(a*(n-i) + b*i + n//2) // n``. Every operand and partial
    sum is an integer or half-integer below ``2**22`` (``255 * 8192 + 4097``),
    so it is exact in float32's 24-bit significand; only ``fl(1/n)`` and the
    final product round, each by a relative ``2**-24``, so the computed ``t``
    is off by less than ``256 * 2**-23 ~ 3.1e-5``. The fractional part of the
    exact ``t`` is ``(k + 0.5) / n`` for an integer ``0 <= k < n``, at least
    ``0.5 / n >= 0.5 / 8192 ~ 6.1e-5`` from an integer, so truncating the
    computed ``t`` (it is positive) gives ``floor(t)`` exactly. The tests
    compare this with the integer formula exhaustively for small ``n``, on
    edge values for every ``n`` up to 64 and at ``n`` near 8192.
    """
    nf = np.asarray(n).astype(np.float32)
    if repeats is not None:
        nf = np.repeat(nf, repeats)
    i_f = np.asarray(i).astype(np.float32)
    wa = nf - i_f
    half = np.floor(nf * np.float32(0.5))
    half += np.float32(0.5)
    inv = np.float32(1.0) / nf
    out = []
    for ca, cb in zip(_channels(a), _channels(b)):
        ca = ca.astype(np.float32)
        cb = cb.astype(np.float32)
        if repeats is not None:
            ca = np.repeat(ca, repeats)
            cb = np.repeat(cb, repeats)
        v = ca * wa
        v += cb * i_f
        v += half
        v *= inv
        out.append(v.astype(np.int32))
    return _join(*out)


def fill_linear(a: object, b: object, n: object, i: object) -> np.ndarray:
    """The ``linear`` fill of pixel ``i`` of a segment of length ``n``.

    Per channel ``(a * (n - i) + b * i + n // 2) // n``: the linear
    interpolation from ``a`` (at ``i = 0``) to ``b`` (at ``i = n``), rounded
    half up. All operands are non-negative, so floor division is exact
    rounding-down and no sign issue arises.

    Parameters
    ----------
    a, b : array_like of int
        Packed colours of the end pixels ``x0`` and ``x1`` (broadcast).
    n : array_like of int
        Segment length ``x1 - x0``, in ``1..8192``.
    i : array_like of int
        Offset ``x - x0`` of the pixel, in ``0..n`` (the interior is
        ``1..n-1``; the endpoints give back ``a`` and ``b``).

    Returns
    -------
    numpy.ndarray of uint32
        Packed fill colours.

    Raises
    ------
    ValueError
        If ``n`` is outside ``1..8192`` or ``i`` is outside ``0..n``.
    """
    a = _packed(a, "a")
    b = _packed(b, "b")
    n_arr = np.asarray(n)
    i_arr = np.asarray(i)
    for name, arr in (("n", n_arr), ("i", i_arr)):
        if arr.dtype == np.bool_ or not np.issubdtype(arr.dtype, np.integer):
            raise TypeError(f"{name} must be of an integer dtype, got dtype {arr.dtype}")
    if n_arr.size and (int(n_arr.min()) < 1 or int(n_arr.max()) > 8192):
        raise ValueError(
            f"n must be in 1..8192 (segment length x1 - x0), got range "
            f"{int(n_arr.min())}..{int(n_arr.max())}"
        )
    n_b, i_b = np.broadcast_arrays(n_arr, i_arr)
    if i_b.size and (bool((i_b < 0).any()) or bool((i_b > n_b).any())):
        raise ValueError("i must be in 0..n (pixel offset x - x0 within the segment)")
    return _fill_linear(a, b, n_arr, i_arr)

"""RGB888 colours packed ``0xRRGGBB`` (``docs/CONTRACT.md``, section 2).

``pack_rgb`` and ``unpack_rgb`` work on Python integers and numpy arrays alike
and check that every channel and every code is in range.
"""

import numpy as np

__all__ = ["MAX_COLOUR", "CHANNEL_SHIFTS", "pack_rgb", "unpack_rgb"]

#: Largest packed colour.
MAX_COLOUR: int = 0xFFFFFF
#: Bit positions of R, G and B.
CHANNEL_SHIFTS: tuple[int, int, int] = (16, 8, 0)


def _int_array(value, name, hi):
    arr = np.asarray(value)
    if arr.dtype == np.bool_ or not np.issubdtype(arr.dtype, np.integer):
        raise TypeError(f"{name} must be integers in 0..{hi}, got dtype {arr.dtype}")
    if arr.size and (int(arr.min()) < 0 or int(arr.max()) > hi):
        raise ValueError(f"{name} must be in 0..{hi}, got values in "
                         f"{int(arr.min())}..{int(arr.max())}")
    return arr.astype(np.uint32)


def pack_rgb(r, g, b):
    """Pack channels ``r, g, b`` (each ``0..255``) into ``0xRRGGBB``.

    Returns
    -------
    int or numpy.ndarray of uint32
        A Python ``int`` when all three are scalars, else an array (broadcast).
    """
    scalar = all(np.ndim(c) == 0 for c in (r, g, b))
    r, g, b = (_int_array(c, n, 255) for c, n in ((r, "r"), (g, "g"), (b, "b")))
    code = (r << 16) | (g << 8) | b
    return int(code) if scalar else code


def unpack_rgb(codes):
    """Split ``0xRRGGBB`` codes into channels.

    Returns
    -------
    tuple of int or numpy.ndarray of uint8, shape (..., 3)
        ``(r, g, b)`` for a scalar code, else an array with R, G, B on the last axis.
    """
    c = _int_array(codes, "colour", MAX_COLOUR)
    rgb = np.stack([(c >> 16) & 0xFF, (c >> 8) & 0xFF, c & 0xFF], axis=-1).astype(np.uint8)
    if np.ndim(codes) == 0:
        return tuple(int(v) for v in rgb)
    return rgb

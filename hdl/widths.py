"""The small arithmetic every component shares: bit widths, the grid of CONTRACT section 3
and the line-buffer slot of a row. A leaf: it imports nothing of ``hdl/``."""

from amaranth import Cat, C

__all__ = ["bits_for", "column_bits", "grid_points", "slot_of"]


def bits_for(value):
    """Number of bits of an unsigned integer that holds ``0..value`` (at least 1)."""
    return max(1, int(value).bit_length())


def grid_points(width, step):
    """Grid of CONTRACT section 3: ``0, s, 2s, ... <= W-1`` plus ``W-1``.

    Parameters
    ----------
    width : int
        Frame width ``W``.
    step : int
        Grid step ``s``.

    Returns
    -------
    list of int
    """
    pts = list(range(0, width, step))
    if pts[-1] != width - 1:
        pts.append(width - 1)
    return pts


def column_bits(width):
    """Bits of a column ``x`` (0..W-1)."""
    return max(1, (width - 1).bit_length())


def slot_of(y, sw):
    """Line-buffer slot of row ``y``: ``y mod 2**sw`` (``y`` zero-extended if narrower).

    Parameters
    ----------
    y : Value
        A row number (unsigned).
    sw : int
        Slot bits (:attr:`UnitParams.sw`).

    Returns
    -------
    Value
        ``sw`` bits.
    """
    pad = max(0, sw - len(y))
    return Cat(y, C(0, pad))[:sw] if pad else y[:sw]

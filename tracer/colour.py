"""Radiance to RGB888 (CONTRACT section 2).

Linear float radiance is clamped to [0, 1], encoded with the sRGB transfer
curve (or left linear), rounded half up to 8 bits per channel and packed
``0xRRGGBB`` into ``uint32``. A pixel with a NaN or infinite channel never
reaches a colour: it becomes :data:`NAN_COLOUR` (magenta) and is counted.

Rounding is done by comparing the linear value with the 255 exact decision
thresholds ``decode((k - 0.5) / 255)``, ``k = 1..255`` (``decode`` the inverse
transfer curve), so the 8-bit code is ``round_half_up(255 * encode(L))``
without evaluating a power function per pixel; the result is the same for a
pixel whatever other pixels are encoded with it.
"""

import numpy as np

__all__ = [
    "ENCODINGS",
    "NAN_COLOUR",
    "srgb_encode",
    "srgb_decode",
    "check_encoding",
    "encode_radiance",
    "pack_rgb",
    "unpack_rgb",
]

#: Names accepted for the transfer curve.
ENCODINGS = ("srgb", "linear")

#: Colour given to a pixel whose radiance has a NaN or infinite channel (magenta).
NAN_COLOUR = 0xFF00FF


def srgb_encode(linear):
    """The sRGB transfer curve (IEC 61966-2-1), linear [0, 1] -> encoded [0, 1].

    Parameters
    ----------
    linear : array_like
        Linear values in [0, 1].

    Returns
    -------
    numpy.ndarray
    """
    x = np.asarray(linear, dtype=np.float64)
    return np.where(
        x <= 0.0031308, 12.92 * x, 1.055 * np.power(np.maximum(x, 0.0031308), 1.0 / 2.4) - 0.055
    )


def srgb_decode(encoded):
    """Inverse of :func:`srgb_encode`, encoded [0, 1] -> linear [0, 1].

    Parameters
    ----------
    encoded : array_like
        Encoded values in [0, 1].

    Returns
    -------
    numpy.ndarray
    """
    v = np.asarray(encoded, dtype=np.float64)
    return np.where(
        v <= 0.04045, v / 12.92, np.power((np.maximum(v, 0.04045) + 0.055) / 1.055, 2.4)
    )


def _thresholds(encoding):
    half_steps = (np.arange(1, 256, dtype=np.float64) - 0.5) / 255.0
    if encoding == "srgb":
        return srgb_decode(half_steps)
    return half_steps


_THRESHOLDS = {name: _thresholds(name) for name in ENCODINGS}


def check_encoding(encoding):
    """Return ``encoding`` if it is one of :data:`ENCODINGS`, else raise ValueError."""
    if encoding not in ENCODINGS:
        raise ValueError(f"encoding must be one of {ENCODINGS}, got {encoding!r}")
    return encoding


def pack_rgb(r, g, b):
    """Pack 8-bit channels into ``0xRRGGBB`` ``uint32`` codes."""
    r = np.asarray(r, dtype=np.uint32)
    g = np.asarray(g, dtype=np.uint32)
    b = np.asarray(b, dtype=np.uint32)
    return (r << 16) | (g << 8) | b


def unpack_rgb(codes):
    """Split ``0xRRGGBB`` codes into an ``(..., 3)`` ``uint8`` array (R, G, B)."""
    c = np.asarray(codes, dtype=np.uint32)
    return np.stack([(c >> 16) & 0xFF, (c >> 8) & 0xFF, c & 0xFF], axis=-1).astype(np.uint8)


def encode_radiance(radiance, encoding="srgb"):
    """Turn linear radiance into packed RGB888 codes.

    Parameters
    ----------
    radiance : array_like
        ``(..., 3)`` linear RGB radiance (any float; values outside [0, 1]
        are clamped, NaN and infinity are mapped to :data:`NAN_COLOUR`).
    encoding : {'srgb', 'linear'}
        Transfer curve applied after clamping.

    Returns
    -------
    codes : numpy.ndarray
        ``radiance.shape[:-1]`` ``uint32`` codes ``0xRRGGBB``.
    bad : numpy.ndarray
        Same shape, ``True`` where the radiance had a NaN or infinite
        channel (those pixels hold :data:`NAN_COLOUR`).
    """
    check_encoding(encoding)
    rad = np.asarray(radiance, dtype=np.float64)
    if rad.shape[-1:] != (3,):
        raise ValueError(f"radiance must have shape (..., 3), got {rad.shape}")
    bad = ~np.all(np.isfinite(rad), axis=-1)
    safe = np.where(bad[..., None], 0.0, rad)
    q = np.searchsorted(_THRESHOLDS[encoding], safe, side="right").astype(np.uint32)
    codes = pack_rgb(q[..., 0], q[..., 1], q[..., 2])
    codes = np.where(bad, np.uint32(NAN_COLOUR), codes).astype(np.uint32)
    return codes, bad

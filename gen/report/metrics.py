"""Image-error metrics of an interpolated frame against its fully traced reference.

Every function takes two images of the same size, each either a packed
``0xRRGGBB`` frame of shape ``(H, W)`` (what the tracer and the golden model
produce) or an RGB888 array of shape ``(H, W, 3)`` and dtype ``uint8``.

* :func:`psnr` -- peak signal-to-noise ratio over all three channels, in dB,
  peak 255 (``inf`` for identical images).
* :func:`ssim` -- structural similarity of scikit-image
  (``structural_similarity`` with ``data_range=255``, ``channel_axis=-1``:
  the 7x7 uniform window of Wang et al.): the mean of its SSIM map over
  the three channels without the 3-pixel border, as scikit-image averages
  it, but summed in float64 (scikit-image rounds each channel's mean to
  float32 for float32 input, so the two differ by ~1e-7).
* :func:`flip_mean` -- mean LDR-FLIP error of NVIDIA's ``flip-evaluator``
  (``flip_evaluator.evaluate(reference, test, "LDR")``, default viewing
  conditions: 67 pixels per degree, inputs in ``[0, 1]``): the float64
  mean of its error map (the library's own float32 mean differs by ~1e-7).
* :func:`channel_error_stats` -- the largest channel error (0..255), the
  mean absolute channel error, and the shares of pixels whose largest
  channel error is above 1% (2.55) and above 25% (63.75) of full scale.
* :func:`image_errors` -- all of the above in one ``dict``.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = [
    "ERROR_KEYS",
    "as_rgb8",
    "psnr",
    "ssim",
    "flip_mean",
    "channel_error_stats",
    "image_errors",
    "SSIM_RADIUS",
    "ERROR_FULL_SCALE",
    "error_map_rgb",
]

#: Largest channel error (levels of 255) an error map shows at full brightness.
ERROR_FULL_SCALE: float = 16.0

#: Rows of context of scikit-image's 7x7 SSIM window (and its border).
SSIM_RADIUS: int = 3

#: Keys of the ``dict`` returned by :func:`image_errors`, in table order.
ERROR_KEYS: tuple[str, ...] = (
    "psnr_db",
    "ssim",
    "flip_mean",
    "max_channel_error",
    "mean_abs_error",
    "share_over_1pct",
    "share_over_25pct",
)

#: 1% and 25% of full scale, in 8-bit levels.
_ONE_PCT = 2.55
_QUARTER = 63.75


def as_rgb8(image: object, name: str = "image") -> np.ndarray:
    """Return ``image`` as an ``(H, W, 3)`` ``uint8`` RGB array.

    Parameters
    ----------
    image : array_like
        A packed ``(H, W)`` frame of an integer dtype with values in
        ``0..0xFFFFFF``, or an ``(H, W, 3)`` ``uint8`` array.
    name : str
        Name used in error messages.

    Returns
    -------
    numpy.ndarray of uint8, shape (H, W, 3)

    Raises
    ------
    TypeError
        If the dtype is not an integer dtype (or not ``uint8`` for a 3-D
        array).
    ValueError
        If the shape is neither ``(H, W)`` nor ``(H, W, 3)``, the image is
        empty, or a packed value lies outside ``0..0xFFFFFF``.
    """
    from golden.colour import unpack

    arr = np.asarray(image)
    if arr.ndim == 3 and arr.shape[-1] == 3:
        if arr.dtype != np.uint8:
            raise TypeError(f"{name} as an (H, W, 3) array must be uint8, got dtype {arr.dtype}")
        if arr.size == 0:
            raise ValueError(f"{name} must not be empty, got shape {arr.shape}")
        return arr
    if arr.ndim != 2:
        raise ValueError(
            f"{name} must be a packed (H, W) frame or an (H, W, 3) uint8 image, got shape {arr.shape}"
        )
    if arr.size == 0:
        raise ValueError(f"{name} must not be empty, got shape {arr.shape}")
    if arr.dtype == np.bool_ or not np.issubdtype(arr.dtype, np.integer):
        raise TypeError(f"{name} as a packed frame must have an integer dtype, got {arr.dtype}")
    try:
        return unpack(arr)
    except ValueError as exc:
        raise ValueError(f"{name}: {exc}") from None


def _pair(reference: object, image: object) -> tuple[np.ndarray, np.ndarray]:
    """Both images as RGB888, checked to have the same shape."""
    a = as_rgb8(reference, "reference")
    b = as_rgb8(image, "image")
    if a.shape != b.shape:
        raise ValueError(
            f"image shape {b.shape[:2]} must equal reference shape {a.shape[:2]} (H, W)"
        )
    return a, b


def psnr(reference: object, image: object) -> float:
    """Peak signal-to-noise ratio in dB, peak 255, over all channels.

    Returns
    -------
    float
        ``10 log10(255^2 / MSE)``; ``inf`` when the images are identical.
    """
    a, b = _pair(reference, image)
    mse = float(np.mean((a.astype(np.float64) - b.astype(np.float64)) ** 2))
    return math.inf if mse == 0.0 else 10.0 * math.log10(255.0 ** 2 / mse)


def _flip_map(a: np.ndarray, b: np.ndarray, srgb: bool) -> np.ndarray:
    """FLIP error map ``(h, w)`` float32 of two RGB888 arrays."""
    import flip_evaluator

    ref = np.ascontiguousarray(a, dtype=np.float32) / np.float32(255.0)
    test = np.ascontiguousarray(b, dtype=np.float32) / np.float32(255.0)
    emap, _, _ = flip_evaluator.evaluate(ref, test, "LDR", inputsRGB=bool(srgb),
                                         applyMagma=False, computeMeanError=False)
    return np.asarray(emap).reshape(a.shape[:2])


def _ssim_map(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """scikit-image SSIM map ``(h, w, 3)`` of two RGB888 arrays (float32)."""
    from skimage.metrics import structural_similarity

    _, smap = structural_similarity(a.astype(np.float32), b.astype(np.float32), channel_axis=-1,
                                    data_range=255.0, full=True)
    return smap


def ssim(reference: object, image: object) -> float:
    """Mean structural similarity (scikit-image map), ``data_range = 255``.

    Returns
    -------
    float
        In ``[-1, 1]``; ``1`` for identical images.

    Raises
    ------
    ValueError
        If an image side is shorter than the 7-pixel window.
    """
    a, b = _pair(reference, image)
    if min(a.shape[:2]) < 7:
        raise ValueError(
            f"ssim needs images of at least 7x7 pixels (the window), got shape {a.shape[:2]}"
        )
    smap = _ssim_map(a, b)
    p = SSIM_RADIUS
    return float(smap[p:-p, p:-p].mean(dtype=np.float64))


def flip_mean(reference: object, image: object, *, srgb: bool = True) -> float:
    """Mean LDR-FLIP error (``flip-evaluator``), averaged in float64.

    Parameters
    ----------
    reference, image : array_like
        The images (see the module docstring).
    srgb : bool
        Whether the 8-bit codes are sRGB-encoded (the tracer's default
        encoding); ``False`` for linear codes.

    Returns
    -------
    float
        Mean of the per-pixel FLIP error map, in ``[0, 1]``; ``0`` for
        identical images.
    """
    a, b = _pair(reference, image)
    return float(_flip_map(a, b, srgb).mean(dtype=np.float64))


def channel_error_stats(reference: object, image: object) -> dict:
    """Per-pixel largest channel error and the shares the issue asks for.

    Returns
    -------
    dict
        ``max_channel_error`` (int, 0..255), ``mean_abs_error`` (float,
        mean over pixels and channels), ``share_over_1pct`` and
        ``share_over_25pct`` (fractions of pixels whose largest channel
        error is above 2.55, i.e. >= 3 levels, and above 63.75, i.e. >= 64
        levels).
    """
    a, b = _pair(reference, image)
    diff = np.abs(a.astype(np.int16) - b.astype(np.int16))
    worst = diff.max(axis=-1)
    return {
        "max_channel_error": int(worst.max()),
        "mean_abs_error": float(diff.mean()),
        "share_over_1pct": float(np.mean(worst > _ONE_PCT)),
        "share_over_25pct": float(np.mean(worst > _QUARTER)),
    }


def image_errors(reference: object, image: object, *, perceptual: bool = True,
                 srgb: bool = True) -> dict:
    """All metrics of :data:`ERROR_KEYS` in one ``dict``.

    Parameters
    ----------
    reference, image : array_like
        The images (see the module docstring).
    perceptual : bool
        Compute SSIM and FLIP (the slow ones, about 0.1 s and 0.4 s for a
        512x512 frame); when ``False`` they are ``None``.
    srgb : bool
        Passed to :func:`flip_mean`.

    Returns
    -------
    dict
        Keys :data:`ERROR_KEYS`. Identical images give PSNR ``inf``, SSIM
        ``1.0`` and FLIP ``0.0`` without calling the libraries (both are
        exactly those values there).
    """
    a, b = _pair(reference, image)
    out = {"psnr_db": psnr(a, b)}
    same = bool(np.array_equal(a, b))
    if not perceptual:
        out["ssim"] = None
        out["flip_mean"] = None
    elif same:
        out["ssim"] = 1.0
        out["flip_mean"] = 0.0
    else:
        if min(a.shape[:2]) < 7:
            raise ValueError(f"perceptual metrics need images of at least 7x7 pixels, "
                             f"got shape {a.shape[:2]}")
        out["flip_mean"], out["ssim"] = flip_mean(a, b, srgb=srgb), ssim(a, b)
    out.update(channel_error_stats(a, b))
    return {k: out[k] for k in ERROR_KEYS}


#: The error maps' colour ramp: (level, (R, G, B)) points, linear between them; black is
#: exact, then purple, red, orange and pale yellow at :data:`ERROR_FULL_SCALE` levels off.
#: Our own table, so the tracer's ``error.png`` needs no plotting package.
ERROR_RAMP = ((0.0, (0, 0, 0)), (0.25, (90, 20, 120)), (0.5, (210, 40, 80)),
              (0.75, (250, 140, 40)), (1.0, (255, 250, 190)))


def error_map_rgb(reference: object, image: object) -> np.ndarray:
    """Per-pixel largest channel error as an RGB image.

    The :data:`ERROR_RAMP` colours: black = exact, full brightness =
    :data:`ERROR_FULL_SCALE` or more levels off.

    Returns
    -------
    numpy.ndarray of uint8, shape (H, W, 3)
    """
    a, b = _pair(reference, image)
    worst = np.abs(a.astype(np.int16) - b.astype(np.int16)).max(axis=-1)
    level = np.clip(worst / ERROR_FULL_SCALE, 0.0, 1.0)
    stops = np.array([t for t, _ in ERROR_RAMP])
    colours = np.array([c for _, c in ERROR_RAMP], dtype=np.float64)
    rgb = np.stack([np.interp(level, stops, colours[:, k]) for k in range(3)], axis=-1)
    return (rgb + 0.5).astype(np.uint8)

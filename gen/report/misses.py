"""What a method leaves wrong: the connected regions of pixels off by more than 25%.

:func:`wrong_regions` labels the pixels whose largest channel error is above 25% of full
scale (63.75 levels) into 8-connected regions and measures them: their count, sizes, the
largest, and how many are **one pixel wide**. A region is one pixel wide (a missed line,
a silhouette, a texture thread) when it has at least :data:`THIN_MIN_PIXELS` pixels, spans
at least that many rows or columns, and holds no 2x2 square of its own pixels: eroding it
with a 2x2 square leaves nothing, so its thickness is 1 px everywhere. Specks below that
size are counted as regions but not as thin features.

:func:`error_class_map` is the PNG beside the numbers: black exact, dark grey off by 1 or 2
levels (not visible), orange off by more than 1%, red off by more than 25%, yellow the
pixels of one-pixel-wide regions.
"""

from __future__ import annotations

import numpy as np

__all__ = ["wrong_regions", "error_class_map", "save_error_map", "THIN_MIN_PIXELS",
           "QUARTER_LEVELS"]

#: Largest channel error above which a pixel is off by more than 25% (of 255).
QUARTER_LEVELS = 63.75
#: Smallest pixel count and extent of a region that counts as a one-pixel-wide feature.
THIN_MIN_PIXELS = 3

_COLOURS = np.array([[0, 0, 0], [60, 60, 60], [230, 120, 0], [220, 0, 0], [255, 255, 0]],
                    dtype=np.uint8)


def _worst(reference, image) -> np.ndarray:
    from .metrics import _pair

    a, b = _pair(reference, image)
    return np.abs(a.astype(np.int16) - b.astype(np.int16)).max(axis=-1)


def _labels(reference, image):
    from scipy import ndimage

    worst = _worst(reference, image)
    labels, count = ndimage.label(worst > QUARTER_LEVELS, structure=np.ones((3, 3), bool))
    return worst, labels, count


def _thin(labels: np.ndarray, count: int) -> np.ndarray:
    """Per region 1..count, whether it is one pixel wide (see the module docstring)."""
    from scipy import ndimage

    if count == 0:
        return np.zeros(0, dtype=bool)
    sizes = np.bincount(labels.ravel(), minlength=count + 1)[1:]
    # a 2x2 square of one region: its four pixels share a label
    sq = ((labels[:-1, :-1] == labels[1:, :-1]) & (labels[:-1, :-1] == labels[:-1, 1:])
          & (labels[:-1, :-1] == labels[1:, 1:]) & (labels[:-1, :-1] > 0))
    has_square = np.zeros(count + 1, dtype=bool)
    has_square[labels[:-1, :-1][sq]] = True
    extent = np.zeros(count, dtype=np.int64)
    for i, sl in enumerate(ndimage.find_objects(labels)):
        if sl is not None:
            extent[i] = max(sl[0].stop - sl[0].start, sl[1].stop - sl[1].start)
    return (sizes >= THIN_MIN_PIXELS) & (extent >= THIN_MIN_PIXELS) & ~has_square[1:]


def wrong_regions(reference, image) -> dict:
    """The regions of pixels off by more than 25% of a frame against its reference.

    Returns
    -------
    dict
        ``regions`` (count), ``pixels`` (off by > 25%), ``largest`` (pixels of the largest
        region, 0 without any), ``sizes`` (every region's, largest first), ``thin_regions``
        and ``thin_pixels`` (the one-pixel-wide ones).
    """
    _, labels, count = _labels(reference, image)
    sizes = np.bincount(labels.ravel(), minlength=count + 1)[1:]
    thin = _thin(labels, count)
    return {"regions": int(count), "pixels": int(sizes.sum()),
            "largest": int(sizes.max()) if count else 0,
            "sizes": sorted((int(s) for s in sizes), reverse=True),
            "thin_regions": int(thin.sum()), "thin_pixels": int(sizes[thin].sum())}


def _classes(reference, image) -> np.ndarray:
    """The error class of every pixel, 0..4 (rows of ``_COLOURS``)."""
    worst, labels, count = _labels(reference, image)
    cls = np.zeros(worst.shape, dtype=np.uint8)
    cls[worst > 0] = 1
    cls[worst > 2.55] = 2
    cls[worst > QUARTER_LEVELS] = 3
    thin = np.concatenate([[False], _thin(labels, count)])
    cls[thin[labels]] = 4
    return cls


def error_class_map(reference, image) -> np.ndarray:
    """The error classes of a frame as an ``(H, W, 3)`` RGB image (module docstring)."""
    return _COLOURS[_classes(reference, image)]


def save_error_map(path, reference, image):
    """Write :func:`error_class_map` as a palette PNG (a few colours: small files)."""
    from pathlib import Path

    from PIL import Image

    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    img = Image.fromarray(_classes(reference, image), mode="P")
    img.putpalette(_COLOURS.ravel().tolist())
    img.save(p, optimize=True)
    return p

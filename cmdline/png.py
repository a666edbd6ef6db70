"""PNG writing for the command lines."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from contract import unpack_rgb

__all__ = ["write_png"]


def write_png(path, image: np.ndarray) -> Path:
    """Write an image as PNG and return its path.

    Parameters
    ----------
    path : str or pathlib.Path
    image : numpy.ndarray
        A packed ``0xRRGGBB`` frame (H, W) of integers, an (H, W, 3) uint8 RGB
        image, or an (H, W) bool mask (white = True).
    """
    from PIL import Image

    image = np.asarray(image)
    if image.dtype == np.bool_:
        arr = np.where(image, 255, 0).astype(np.uint8)
    elif image.ndim == 2:
        arr = unpack_rgb(image)
    elif image.ndim == 3 and image.shape[-1] == 3 and image.dtype == np.uint8:
        arr = image
    else:
        raise ValueError(f"image must be a packed (H, W) frame, an (H, W, 3) uint8 image or an "
                         f"(H, W) bool mask, got shape {image.shape} of {image.dtype}")
    Image.fromarray(arr).save(path, format="PNG")
    return Path(path)

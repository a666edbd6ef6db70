"""The report's image strips: reference, interpolated frame, error map and traced mask."""

from __future__ import annotations

from pathlib import Path

import numpy as np

__all__ = ["image_strip"]


def image_strip(reference: np.ndarray, image: np.ndarray, traced: np.ndarray,
                path: str | Path, title: str = "") -> Path:
    """Write reference | interpolated | error map | traced mask as one PNG.

    Parameters
    ----------
    reference, image : numpy.ndarray of uint32, shape (H, W)
        Packed frames.
    traced : numpy.ndarray of bool, shape (H, W)
        Mask of the traced pixels (white = traced).
    path : str or pathlib.Path
    title : str
        Caption drawn above the strip.

    Returns
    -------
    pathlib.Path
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from contract import unpack_rgb as unpack

    from .metrics import ERROR_FULL_SCALE, error_map_rgb

    if reference.shape != image.shape or reference.shape != traced.shape:
        raise ValueError(f"reference, image and traced must have one shape, got "
                         f"{reference.shape}, {image.shape}, {traced.shape}")
    panels = [(unpack(reference), "reference (full tracing)"),
              (unpack(image), "interpolated"),
              (error_map_rgb(reference, image), f"error (largest channel, black = 0, bright = {ERROR_FULL_SCALE:g}+)"),
              (np.where(traced, 255, 0).astype(np.uint8), f"traced mask ({100 * traced.mean():.1f}% of pixels)")]
    h, w = reference.shape
    fig, axes = plt.subplots(1, 4, figsize=(4 * 4, 4 * h / w + 0.6), constrained_layout=True)
    for ax, (img, name) in zip(axes, panels):
        ax.imshow(img, cmap="gray" if img.ndim == 2 else None, interpolation="nearest", vmin=0, vmax=255)
        ax.set_title(name, fontsize=9)
        ax.axis("off")
    if title:
        fig.suptitle(title, fontsize=10)
    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(p, dpi=100)
    plt.close(fig)
    return p

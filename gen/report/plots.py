"""PNG figures of the report: error against rays and wall time, and image strips.

:func:`plot_scene` draws, for one scene, mean FLIP and PSNR against the ray
fraction and against the software wall time (tracing plus the model's
overhead), every model point coloured by mode (filled markers: linear fill,
hollow: average), the Pareto front of the model points as a line, the
baselines drawn (naive subsampling as a dashed line, the literal Fig. 1 fill
as grey crosses, full tracing as a star / a vertical line).
:func:`image_strip` writes reference, interpolated frame, error map and
traced mask side by side.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from contract import FILLS

from .pareto import pareto_mask

__all__ = ["plot_scene", "image_strip", "FLIP_FLOOR"]

#: FLIP values are drawn on a log axis; zero (identical frames) is drawn here.
FLIP_FLOOR = 1e-4

_MODE_STYLE = {"refine": ("tab:blue", "o"), "fixed": ("tab:orange", "s"),
               "variable": ("tab:green", "^")}


def _num(v) -> float:
    if v is None:
        return math.nan
    try:
        return float(v)
    except (TypeError, ValueError):
        return math.nan


def _yval(r, yk):
    v = _num(r.get(yk))
    if yk == "flip_mean":
        return max(v, FLIP_FLOOR) if not math.isnan(v) else v
    return v


def _draw_model_points(ax, model, xk, yk):
    """The model points by mode (colour, marker) and fill (filled: linear, hollow: average)."""
    def yval(r):
        return _yval(r, yk)

    for mode, (colour, marker) in _MODE_STYLE.items():
        for fill in FILLS[::-1]:   # linear first, drawn below the hollow average markers
            pts = [r for r in model if r["method"] == mode and r["fill"] == fill]
            if not pts:
                continue
            xs = [_num(r[xk]) for r in pts]
            ys = [yval(r) for r in pts]
            ax.scatter(xs, ys, s=14, marker=marker, alpha=0.6,
                       facecolors=colour if fill == "linear" else "none", edgecolors=colour,
                       label=f"{mode} {fill}")


def _draw_references(ax, mine, model, xk, yk, recommended):
    """The Pareto front, the baselines, full tracing and the recommended point."""
    def yval(r):
        return _yval(r, yk)

    # Pareto front of the model points.
    if model:
        xs = np.array([_num(r[xk]) for r in model])
        ys = np.array([yval(r) for r in model])
        err = ys if yk == "flip_mean" else -ys
        front = pareto_mask(xs, err)
        order = np.argsort(xs[front])
        ax.step(xs[front][order], ys[front][order], where="post", color="black", lw=1.2,
                label="Pareto front (model points)")
    naive = sorted((r for r in mine if r["method"] == "naive"), key=lambda r: _num(r[xk]))
    if naive:
        ax.plot([_num(r[xk]) for r in naive], [yval(r) for r in naive], "k--", lw=1,
                marker="D", ms=4, label="naive subsampling (baseline)")
    lit = [r for r in mine if r["method"] == "fig1_literal"]
    if lit:
        ax.scatter([_num(r[xk]) for r in lit], [yval(r) for r in lit], marker="x", s=14,
                   color="grey", alpha=0.6, label="Fig. 1 literal fill (baseline)")
    full = [r for r in mine if r["method"] == "full"]
    if full:
        fx = _num(full[0][xk])
        if yk == "flip_mean":
            ax.scatter([fx], [FLIP_FLOOR], marker="*", s=120, color="red",
                       label="full tracing (reference)")
        else:
            ax.axvline(fx, color="red", lw=1, ls=":", label="full tracing (reference, PSNR inf)")
    if recommended is not None:
        rec = [r for r in mine if r["key"] == recommended]
        if rec:
            ax.scatter([_num(rec[0][xk])], [yval(rec[0])], s=160, facecolors="none",
                       edgecolors="magenta", linewidths=2, label="recommended")


def _label_axes(ax, xk, yk, target_flip):
    """Scales, labels, the target line and the grid of one panel."""
    import matplotlib.ticker

    if yk == "flip_mean":
        ax.set_yscale("log")
        ax.set_ylabel(f"mean FLIP (log; 0 drawn at {FLIP_FLOOR:g})")
        if target_flip is not None:
            ax.axhline(max(target_flip, FLIP_FLOOR), color="magenta", lw=0.8, ls="--",
                       label=f"target FLIP {target_flip:g}")
    else:
        ax.set_ylabel("PSNR (dB)")
    if xk == "ray_fraction":
        ax.set_xlabel("rays traced (fraction of W*H)")
    else:
        ax.set_xscale("log")
        ax.set_xlabel("wall time, tracing + model (s, log)")
        ax.xaxis.set_major_formatter(matplotlib.ticker.FormatStrFormatter("%g"))
        ax.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
    ax.grid(True, which="both", alpha=0.3)


def plot_scene(rows: list, scene: str, path: str | Path, *, recommended: str | None = None,
               target_flip: float | None = None) -> Path:
    """Write the 2x2 figure of one scene.

    Parameters
    ----------
    rows : list of dict
        Points of the report (other scenes are ignored); each needs
        ``method``, ``fill``, ``ray_fraction``, ``wall_seconds``,
        ``flip_mean``, ``psnr_db``, ``key`` and ``time_source``.
    scene : str
    path : str or pathlib.Path
        Output PNG.
    recommended : str or None
        Key of the recommended point (circled).
    target_flip : float or None
        Drawn as a horizontal line on the FLIP panels.

    Returns
    -------
    pathlib.Path
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    mine = [r for r in rows if r["scene"] == scene]
    if not mine:
        raise ValueError(f"no rows of scene {scene!r}")
    fig, axes = plt.subplots(2, 2, figsize=(12, 9), constrained_layout=True)
    panels = [("ray_fraction", "flip_mean", axes[0, 0]), ("wall_seconds", "flip_mean", axes[0, 1]),
              ("ray_fraction", "psnr_db", axes[1, 0]), ("wall_seconds", "psnr_db", axes[1, 1])]
    model = [r for r in mine if r["method"] in _MODE_STYLE]
    for xk, yk, ax in panels:
        _draw_model_points(ax, model, xk, yk)
        _draw_references(ax, mine, model, xk, yk, recommended)
        _label_axes(ax, xk, yk, target_flip)
    axes[0, 0].legend(fontsize=7, loc="upper right")
    fig.suptitle(f"{scene}: error against rays and wall time")
    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(p, dpi=90)
    plt.close(fig)
    return p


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

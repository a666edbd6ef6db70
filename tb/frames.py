"""Frames the tracer model answers from: traced in advance, cached on disk.

CONTRACT.md section 5 makes a pixel's colour depend only on the scene and the pixel, so a
testbench may answer ray requests from a frame traced once in advance. The
frames of the Embree tracer are rendered once per (scene, W, H) and kept as
``.npy`` files below ``build/tb/frames/``; every later test (and every
pytest-xdist worker) loads the file. Random rows are generated from a seed.
"""

from __future__ import annotations

import fcntl
import os
from pathlib import Path

import numpy as np

__all__ = ["SCENES", "FRAME_CACHE", "scene_frame", "random_rows_frame", "load_frame", "frame_source"]

SCENES = ("cornell", "spheres", "thin")
"""The built-in scenes the regression uses."""

FRAME_CACHE = Path(__file__).resolve().parent.parent / "build" / "tb" / "frames"
"""Where traced frames are cached."""


def _check_size(width: int, height: int) -> None:
    for name, value in (("width", width), ("height", height)):
        if not isinstance(value, (int, np.integer)) or not 1 <= value <= 8192:
            raise ValueError(f"{name} = {value!r} is out of range 1..8192")


def scene_frame(scene: str, width: int, height: int, *, cache: Path | None = None) -> Path:
    """Trace ``scene`` at ``width`` x ``height`` once and return the cached ``.npy`` path.

    Parameters
    ----------
    scene : str
        A built-in scene name of :func:`tracer.scenes.build`.
    width, height : int
        Frame size.
    cache : pathlib.Path or None
        Cache folder (default :data:`FRAME_CACHE`).

    Returns
    -------
    pathlib.Path
        A file holding an (H, W) ``uint32`` array of ``0xRRGGBB`` colours.

    Raises
    ------
    ValueError
        The size is out of range or the tracer returned a frame of the wrong
        shape or with colours above 24 bits.
    """
    _check_size(width, height)
    folder = Path(cache) if cache is not None else FRAME_CACHE
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / f"{scene}_{width}x{height}.npy"
    with open(folder / f".{scene}_{width}x{height}.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        if not path.exists():
            from tracer import Tracer, scenes
            frame = np.asarray(Tracer(scenes.build(scene), width, height).render())
            if frame.shape != (height, width):
                raise ValueError(f"tracer returned a frame of shape {frame.shape}, "
                                 f"expected {(height, width)}")
            if frame.size and int(frame.max()) > 0xFFFFFF:
                raise ValueError(f"tracer returned colour {int(frame.max()):#x} above 24 bits")
            tmp = path.with_name(path.stem + f".{os.getpid()}.tmp.npy")
            np.save(tmp, frame.astype(np.uint32))
            tmp.replace(path)
    return path


def random_rows_frame(width: int, height: int, seed: int) -> np.ndarray:
    """A frame of random rows that exercises every segment outcome.

    Each row is one of: uniform noise (most tests fail, deep refinement),
    piecewise constant with random edges (OK segments and refinement towards
    the edge), a smooth ramp plus small noise (OK at the first test for a
    medium ``eps``), or a constant row.

    Parameters
    ----------
    width, height : int
        Frame size.
    seed : int
        Seed of the generator (the frame is a pure function of the arguments).

    Returns
    -------
    numpy.ndarray
        (H, W) ``uint32`` of ``0xRRGGBB``.
    """
    _check_size(width, height)
    rng = np.random.default_rng(seed)
    frame = np.zeros((height, width, 3), dtype=np.int64)
    x = np.arange(width)
    for y in range(height):
        kind = y % 4
        if kind == 0:
            frame[y] = rng.integers(0, 256, size=(width, 3))
        elif kind == 1:
            edges = np.sort(rng.choice(max(width, 1), size=min(3, width), replace=False))
            levels = rng.integers(0, 256, size=(len(edges) + 1, 3))
            frame[y] = levels[np.searchsorted(edges, x, side="right")]
        elif kind == 2:
            a, b = rng.integers(0, 256, size=(2, 3))
            ramp = a + (b - a) * x[:, None] / max(width - 1, 1)
            frame[y] = np.clip(ramp + rng.integers(-2, 3, size=(width, 3)), 0, 255).astype(np.int64)
        else:
            frame[y] = rng.integers(0, 256, size=3)
    frame = np.clip(frame, 0, 255)
    return ((frame[..., 0] << 16) | (frame[..., 1] << 8) | frame[..., 2]).astype(np.uint32)


def load_frame(path: str | Path) -> np.ndarray:
    """Load a cached frame (an (H, W) ``uint32`` array)."""
    return np.load(path).astype(np.uint32)


def frame_source(source: str, width: int, height: int, seed: int = 0) -> np.ndarray:
    """The frame named by ``source``: a scene name or ``"random"``.

    Parameters
    ----------
    source : str
        One of :data:`SCENES` (or any tracer scene name), or ``"random"`` for
        :func:`random_rows_frame`.
    width, height : int
        Frame size.
    seed : int
        Seed for ``"random"``.
    """
    if source == "random":
        return random_rows_frame(width, height, seed)
    return load_frame(scene_frame(source, width, height))

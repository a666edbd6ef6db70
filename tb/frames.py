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

__all__ = ["SCENES", "FRAME_CACHE", "scene_frame", "scene_ids", "random_rows_frame", "random_ids",
           "load_frame", "frame_source", "pixel_words", "split_pixel_words"]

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


def scene_ids(scene: str, width: int, height: int, *, cache: Path | None = None) -> Path:
    """Trace ``scene`` once with its ID words (``Tracer.render_ids``); the cached ``.npy`` path
    of the (H, W) ``uint16`` IDs (docs/METHODS.md section 4). The colours of that render are
    the ones :func:`scene_frame` caches."""
    _check_size(width, height)
    folder = Path(cache) if cache is not None else FRAME_CACHE
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / f"{scene}_{width}x{height}_ids.npy"
    with open(folder / f".{scene}_{width}x{height}_ids.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        if not path.exists():
            from tracer import Tracer, scenes
            _, ids = Tracer(scenes.build(scene), width, height).render_ids()
            ids = np.asarray(ids)
            if ids.shape != (height, width):
                raise ValueError(f"tracer returned IDs of shape {ids.shape}, expected {(height, width)}")
            tmp = path.with_name(path.stem + f".{os.getpid()}.tmp.npy")
            np.save(tmp, ids.astype(np.uint16))
            tmp.replace(path)
    return path


def random_ids(width: int, height: int, seed: int) -> np.ndarray:
    """ID words for a random frame: runs of 1..9 equal IDs along each row, one random bit
    of the 16 flipped from one run to the next (so every bit width ``m`` sees ID edges
    that only the bits below ``m`` decide); (H, W) ``uint16``."""
    _check_size(width, height)
    rng = np.random.default_rng(seed)
    ids = np.zeros((height, width), dtype=np.uint16)
    for y in range(height):
        x, v = 0, int(rng.integers(0, 1 << 16))
        while x < width:
            n = int(rng.integers(1, 10))
            ids[y, x:x + n] = v
            v ^= 1 << int(rng.integers(0, 16))
            x += n
    return ids


def pixel_words(frame: np.ndarray, ids: np.ndarray) -> np.ndarray:
    """``colour | id << 24`` per pixel (``uint64``): what the tracer model answers with."""
    frame, ids = np.asarray(frame), np.asarray(ids)
    if frame.shape != ids.shape:
        raise ValueError(f"ids shape {ids.shape} differs from the frame's {frame.shape}")
    if frame.size and int(frame.max()) > 0xFFFFFF:
        raise ValueError(f"colour {int(frame.max()):#x} above 24 bits")
    if ids.size and (int(ids.min()) < 0 or int(ids.max()) > 0xFFFF):
        raise ValueError("ID words must be in 0..0xFFFF")
    return frame.astype(np.uint64) | (ids.astype(np.uint64) << np.uint64(24))


def split_pixel_words(words: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(colours uint32, ids uint16)`` of :func:`pixel_words` (a plain frame: IDs 0)."""
    words = np.asarray(words).astype(np.uint64)
    return ((words & np.uint64(0xFFFFFF)).astype(np.uint32),
            (words >> np.uint64(24)).astype(np.uint16))

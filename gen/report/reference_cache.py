"""Fully traced reference frames of the report's scenes, cached on disk.

A reference is keyed by the scene (built-in name, or a mesh file's path and
content hash), the frame size, the colour encoding and a fingerprint of the
tracer's source files, so editing the tracer or the mesh renders afresh.
Files: ``<folder>/<scene>_<W>x<H>_<key>.npy`` (the packed ``(H, W)``
``uint32`` frame), ``..._ids.npy`` (its ``uint16`` per-pixel ID words, from the
same camera rays: ``tracer.Tracer.render_ids``) and a ``.json`` beside it (what
the key was made of and the render's wall time).
"""

from __future__ import annotations

import hashlib
import json
import os
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from contract import ENCODINGS, check_choice

__all__ = ["SceneSpec", "ReferenceCache", "tracer_fingerprint"]


def tracer_fingerprint() -> str:
    """Hash of the tracer package's ``.py`` sources (16 hex digits)."""
    import tracer

    root = Path(tracer.__file__).resolve().parent
    h = hashlib.blake2b(digest_size=8)
    for path in sorted(root.rglob("*.py")):
        h.update(str(path.relative_to(root)).encode())
        h.update(path.read_bytes())
    return h.hexdigest()


@dataclass(frozen=True)
class SceneSpec:
    """A scene of the report: a built-in scene or a mesh file.

    Parameters
    ----------
    name : str
        Built-in scene name, or the label of a mesh scene (the file stem).
    mesh : pathlib.Path or None
        Mesh file (any format trimesh reads); ``None`` for a built-in scene.

    Raises
    ------
    ValueError
        If ``name`` is not a built-in scene and no mesh is given, or the mesh
        file does not exist.
    """

    name: str
    mesh: Path | None = None

    def __post_init__(self) -> None:
        from tracer.scenes import ALL_SCENE_NAMES

        if self.mesh is None:
            if self.name not in ALL_SCENE_NAMES:
                raise ValueError(f"scene must be one of {ALL_SCENE_NAMES} or a mesh file, "
                                 f"got {self.name!r}")
        else:
            object.__setattr__(self, "mesh", Path(self.mesh))
            if not self.mesh.is_file():
                raise ValueError(f"mesh file {str(self.mesh)!r} does not exist or is not a file")

    @classmethod
    def from_mesh(cls, path: str | Path) -> "SceneSpec":
        """A mesh scene labelled by the file's stem."""
        p = Path(path)
        return cls(p.stem or p.name, p)

    def build(self):
        """The :class:`tracer.Scene` (raises the tracer's clear error on a bad mesh)."""
        from tracer import scenes

        if self.mesh is not None:
            return scenes.load_mesh_scene(self.mesh)
        return scenes.build(self.name)

    def identity(self) -> str:
        """What the cache key is made of for the scene."""
        if self.mesh is None:
            return f"builtin:{self.name}"
        digest = hashlib.blake2b(self.mesh.read_bytes(), digest_size=8).hexdigest()
        return f"mesh:{self.mesh.resolve()}:{digest}"


class ReferenceCache:
    """Render and cache fully traced frames.

    Parameters
    ----------
    folder : str or pathlib.Path
        Where the cached frames live (created on first use).
    width, height : int
        Frame size, 1..8192 each.
    encoding : {'srgb', 'linear'}
        The tracer's colour encoding.
    also : sequence of str or pathlib.Path
        Folders searched (read only) for a cached frame when ``folder`` has none.

    Attributes
    ----------
    hits, misses : int
        Cached frames reused and frames rendered.
    """

    def __init__(self, folder: str | Path, width: int, height: int, encoding: str = "srgb",
                 also=()) -> None:
        for name, v in (("width", width), ("height", height)):
            if isinstance(v, bool) or not isinstance(v, int) or not 1 <= v <= 8192:
                raise ValueError(f"{name} must be an integer in 1..8192, got {v!r}")
        check_choice("encoding", encoding, ENCODINGS)
        self.folder = Path(folder)
        self.also = tuple(Path(f) for f in also)
        self.width = width
        self.height = height
        self.encoding = encoding
        self.hits = 0
        self.misses = 0
        self._fingerprint: str | None = None
        self._ids: dict = {}

    def _key(self, spec: SceneSpec) -> tuple[str, dict]:
        if self._fingerprint is None:
            self._fingerprint = tracer_fingerprint()
        meta = {"scene": spec.identity(), "width": self.width, "height": self.height,
                "encoding": self.encoding, "tracer": self._fingerprint}
        key = hashlib.blake2b(json.dumps(meta, sort_keys=True).encode(), digest_size=6).hexdigest()
        return key, meta

    def path(self, spec: SceneSpec) -> Path:
        """The ``.npy`` file of the scene's reference."""
        key, _ = self._key(spec)
        return self.folder / f"{spec.name}_{self.width}x{self.height}_{key}.npy"

    def _read(self, path: Path):
        """``(frame, meta)`` of a cached entry, or None when it is missing or unusable."""
        side = path.with_suffix(".json")
        if not (path.is_file() and side.is_file()):
            return None
        try:
            frame = np.load(path)
            meta = json.loads(side.read_text())
        except (OSError, ValueError):
            return None
        if frame.shape != (self.height, self.width) or frame.dtype != np.uint32:
            return None
        meta["cached"] = True
        ids_path = path.with_name(path.stem + "_ids.npy")
        try:
            ids = np.load(ids_path) if ids_path.is_file() else None
        except (OSError, ValueError):
            ids = None
        if ids is None or ids.shape != frame.shape:
            return None
        self._ids[path.name] = ids
        return frame, meta

    def ids(self, spec: SceneSpec) -> np.ndarray:
        """The per-pixel ID words of the scene's reference (after :meth:`get`)."""
        name = self.path(spec).name
        if name not in self._ids:
            self.get(spec)
        return self._ids[name]

    def get(self, spec: SceneSpec) -> tuple[np.ndarray, dict]:
        """The scene's reference frame, rendered now or read from the cache.

        Returns
        -------
        frame : numpy.ndarray of uint32, shape (H, W)
        meta : dict
            The key's parts, ``render_seconds`` (of the render that made
            the file) and ``cached`` (whether it was read from disk).
        """
        from tracer import Tracer

        path = self.path(spec)
        for folder in (self.folder, *self.also):
            found = self._read(folder / path.name)
            if found is not None:
                self.hits += 1
                return found
        _, meta = self._key(spec)
        tracer = Tracer(spec.build(), self.width, self.height, encoding=self.encoding)
        t0 = time.perf_counter()
        frame, ids = tracer.render_ids()
        frame = np.asarray(frame, dtype=np.uint32)
        ids = np.asarray(ids, dtype=np.uint16)
        meta["render_seconds"] = time.perf_counter() - t0
        meta["nan_pixels"] = int(tracer.counters.nan_pixels)
        self.folder.mkdir(parents=True, exist_ok=True)
        # under temporary names first: an interrupted run leaves no half-written entry
        tmp = path.with_name(f".{path.stem}.tmp.npy")
        np.save(tmp, frame)
        tmp_ids = path.with_name(f".{path.stem}.tmp_ids.npy")
        np.save(tmp_ids, ids)
        tmp_side = path.with_name(f".{path.stem}.tmp.json")
        tmp_side.write_text(json.dumps(meta, indent=1, sort_keys=True) + "\n")
        os.replace(tmp, path)
        os.replace(tmp_ids, path.with_name(path.stem + "_ids.npy"))
        self._ids[path.name] = ids
        os.replace(tmp_side, path.with_suffix(".json"))
        self.misses += 1
        meta["cached"] = False
        return frame, meta

"""A scene from any mesh file trimesh reads, with a default camera and light."""

import math
import os

import numpy as np

from ..camera import Camera
from ..errors import SceneError
from ..light import PointLight
from ..material import Material
from ..mesh_visuals import surface_from_visual
from ..scene import FLOAT32_MAX, Scene

__all__ = ["load_mesh", "load_mesh_arrays", "load_mesh_scene", "default_camera"]


#: Text mesh formats: a file of one of these holding binary bytes is not a mesh.
_TEXT_FORMATS = (".obj", ".off", ".stl", ".ply")


def _looks_binary(path):
    """Whether a text-format mesh file's first 4 KiB look like binary data.

    NUL bytes, or more than 10% of bytes that are neither printable ASCII,
    whitespace nor part of a UTF-8/Latin-1 text, mark binary data. Binary
    STL and PLY files with no triangles also count (they are empty then).
    """
    if os.path.splitext(path)[1].lower() not in _TEXT_FORMATS:
        return False
    with open(path, "rb") as fh:
        head = fh.read(4096)
    if not head:
        return False
    if b"\0" in head and os.path.splitext(path)[1].lower() in (".obj", ".off"):
        return True
    control = sum(1 for b in head if b < 32 and b not in (9, 10, 13))
    return control > len(head) // 10


def load_mesh_arrays(path):
    """Read a mesh file's raw vertex and face arrays, validated.

    (:func:`load_mesh_scene` also reads the file's colours; see
    :func:`load_mesh`.)

    The file is loaded with ``process=False`` so trimesh neither merges nor
    drops anything (by default it silently removes NaN vertices, and a single
    NaN vertex handed to Embree makes every ray miss); the raw arrays are
    then checked here.

    Parameters
    ----------
    path : str or os.PathLike
        A file in any format trimesh reads (OBJ, PLY, STL, OFF, GLB, ...).

    Returns
    -------
    vertices : numpy.ndarray
        ``(N, 3)`` float64, all finite.
    faces : numpy.ndarray
        ``(M, 3)`` int64, ``M >= 1``, indices in range.

    Raises
    ------
    SceneError
        If the file is missing, does not parse, holds no triangles, or has NaN
        or infinite vertices; the message names the file and the problem.
    """
    vertices, faces, _ = load_mesh(path)
    return vertices, faces


def load_mesh(path):
    """:func:`load_mesh_arrays` plus the :class:`trimesh.Trimesh` read (for its visuals)."""
    import trimesh

    path = os.fspath(path)
    if not os.path.exists(path):
        raise SceneError(f"mesh file not found: {path}")
    if not os.path.isfile(path):
        raise SceneError(f"mesh path is not a file: {path}")
    try:
        loaded = trimesh.load(path, process=False, force="mesh")
    except Exception as exc:  # trimesh raises many kinds; all mean "does not parse"
        raise SceneError(
            f"mesh file {path} does not parse: {type(exc).__name__}: {exc}"
        ) from exc
    if not isinstance(loaded, trimesh.Trimesh):
        raise SceneError(
            f"mesh file {path} holds no triangle mesh (trimesh read a {type(loaded).__name__})"
        )
    vertices = np.asarray(loaded.vertices, dtype=np.float64)
    faces = np.asarray(loaded.faces)
    if faces.size == 0:
        if _looks_binary(path):
            raise SceneError(
                f"mesh file {path} does not parse: it holds binary data that is not a mesh "
                f"(no triangles found; is it really a {os.path.splitext(path)[1] or 'mesh'} file?)"
            )
        raise SceneError(
            f"mesh file {path} is empty: no triangles (the file is empty or not a mesh "
            f"trimesh can parse)"
        )
    bad = ~np.all(np.isfinite(vertices), axis=1)
    if np.any(bad):
        idx = np.flatnonzero(bad)
        raise SceneError(
            f"mesh file {path} has {idx.size} NaN or infinite vertices of {len(vertices)} "
            f"(first: vertex {int(idx[0])} = {vertices[idx[0]].tolist()})"
        )
    huge = np.any(np.abs(vertices) > FLOAT32_MAX, axis=1)
    if np.any(huge):
        idx = np.flatnonzero(huge)
        raise SceneError(
            f"mesh file {path} has {idx.size} vertices of {len(vertices)} out of float32 range "
            f"(a coordinate beyond +-{FLOAT32_MAX:.4g}; first: vertex {int(idx[0])} = "
            f"{vertices[idx[0]].tolist()})"
        )
    return vertices, faces.astype(np.int64), loaded


def default_camera(lo, hi, fov_deg=40.0):
    """A camera framing the box ``lo..hi``: from +z, a little above and to the right.

    Parameters
    ----------
    lo, hi : array_like
        Corners of the bounding box.
    fov_deg : float
        Vertical field of view.

    Returns
    -------
    Camera
    """
    lo = np.asarray(lo, dtype=np.float64)
    hi = np.asarray(hi, dtype=np.float64)
    centre = (lo + hi) / 2.0
    radius = float(np.linalg.norm(hi - lo)) / 2.0
    view = np.array([0.35, 0.4, 1.0])
    view /= np.linalg.norm(view)
    distance = 1.05 * radius / math.sin(math.radians(fov_deg) / 2.0)
    return Camera(position=centre + view * distance, look_at=centre, up=(0.0, 1.0, 0.0),
                  fov_deg=fov_deg)


def load_mesh_scene(path, name=None):
    """A scene made of the mesh in ``path``, framed by a default camera and light.

    The mesh is rendered with its own colours when the file has them
    (trimesh's visuals: face or vertex colours, an MTL diffuse colour, a UV
    texture; :mod:`tracer.mesh_visuals`), else with one grey material
    (diffuse 0.75); both with a faint highlight. The
    camera looks at the centre of the mesh's bounding box from +z, a little
    above and to the right, far enough that the bounding sphere fills the
    view (40 degrees vertical); one white point light without falloff sits
    above, right and in front of the mesh; ambient 0.1, background dark grey.

    Parameters
    ----------
    path : str or os.PathLike
        A mesh file trimesh reads.
    name : str or None
        The scene's label (default: the file name).

    Returns
    -------
    tracer.Scene

    Raises
    ------
    SceneError
        If the file is missing, does not parse, is empty, has NaN or infinite
        vertices, or only degenerate triangles (the message names the file).
    """
    vertices, faces, mesh = load_mesh(path)
    if faces.min() < 0 or faces.max() >= len(vertices):
        raise SceneError(
            f"mesh file {os.fspath(path)}: face vertex indices must be in "
            f"0..{len(vertices) - 1}, got {int(faces.min())}..{int(faces.max())}"
        )
    used = vertices[np.unique(faces.reshape(-1))]
    lo, hi = used.min(axis=0), used.max(axis=0)
    if not np.any(hi > lo):
        raise SceneError(
            f"mesh file {os.fspath(path)}: all {len(faces)} triangles are degenerate "
            f"(every vertex is the same point)"
        )
    camera = default_camera(lo, hi)
    centre = (lo + hi) / 2.0
    radius = float(np.linalg.norm(hi - lo)) / 2.0
    light_dir = np.array([0.8, 1.2, 0.9]) / np.linalg.norm([0.8, 1.2, 0.9])
    light = PointLight(position=centre + light_dir * 4.0 * radius, colour=1.0, intensity=0.9)
    try:
        return Scene(
            vertices=vertices,
            faces=faces,
            material_ids=np.zeros(len(faces), dtype=np.int64),
            materials=(Material(diffuse=0.75, specular=0.15, exponent=40.0,
                                texture=surface_from_visual(mesh)),),
            lights=(light,),
            camera=camera,
            background=0.05,
            ambient=0.1,
            name=name or os.path.basename(os.fspath(path)),
        )
    except SceneError as exc:
        raise SceneError(f"mesh file {os.fspath(path)}: {exc}") from exc

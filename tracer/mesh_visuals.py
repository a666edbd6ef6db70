"""Diffuse colour of a mesh file's surface from trimesh's visuals.

A :class:`SurfaceColours` is a texture (see :mod:`tracer.textures`) that is
evaluated on the hit *triangle* rather than on the hit point: the tracer
calls ``texture.at_hits(faces, u, v)`` with the hit face indices (into
``Scene.faces``) and Embree's barycentric coordinates ``u, v`` (the hit is
``(1-u-v) p0 + u p1 + v p2``). It is a pure per-hit function, so a pixel's
colour still depends only on the scene and the pixel. Three kinds, taken
from what trimesh read:

* ``face``: one colour per triangle (``ColorVisuals.face_colors``);
* ``vertex``: vertex colours interpolated with the barycentric coordinates;
* ``uv``: a UV-mapped image (``TextureVisuals``: MTL ``map_Kd`` and the
  like), texture coordinates interpolated, the texel looked up nearest
  (``s = frac(uv_x) * w``, ``t = (1 - frac(uv_y)) * h``, floor, clamped),
  times the material's diffuse colour (MTL ``Kd``).

Colours in files are 8-bit sRGB; they are decoded to linear reflectance.
"""

from dataclasses import dataclass, field

import numpy as np

from .colour import srgb_decode

__all__ = ["SurfaceColours", "surface_from_visual"]


def _linear(rgb8):
    """8-bit sRGB (``(..., 3+)`` uint8) to linear reflectance in [0, 1]."""
    return srgb_decode(np.asarray(rgb8, dtype=np.float64)[..., :3] / 255.0)


@dataclass(frozen=True, eq=False)
class SurfaceColours:
    """Per-hit diffuse colours of a mesh (see the module docstring).

    Parameters
    ----------
    kind : {'face', 'vertex', 'uv'}
    faces : numpy.ndarray
        ``(M, 3)`` vertex indices of the scene's triangles.
    face_colours, vertex_colours : numpy.ndarray or None
        ``(M, 3)`` / ``(N, 3)`` linear reflectances (``face`` / ``vertex``).
    uv : numpy.ndarray or None
        ``(N, 2)`` texture coordinates (``uv``).
    image : numpy.ndarray or None
        ``(h, w, 3)`` linear reflectances, row 0 the top (``uv``).
    tint : numpy.ndarray
        Linear RGB the looked-up colour is multiplied by (``uv``: MTL ``Kd``).
    """

    kind: str
    faces: np.ndarray
    face_colours: np.ndarray = None
    vertex_colours: np.ndarray = None
    uv: np.ndarray = None
    image: np.ndarray = None
    tint: np.ndarray = field(default_factory=lambda: np.ones(3))

    def __post_init__(self):
        if self.kind not in ("face", "vertex", "uv"):
            raise ValueError(f"kind must be one of 'face', 'vertex', 'uv', got {self.kind!r}")

    def __call__(self, points):
        raise TypeError("a SurfaceColours texture is evaluated with at_hits(faces, u, v)")

    def transformed(self, scale, offset):
        """The same texture: it does not depend on world coordinates."""
        return self

    def at_hits(self, faces, u, v):
        """Linear diffuse colours ``(K, 3)`` at hits on ``faces`` with barycentrics ``u, v``."""
        if self.kind == "face":
            return self.face_colours[faces]
        w = np.stack([1.0 - u - v, u, v], axis=1).astype(np.float64)[:, :, None]
        corner = self.faces[faces]
        if self.kind == "vertex":
            return np.clip(np.sum(self.vertex_colours[corner] * w, axis=1), 0.0, 1.0)
        uv = np.sum(self.uv[corner] * w, axis=1)
        h, wd = self.image.shape[:2]
        s = np.clip(np.floor((uv[:, 0] - np.floor(uv[:, 0])) * wd), 0, wd - 1).astype(np.int64)
        t = np.clip(np.floor((1.0 - (uv[:, 1] - np.floor(uv[:, 1]))) * h), 0, h - 1).astype(np.int64)
        return self.image[t, s] * self.tint


def surface_from_visual(mesh):
    """The :class:`SurfaceColours` of a trimesh mesh's visuals, or ``None`` if it has none.

    Parameters
    ----------
    mesh : trimesh.Trimesh
        Loaded with ``process=False``.

    Returns
    -------
    SurfaceColours or None
        ``None`` when the file gives no colours (trimesh's default grey).
    """
    visual = getattr(mesh, "visual", None)
    faces = np.asarray(mesh.faces, dtype=np.int64)
    kind = getattr(visual, "kind", None)
    if kind == "texture":
        material = visual.material
        image = getattr(material, "image", None)
        if image is None and hasattr(material, "baseColorTexture"):
            image = material.baseColorTexture
        diffuse = getattr(material, "diffuse", None)
        if diffuse is None and hasattr(material, "baseColorFactor"):
            diffuse = material.baseColorFactor
        tint = np.ones(3) if diffuse is None else _linear(np.asarray(diffuse, dtype=np.uint8))
        if visual.uv is None or image is None:
            return SurfaceColours("face", faces, face_colours=np.tile(tint, (len(faces), 1)))
        img = _linear(np.asarray(image.convert("RGB"), dtype=np.uint8))
        return SurfaceColours("uv", faces, uv=np.asarray(visual.uv, dtype=np.float64),
                              image=img, tint=tint)
    if kind == "vertex":
        return SurfaceColours("vertex", faces, vertex_colours=_linear(visual.vertex_colors))
    if kind == "face":
        return SurfaceColours("face", faces, face_colours=_linear(visual.face_colors))
    return None

"""A traceable scene: triangle mesh, materials, lights, camera."""

from dataclasses import dataclass, field

import numpy as np

from .camera import Camera
from .errors import SceneError
from .light import PointLight
from .material import Material
from .textures import transform_texture
from .validation import as_colour, as_finite_float, as_vector3

__all__ = ["Scene", "MAX_LIGHTS", "DEGENERATE_SINE", "FLOAT32_MAX"]

#: Largest float32 magnitude; a vertex coordinate beyond it cannot reach Embree.
FLOAT32_MAX = float(np.finfo(np.float32).max)

#: Most point lights a scene may hold (SaarCOR's figure, CONTRACT section 5).
MAX_LIGHTS = 256

#: A triangle whose edge vectors ``e1, e2`` satisfy ``|e1 x e2| <= DEGENERATE_SINE * |e1| |e2|``
#: has (numerically) zero area; it is left out of the Embree scene and counted.
DEGENERATE_SINE = 1e-12


def _describe_bad_rows(name, one, bad, values):
    idx = np.flatnonzero(bad)
    first = int(idx[0])
    return (
        f"{idx.size} of {len(values)} {name} are NaN or infinite "
        f"(first: {one} {first} = {values[first].tolist()})"
    )


def _check_vertices(verts):
    """Raise :class:`SceneError` for NaN, infinite or beyond-float32 vertex coordinates."""
    bad = ~np.all(np.isfinite(verts), axis=1)
    if np.any(bad):
        raise SceneError(_describe_bad_rows("vertices", "vertex", bad, verts))
    huge = np.any(np.abs(verts) > FLOAT32_MAX, axis=1)
    if np.any(huge):
        idx = np.flatnonzero(huge)
        raise SceneError(
            f"{idx.size} of {len(verts)} vertices are out of float32 range (a coordinate "
            f"beyond +-{FLOAT32_MAX:.4g}; first: vertex {int(idx[0])} = "
            f"{verts[idx[0]].tolist()})"
        )


@dataclass(frozen=True, eq=False)
class Scene:
    """Everything the tracer needs to render one image.

    Parameters
    ----------
    vertices : array_like
        ``(N, 3)`` vertex positions, all finite.
    faces : array_like
        ``(M, 3)`` vertex indices of the triangles, ``M >= 1``.
    material_ids : array_like
        ``(M,)`` index into ``materials`` for every triangle.
    materials : sequence of Material
        At least one material.
    lights : sequence of PointLight
        0 to :data:`MAX_LIGHTS` point lights.
    camera : Camera
        The viewpoint.
    background : float or array_like
        Linear radiance of rays that hit nothing (channels >= 0).
    ambient : float or array_like
        Constant light every surface receives, multiplied by its diffuse
        colour (a crude stand-in for indirect light; 0 for none).
    vertex_normals : array_like or None
        Optional ``(N, 3)`` per-vertex normals for materials with
        ``smooth=True``.
    name : str
        A label for reports.

    Attributes
    ----------
    live_faces : numpy.ndarray
        Indices of the non-degenerate triangles (those given to Embree).
    degenerate_faces : int
        Number of zero-area triangles left out (counted, never silently).
    face_normals : numpy.ndarray
        ``(M, 3)`` unit geometric normals (zero for degenerate triangles),
        oriented by the right-hand rule on the vertex order.

    Raises
    ------
    SceneError
        On an empty mesh, NaN or infinite vertices, out-of-range indices,
        all triangles degenerate, or more than :data:`MAX_LIGHTS` lights.
    """

    vertices: np.ndarray
    faces: np.ndarray
    material_ids: np.ndarray
    materials: tuple
    lights: tuple
    camera: Camera
    background: np.ndarray = field(default_factory=lambda: np.zeros(3))
    ambient: np.ndarray = field(default_factory=lambda: np.zeros(3))
    vertex_normals: np.ndarray | None = None
    name: str = "scene"

    def __post_init__(self):
        setf = lambda k, v: object.__setattr__(self, k, v)  # noqa: E731
        try:
            verts = np.array(self.vertices, dtype=np.float64)
        except (TypeError, ValueError) as exc:
            raise SceneError(f"vertices must be an (N, 3) array of numbers: {exc}") from exc
        if verts.ndim != 2 or verts.shape[1] != 3:
            raise SceneError(f"vertices must have shape (N, 3), got {verts.shape}")
        faces = np.asarray(self.faces)
        if faces.size == 0:
            raise SceneError("the mesh is empty: it has no triangles")
        if faces.ndim != 2 or faces.shape[1] != 3:
            raise SceneError(f"faces must have shape (M, 3), got {faces.shape}")
        if not np.issubdtype(faces.dtype, np.integer):
            raise SceneError(f"faces must hold integer vertex indices, got dtype {faces.dtype}")
        faces = faces.astype(np.int64)
        _check_vertices(verts)
        if faces.min() < 0 or faces.max() >= len(verts):
            raise SceneError(
                f"face vertex indices must be in 0..{len(verts) - 1}, "
                f"got {int(faces.min())}..{int(faces.max())}"
            )

        materials = tuple(self.materials)
        if not materials:
            raise SceneError("materials must hold at least one Material")
        for i, m in enumerate(materials):
            if not isinstance(m, Material):
                raise SceneError(f"materials[{i}] must be a Material, got {type(m).__name__}")
        mids = np.asarray(self.material_ids)
        if mids.ndim == 0:
            mids = np.full(len(faces), mids)
        if mids.shape != (len(faces),) or not np.issubdtype(mids.dtype, np.integer):
            raise SceneError(
                f"material_ids must be {len(faces)} integers (one per face), got "
                f"shape {mids.shape} dtype {mids.dtype}"
            )
        mids = mids.astype(np.int64)
        if mids.min() < 0 or mids.max() >= len(materials):
            raise SceneError(
                f"material_ids must be in 0..{len(materials) - 1}, "
                f"got {int(mids.min())}..{int(mids.max())}"
            )

        lights = tuple(self.lights)
        if len(lights) > MAX_LIGHTS:
            raise SceneError(f"lights: {len(lights)} given, allowed range 0..{MAX_LIGHTS}")
        for i, light in enumerate(lights):
            if not isinstance(light, PointLight):
                raise SceneError(f"lights[{i}] must be a PointLight, got {type(light).__name__}")
        if not isinstance(self.camera, Camera):
            raise SceneError(f"camera must be a Camera, got {type(self.camera).__name__}")

        normals = None
        if self.vertex_normals is not None:
            normals = np.array(self.vertex_normals, dtype=np.float64)
            if normals.shape != verts.shape:
                raise SceneError(
                    f"vertex_normals must have shape {verts.shape}, got {normals.shape}"
                )
            badn = ~np.all(np.isfinite(normals), axis=1)
            if np.any(badn):
                raise SceneError(_describe_bad_rows("vertex_normals", "vertex normal", badn, normals))
            normals.setflags(write=False)

        tri = verts[faces]
        e1 = tri[:, 1] - tri[:, 0]
        e2 = tri[:, 2] - tri[:, 0]
        cross = np.cross(e1, e2)
        cross_len = np.sqrt(np.sum(cross * cross, axis=1))
        edge_prod = np.sqrt(np.sum(e1 * e1, axis=1) * np.sum(e2 * e2, axis=1))
        live = (cross_len > DEGENERATE_SINE * edge_prod) & (cross_len > 0.0)
        if not np.any(live):
            raise SceneError(
                f"all {len(faces)} triangles are degenerate (zero area): nothing can be hit"
            )
        if not np.all(np.isfinite(cross_len)):
            raise SceneError("vertex coordinates are too large: triangle areas overflow float64")
        fn = np.zeros_like(cross)
        fn[live] = cross[live] / cross_len[live, None]

        for arr in (verts, faces, mids, fn):
            arr.setflags(write=False)
        live_idx = np.flatnonzero(live)
        live_idx.setflags(write=False)
        setf("vertices", verts)
        setf("faces", faces)
        setf("material_ids", mids)
        setf("materials", materials)
        setf("lights", lights)
        setf("vertex_normals", normals)
        setf("background", as_colour("background", self.background, allow_above_one=True))
        setf("ambient", as_colour("ambient", self.ambient, allow_above_one=True))
        setf("name", str(self.name))
        setf("face_normals", fn)
        setf("live_faces", live_idx)
        setf("degenerate_faces", int(len(faces) - live_idx.size))

    @property
    def triangle_count(self):
        """Number of triangles, degenerate ones included."""
        return len(self.faces)

    @property
    def mesh(self):
        """The geometry as a :class:`trimesh.Trimesh` (unprocessed copy)."""
        import trimesh

        return trimesh.Trimesh(vertices=self.vertices.copy(), faces=self.faces.copy(),
                               process=False)

    def transformed(self, scale, offset=(0.0, 0.0, 0.0)):
        """The same scene after ``p -> p * scale + offset``.

        Every length follows: vertices, camera, light positions and falloff
        distances, texture coordinates. Rendering the result gives the same
        image (this is how scale invariance is tested).

        Parameters
        ----------
        scale : float
            Positive, finite uniform scale.
        offset : array_like
            Translation (3 finite numbers).

        Returns
        -------
        Scene
        """
        scale = as_finite_float("scale", scale, 0.0, low_open=True)
        offset = as_vector3("offset", offset)
        from dataclasses import replace

        materials = tuple(
            replace(m, texture=transform_texture(m.texture, scale, offset)) for m in self.materials
        )
        return Scene(
            vertices=self.vertices * scale + offset,
            faces=self.faces,
            material_ids=self.material_ids,
            materials=materials,
            lights=tuple(light.transformed(scale, offset) for light in self.lights),
            camera=self.camera.transformed(scale, offset),
            background=self.background,
            ambient=self.ambient,
            vertex_normals=self.vertex_normals,
            name=self.name,
        )

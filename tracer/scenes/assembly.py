"""Assemble a Scene from parts (quads, boxes, spheres, cylinders), each with a material."""

import numpy as np
import trimesh

from ..scene import Scene

__all__ = ["SceneBuilder"]


class SceneBuilder:
    """Collects triangle parts and materials, then makes a :class:`~tracer.Scene`.

    Examples
    --------
    >>> b = SceneBuilder()
    >>> white = b.material(Material(diffuse=0.7))
    >>> b.quad([(0, 0, 0), (1, 0, 0), (1, 0, 1), (0, 0, 1)], white)
    >>> scene = b.build(lights=[...], camera=Camera(...))
    """

    def __init__(self):
        self._vertices = []
        self._faces = []
        self._mids = []
        self._normals = []
        self._materials = []
        self._count = 0
        self._any_normals = False

    def material(self, material):
        """Register ``material``; returns its id for the ``add*`` methods."""
        self._materials.append(material)
        return len(self._materials) - 1

    def add(self, vertices, faces, material_id, vertex_normals=None):
        """Add a triangle mesh part.

        Parameters
        ----------
        vertices : array_like
            ``(N, 3)`` positions.
        faces : array_like
            ``(M, 3)`` indices into ``vertices``.
        material_id : int
            A value returned by :meth:`material`.
        vertex_normals : array_like or None
            ``(N, 3)`` normals for smooth shading.
        """
        v = np.asarray(vertices, dtype=np.float64).reshape(-1, 3)
        f = np.asarray(faces, dtype=np.int64).reshape(-1, 3)
        if not 0 <= material_id < len(self._materials):
            raise ValueError(
                f"material_id must be in 0..{len(self._materials) - 1}, got {material_id}"
            )
        self._vertices.append(v)
        self._faces.append(f + self._count)
        self._mids.append(np.full(len(f), material_id, dtype=np.int64))
        if vertex_normals is None:
            self._normals.append(np.zeros_like(v))
        else:
            self._normals.append(np.asarray(vertex_normals, dtype=np.float64).reshape(-1, 3))
            self._any_normals = True
        self._count += len(v)

    def quad(self, corners, material_id):
        """Add a planar quad given by four corners in order (two triangles)."""
        self.add(corners, [[0, 1, 2], [0, 2, 3]], material_id)

    def polygon_prism(self, quads, material_id):
        """Add several quads (e.g. the published faces of a Cornell block)."""
        for q in quads:
            self.quad(q, material_id)

    def box(self, lo, hi, material_id):
        """Add an axis-aligned box from corner ``lo`` to corner ``hi``."""
        lo = np.asarray(lo, dtype=np.float64)
        hi = np.asarray(hi, dtype=np.float64)
        mesh = trimesh.creation.box(extents=hi - lo)
        self.add(mesh.vertices + (lo + hi) / 2.0, mesh.faces, material_id)

    def sphere(self, centre, radius, material_id, subdivisions=4):
        """Add an icosphere with smooth vertex normals."""
        mesh = trimesh.creation.icosphere(subdivisions=subdivisions, radius=1.0)
        unit = mesh.vertices / np.linalg.norm(mesh.vertices, axis=1, keepdims=True)
        self.add(unit * radius + np.asarray(centre, dtype=np.float64), mesh.faces, material_id,
                 vertex_normals=unit)

    def cylinder(self, a, b, radius, material_id, sections=12):
        """Add a closed cylinder from point ``a`` to point ``b`` with smooth side normals."""
        a = np.asarray(a, dtype=np.float64)
        b = np.asarray(b, dtype=np.float64)
        axis = b - a
        length = float(np.linalg.norm(axis))
        ang = np.linspace(0.0, 2.0 * np.pi, sections, endpoint=False)
        ring = np.stack([np.cos(ang), np.sin(ang), np.zeros_like(ang)], axis=1)
        z = axis / length
        helper = np.array([1.0, 0.0, 0.0]) if abs(z[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
        x = np.cross(helper, z)
        x /= np.linalg.norm(x)
        y = np.cross(z, x)
        basis = np.stack([x, y, z])
        radial = ring @ basis
        bottom, top = a + radius * radial, b + radius * radial
        k = sections
        # Side rings (radial normals), cap rings (axial normals), cap centres.
        verts = np.concatenate([bottom, top, bottom, top, [a, b]])
        normals = np.concatenate(
            [radial, radial, np.tile(-z, (k, 1)), np.tile(z, (k, 1)), [-z, z]]
        )
        faces = []
        for i in range(k):
            j = (i + 1) % k
            faces += [
                [i, j, k + j],
                [i, k + j, k + i],
                [4 * k, 2 * k + j, 2 * k + i],
                [4 * k + 1, 3 * k + i, 3 * k + j],
            ]
        self.add(verts, faces, material_id, vertex_normals=normals)

    def build(self, lights, camera, background=0.0, ambient=0.0, name="scene"):
        """Make the :class:`~tracer.Scene` from everything added so far."""
        return Scene(
            vertices=np.concatenate(self._vertices),
            faces=np.concatenate(self._faces),
            material_ids=np.concatenate(self._mids),
            materials=tuple(self._materials),
            lights=tuple(lights),
            camera=camera,
            background=background,
            ambient=ambient,
            vertex_normals=np.concatenate(self._normals) if self._any_normals else None,
            name=name,
        )

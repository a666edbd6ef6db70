"""Scale invariance, no shadow acne, one outlier vertex (self-intersection offset and frame)."""

from dataclasses import replace

import numpy as np
import pytest

import tracer.frame
from tracer import Camera, Material, PointLight, Tracer, scenes, unpack_rgb
from tracer.scenes.assembly import SceneBuilder

SIZE = 48


def _close_fraction(a, b):
    """Share of pixels whose channels all differ by at most 1 LSB."""
    d = np.abs(unpack_rgb(a).astype(int) - unpack_rgb(b).astype(int)).max(axis=-1)
    return float(np.mean(d <= 1))


@pytest.fixture(scope="module")
def references():
    return {name: Tracer(scenes.build(name), SIZE, SIZE).render()
            for name in ("cornell", "spheres", "thin")}


@pytest.mark.parametrize("name", ["cornell", "spheres", "thin"])
@pytest.mark.parametrize(
    "scale, offset",
    [
        (1e-3, (0.0, 0.0, 0.0)),
        (1e6, (0.0, 0.0, 0.0)),
        (1.0, (3e7, -2e7, 1e7)),  # far from the origin
        (1e-3, (1e4, 1e4, -1e4)),  # small and far: 1e7 times its own size away
    ],
)
def test_scaled_and_moved_scene_renders_the_same(references, name, scale, offset):
    scene = scenes.build(name).transformed(scale, offset)
    img = Tracer(scene, SIZE, SIZE).render()
    assert _close_fraction(img, references[name]) >= 0.999


def _tilted_plane(offset=(0.0, 0.0, 0.0)):
    """A large plane, not axis-aligned, lit by a far light, seen at a slant."""
    n = np.array([0.3, 0.9, 0.31])
    n /= np.linalg.norm(n)
    u = np.cross(n, [0.0, 0.0, 1.0])
    u /= np.linalg.norm(u)
    v = np.cross(n, u)
    centre = np.array([12.3, -4.56, 7.89])
    s = 40.0
    corners = [centre + s * (a * u + b * v) for a, b in ((-1, -1), (1, -1), (1, 1), (-1, 1))]
    b = SceneBuilder()
    m = b.material(Material(diffuse=0.7))
    b.quad(corners, m)
    light = PointLight(position=centre + 1e6 * (n + 0.4 * u), intensity=0.8)
    cam = Camera(position=centre + 6.0 * n - 9.0 * v + 2.0 * u, look_at=centre + 3.0 * v,
                 fov_deg=50.0)
    return b.build([light], cam, ambient=0.1).transformed(1.0, offset)


@pytest.mark.parametrize("offset", [(0.0, 0.0, 0.0), (5e6, 5e6, -5e6)])
def test_no_shadow_acne_on_a_lit_plane(offset):
    tr = Tracer(_tilted_plane(offset), 64, 64)
    rgb = unpack_rgb(tr.render()).astype(int)
    plane = np.any(rgb != 0, axis=-1)  # background is black
    assert plane.mean() > 0.5
    vals = rgb[plane]
    # A far light without falloff: the whole plane has one colour (within 1 LSB).
    assert np.all(vals.max(axis=0) - vals.min(axis=0) <= 1)


def test_acne_appears_without_the_offset(monkeypatch):
    # Control: the scene above does show acne when shadow rays start on the surface,
    # so the previous test would catch a missing or too small offset.
    monkeypatch.setattr(tracer.frame, "OFFSET_REL", 0.0)
    monkeypatch.setattr(tracer.frame, "OFFSET_DIST", 0.0)
    tr = Tracer(_tilted_plane(), 64, 64)
    rgb = unpack_rgb(tr.render()).astype(int)
    vals = rgb[np.any(rgb != 0, axis=-1)]
    spread = vals.max(axis=0) - vals.min(axis=0)
    assert np.any(spread > 10)


def _with_outlier(scene, distance):
    """Add one triangle hanging straight down below the scene, one vertex ``distance`` away."""
    lo = scene.vertices.min(axis=0)
    hi = scene.vertices.max(axis=0)
    top = np.array([(lo[0] + hi[0]) / 2, lo[1] - 1e-3 * (hi[1] - lo[1]), hi[2]])
    extra = np.array([top, top + (1.0, 0.0, 0.0), top - (0.0, distance, 0.0)])
    n = len(scene.vertices)
    normals = scene.vertex_normals
    return replace(
        scene,
        vertices=np.vstack([scene.vertices, extra]),
        faces=np.vstack([scene.faces, [[n, n + 1, n + 2]]]),
        material_ids=np.append(scene.material_ids, 0),
        vertex_normals=None if normals is None else np.vstack([normals, np.zeros((3, 3))]),
    )


@pytest.mark.parametrize("name", ["cornell", "spheres"])
@pytest.mark.parametrize("distance", [1e5, 1e9])
def test_one_outlier_vertex_changes_nothing(references, name, distance):
    # The triangle is out of view (below the floor), but its far vertex inflates the
    # bounding box a million-fold or more: neither the Embree frame nor the offset
    # may follow it.
    scene = _with_outlier(scenes.build(name), distance)
    img = Tracer(scene, SIZE, SIZE).render()
    assert _close_fraction(img, references[name]) >= 0.999


def _checker_wall(camera_distance):
    """A checkerboard of separate squares (geometry, so Embree decides every pixel),
    seen head-on along (1, 1, 1) and framed alike from any distance."""
    n = np.array([1.0, 1.0, 1.0]) / np.sqrt(3.0)
    u = np.array([1.0, -1.0, 0.0]) / np.sqrt(2.0)
    v = np.cross(n, u)
    b = SceneBuilder()
    m = b.material(Material(diffuse=0.6))
    cell = 0.0713
    for i in range(-15, 15):
        for j in range(-15, 15):
            if (i + j) % 2 == 0:
                b.quad([(i + a) * cell * u + (j + c) * cell * v
                        for a, c in ((0, 0), (1, 0), (1, 1), (0, 1))], m)
    fov = 2 * np.degrees(np.arctan(0.8 / camera_distance))
    # Off-axis in world coordinates: all three camera coordinates are large.
    cam = Camera(position=camera_distance * n, look_at=(0, 0, 0), up=v, fov_deg=fov)
    return b.build([], cam, ambient=1.0)


@pytest.mark.parametrize("distance", [1e3, 1e6])
def test_camera_far_from_the_scene(distance):
    # Dolly and zoom on a plane seen head-on: every pixel sees the same wall point, so
    # the image may not change. Float32 camera rays from far away would shift it.
    img_near = Tracer(_checker_wall(5.0), 40, 40).render()
    img_far = Tracer(_checker_wall(distance), 40, 40).render()
    assert _close_fraction(img_near, img_far) >= 0.999

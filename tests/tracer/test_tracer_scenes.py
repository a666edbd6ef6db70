"""Built-in scenes and mesh-file scenes render something meaningful."""

import math

import numpy as np
import pytest
import trimesh

from tracer import NAN_COLOUR, Tracer, scenes, unpack_rgb
from tracer.scenes.cornell import CORNELL_FOV_DEG, LIGHT_RECT


@pytest.mark.parametrize("name", scenes.SCENE_NAMES)
def test_builtin_scene_renders_something_non_trivial(name):
    tr = Tracer(scenes.build(name), 48, 40)
    img = tr.render()
    assert img.shape == (40, 48) and img.dtype == np.uint32
    values, counts = np.unique(img, return_counts=True)
    assert len(values) >= 30  # many distinct colours
    assert counts.max() < 0.5 * img.size  # no colour covers half the frame
    assert not np.any(img == NAN_COLOUR) and tr.counters.nan_pixels == 0
    assert np.all(img <= 0xFFFFFF)
    rows_differ = [len(np.unique(row)) > 1 for row in img]
    assert sum(rows_differ) > 0.5 * len(img)


def test_scene_names():
    assert set(scenes.SCENE_NAMES) == {"cornell", "spheres", "thin", "gradient"}
    with pytest.raises(ValueError, match="cornell"):
        scenes.build("teapot")


def test_cornell_red_left_and_green_right():
    rgb = unpack_rgb(Tracer(scenes.build("cornell"), 64, 64).render()).astype(int)
    band = slice(20, 44)  # mid-height rows
    left = rgb[band, 1:6].reshape(-1, 3).mean(axis=0)
    right = rgb[band, 58:63].reshape(-1, 3).mean(axis=0)
    assert left[0] > 2 * left[1] and left[0] > 2 * left[2]
    assert right[1] > 1.5 * right[0] and right[1] > 1.5 * right[2]
    # The back wall in the middle is white-ish (all channels bright and close).
    mid = rgb[10:20, 28:36].reshape(-1, 3).mean(axis=0)
    assert mid.min() > 120 and mid.max() - mid.min() < 40


def test_cornell_published_dimensions():
    scene = scenes.build("cornell", light_grid=4)
    lo, hi = scene.vertices.min(axis=0), scene.vertices.max(axis=0)
    np.testing.assert_allclose(lo, [0.0, 0.0, 0.0])
    np.testing.assert_allclose(hi, [556.0, 548.8, 559.2])
    x0, x1, z0, z1, y = LIGHT_RECT
    assert (x1 - x0, z1 - z0) == (130.0, 105.0)
    assert len(scene.lights) == 16
    pos = np.array([light.position for light in scene.lights])
    assert np.all((pos[:, 0] > x0) & (pos[:, 0] < x1) & (pos[:, 2] > z0) & (pos[:, 2] < z1))
    assert np.all(pos[:, 1] < y)  # just below the ceiling
    total = sum(light.intensity for light in scene.lights)
    assert total == pytest.approx(1.3)
    np.testing.assert_allclose(scene.camera.position, [278.0, 273.0, -800.0])
    assert CORNELL_FOV_DEG == pytest.approx(2 * math.degrees(math.atan(0.0125 / 0.035)))
    # Five quads per block, five walls, one lamp quad: 2 triangles each.
    assert scene.triangle_count == 2 * (5 + 5 + 5 + 1)


def test_cornell_light_grid_range():
    with pytest.raises(ValueError, match="light_grid"):
        scenes.build("cornell", light_grid=17)
    with pytest.raises(TypeError):
        scenes.build("cornell", colour="blue")


def test_spheres_reflect_and_thin_has_thin_features():
    tr = Tracer(scenes.build("spheres"), 48, 40)
    tr.render()
    assert tr.counters.reflection > 0
    # Poles are about one pixel wide at 256 across: a row crosses several narrow dark runs.
    img = unpack_rgb(Tracer(scenes.build("thin"), 256, 192).render()).astype(int)
    row = img[96].sum(axis=1)
    dark = row < 0.6 * np.median(row)
    runs = np.diff(np.concatenate([[0], dark.astype(int), [0]]))
    starts, stops = np.flatnonzero(runs == 1), np.flatnonzero(runs == -1)
    widths = stops - starts
    # (a pole and its shadow on the wall may touch: up to 4 pixels together)
    assert len(widths) >= 6 and np.all(widths <= 4) and np.median(widths) <= 2


def test_gradient_rows_are_smooth():
    img = unpack_rgb(Tracer(scenes.build("gradient"), 64, 64).render()).astype(int)
    # Neighbours differ by a few codes at most, and the slope changes by at most 2.
    assert np.abs(np.diff(img, axis=1)).max() <= 8
    assert np.abs(np.diff(img, n=2, axis=1)).max() <= 2
    assert len(np.unique(img.reshape(-1, 3), axis=0)) > 500


def test_mesh_file_scene(tmp_path):
    path = tmp_path / "box.obj"
    trimesh.creation.box(extents=(2.0, 1.0, 3.0)).export(path)
    scene = scenes.load_mesh_scene(path)
    assert scene.triangle_count == 12 and len(scene.lights) == 1
    tr = Tracer(scene, 32, 32)
    img = tr.render()
    background = img[0, 0]
    assert img[16, 16] != background  # the mesh fills the centre
    assert np.all(img[[0, 0, -1, -1], [0, -1, 0, -1]] == background)  # and not the corners
    assert tr.counters.shadow > 0


@pytest.mark.parametrize("ext", ["stl", "ply", "off", "glb"])
def test_mesh_file_formats(tmp_path, ext):
    path = tmp_path / f"sphere.{ext}"
    trimesh.creation.icosphere(subdivisions=1).export(path)
    scene = scenes.load_mesh_scene(path)
    assert scene.triangle_count == 80
    img = Tracer(scene, 16, 16).render()
    assert img[8, 8] != img[0, 0]

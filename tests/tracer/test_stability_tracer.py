"""Numerical stability of the tracer on grazing rays and skinny triangles; bad input
through the command line (issue 7).

The owners already test scale and offset invariance of the built-in scenes,
shadow acne on a lit plane seen at a slant, one outlier vertex, a camera far
away (``tests/tracer/test_tracer_robustness.py``), bad files and vertices through the
API (``tests/tracer/test_tracer_errors.py``) and NaN radiance (``tests/tracer/test_tracer_colour.py``).
This file adds the grazing cases (camera and light almost in the plane), a
quad cut into slivers, and each kind of bad input through ``python -m tracer
render`` writing nothing.
"""

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from tracer import Camera, Checkerboard, Material, PointLight, Tracer, unpack_rgb
from tracer.scenes.assembly import SceneBuilder

REPO = Path(__file__).resolve().parents[2]
SIZE = 48


def _close_fraction(a, b):
    """Share of pixels whose channels all differ by at most 1 LSB."""
    d = np.abs(unpack_rgb(a).astype(int) - unpack_rgb(b).astype(int)).max(axis=-1)
    return float(np.mean(d <= 1))


def _ground(camera_height, light_elevation_deg, texture=True, tiles=40):
    """A big ground plane (z = 0) of separate quads, a far light low over the horizon,
    a camera ``camera_height`` above the plane looking along it (grazing view)."""
    b = SceneBuilder()
    mat = b.material(Material(diffuse=0.8, texture=Checkerboard(0.9, 0.2, size=1.0, axes=(0, 1)) if texture else None))
    span = 200.0
    edges = np.linspace(-span, span, tiles + 1)
    for i in range(tiles):
        for j in range(tiles):
            x0, x1, y0, y1 = edges[i], edges[i + 1], edges[j], edges[j + 1]
            b.quad([(x0, y0, 0.0), (x1, y0, 0.0), (x1, y1, 0.0), (x0, y1, 0.0)], mat)
    el = np.radians(light_elevation_deg)
    light = PointLight(position=1e6 * np.array([np.cos(el) * 0.6, np.cos(el) * 0.8, np.sin(el)]),
                       intensity=0.9)
    cam = Camera(position=(0.3, -40.0, camera_height), look_at=(0.3, 60.0, 0.0),
                 up=(0.0, 0.0, 1.0), fov_deg=40.0)
    return b.build([light], cam, ambient=0.05)


@pytest.mark.parametrize("scale, offset", [(1e-3, (0, 0, 0)), (1e6, (0, 0, 0)),
                                           (1.0, (2e7, -3e7, 1e7))])
def test_grazing_view_renders_the_same_at_any_scale(scale, offset):
    """The camera 0.5 above a textured plane looks along it: rays meet the plane at
    0.3 to 20 degrees. Same image at 1e-3, 1e6 and far from the origin."""
    scene = _ground(0.5, 20.0)
    tr = Tracer(scene, SIZE, SIZE)
    ref = tr.render()
    assert tr.counters.nan_pixels == 0
    assert np.unique(ref[ref != 0]).size >= 2       # both checker colours are seen
    assert 0.2 < np.mean(ref != 0) < 0.9            # plane below, black sky above
    moved = Tracer(scene.transformed(scale, offset), SIZE, SIZE)
    img = moved.render()
    assert moved.counters.nan_pixels == 0
    assert _close_fraction(img, ref) >= 0.999


@pytest.mark.parametrize("elevation", [0.5, 2.0, 10.0])
@pytest.mark.parametrize("offset", [(0.0, 0.0, 0.0), (5e6, -5e6, 5e6)])
def test_no_shadow_acne_under_a_grazing_light(elevation, offset):
    """A far light 0.5 to 10 degrees over an untextured plane: every lit pixel of the
    plane has the same colour (no self-shadowing speckle), near and far from the origin."""
    scene = _ground(6.0, elevation, texture=False).transformed(1.0, offset)
    tr = Tracer(scene, SIZE, SIZE)
    rgb = unpack_rgb(tr.render()).astype(int)
    plane = np.any(rgb != 0, axis=-1)
    assert plane.mean() > 0.3
    vals = rgb[plane]
    assert np.all(vals.max(axis=0) - vals.min(axis=0) <= 1), vals.max(axis=0) - vals.min(axis=0)
    # the light does reach the plane: brighter than ambient alone
    assert vals.min() > 0.05 * 255


def test_camera_exactly_in_the_plane_gives_no_nan():
    """Camera rays parallel to the plane (height 0): defined colours, nothing counted."""
    scene = _ground(0.0, 20.0)
    tr = Tracer(scene, SIZE, SIZE)
    img = tr.render()
    assert tr.counters.nan_pixels == 0
    assert int(img.max()) <= 0xFFFFFF


def _quad_scene(slivers):
    """A unit quad facing the camera, as 2 triangles or as a fan of ``slivers``
    triangles from one corner (aspect ratio up to ~``slivers``), lit head-on."""
    b = SceneBuilder()
    mat = b.material(Material(diffuse=0.7, texture=Checkerboard(0.9, 0.2, size=0.25, axes=(0, 1))))
    if slivers == 0:
        b.quad([(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0)], mat)
    else:
        k = slivers // 2
        t = np.linspace(0.0, 1.0, k + 1)
        rim = np.concatenate([np.stack([np.ones(k + 1), t, np.zeros(k + 1)], 1),       # x = 1
                              np.stack([1 - t[1:], np.ones(k), np.zeros(k)], 1)])      # y = 1
        verts = np.vstack([[0.0, 0.0, 0.0], rim])
        faces = [[0, i, i + 1] for i in range(1, len(verts) - 1)]
        b.add(verts, faces, mat)
    light = PointLight(position=(0.5, 0.5, -1e5), intensity=1.0)
    cam = Camera(position=(0.5, 0.5, -1.2), look_at=(0.5, 0.5, 0.0), up=(0, 1, 0), fov_deg=60.0)
    return b.build([light], cam, ambient=0.1)


@pytest.mark.parametrize("slivers", [64, 2000])
def test_skinny_triangles_render_like_the_quad(slivers):
    """The same quad cut into thousands of slivers: no holes along the shared edges,
    the same image within 1 LSB in 99.9% of pixels."""
    ref = Tracer(_quad_scene(0), SIZE, SIZE).render()
    tr = Tracer(_quad_scene(slivers), SIZE, SIZE)
    img = tr.render()
    assert tr.counters.nan_pixels == 0
    inside = unpack_rgb(ref).astype(int).max(axis=-1) > 0
    assert inside.mean() > 0.3
    holes = inside & (unpack_rgb(img).astype(int).max(axis=-1) == 0)
    assert holes.sum() == 0
    assert _close_fraction(img, ref) >= 0.999


def test_skinny_triangles_far_from_the_origin():
    """Slivers 1e6 units away from the origin (float32 vertices lose ~0.06 of a unit
    there, so the quad is scaled up to 1e3): still no holes."""
    scene = _quad_scene(2000).transformed(1e3, (1e6, 1e6, 1e6))
    tr = Tracer(scene, SIZE, SIZE)
    img = tr.render()
    ref = Tracer(_quad_scene(0).transformed(1e3, (1e6, 1e6, 1e6)), SIZE, SIZE).render()
    inside = unpack_rgb(ref).astype(int).max(axis=-1) > 0
    assert (inside & (unpack_rgb(img).astype(int).max(axis=-1) == 0)).sum() == 0
    assert _close_fraction(img, ref) >= 0.999


# ------------------------------------------------------------- bad input through the CLI


def _render(*args):
    return subprocess.run([sys.executable, "-m", "tracer", "render", *args],
                          cwd=REPO, capture_output=True, text=True, timeout=120)


@pytest.mark.parametrize("name, text, needle", [
    ("empty.obj", "", "empty"),
    ("points.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n", "no triangle"),
    ("inf.obj", "v 0 0 0\nv 1 0 0\nv inf 1 0\nf 1 2 3\n", "inf"),
    ("broken.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nbroken\n",
     "does not parse"),
    ("flat.obj", "v 0 0 0\nv 1 1 1\nv 2 2 2\nf 1 2 3\n", "degenerate"),
])
def test_bad_mesh_files_are_clear_errors_and_write_nothing(tmp_path, name, text, needle):
    path = tmp_path / name
    path.write_text(text)
    out = tmp_path / "out"
    r = _render("--mesh", str(path), "--size", "8x8", "-o", str(out))
    assert r.returncode != 0
    assert "error:" in r.stderr and needle in r.stderr.lower(), r.stderr
    assert "Traceback" not in r.stderr
    assert not out.exists()


def test_missing_mesh_file_is_a_clear_error_and_writes_nothing(tmp_path):
    out = tmp_path / "out"
    r = _render("--mesh", str(tmp_path / "nope.stl"), "--size", "8x8", "-o", str(out))
    assert r.returncode != 0 and "nope.stl" in r.stderr and "Traceback" not in r.stderr
    assert not out.exists()


def test_grazing_light_shows_acne_without_the_offset(monkeypatch):
    """Control: with shadow rays starting on the surface the grazing-light plane does
    speckle, so the acne test above would catch a missing or too small offset."""
    import tracer.frame
    monkeypatch.setattr(tracer.frame, "OFFSET_REL", 0.0)
    monkeypatch.setattr(tracer.frame, "OFFSET_DIST", 0.0)
    rgb = unpack_rgb(Tracer(_ground(6.0, 2.0, texture=False).transformed(1.0, (5e6, -5e6, 5e6)),
                            SIZE, SIZE).render()).astype(int)
    vals = rgb[np.any(rgb != 0, axis=-1)]
    assert np.any(vals.max(axis=0) - vals.min(axis=0) > 10)

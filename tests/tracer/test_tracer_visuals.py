"""Mesh files rendered with their own colours and textures (trimesh visuals), and real meshes."""

import numpy as np
import pytest
from PIL import Image

import golden
from tracer import Tracer, scenes
from tracer.mesh_visuals import SurfaceColours
from tracer.scenes import load_mesh_scene

QUAD = "v -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\n"


def _rgb(frame):
    return golden.unpack(frame).astype(np.int64)


def test_uv_lookup_is_nearest_texel_with_row_zero_at_the_top():
    image = np.array([[[1, 0, 0], [0, 1, 0]], [[0, 0, 1], [1, 1, 1]]], dtype=np.float64)
    uv = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]])
    tex = SurfaceColours("uv", np.array([[0, 1, 2]]), uv=uv, image=image, tint=np.full(3, 0.5))
    # (u, v) barycentrics: the hit is (1-u-v) p0 + u p1 + v p2, uv likewise.
    got = tex.at_hits(np.zeros(4, dtype=np.int64), np.array([0.1, 0.8, 0.1, 0.45]),
                      np.array([0.1, 0.1, 0.8, 0.45]))
    # uv (0.1, 0.1) bottom-left texel = image row 1 col 0 (blue); (0.8, 0.1) bottom-right (white);
    # (0.1, 0.8) top-left (red); (0.45, 0.45) bottom-left (blue)
    assert np.allclose(got, 0.5 * image[[1, 1, 0, 1], [0, 1, 0, 0]])


def test_vertex_and_face_colours_interpolate():
    faces = np.array([[0, 1, 2]])
    vc = np.array([[1.0, 0, 0], [0, 1.0, 0], [0, 0, 1.0]])
    tex = SurfaceColours("vertex", faces, vertex_colours=vc)
    assert np.allclose(tex.at_hits(np.array([0]), np.array([0.25]), np.array([0.5])),
                       [[0.25, 0.25, 0.5]])
    flat = SurfaceColours("face", faces, face_colours=np.array([[0.2, 0.4, 0.6]]))
    assert np.allclose(flat.at_hits(np.array([0, 0]), np.zeros(2), np.zeros(2)), [[0.2, 0.4, 0.6]] * 2)


def test_obj_with_mtl_texture_renders_the_texture(tmp_path):
    img = np.zeros((2, 2, 3), dtype=np.uint8)
    img[0, 0], img[0, 1], img[1, 0], img[1, 1] = (255, 0, 0), (0, 255, 0), (0, 0, 255), (255, 255, 0)
    Image.fromarray(img).save(tmp_path / "tex.png")
    (tmp_path / "quad.mtl").write_text("newmtl m\nKd 1 1 1\nmap_Kd tex.png\n")
    (tmp_path / "quad.obj").write_text(
        "mtllib quad.mtl\n" + QUAD + "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nusemtl m\n"
        "f 1/1 2/2 3/3\nf 1/1 3/3 4/4\n")
    rgb = _rgb(Tracer(load_mesh_scene(tmp_path / "quad.obj"), 64, 64).render())
    lit = np.any(rgb != rgb[0, 0], axis=2)   # not the background (corner pixel)
    dominant = {tuple(np.sign(c - c.max() + 1e-9).astype(int)) for c in rgb[lit]}
    # red, green, blue and yellow quarters are all seen
    reds = lit & (rgb[..., 0] > 2 * rgb[..., 1]) & (rgb[..., 0] > 2 * rgb[..., 2])
    greens = lit & (rgb[..., 1] > 2 * rgb[..., 0]) & (rgb[..., 1] > 2 * rgb[..., 2])
    blues = lit & (rgb[..., 2] > 2 * rgb[..., 0]) & (rgb[..., 2] > 2 * rgb[..., 1])
    yellows = lit & (rgb[..., 0] > 2 * rgb[..., 2]) & (rgb[..., 1] > 2 * rgb[..., 2]) & ~reds & ~greens
    assert dominant and all(m.sum() > 20 for m in (reds, greens, blues, yellows))
    # red is the top-left texel: it shows above the blue one
    assert np.nonzero(reds)[0].mean() < np.nonzero(blues)[0].mean()


def test_mtl_diffuse_colour_without_texture(tmp_path):
    (tmp_path / "red.mtl").write_text("newmtl r\nKd 0.8 0.05 0.05\n")
    (tmp_path / "red.obj").write_text("mtllib red.mtl\n" + QUAD + "usemtl r\nf 1 2 3\nf 1 3 4\n")
    rgb = _rgb(Tracer(load_mesh_scene(tmp_path / "red.obj"), 32, 32).render())
    lit = np.any(rgb != rgb[0, 0], axis=2)   # not the background (corner pixel)
    assert lit.sum() > 100
    assert np.all(rgb[lit][:, 0] > rgb[lit][:, 1] + 40)


def test_ply_face_colours(tmp_path):
    (tmp_path / "two.ply").write_text(
        "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n"
        "property float z\nelement face 2\nproperty list uchar int vertex_indices\n"
        "property uchar red\nproperty uchar green\nproperty uchar blue\nend_header\n"
        "-1 -1 0\n1 -1 0\n1 1 0\n-1 1 0\n3 0 1 2 0 200 0\n3 0 2 3 0 0 200\n")
    rgb = _rgb(Tracer(load_mesh_scene(tmp_path / "two.ply"), 48, 48).render())
    lit = np.any(rgb != rgb[0, 0], axis=2)   # not the background (corner pixel)
    green = lit & (rgb[..., 1] > rgb[..., 2] + 30)
    blue = lit & (rgb[..., 2] > rgb[..., 1] + 30)
    assert green.sum() > 50 and blue.sum() > 50 and not np.any(lit & (rgb[..., 0] > 60))


def test_mesh_without_colours_stays_grey(tmp_path):
    (tmp_path / "g.obj").write_text(QUAD + "f 1 2 3\nf 1 3 4\n")
    rgb = _rgb(Tracer(load_mesh_scene(tmp_path / "g.obj"), 24, 24).render())
    assert np.all(rgb[..., 0] == rgb[..., 1]) and np.all(rgb[..., 1] == rgb[..., 2])


@pytest.mark.parametrize("name", scenes.MESH_SCENE_NAMES)
def test_real_mesh_scenes_come_from_the_installed_package(name):
    scene = scenes.build(name)
    assert scene.name == name and scene.triangle_count > 500
    tr = Tracer(scene, 64, 48)
    frame = tr.render()
    assert len(np.unique(frame)) > 20
    ys, xs = np.nonzero(np.ones_like(frame, dtype=bool))
    pick = np.random.default_rng(1).permutation(xs.size)[:300]
    assert np.array_equal(Tracer(scene, 64, 48).trace(xs[pick], ys[pick]), frame[ys[pick], xs[pick]])


def test_duck_is_textured_yellow():
    rgb = _rgb(Tracer(scenes.build("duck"), 96, 72).render())
    duck = np.any(rgb != rgb[0, 0], axis=2)
    assert duck.sum() > 300
    r, g, b = (rgb[duck][:, k].mean() for k in range(3))
    assert r > 1.3 * b and g > 1.3 * b
    assert len({tuple(c) for c in rgb[duck]}) > 100


def test_scene_names_stay_and_meshes_are_extra():
    assert scenes.SCENE_NAMES == ("cornell", "spheres", "thin", "gradient")
    assert scenes.ALL_SCENE_NAMES == scenes.SCENE_NAMES + ("duck", "soccerball", "bunny")
    with pytest.raises(ValueError, match="duck"):
        scenes.build("nope")

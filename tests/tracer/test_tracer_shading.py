"""Shading, shadows, mirrors and the work the tracer does (ray counters)."""

import math

import numpy as np
import pytest

from tracer import Camera, Material, PointLight, Tracer, scenes, unpack_rgb
from tracer.scenes.assembly import SceneBuilder


def _grey(tracer, x, y):
    rgb = unpack_rgb(tracer.trace(np.array([x]), np.array([y])))[0]
    assert rgb[0] == rgb[1] == rgb[2]
    return int(rgb[0])


def _facing_wall(material, lights, ambient=0.0, size=10.0, camera_z=-5.0):
    """A wall in the plane z = 0 facing a camera on the -z axis."""
    b = SceneBuilder()
    m = b.material(material)
    s = size
    b.quad([(-s, -s, 0), (s, -s, 0), (s, s, 0), (-s, s, 0)], m)
    cam = Camera(position=(0, 0, camera_z), look_at=(0, 0, 0), fov_deg=30.0)
    return b.build(lights, cam, ambient=ambient)


def test_lambert_cosine_at_the_centre_pixel():
    # Light 60 degrees off the normal: n.l = 0.5, kd = 0.8 -> 0.4 -> 0.4 * 255 = 102.
    a = math.radians(60.0)
    light = PointLight(position=(0.0, 100 * math.sin(a), -100 * math.cos(a)))
    tr = Tracer(_facing_wall(Material(diffuse=0.8), [light]), 9, 9, encoding="linear")
    assert _grey(tr, 4, 4) == 102


def test_blinn_phong_highlight_at_the_centre_pixel():
    # Viewer along the normal, light 60 degrees off: h is 30 degrees off the normal.
    # kd * cos60 + ks * cos30^2 = 0.4 * 0.5 + 0.2 * 0.75 = 0.35 -> 89.25 -> 89.
    a = math.radians(60.0)
    light = PointLight(position=(0.0, 100 * math.sin(a), -100 * math.cos(a)))
    mat = Material(diffuse=0.4, specular=0.2, exponent=2.0)
    tr = Tracer(_facing_wall(mat, [light]), 9, 9, encoding="linear")
    assert _grey(tr, 4, 4) == 89
    # A much higher exponent leaves only the diffuse part: 0.2 -> 51.
    mat = Material(diffuse=0.4, specular=0.2, exponent=5000.0)
    tr = Tracer(_facing_wall(mat, [light]), 9, 9, encoding="linear")
    assert _grey(tr, 4, 4) == 51


def test_inverse_square_falloff_and_ambient_and_emission():
    # Light on the axis 10 units from the centre hit, reference distance 5: E = 0.25 * 2 = 0.5.
    light = PointLight(position=(0, 0, -10), intensity=2.0, reference_distance=5.0)
    mat = Material(diffuse=0.6, emission=0.02)
    tr = Tracer(_facing_wall(mat, [light], ambient=0.1), 9, 9, encoding="linear")
    # 0.02 + 0.1 * 0.6 + 0.6 * 0.5 = 0.38 -> 96.9 -> 97.
    assert _grey(tr, 4, 4) == 97


def test_light_behind_the_surface_casts_no_shadow_ray_and_adds_nothing():
    light = PointLight(position=(0, 0, 10))
    tr = Tracer(_facing_wall(Material(diffuse=0.8), [light], ambient=0.25), 9, 9,
                encoding="linear")
    img = tr.render()
    assert np.all(unpack_rgb(img) == 51)  # 0.25 * 0.8 * 255
    assert tr.counters.shadow == 0


def _shadow_scene():
    """Floor y=0, a square blocker at y=2 over the origin, light at (3, 10, 0), camera straight down."""
    b = SceneBuilder()
    floor = b.material(Material(diffuse=0.5))
    block = b.material(Material(diffuse=0.9))
    b.quad([(-6, 0, -6), (6, 0, -6), (6, 0, 6), (-6, 0, 6)], floor)
    b.quad([(-0.5, 2, -0.5), (0.5, 2, -0.5), (0.5, 2, 0.5), (-0.5, 2, 0.5)], block)
    light = PointLight(position=(3.0, 10.0, 0.0))
    cam = Camera(position=(0, 8, 0), look_at=(0, 0, 0), up=(0, 0, 1), fov_deg=60.0)
    return b.build([light], cam, ambient=0.1)


def test_hard_shadow_where_the_light_is_blocked():
    n = 64
    tr = Tracer(_shadow_scene(), n, n, encoding="linear")
    img = unpack_rgb(tr.render())[..., 0].astype(int)
    # Floor point seen by each pixel (camera at height 8 looking down, right = -x, up = +z).
    tan_half = math.tan(math.radians(30.0))
    c = (2.0 * (np.arange(n) + 0.5) / n - 1.0) * tan_half
    fx = -8.0 * c[None, :]
    fz = 8.0 * -c[:, None]
    fz, fx = np.broadcast_arrays(fz, fx)
    # Shadow of the blocker from the light (3, 10, 0) through y = 2 onto y = 0: scale 10/8.
    sx = 3.0 + (np.array([-0.5, 0.5]) - 3.0) * 1.25
    sz = np.array([-0.5, 0.5]) * 1.25
    # Floor region hidden by the blocker from the camera (scale 8/6).
    hx = hz = 0.5 * 8.0 / 6.0
    m = 0.1
    in_shadow = (fx > sx[0] + m) & (fx < sx[1] - m) & (fz > sz[0] + m) & (fz < sz[1] - m)
    hidden = (np.abs(fx) < hx + m) & (np.abs(fz) < hz + m)
    out_shadow = ~((fx > sx[0] - m) & (fx < sx[1] + m) & (fz > sz[0] - m) & (fz < sz[1] + m))
    shadowed = in_shadow & ~hidden
    lit = out_shadow & ~hidden
    assert shadowed.sum() > 20 and lit.sum() > 1000
    # In shadow only ambient light: 0.1 * 0.5 = 0.05 -> 12.75 -> 13.
    assert np.all(img[shadowed] == 13)
    # Lit floor: 0.05 + 0.5 * cos, cos > 0.7 over this floor region -> above 100.
    assert np.all(img[lit] > 100)
    assert tr.counters.shadow > 0


def test_no_shadow_rays_without_lights():
    scene = scenes.build("cornell")
    from dataclasses import replace

    dark = replace(scene, lights=())
    tr = Tracer(dark, 24, 24)
    img = tr.render()
    assert tr.counters.shadow == 0
    assert tr.counters.primary == 24 * 24
    assert len(np.unique(img)) > 3  # ambient still shows the walls


def test_no_shadow_rays_for_dark_lights_or_unlit_materials():
    dark = PointLight(position=(0, 0, -10), intensity=0.0)
    tr = Tracer(_facing_wall(Material(diffuse=0.8), [dark]), 12, 12)
    tr.render()
    assert tr.counters.shadow == 0
    # A pure emitter (no diffuse, no specular) needs no shadow ray either.
    bright = PointLight(position=(0, 0, -10))
    tr = Tracer(_facing_wall(Material(diffuse=0.0, emission=0.5), [bright]), 12, 12)
    tr.render()
    assert tr.counters.shadow == 0


def test_shadow_rays_at_most_one_per_hit_and_light():
    scene = scenes.build("cornell", light_grid=2)
    tr = Tracer(scene, 32, 32)
    tr.render()
    assert 0 < tr.counters.shadow <= 4 * 32 * 32
    assert tr.counters.primary == tr.counters.pixels == 32 * 32


def test_no_reflection_rays_without_mirrors():
    tr = Tracer(scenes.build("cornell"), 24, 24, reflection_depth=16)
    tr.render()
    assert tr.counters.reflection == 0
    tr = Tracer(scenes.build("spheres"), 24, 24, reflection_depth=0)
    tr.render()
    assert tr.counters.reflection == 0
    tr = Tracer(scenes.build("spheres"), 24, 24)
    tr.render()
    assert tr.counters.reflection > 0


def _mirror_corridor(reflectivity, emission=0.2):
    """Camera between two facing mirrors: every ray bounces back and forth forever."""
    b = SceneBuilder()
    m = b.material(Material(diffuse=0.0, reflectivity=reflectivity, emission=emission))
    s = 1e4
    b.quad([(-s, -s, 1), (s, -s, 1), (s, s, 1), (-s, s, 1)], m)
    b.quad([(-s, -s, -1), (s, -s, -1), (s, s, -1), (-s, s, -1)], m)
    cam = Camera(position=(0, 0, 0), look_at=(0, 0, 1), fov_deg=20.0)
    return b.build([], cam)


@pytest.mark.parametrize("depth, code", [(0, 51), (1, 82), (2, 100), (3, 111)])
def test_reflection_depth_between_two_mirrors(depth, code):
    # Radiance = 0.2 * (1 + 0.6 + 0.6^2 + ... + 0.6^depth): 0.2, 0.32, 0.392, 0.4352.
    tr = Tracer(_mirror_corridor(0.6), 8, 8, encoding="linear", reflection_depth=depth)
    img = unpack_rgb(tr.render())
    assert np.all(img == code)
    assert tr.counters.reflection == depth * 64
    assert tr.counters.shadow == 0


def test_mirror_shows_the_background():
    b = SceneBuilder()
    m = b.material(Material(diffuse=0.0, reflectivity=(0.5, 0.25, 1.0)))
    b.quad([(-50, -50, 0), (50, -50, 0), (50, 50, 0), (-50, 50, 0)], m)
    cam = Camera(position=(0, 0, -3), look_at=(0, 0, 0), fov_deg=40.0)
    scene = b.build([], cam, background=(0.8, 0.8, 0.4))
    tr = Tracer(scene, 6, 6, encoding="linear", reflection_depth=1)
    rgb = unpack_rgb(tr.render())
    # (0.4, 0.2, 0.4) * 255 = (102, 51, 102)
    assert np.all(rgb == [102, 51, 102])
    assert tr.counters.reflection == 36


def test_missed_camera_rays_get_the_background():
    b = SceneBuilder()
    m = b.material(Material(diffuse=0.5))
    b.add([(10, 10, 10), (11, 10, 10), (11, 11, 10)], [[0, 1, 2]], m)
    cam = Camera(position=(0, 0, 0), look_at=(0, 0, -1), fov_deg=30.0)
    scene = b.build([PointLight(position=(0, 5, 0))], cam, background=(0.2, 0.4, 0.6))
    tr = Tracer(scene, 5, 4, encoding="linear")
    rgb = unpack_rgb(tr.render())
    assert np.all(rgb == [51, 102, 153])
    assert tr.counters.shadow == 0 and tr.counters.reflection == 0

"""Pinhole camera: pixel centres, orientation, field of view, validation."""

import math

import numpy as np
import pytest

from tracer import Camera


def _angle_deg(a, b):
    return math.degrees(math.acos(np.clip(np.dot(a, b), -1.0, 1.0)))


def test_centre_pixel_looks_along_forward():
    cam = Camera(position=(1.0, 2.0, 3.0), look_at=(1.0, 2.0, 10.0), fov_deg=50.0)
    d = cam.ray_directions(np.array([2]), np.array([2]), 5, 5)[0]
    np.testing.assert_allclose(d, [0.0, 0.0, 1.0], atol=1e-15)


def test_directions_are_unit_length():
    cam = Camera(position=(0, 0, 0), look_at=(1, 2, 3), up=(0, 0, 1), fov_deg=70.0)
    ys, xs = np.indices((7, 11))
    d = cam.ray_directions(xs.ravel(), ys.ravel(), 11, 7)
    np.testing.assert_allclose(np.linalg.norm(d, axis=1), 1.0, rtol=1e-14)


def test_vertical_field_of_view_spans_pixel_edges():
    # Pixel centres of an H-row image sit (H-1)/H of the way to the frame edge, so
    # the angle between the top and bottom rows' centre rays follows from fov exactly.
    fov, h = 40.0, 10
    cam = Camera(position=(0, 0, 0), look_at=(0, 0, 1), fov_deg=fov)
    d = cam.ray_directions(np.array([0, 0]), np.array([0, h - 1]), 1, h)
    tan_half = math.tan(math.radians(fov) / 2.0)
    expected = 2.0 * math.degrees(math.atan(tan_half * (h - 1) / h))
    assert _angle_deg(d[0], d[1]) == pytest.approx(expected, rel=1e-12)


def test_row_zero_is_the_top_and_x_grows_to_the_right():
    # Looking along +z with up +y, the camera's right is -x (right-handed frame).
    cam = Camera(position=(0, 0, 0), look_at=(0, 0, 1), up=(0, 1, 0), fov_deg=60.0)
    top = cam.ray_directions(np.array([1]), np.array([0]), 3, 3)[0]
    bottom = cam.ray_directions(np.array([1]), np.array([2]), 3, 3)[0]
    left = cam.ray_directions(np.array([0]), np.array([1]), 3, 3)[0]
    right = cam.ray_directions(np.array([2]), np.array([1]), 3, 3)[0]
    assert top[1] > 0 > bottom[1]
    assert left[0] > 0 > right[0]
    # (right, true_up, -forward) is a right-handed orthonormal basis.
    np.testing.assert_allclose(np.cross(cam.right, cam.true_up), -cam.forward, atol=1e-15)


def test_aspect_ratio_widens_horizontal_view():
    cam = Camera(position=(0, 0, 0), look_at=(0, 0, 1), fov_deg=60.0)
    wide = cam.ray_directions(np.array([0]), np.array([0]), 200, 100)[0]
    # x / z and y / z of the corner ray: horizontal extent is twice the vertical one.
    assert abs(wide[0] / wide[2]) == pytest.approx(2.0 * abs(wide[1] / wide[2]) * (199 / 200) / (99 / 100))


def test_pixel_centre_offset_is_half_a_pixel():
    cam = Camera(position=(0, 0, 0), look_at=(0, 0, 1), fov_deg=90.0)
    d = cam.ray_directions(np.array([0]), np.array([0]), 2, 2)[0]
    # tan(45 deg) = 1: the centre of pixel (0, 0) of a 2x2 image is at (+0.5, +0.5) on the plane z=1.
    np.testing.assert_allclose(d / d[2], [0.5, 0.5, 1.0], atol=1e-15)


@pytest.mark.parametrize(
    "kwargs, word",
    [
        (dict(position=(0, 0, 0), look_at=(0, 0, 0)), "look_at"),
        (dict(position=(0, 0, 0), look_at=(0, 1, 0), up=(0, 2, 0)), "up"),
        (dict(position=(0, 0, 0), look_at=(0, 0, 1), fov_deg=0.0), "fov_deg"),
        (dict(position=(0, 0, 0), look_at=(0, 0, 1), fov_deg=180.0), "fov_deg"),
        (dict(position=(0, float("nan"), 0), look_at=(0, 0, 1)), "position"),
        (dict(position=(0, 0), look_at=(0, 0, 1)), "position"),
    ],
)
def test_bad_camera_raises_naming_parameter(kwargs, word):
    with pytest.raises(ValueError, match=word):
        Camera(**kwargs)


def test_transformed_camera_keeps_directions():
    cam = Camera(position=(1, 2, 3), look_at=(4, 1, 7), up=(0, 1, 0), fov_deg=33.0)
    moved = cam.transformed(1e6, (5e6, -3e6, 2e6))
    xs, ys = np.array([0, 5, 9]), np.array([3, 0, 9])
    np.testing.assert_allclose(moved.ray_directions(xs, ys, 10, 10),
                               cam.ray_directions(xs, ys, 10, 10), atol=1e-12)

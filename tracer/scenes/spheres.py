"""Mirror and diffuse spheres on a checkerboard plane: a high-frequency scene.

A fine checkerboard (cell 0.5 units by default) runs to the horizon, so far
cells shrink below a pixel and alias; two mirror spheres reflect it and each
other (several bounces), two glossy diffuse spheres add Blinn-Phong
highlights, and two point lights without falloff (the main one low on the right) cast hard shadows to the left. The
checker colour is computed per hit from the hit position (a texture).
"""

from ..camera import Camera
from ..light import PointLight
from ..material import Material
from ..textures import Checkerboard
from ..validation import as_finite_float, as_int_in_range
from .assembly import SceneBuilder

__all__ = ["build_spheres"]


def build_spheres(checker_size=0.5, subdivisions=4, plane_extent=200.0):
    """Build the spheres scene.

    Parameters
    ----------
    checker_size : float
        Edge of a checker cell, > 0 (spheres have radius 0.4 to 1.0).
    subdivisions : int
        Icosphere subdivision level, 1..6 (4: 5120 triangles per sphere).
    plane_extent : float
        Half-size of the checkerboard plane, >= 10.

    Returns
    -------
    tracer.Scene
    """
    checker_size = as_finite_float("checker_size", checker_size, 0.0, low_open=True)
    subdivisions = as_int_in_range("subdivisions", subdivisions, 1, 6)
    plane_extent = as_finite_float("plane_extent", plane_extent, 10.0)
    b = SceneBuilder()
    board = Checkerboard(colour_a=0.85, colour_b=0.06, size=checker_size, axes=(0, 2))
    floor = b.material(Material(diffuse=0.5, texture=board))
    mirror = b.material(Material(diffuse=0.02, specular=0.6, exponent=400.0,
                                 reflectivity=0.85, smooth=True))
    tinted = b.material(Material(diffuse=(0.02, 0.03, 0.05), specular=0.5, exponent=200.0,
                                 reflectivity=(0.45, 0.6, 0.9), smooth=True))
    red = b.material(Material(diffuse=(0.7, 0.08, 0.06), specular=0.35, exponent=60.0,
                              smooth=True))
    yellow = b.material(Material(diffuse=(0.75, 0.6, 0.1), specular=0.2, exponent=30.0,
                                 smooth=True))
    e = plane_extent
    b.quad([(-e, 0.0, -e), (e, 0.0, -e), (e, 0.0, e), (-e, 0.0, e)], floor)
    b.sphere((-1.3, 1.0, 1.0), 1.0, mirror, subdivisions)
    b.sphere((1.2, 0.7, 0.2), 0.7, red, subdivisions)
    b.sphere((0.3, 0.4, -1.4), 0.4, tinted, subdivisions)
    b.sphere((2.6, 0.9, 3.2), 0.9, mirror, subdivisions)
    b.sphere((-3.2, 0.6, -0.6), 0.6, yellow, subdivisions)
    lights = [
        PointLight(position=(7.0, 6.0, 2.0), colour=(1.0, 0.97, 0.9), intensity=0.85),
        PointLight(position=(-7.0, 5.0, -2.0), colour=(0.8, 0.85, 1.0), intensity=0.3),
    ]
    camera = Camera(position=(0.0, 2.2, -8.0), look_at=(0.0, 0.7, 0.5), fov_deg=40.0)
    return b.build(lights, camera, background=(0.35, 0.55, 0.85), ambient=0.06, name="spheres")

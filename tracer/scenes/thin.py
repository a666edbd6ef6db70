"""Thin poles and wires in front of a smooth background: where interpolation fails.

A large back wall carries a smooth colour ramp lit by one point light with
inverse-square falloff (smooth everywhere). In front of it stand vertical
poles and run horizontal and slanted wires about one pixel wide at 256
pixels across (radius 0.03 and 0.015 units at 10 to 20 units distance), and
they cast equally thin shadows on the wall. Row interpolation between traced
pixels on either side of such a feature sees two nearly equal wall colours
and fills over the feature: the case the paper's tolerance test gets wrong.
"""

from ..camera import Camera
from ..light import PointLight
from ..material import Material
from ..textures import LinearGradient
from ..validation import as_finite_float
from .assembly import SceneBuilder

__all__ = ["build_thin"]


def build_thin(pole_radius=0.03, wire_radius=0.015):
    """Build the thin-features scene.

    Parameters
    ----------
    pole_radius : float
        Radius of the vertical poles, in (0, 1].
    wire_radius : float
        Radius of the wires, in (0, 1].

    Returns
    -------
    tracer.Scene
    """
    pole_radius = as_finite_float("pole_radius", pole_radius, 0.0, 1.0, low_open=True)
    wire_radius = as_finite_float("wire_radius", wire_radius, 0.0, 1.0, low_open=True)
    b = SceneBuilder()
    ramp = LinearGradient(colour_a=(0.55, 0.7, 0.85), colour_b=(0.85, 0.7, 0.5),
                          start=(-16.0, -6.0, 10.0), end=(16.0, 14.0, 10.0))
    wall = b.material(Material(diffuse=0.8, texture=ramp))
    pole = b.material(Material(diffuse=(0.15, 0.12, 0.1), specular=0.3, exponent=40.0,
                               smooth=True))
    wire = b.material(Material(diffuse=(0.05, 0.05, 0.06), specular=0.2, exponent=20.0,
                               smooth=True))
    b.quad([(-30.0, -12.0, 10.0), (30.0, -12.0, 10.0), (30.0, 20.0, 10.0), (-30.0, 20.0, 10.0)],
           wall)
    for x, z in ((-7.5, 2.0), (-4.2, -1.0), (-1.3, 4.0), (0.9, 0.5), (3.7, 6.5), (6.8, -2.0)):
        b.cylinder((x, -12.0, z), (x, 20.0, z), pole_radius, pole, sections=8)
    for y, z in ((9.5, 1.0), (7.2, 3.0), (5.1, 0.0), (1.8, 5.0)):
        b.cylinder((-30.0, y, z), (30.0, y, z), wire_radius, wire, sections=6)
    b.cylinder((-30.0, -2.0, 2.5), (30.0, 12.0, 2.5), wire_radius, wire, sections=6)
    b.cylinder((-30.0, 13.0, 4.0), (30.0, -4.0, 4.0), wire_radius, wire, sections=6)
    lights = [
        PointLight(position=(-4.0, 10.0, -6.0), colour=(1.0, 0.98, 0.95), intensity=1.0,
                   reference_distance=20.0),
    ]
    camera = Camera(position=(0.0, 4.0, -10.0), look_at=(0.0, 4.0, 10.0), fov_deg=50.0)
    return b.build(lights, camera, background=0.0, ambient=0.12, name="thin")

"""A smooth gradient: the best case for interpolation.

One large wall fills the whole view; its diffuse colour is a linear ramp
across the image and it is lit by a nearby point light with inverse-square
falloff and a broad Blinn-Phong highlight. No edge, no shadow, no texture
discontinuity is in view: every row is smooth.
"""

from ..camera import Camera
from ..light import PointLight
from ..material import Material
from ..textures import LinearGradient
from .assembly import SceneBuilder

__all__ = ["build_gradient"]


def build_gradient():
    """Build the gradient scene.

    Returns
    -------
    tracer.Scene
    """
    b = SceneBuilder()
    ramp = LinearGradient(colour_a=(0.9, 0.3, 0.12), colour_b=(0.12, 0.4, 0.9),
                          start=(-6.0, -6.0, 0.0), end=(6.0, 6.0, 0.0))
    wall = b.material(Material(diffuse=0.8, specular=0.15, exponent=6.0, texture=ramp))
    b.quad([(-20.0, -20.0, 0.0), (20.0, -20.0, 0.0), (20.0, 20.0, 0.0), (-20.0, 20.0, 0.0)],
           wall)
    lights = [
        PointLight(position=(-2.5, 3.0, -5.0), colour=1.0, intensity=0.9,
                   reference_distance=6.0),
    ]
    camera = Camera(position=(0.0, 0.0, -10.0), look_at=(0.0, 0.0, 0.0), fov_deg=60.0)
    return b.build(lights, camera, background=0.0, ambient=0.08, name="gradient")

"""The Cornell box, from the Cornell Program of Computer Graphics' published data.

Geometry (millimetres-like units, the "Cornell Box Data" page): a room about
555 units on a side open towards the camera (the floor runs from z = 0 to
z = 559.2, the ceiling is at y = 548.8), a red left wall (x about 556), a green
right wall (x = 0), a white floor, ceiling and back wall, a short block
(165 high) and a tall block (330 high), each given as the published quads,
and a 130 x 105 ceiling light (x 213..343, z 227..332). Camera: position
(278, 273, -800), looking along +z, up +y, focal length 0.035 and a
0.025 x 0.025 film, i.e. a vertical field of view of 2 atan(0.0125 / 0.035)
= 39.31 degrees.

Modelling choices (documented, not in the published data):

* The area light is ``light_grid x light_grid`` point lights at the centres
  of an even subdivision of the light rectangle (default 3 x 3 = 9), sharing
  the total intensity, 1 unit below the ceiling; they give hard, overlapping
  shadows instead of a true penumbra.
* The light fixture itself is an emissive quad 0.5 units below the ceiling
  (so it is visible and not coplanar with the ceiling, and the point lights
  lie below it).
* Reflectances are the usual RGB stand-ins for the published spectra:
  white 0.73, red (0.63, 0.065, 0.05), green (0.14, 0.45, 0.091).
* Lights fall off with the inverse square of distance, referenced to the
  ceiling height; a small ambient term stands in for indirect light so the
  ceiling and shadows are not pitch black.
"""

import math

from ..camera import Camera
from ..light import PointLight
from ..material import Material
from ..validation import as_finite_float, as_int_in_range
from .assembly import SceneBuilder

__all__ = ["build_cornell", "CORNELL_FOV_DEG", "LIGHT_RECT"]

#: Vertical field of view of the published camera (focal 0.035, film 0.025).
CORNELL_FOV_DEG = math.degrees(2.0 * math.atan(0.0125 / 0.035))

#: The ceiling light rectangle: (x0, x1, z0, z1, y).
LIGHT_RECT = (213.0, 343.0, 227.0, 332.0, 548.8)

_FLOOR = [(552.8, 0.0, 0.0), (0.0, 0.0, 0.0), (0.0, 0.0, 559.2), (549.6, 0.0, 559.2)]
_CEILING = [(556.0, 548.8, 0.0), (556.0, 548.8, 559.2), (0.0, 548.8, 559.2), (0.0, 548.8, 0.0)]
_BACK = [(549.6, 0.0, 559.2), (0.0, 0.0, 559.2), (0.0, 548.8, 559.2), (556.0, 548.8, 559.2)]
_RIGHT_GREEN = [(0.0, 0.0, 559.2), (0.0, 0.0, 0.0), (0.0, 548.8, 0.0), (0.0, 548.8, 559.2)]
_LEFT_RED = [(552.8, 0.0, 0.0), (549.6, 0.0, 559.2), (556.0, 548.8, 559.2), (556.0, 548.8, 0.0)]
_SHORT_BLOCK = [
    [(130.0, 165.0, 65.0), (82.0, 165.0, 225.0), (240.0, 165.0, 272.0), (290.0, 165.0, 114.0)],
    [(290.0, 0.0, 114.0), (290.0, 165.0, 114.0), (240.0, 165.0, 272.0), (240.0, 0.0, 272.0)],
    [(130.0, 0.0, 65.0), (130.0, 165.0, 65.0), (290.0, 165.0, 114.0), (290.0, 0.0, 114.0)],
    [(82.0, 0.0, 225.0), (82.0, 165.0, 225.0), (130.0, 165.0, 65.0), (130.0, 0.0, 65.0)],
    [(240.0, 0.0, 272.0), (240.0, 165.0, 272.0), (82.0, 165.0, 225.0), (82.0, 0.0, 225.0)],
]
_TALL_BLOCK = [
    [(423.0, 330.0, 247.0), (265.0, 330.0, 296.0), (314.0, 330.0, 456.0), (472.0, 330.0, 406.0)],
    [(423.0, 0.0, 247.0), (423.0, 330.0, 247.0), (472.0, 330.0, 406.0), (472.0, 0.0, 406.0)],
    [(472.0, 0.0, 406.0), (472.0, 330.0, 406.0), (314.0, 330.0, 456.0), (314.0, 0.0, 456.0)],
    [(314.0, 0.0, 456.0), (314.0, 330.0, 456.0), (265.0, 330.0, 296.0), (265.0, 0.0, 296.0)],
    [(265.0, 0.0, 296.0), (265.0, 330.0, 296.0), (423.0, 330.0, 247.0), (423.0, 0.0, 247.0)],
]


def build_cornell(light_grid=3, intensity=1.3, ambient=0.1):
    """Build the Cornell box.

    Parameters
    ----------
    light_grid : int
        The ceiling light is ``light_grid ** 2`` point lights, 1..16 per side
        (the scene limit of 256 lights).
    intensity : float
        Total light delivered at the ceiling-to-floor distance, >= 0.
    ambient : float
        Ambient light level, >= 0.

    Returns
    -------
    tracer.Scene
    """
    light_grid = as_int_in_range("light_grid", light_grid, 1, 16)
    intensity = as_finite_float("intensity", intensity, 0.0)
    ambient = as_finite_float("ambient", ambient, 0.0)
    b = SceneBuilder()
    white = b.material(Material(diffuse=0.73))
    red = b.material(Material(diffuse=(0.63, 0.065, 0.05)))
    green = b.material(Material(diffuse=(0.14, 0.45, 0.091)))
    lamp = b.material(Material(diffuse=0.0, emission=(1.0, 0.92, 0.8)))
    for quad in (_FLOOR, _CEILING, _BACK):
        b.quad(quad, white)
    b.quad(_LEFT_RED, red)
    b.quad(_RIGHT_GREEN, green)
    b.polygon_prism(_SHORT_BLOCK, white)
    b.polygon_prism(_TALL_BLOCK, white)
    x0, x1, z0, z1, y = LIGHT_RECT
    b.quad([(x1, y - 0.5, z0), (x1, y - 0.5, z1), (x0, y - 0.5, z1), (x0, y - 0.5, z0)], lamp)
    n = light_grid
    lights = [
        PointLight(
            position=(x0 + (i + 0.5) * (x1 - x0) / n, y - 1.0, z0 + (j + 0.5) * (z1 - z0) / n),
            colour=(1.0, 0.92, 0.8),
            intensity=intensity / (n * n),
            reference_distance=y,
        )
        for i in range(n)
        for j in range(n)
    ]
    camera = Camera(position=(278.0, 273.0, -800.0), look_at=(278.0, 273.0, 0.0),
                    up=(0.0, 1.0, 0.0), fov_deg=CORNELL_FOV_DEG)
    return b.build(lights, camera, background=0.0, ambient=ambient, name="cornell")

"""Surface material: Lambert diffuse, Blinn-Phong specular, mirror, emission."""

from dataclasses import dataclass, field

import numpy as np

from .validation import as_colour, as_finite_float

__all__ = ["Material"]


@dataclass(frozen=True)
class Material:
    """How a surface reflects light.

    The radiance leaving a hit point towards the viewer is (all products per
    channel, ``n`` the shading normal facing the viewer, ``v`` the direction
    to the viewer, ``l`` the unit direction to a light, ``h`` the normalized
    ``l + v``, ``E`` the light delivered by an unshadowed light)::

        emission + ambient * kd
          + sum over unshadowed lights with n.l > 0 of
                E * (kd * n.l + specular * (n.h) ** exponent)
          + reflectivity * radiance(mirror ray)

    with ``kd = texture(p)`` when there is a texture, else ``diffuse``.

    Parameters
    ----------
    diffuse : float or array_like
        Lambert reflectance, linear RGB in [0, 1].
    specular : float or array_like
        Blinn-Phong specular colour, linear RGB in [0, 1].
    exponent : float
        Blinn-Phong exponent, in [1, 10000].
    reflectivity : float or array_like
        Mirror reflectance, linear RGB in [0, 1]; zero means no reflection
        ray is ever cast from this material.
    emission : float or array_like
        Emitted radiance, linear RGB >= 0 (e.g. a light fixture's surface).
    texture : callable or None
        Optional per-hit diffuse colour (see :mod:`tracer.textures`).
    smooth : bool
        Shade with normals interpolated from the scene's vertex normals (when
        the scene has them) instead of the flat face normal.
    """

    diffuse: np.ndarray = field(default_factory=lambda: np.full(3, 0.8))
    specular: np.ndarray = field(default_factory=lambda: np.zeros(3))
    exponent: float = 32.0
    reflectivity: np.ndarray = field(default_factory=lambda: np.zeros(3))
    emission: np.ndarray = field(default_factory=lambda: np.zeros(3))
    texture: object = None
    smooth: bool = False

    def __post_init__(self):
        object.__setattr__(self, "diffuse", as_colour("diffuse", self.diffuse))
        object.__setattr__(self, "specular", as_colour("specular", self.specular))
        object.__setattr__(self, "exponent", as_finite_float("exponent", self.exponent, 1.0, 1e4))
        object.__setattr__(self, "reflectivity", as_colour("reflectivity", self.reflectivity))
        object.__setattr__(
            self, "emission", as_colour("emission", self.emission, allow_above_one=True)
        )
        if self.texture is not None and not callable(self.texture):
            raise TypeError(f"texture must be callable or None, got {self.texture!r}")
        if not isinstance(self.smooth, bool):
            raise TypeError(f"smooth must be a bool, got {self.smooth!r}")

    @property
    def reflects(self):
        """True when the material casts mirror rays."""
        return bool(np.any(self.reflectivity > 0.0))

    @property
    def receives_light(self):
        """True when point lights can change this material's colour (shadow rays needed)."""
        return bool(np.any(self.diffuse > 0.0) or np.any(self.specular > 0.0) or self.texture is not None)

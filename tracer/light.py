"""Point light source."""

from dataclasses import dataclass, field

import numpy as np

from .validation import as_colour, as_finite_float, as_vector3

__all__ = ["PointLight"]


@dataclass(frozen=True)
class PointLight:
    """A point light with colour, intensity and optional inverse-square falloff.

    The light a surface point at distance ``r`` receives is
    ``colour * intensity`` when ``reference_distance`` is ``None`` (no
    falloff), else ``colour * intensity * (reference_distance / r) ** 2``:
    ``intensity`` is then what a point at ``reference_distance`` receives.
    Expressing falloff through a length keeps a scene's image unchanged when
    all its lengths are scaled (see :meth:`transformed`).

    Parameters
    ----------
    position : array_like
        Light position (3 finite numbers).
    colour : float or array_like
        Linear RGB colour, channels >= 0.
    intensity : float
        Scale factor, finite and >= 0.
    reference_distance : float or None
        Distance at which the light delivers ``colour * intensity``; ``None``
        for no falloff. Finite and > 0 when given.
    """

    position: np.ndarray
    colour: np.ndarray = field(default_factory=lambda: np.ones(3))
    intensity: float = 1.0
    reference_distance: float | None = None

    def __post_init__(self):
        object.__setattr__(self, "position", as_vector3("position", self.position))
        object.__setattr__(self, "colour", as_colour("colour", self.colour, allow_above_one=True))
        object.__setattr__(self, "intensity", as_finite_float("intensity", self.intensity, 0.0))
        if self.reference_distance is not None:
            ref = as_finite_float("reference_distance", self.reference_distance, 0.0, low_open=True)
            object.__setattr__(self, "reference_distance", ref)

    @property
    def power(self):
        """``colour * intensity`` as a float64 3-vector."""
        return self.colour * self.intensity

    @property
    def is_dark(self):
        """True when the light contributes nothing (no shadow rays are cast for it)."""
        return bool(np.all(self.power == 0.0))

    def transformed(self, scale, offset):
        """This light after ``p -> p * scale + offset``.

        Parameters
        ----------
        scale : float
            Positive uniform scale (``reference_distance`` scales with it).
        offset : array_like
            Translation (3 numbers).

        Returns
        -------
        PointLight
        """
        ref = None if self.reference_distance is None else self.reference_distance * scale
        return PointLight(
            position=self.position * scale + as_vector3("offset", offset),
            colour=self.colour,
            intensity=self.intensity,
            reference_distance=ref,
        )

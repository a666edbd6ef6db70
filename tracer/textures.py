"""Procedural textures: diffuse colour as a function of the hit position.

A texture is any callable ``texture(points) -> colours`` taking world-space
hit points, shape ``(N, 3)`` float64, and returning linear RGB reflectances
in [0, 1], shape ``(N, 3)``. It must be a pure per-point function (a pixel's
colour may depend only on the scene and the pixel). Textures that know how
to follow a similarity transform implement ``transformed(scale, offset)``;
:class:`TransformedTexture` wraps any other callable.
"""

from dataclasses import dataclass

import numpy as np

from .validation import as_colour, as_finite_float, as_vector3

__all__ = ["Checkerboard", "LinearGradient", "TransformedTexture", "transform_texture"]


@dataclass(frozen=True)
class Checkerboard:
    """A checkerboard on two world axes.

    Cell ``(i, j) = floor((p[axes] - origin[axes]) / size)``; cells with
    ``i + j`` even get ``colour_a``, odd ones ``colour_b``. Only two axes are
    used so a plane lying exactly on a cell boundary of the third axis does
    not flicker between colours.

    Parameters
    ----------
    colour_a, colour_b : float or array_like
        Linear RGB reflectances in [0, 1].
    size : float
        Edge length of a cell, finite and > 0.
    origin : array_like
        A cell corner.
    axes : tuple of int
        Two distinct world axes out of 0, 1, 2.
    """

    colour_a: np.ndarray
    colour_b: np.ndarray
    size: float
    origin: np.ndarray = (0.0, 0.0, 0.0)
    axes: tuple = (0, 2)

    def __post_init__(self):
        object.__setattr__(self, "colour_a", as_colour("colour_a", self.colour_a))
        object.__setattr__(self, "colour_b", as_colour("colour_b", self.colour_b))
        object.__setattr__(self, "size", as_finite_float("size", self.size, 0.0, low_open=True))
        object.__setattr__(self, "origin", as_vector3("origin", self.origin))
        axes = tuple(self.axes)
        if len(axes) != 2 or len(set(axes)) != 2 or not all(a in (0, 1, 2) for a in axes):
            raise ValueError(f"axes must be two distinct values of 0, 1, 2, got {self.axes!r}")
        object.__setattr__(self, "axes", axes)

    def __call__(self, points):
        """Colours of ``points`` (``(N, 3)`` world coordinates) as ``(N, 3)``."""
        a0, a1 = self.axes
        i = np.floor((points[:, a0] - self.origin[a0]) / self.size)
        j = np.floor((points[:, a1] - self.origin[a1]) / self.size)
        odd = np.mod(i + j, 2.0) != 0.0
        return np.where(odd[:, None], self.colour_b, self.colour_a)

    def transformed(self, scale, offset):
        """This texture after ``p -> p * scale + offset``."""
        return Checkerboard(
            self.colour_a,
            self.colour_b,
            self.size * scale,
            self.origin * scale + as_vector3("offset", offset),
            self.axes,
        )


@dataclass(frozen=True)
class LinearGradient:
    """A colour ramp from ``colour_a`` at ``start`` to ``colour_b`` at ``end``.

    ``t`` is the projection of ``p - start`` on ``end - start``, clamped to
    [0, 1]; the colour is ``colour_a * (1 - t) + colour_b * t``.

    Parameters
    ----------
    colour_a, colour_b : float or array_like
        Linear RGB reflectances in [0, 1].
    start, end : array_like
        Distinct world points.
    """

    colour_a: np.ndarray
    colour_b: np.ndarray
    start: np.ndarray
    end: np.ndarray

    def __post_init__(self):
        object.__setattr__(self, "colour_a", as_colour("colour_a", self.colour_a))
        object.__setattr__(self, "colour_b", as_colour("colour_b", self.colour_b))
        start = as_vector3("start", self.start)
        end = as_vector3("end", self.end)
        axis = end - start
        length2 = float(axis @ axis)
        if not length2 > 0.0 or not np.isfinite(length2):
            raise ValueError(f"end must differ from start, both are {start.tolist()}")
        object.__setattr__(self, "start", start)
        object.__setattr__(self, "end", end)
        object.__setattr__(self, "_axis", axis / length2)

    def __call__(self, points):
        """Colours of ``points`` (``(N, 3)`` world coordinates) as ``(N, 3)``."""
        rel = points - self.start
        ax = self._axis
        t = rel[:, 0] * ax[0] + rel[:, 1] * ax[1] + rel[:, 2] * ax[2]
        t = np.clip(t, 0.0, 1.0)[:, None]
        return self.colour_a * (1.0 - t) + self.colour_b * t

    def transformed(self, scale, offset):
        """This texture after ``p -> p * scale + offset``."""
        offset = as_vector3("offset", offset)
        return LinearGradient(
            self.colour_a, self.colour_b, self.start * scale + offset, self.end * scale + offset
        )


@dataclass(frozen=True)
class TransformedTexture:
    """Any texture callable seen through ``p -> p * scale + offset``.

    Evaluates ``inner((p - offset) / scale)``.

    Parameters
    ----------
    inner : callable
        The texture in the original coordinates.
    scale : float
        Positive scale of the transform.
    offset : array_like
        Translation of the transform.
    """

    inner: object
    scale: float
    offset: np.ndarray

    def __post_init__(self):
        if not callable(self.inner):
            raise TypeError(f"inner must be callable, got {self.inner!r}")
        object.__setattr__(self, "scale", as_finite_float("scale", self.scale, 0.0, low_open=True))
        object.__setattr__(self, "offset", as_vector3("offset", self.offset))

    def __call__(self, points):
        """Colours of ``points`` (``(N, 3)`` world coordinates) as ``(N, 3)``."""
        return self.inner((points - self.offset) / self.scale)

    def transformed(self, scale, offset):
        """This texture after a further ``p -> p * scale + offset``."""
        offset = as_vector3("offset", offset)
        return TransformedTexture(self.inner, self.scale * scale, self.offset * scale + offset)


def transform_texture(texture, scale, offset):
    """Return ``texture`` after ``p -> p * scale + offset`` (``None`` stays ``None``).

    Parameters
    ----------
    texture : callable or None
        A texture; its own ``transformed`` method is used when it has one.
    scale : float
        Positive uniform scale.
    offset : array_like
        Translation.

    Returns
    -------
    callable or None
    """
    if texture is None:
        return None
    if hasattr(texture, "transformed"):
        return texture.transformed(scale, offset)
    return TransformedTexture(texture, scale, offset)

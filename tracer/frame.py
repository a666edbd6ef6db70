"""The coordinate frame Embree works in, and the self-intersection offset.

Embree computes in float32. Sending it world coordinates as they are would
make a scene far from the origin lose its small features (at 1e6, float32
resolves only 0.06 units) and would make results depend on the scene's
absolute scale. So the tracer keeps its own geometry in float64 and hands
Embree the scene in a *frame* ``q = (p - centre) / unit``:

* ``centre`` is the per-axis median of the vertices the triangles use, and
  ``unit`` the median distance of those vertices from ``centre``. Medians,
  not the bounding box: one outlier vertex (a stray triangle 1e8 away) must
  not move the frame or inflate its unit, which would wreck float32
  precision and the offset below for the rest of the scene.
* Scaling or translating a scene scales or translates ``centre`` and
  ``unit`` with it, so Embree sees (up to float64 rounding) the same numbers
  whatever the scene's scale or position.

Self-intersection: a secondary ray (shadow, mirror) starts at the hit point
pushed along the geometric normal, to the side the ray leaves on, by::

    eps = OFFSET_REL * (1 + |q|_inf + extent) + OFFSET_DIST * t

in frame units, where ``|q|_inf`` is the hit point's largest frame
coordinate, ``extent`` the hit triangle's size (its vertices' largest
distance from its centroid) and ``t`` the hit distance. Float32 rounding
error in Embree's triangle test grows with exactly these magnitudes, so the
offset is a fixed multiple (``OFFSET_REL = 2**-16``, about 256 float32 ulps)
of them. In world units the offset is proportional to the scene's size
(``unit``) and to the hit's distance from the frame centre and the ray's
length: it is scale-relative, never an absolute constant.
"""

from dataclasses import dataclass

import numpy as np

from .errors import SceneError

__all__ = [
    "EmbreeFrame",
    "offset_distance",
    "OFFSET_REL",
    "OFFSET_DIST",
    "MAX_FRAME_COORDINATE",
]

#: Offset per unit of frame magnitude (about 256 float32 ulps).
OFFSET_REL = 2.0**-16

#: Offset per unit of hit distance (covers float64 rounding of recomputed hit points).
OFFSET_DIST = 2.0**-32

#: Largest frame coordinate accepted; beyond this float32 loses all precision.
MAX_FRAME_COORDINATE = 1e30


@dataclass(frozen=True, eq=False)
class EmbreeFrame:
    """The similarity ``q = (p - centre) / unit`` between world and Embree coordinates.

    Parameters
    ----------
    centre : numpy.ndarray
        World point mapped to the frame origin.
    unit : float
        World length mapped to 1.
    """

    centre: np.ndarray
    unit: float

    @classmethod
    def for_scene(cls, scene):
        """The frame for ``scene``: median centre and median radius of its used vertices.

        Parameters
        ----------
        scene : tracer.Scene
            A validated scene.

        Returns
        -------
        EmbreeFrame

        Raises
        ------
        SceneError
            If the scene's coordinates span more than float32 can hold.
        """
        used = np.unique(scene.faces[scene.live_faces].reshape(-1))
        pts = scene.vertices[used]
        centre = np.median(pts, axis=0)
        rel = pts - centre
        dist = np.sqrt(rel[:, 0] ** 2 + rel[:, 1] ** 2 + rel[:, 2] ** 2)
        unit = float(np.median(dist))
        if not unit > 0.0:
            unit = float(dist.max())
        frame = cls(centre=centre, unit=unit)
        extreme = float(np.max(np.abs(frame.to_frame(scene.vertices[used]))))
        if not extreme <= MAX_FRAME_COORDINATE:
            raise SceneError(
                f"vertex coordinates span {extreme:.3g} times the scene's median size; "
                f"Embree's float32 cannot hold more than {MAX_FRAME_COORDINATE:.0e}"
            )
        return frame

    def to_frame(self, points):
        """World points (``(..., 3)``) to frame coordinates."""
        return (np.asarray(points, dtype=np.float64) - self.centre) / self.unit

    def from_frame(self, q):
        """Frame coordinates (``(..., 3)``) back to world points."""
        return np.asarray(q, dtype=np.float64) * self.unit + self.centre

    def length_to_frame(self, length):
        """A world length in frame units."""
        return length / self.unit


def offset_distance(q, extent, t):
    """Self-intersection offset (frame units) for hit points ``q``.

    Parameters
    ----------
    q : numpy.ndarray
        ``(N, 3)`` hit points in frame coordinates.
    extent : numpy.ndarray
        ``(N,)`` size of each hit triangle in frame units.
    t : numpy.ndarray
        ``(N,)`` hit distances in frame units.

    Returns
    -------
    numpy.ndarray
        ``(N,)`` offsets, > 0.
    """
    qmax = np.maximum(np.maximum(np.abs(q[:, 0]), np.abs(q[:, 1])), np.abs(q[:, 2]))
    return OFFSET_REL * ((1.0 + qmax) + extent) + OFFSET_DIST * np.abs(t)


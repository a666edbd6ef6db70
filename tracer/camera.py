"""Pinhole camera."""

from dataclasses import dataclass, field

import numpy as np

from .validation import as_finite_float, as_vector3

__all__ = ["Camera"]


@dataclass(frozen=True)
class Camera:
    """A pinhole camera.

    The image plane is spanned by ``right = normalize(forward x up)`` and
    ``true_up = right x forward``; pixel ``(x, y)`` of a ``W x H`` image is
    sampled at its centre ``(x + 0.5, y + 0.5)``, ``y = 0`` being the top
    row. ``fov_deg`` is the *vertical* field of view; the horizontal one
    follows from the aspect ratio ``W / H`` (square pixels).

    Parameters
    ----------
    position : array_like
        Eye point (3 numbers, finite).
    look_at : array_like
        A point the camera looks at; must differ from ``position``.
    up : array_like
        Approximate up direction; must not be parallel to the view direction.
    fov_deg : float
        Vertical field of view in degrees, in (0, 180).

    Raises
    ------
    ValueError
        On non-finite vectors, ``look_at == position``, ``up`` parallel to
        the view direction, or ``fov_deg`` out of range.
    """

    position: np.ndarray
    look_at: np.ndarray
    up: np.ndarray = field(default_factory=lambda: np.array([0.0, 1.0, 0.0]))
    fov_deg: float = 45.0

    def __post_init__(self):
        pos = as_vector3("position", self.position)
        at = as_vector3("look_at", self.look_at)
        up = as_vector3("up", self.up)
        fov = as_finite_float("fov_deg", self.fov_deg, 0.0, 180.0, low_open=True, high_open=True)
        fwd = at - pos
        fwd_len = float(np.linalg.norm(fwd))
        if not fwd_len > 0.0 or not np.isfinite(fwd_len):
            raise ValueError(f"look_at must differ from position, both are {pos.tolist()}")
        fwd = fwd / fwd_len
        up_len = float(np.linalg.norm(up))
        if not up_len > 0.0:
            raise ValueError(f"up must be a non-zero vector, got {up.tolist()}")
        right = np.cross(fwd, up / up_len)
        right_len = float(np.linalg.norm(right))
        if right_len < 1e-9:
            raise ValueError(
                f"up {up.tolist()} must not be parallel to the view direction {fwd.tolist()}"
            )
        right = right / right_len
        true_up = np.cross(right, fwd)
        object.__setattr__(self, "position", pos)
        object.__setattr__(self, "look_at", at)
        object.__setattr__(self, "up", up)
        object.__setattr__(self, "fov_deg", fov)
        for name, vec in (("forward", fwd), ("right", right), ("true_up", true_up)):
            vec.setflags(write=False)
            object.__setattr__(self, name, vec)

    def ray_directions(self, xs, ys, width, height):
        """Unit directions of the primary rays through pixel centres.

        Parameters
        ----------
        xs, ys : numpy.ndarray
            Integer pixel coordinates (same shape, already range-checked).
        width, height : int
            Image size in pixels.

        Returns
        -------
        numpy.ndarray
            Shape ``xs.shape + (3,)``, float64, unit length.
        """
        xs = np.asarray(xs, dtype=np.float64)
        ys = np.asarray(ys, dtype=np.float64)
        tan_half = np.tan(np.radians(self.fov_deg) / 2.0)
        aspect = width / height
        sx = (2.0 * (xs + 0.5) / width - 1.0) * (tan_half * aspect)
        sy = (1.0 - 2.0 * (ys + 0.5) / height) * tan_half
        f, r, u = self.forward, self.right, self.true_up
        # Per component on contiguous arrays (faster than (N, 3) broadcasting, same bits).
        dx = (f[0] + sx * r[0]) + sy * u[0]
        dy = (f[1] + sx * r[1]) + sy * u[1]
        dz = (f[2] + sx * r[2]) + sy * u[2]
        norm = np.sqrt(dx * dx + dy * dy + dz * dz)
        return np.stack([dx / norm, dy / norm, dz / norm], axis=-1)

    def transformed(self, scale, offset):
        """This camera after ``p -> p * scale + offset`` (a similarity).

        Parameters
        ----------
        scale : float
            Positive uniform scale.
        offset : array_like
            Translation (3 numbers).

        Returns
        -------
        Camera
        """
        offset = as_vector3("offset", offset)
        return Camera(
            position=self.position * scale + offset,
            look_at=self.look_at * scale + offset,
            up=self.up,
            fov_deg=self.fov_deg,
        )

"""Ray and pixel counters of a :class:`tracer.Tracer`."""

from dataclasses import dataclass

__all__ = ["RayCounters"]


@dataclass
class RayCounters:
    """What a tracer has done since it was made or last reset.

    Attributes
    ----------
    primary : int
        Camera rays cast (one per traced pixel).
    shadow : int
        Shadow rays cast (one per hit point, light in front of the surface,
        and surface that lights can change).
    reflection : int
        Mirror rays cast.
    nan_pixels : int
        Pixels whose radiance had a NaN or infinite channel and were given
        :data:`tracer.colour.NAN_COLOUR`.
    pixels : int
        Pixels traced (``primary`` equals it; kept separate so a reader can
        check the tracer casts exactly one camera ray per pixel).
    """

    primary: int = 0
    shadow: int = 0
    reflection: int = 0
    nan_pixels: int = 0
    pixels: int = 0

    def reset(self):
        """Set every counter back to zero."""
        self.primary = 0
        self.shadow = 0
        self.reflection = 0
        self.nan_pixels = 0
        self.pixels = 0

    @property
    def rays(self):
        """All rays cast: primary + shadow + reflection."""
        return self.primary + self.shadow + self.reflection

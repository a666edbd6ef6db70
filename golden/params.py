"""Parameters of one interpolation run (SPEC section 1).

The :class:`Params` dataclass is the single, validated description of a run:
frame size, grid step, colour tolerance, fill rule, algorithm, and the
parameters of the variable-step update rule (SPEC section 3, ``variable``).
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass

__all__ = [
    "Params",
    "FILLS",
    "MODES",
    "MAX_SIDE",
    "MAX_STEP",
    "MAX_EPS",
]

#: Allowed values of :attr:`Params.fill`.
FILLS: tuple[str, ...] = ("average", "linear")
#: Allowed values of :attr:`Params.mode`.
MODES: tuple[str, ...] = ("refine", "fixed", "variable")
#: Largest frame width or height (SPEC section 1).
MAX_SIDE: int = 8192
#: Largest grid step ``s`` and largest ``s_max`` (SPEC section 1).
MAX_STEP: int = 64
#: Largest tolerance; ``eps = 256`` makes every pair of colours OK.
MAX_EPS: int = 256


def _check_int(name: str, value: object, lo: int, hi: int) -> int:
    """Return ``value`` as ``int`` if it is an integer in ``lo..hi``.

    Raises
    ------
    TypeError
        If ``value`` is not an integer (``bool`` is rejected).
    ValueError
        If ``value`` lies outside ``lo..hi``.
    """
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise TypeError(
            f"{name} must be an integer in {lo}..{hi}, got {value!r} "
            f"of type {type(value).__name__}"
        )
    value = int(value)
    if not lo <= value <= hi:
        raise ValueError(f"{name} must be in {lo}..{hi}, got {value}")
    return value


def _check_fraction(name: str, value: object) -> float:
    """Return ``value`` as ``float`` if it is a real number in ``[0, 1]``.

    Raises
    ------
    TypeError
        If ``value`` is not a real number (``bool`` is rejected).
    ValueError
        If ``value`` is NaN or lies outside ``[0, 1]``.
    """
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise TypeError(
            f"{name} must be a real number in [0, 1], got {value!r} "
            f"of type {type(value).__name__}"
        )
    value = float(value)
    if math.isnan(value) or not 0.0 <= value <= 1.0:
        raise ValueError(f"{name} must be in [0, 1], got {value!r}")
    return value


def _check_choice(name: str, value: object, allowed: tuple[str, ...]) -> str:
    """Return ``value`` if it is one of the strings in ``allowed``.

    Raises
    ------
    ValueError
        If ``value`` is not one of ``allowed``.
    """
    if not isinstance(value, str) or value not in allowed:
        choices = ", ".join(repr(a) for a in allowed)
        raise ValueError(f"{name} must be one of {choices}, got {value!r}")
    return value


@dataclass(frozen=True)
class Params:
    """Validated parameters of one run of the golden model.

    Parameters
    ----------
    width, height : int
        Frame size ``W``, ``H`` in pixels (the paper's ``stopx``,
        ``stopy``), each in ``1..8192``.
    step : int
        Grid step ``s`` (the paper's ``skipmult``), ``1..64``. ``s = 1``
        traces every pixel. In ``variable`` mode it is the step of row 0.
    eps : int
        Colour tolerance, ``0..256``. A pair is OK when every channel
        differs by strictly less than ``eps``; ``0`` makes nothing OK
        (full tracing), ``256`` makes everything OK.
    fill : {'average', 'linear'}
        How the interior of an OK segment is filled (SPEC section 3).
    mode : {'refine', 'fixed', 'variable'}
        The algorithm: the paper's hardware algorithm (Fig. 3-4), the fixed
        step (Fig. 1) or the variable step (Fig. 2).
    p_hi, p_lo : float
        Thresholds of the variable-step update rule, ``0 <= p_lo <= p_hi
        <= 1`` (defaults 0.9 and 0.5). Used only in ``variable`` mode but
        always validated.
    s_min, s_max : int
        Bounds of the variable-step update rule, ``1 <= s_min <= s_max <=
        64`` (defaults 2 and 16). The rule only moves the step towards this
        range one unit per row; ``step`` itself need not lie inside it.

    Raises
    ------
    TypeError
        If an integer field is not an integer or a fraction is not a real
        number.
    ValueError
        If a field lies outside its range; the message names the field, the
        bad value and the range.
    """

    width: int
    height: int
    step: int
    eps: int
    fill: str = "average"
    mode: str = "refine"
    p_hi: float = 0.9
    p_lo: float = 0.5
    s_min: int = 2
    s_max: int = 16

    def __post_init__(self) -> None:
        put = object.__setattr__
        put(self, "width", _check_int("width", self.width, 1, MAX_SIDE))
        put(self, "height", _check_int("height", self.height, 1, MAX_SIDE))
        put(self, "step", _check_int("step", self.step, 1, MAX_STEP))
        put(self, "eps", _check_int("eps", self.eps, 0, MAX_EPS))
        put(self, "fill", _check_choice("fill", self.fill, FILLS))
        put(self, "mode", _check_choice("mode", self.mode, MODES))
        p_hi = _check_fraction("p_hi", self.p_hi)
        p_lo = _check_fraction("p_lo", self.p_lo)
        if p_lo > p_hi:
            raise ValueError(
                f"p_lo must be in [0, p_hi] = [0, {p_hi!r}] "
                f"(0 <= p_lo <= p_hi <= 1), got p_lo={p_lo!r}"
            )
        put(self, "p_hi", p_hi)
        put(self, "p_lo", p_lo)
        s_min = _check_int("s_min", self.s_min, 1, MAX_STEP)
        s_max = _check_int("s_max", self.s_max, 1, MAX_STEP)
        if s_max < s_min:
            raise ValueError(
                f"s_max must be in s_min..{MAX_STEP} = {s_min}..{MAX_STEP} "
                f"(1 <= s_min <= s_max <= {MAX_STEP}), got s_max={s_max}"
            )
        put(self, "s_min", s_min)
        put(self, "s_max", s_max)

    @property
    def pixels(self) -> int:
        """Number of pixels ``W * H``."""
        return self.width * self.height

    def as_dict(self) -> dict:
        """Return the parameters as a JSON-able ``dict``."""
        return {
            "width": self.width,
            "height": self.height,
            "step": self.step,
            "eps": self.eps,
            "fill": self.fill,
            "mode": self.mode,
            "p_hi": self.p_hi,
            "p_lo": self.p_lo,
            "s_min": self.s_min,
            "s_max": self.s_max,
        }

"""Validation of parameters, with one message format for the whole project.

Every message names the parameter, the allowed range or choices, and the value
that was given: ``"step must be an integer in 1..64, got 65"``.
"""

import math
import numbers

__all__ = ["check_int", "check_fraction", "check_choice"]


def check_int(name, value, lo, hi):
    """Return ``value`` as ``int`` if it is an integer in ``lo..hi``.

    Parameters
    ----------
    name : str
        Parameter name used in the message.
    value : object
        Value to check; ``bool`` is rejected, numpy integers are accepted.
    lo, hi : int
        Inclusive bounds.

    Raises
    ------
    TypeError
        If ``value`` is not an integer.
    ValueError
        If ``value`` lies outside ``lo..hi``.
    """
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise TypeError(f"{name} must be an integer in {lo}..{hi}, got {value!r} "
                        f"of type {type(value).__name__}")
    value = int(value)
    if not lo <= value <= hi:
        raise ValueError(f"{name} must be an integer in {lo}..{hi}, got {value}")
    return value


def check_fraction(name, value, lo=0.0, hi=1.0):
    """Return ``value`` as ``float`` if it is a real number in ``[lo, hi]``.

    Raises
    ------
    TypeError
        If ``value`` is not a real number (``bool`` is rejected).
    ValueError
        If ``value`` is NaN or lies outside ``[lo, hi]``.
    """
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise TypeError(f"{name} must be a real number in [{lo:g}, {hi:g}], got {value!r} "
                        f"of type {type(value).__name__}")
    value = float(value)
    if math.isnan(value) or not lo <= value <= hi:
        raise ValueError(f"{name} must be in [{lo:g}, {hi:g}], got {value!r}")
    return value


def check_choice(name, value, allowed):
    """Return ``value`` if it is one of ``allowed``.

    Raises
    ------
    ValueError
        If ``value`` is not one of ``allowed``; the message lists them.
    """
    if not isinstance(value, str) or value not in allowed:
        choices = ", ".join(repr(a) for a in allowed)
        raise ValueError(f"{name} must be one of {choices}, got {value!r}")
    return value

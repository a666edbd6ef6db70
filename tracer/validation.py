"""Small validators shared by the scene description classes.

Every validator raises ``ValueError`` (or ``TypeError``) whose message names
the parameter, the bad value and the allowed range, as the house rules ask.
"""

import math
import numbers

import numpy as np

__all__ = ["as_vector3", "as_colour", "as_finite_float", "as_int_in_range"]


def as_vector3(name, value):
    """Return ``value`` as a finite float64 3-vector.

    Parameters
    ----------
    name : str
        Parameter name used in the error message.
    value : array_like
        Three numbers.

    Returns
    -------
    numpy.ndarray
        Shape ``(3,)``, dtype float64, read-only.

    Raises
    ------
    ValueError
        If ``value`` does not hold exactly three finite numbers.
    """
    try:
        arr = np.array(value, dtype=np.float64).reshape(-1)
    except (TypeError, ValueError) as exc:
        raise TypeError(f"{name} must be three numbers, got {value!r}") from exc
    if arr.shape != (3,):
        raise ValueError(f"{name} must be three numbers, got {value!r}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite, got {value!r}")
    arr.setflags(write=False)
    return arr


def as_colour(name, value, allow_above_one=False):
    """Return ``value`` as a linear RGB colour (float64 3-vector, >= 0).

    A single number is broadcast to all three channels.

    Parameters
    ----------
    name : str
        Parameter name used in the error message.
    value : float or array_like
        A number or three numbers.
    allow_above_one : bool
        Whether channels above 1 are allowed (emission, light colours);
        reflectances must lie in [0, 1].

    Returns
    -------
    numpy.ndarray
        Shape ``(3,)``, dtype float64, read-only.

    Raises
    ------
    ValueError
        If a channel is negative, not finite, or above 1 when that is not
        allowed.
    """
    if isinstance(value, numbers.Real) and not isinstance(value, bool):
        value = (value, value, value)
    arr = as_vector3(name, value).copy()
    upper = math.inf if allow_above_one else 1.0
    if np.any(arr < 0.0) or np.any(arr > upper):
        rng = "[0, inf)" if allow_above_one else "[0, 1]"
        raise ValueError(f"{name} channels must lie in {rng}, got {value!r}")
    arr.setflags(write=False)
    return arr


def as_finite_float(name, value, low=-math.inf, high=math.inf, low_open=False, high_open=False):
    """Return ``value`` as a finite float in ``[low, high]``.

    Parameters
    ----------
    name : str
        Parameter name used in the error message.
    value : float
        The number.
    low, high : float
        Allowed range (inclusive unless ``low_open``).
    low_open, high_open : bool
        Whether ``low`` (resp. ``high``) itself is excluded.

    Returns
    -------
    float

    Raises
    ------
    TypeError
        If ``value`` is not a real number (``bool`` is rejected).
    ValueError
        If ``value`` is not finite or out of range.
    """
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise TypeError(f"{name} must be a real number, got {value!r}")
    v = float(value)
    bad_low = v <= low if low_open else v < low
    bad_high = v >= high if high_open else v > high
    if not math.isfinite(v) or bad_low or bad_high:
        lb = "(" if low_open else "["
        rb = ")" if high_open else "]"
        raise ValueError(f"{name} must be finite and in {lb}{low}, {high}{rb}, got {value!r}")
    return v


def as_int_in_range(name, value, low, high):
    """Return ``value`` as an int in ``[low, high]``.

    Parameters
    ----------
    name : str
        Parameter name used in the error message.
    value : int
        The number (``bool`` and non-integral types are rejected).
    low, high : int
        Inclusive range.

    Returns
    -------
    int

    Raises
    ------
    TypeError
        If ``value`` is not an integer.
    ValueError
        If ``value`` lies outside ``[low, high]``.
    """
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise TypeError(f"{name} must be an integer, got {value!r}")
    v = int(value)
    if not low <= v <= high:
        raise ValueError(f"{name} must be in {low}..{high}, got {v}")
    return v

"""Validation of golden.Params: every field, both sides of every range."""

from __future__ import annotations

import json
import re

import numpy as np
import pytest

from golden import Params

__all__: list[str] = []

BASE = dict(width=16, height=4, step=4, eps=8)


def make(**changes) -> Params:
    return Params(**{**BASE, **changes})


@pytest.mark.parametrize(
    "field, bad, text",
    [
        ("width", 0, "width must be an integer in 1..8192"),
        ("width", 8193, "width must be an integer in 1..8192"),
        ("height", 0, "height must be an integer in 1..8192"),
        ("height", 8193, "height must be an integer in 1..8192"),
        ("step", 0, "step must be an integer in 1..64"),
        ("step", 65, "step must be an integer in 1..64"),
        ("eps", -1, "eps must be an integer in 0..256"),
        ("eps", 257, "eps must be an integer in 0..256"),
        ("p_hi", -0.01, "p_hi must be in [0, 1]"),
        ("p_hi", 1.01, "p_hi must be in [0, 1]"),
        ("p_hi", float("nan"), "p_hi must be in [0, 1]"),
        ("p_lo", -0.5, "p_lo must be in [0, 1]"),
        ("p_lo", 2.0, "p_lo must be in [0, 1]"),
        ("s_min", 0, "s_min must be an integer in 1..64"),
        ("s_min", 65, "s_min must be an integer in 1..64"),
        ("s_max", 0, "s_max must be an integer in 1..64"),
        ("s_max", 65, "s_max must be an integer in 1..64"),
    ],
)
def test_out_of_range_raises_naming_the_range(field, bad, text):
    with pytest.raises(ValueError, match=re.escape(text)) as info:
        make(**{field: bad})
    assert str(bad) in str(info.value) or repr(bad) in str(info.value)


@pytest.mark.parametrize("field, bad", [("fill", "nearest"), ("fill", None), ("mode", "adaptive"), ("mode", 3)])
def test_bad_choice_names_the_allowed_values(field, bad):
    with pytest.raises(ValueError, match=field) as info:
        make(**{field: bad})
    allowed = ("'average', 'linear'" if field == "fill" else "'refine', 'fixed', 'variable'")
    assert allowed in str(info.value)


def test_p_lo_above_p_hi_raises():
    with pytest.raises(ValueError, match=r"p_lo must be in \[0, p_hi\]"):
        make(p_lo=0.8, p_hi=0.7)
    make(p_lo=0.7, p_hi=0.7)  # equal is allowed


def test_s_max_below_s_min_raises():
    with pytest.raises(ValueError, match=r"s_max must be in s_min\.\.64"):
        make(s_min=5, s_max=4)
    make(s_min=5, s_max=5)


@pytest.mark.parametrize("field", ["width", "height", "step", "eps", "s_min", "s_max"])
@pytest.mark.parametrize("bad", [4.0, "4", True, None])
def test_integer_fields_reject_non_integers(field, bad):
    with pytest.raises(TypeError, match=f"{field} must be an integer"):
        make(**{field: bad})


@pytest.mark.parametrize("field", ["p_hi", "p_lo"])
@pytest.mark.parametrize("bad", ["0.5", True, None])
def test_fraction_fields_reject_non_numbers(field, bad):
    with pytest.raises(TypeError, match=f"{field} must be a real number"):
        make(**{field: bad})


def test_range_ends_are_accepted_and_normalised():
    lo = Params(width=1, height=1, step=1, eps=0, fill="linear", mode="fixed", p_hi=0, p_lo=0, s_min=1, s_max=1)
    hi = Params(width=8192, height=8192, step=64, eps=256, mode="variable", p_hi=1, p_lo=1, s_min=64, s_max=64)
    assert (lo.width, lo.step, lo.eps, lo.s_max) == (1, 1, 0, 1)
    assert (hi.width, hi.height, hi.step, hi.eps, hi.s_min) == (8192, 8192, 64, 256, 64)
    assert isinstance(hi.p_hi, float) and hi.p_hi == 1.0
    # numpy integers are accepted and stored as int
    p = make(width=np.int64(7), eps=np.uint16(3))
    assert type(p.width) is int and type(p.eps) is int and (p.width, p.eps) == (7, 3)


def test_defaults_and_as_dict():
    p = make()
    assert (p.fill, p.mode, p.p_hi, p.p_lo, p.s_min, p.s_max) == ("average", "refine", 0.9, 0.5, 2, 16)
    assert p.pixels == 64
    d = json.loads(json.dumps(p.as_dict()))
    assert d == {**BASE, "fill": "average", "mode": "refine", "p_hi": 0.9, "p_lo": 0.5, "s_min": 2, "s_max": 16}


def test_params_are_frozen():
    p = make()
    with pytest.raises(AttributeError):
        p.width = 3  # type: ignore[misc]

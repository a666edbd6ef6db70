"""Amaranth hardware of the interpolation unit (CONTRACT section 4)."""

from .params import UnitParams
from .top import InterpUnit

__all__ = ["UnitParams", "InterpUnit"]

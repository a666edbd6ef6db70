"""Formal verification of the interpolation unit: property wrapper and SymbiYosys runner."""

from .unit_properties import UnitProperties

__all__ = ["UnitProperties"]

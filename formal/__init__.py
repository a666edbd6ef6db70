"""Formal verification of the interpolation unit: property wrapper and SymbiYosys runner."""

from .unit_properties import UnitProperties, GROUPS, MUTATIONS, expected_frame
from .checks import Check, CHECKS, LONG_CHECKS

__all__ = ["UnitProperties", "GROUPS", "MUTATIONS", "expected_frame", "Check", "CHECKS", "LONG_CHECKS"]

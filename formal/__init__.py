"""Formal verification of the interpolation unit: property wrapper and SymbiYosys runner."""

# a Ctrl-C while `python -m` imports this package: one line, exit 130 (cmdline.starting)
from cmdline.starting import quiet_interrupt_while_starting

quiet_interrupt_while_starting()

from .unit_properties import UnitProperties, GROUPS, MUTATIONS, expected_frame
from .checks import Check, CHECKS, LONG_CHECKS

__all__ = ["UnitProperties", "GROUPS", "MUTATIONS", "expected_frame", "Check", "CHECKS", "LONG_CHECKS"]

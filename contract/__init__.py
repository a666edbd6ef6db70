"""The project's contract in code: limits, choices, validation and colour packing.

One place for the constants that the golden model, the hardware generator, the
tracer, the testbenches and every command line share (``docs/CONTRACT.md``
states them in words). Nothing here imports another package of the project.
"""

from .limits import (MAX_SIDE, MAX_STEP, MAX_EPS, EPS_BITS, FILLS, MODES, HW_MODES,
                     HW_OPTIONS, ENCODINGS, MAX_BASE)
from .validate import check_int, check_fraction, check_choice
from .rgb import MAX_COLOUR, CHANNEL_SHIFTS, pack_rgb, unpack_rgb

__all__ = [
    "MAX_SIDE", "MAX_STEP", "MAX_EPS", "EPS_BITS", "FILLS", "MODES", "HW_MODES", "HW_OPTIONS",
    "ENCODINGS", "MAX_BASE", "check_int", "check_fraction", "check_choice",
    "MAX_COLOUR", "CHANNEL_SHIFTS", "pack_rgb", "unpack_rgb",
]

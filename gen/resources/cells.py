"""Cell classification of a synthesised netlist: every cell in exactly one class.

See :mod:`gen.resources` for the counting rules.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field

__all__ = ["CellCounts", "classify_cells"]


#: LUTs a distributed-RAM or shift-register primitive occupies, per native LUT size.
_LUTRAM_LUTS = {
    4: {"RAM16X1S": 1, "RAM16X2S": 2, "RAM16X4S": 4, "RAM16X8S": 8, "RAM16X1D": 2,
        "RAM32X1S": 2, "RAM32X2S": 4, "RAM32X4S": 8, "RAM32X8S": 16, "RAM32X1D": 4,
        "RAM64X1S": 4, "RAM64X2S": 8, "RAM64X1D": 8, "RAM128X1S": 8,
        "SRL16": 1, "SRL16E": 1, "SRLC16": 1, "SRLC16E": 1},
    6: {"RAM32X1S": 1, "RAM32X1D": 2, "RAM64X1S": 1, "RAM64X1D": 2, "RAM128X1S": 2,
        "RAM128X1D": 4, "RAM256X1S": 4, "RAM256X1D": 8, "RAM512X1S": 8, "RAM32M": 4,
        "RAM64M": 4, "RAM32M16": 8, "RAM64M8": 8, "RAM32X16DR8": 8, "RAM64X8SW": 8,
        "SRL16E": 1, "SRLC16E": 1, "SRLC32E": 1},
}

_CLASSES = ("lut", "lutram", "ff", "carry", "muxf", "bram", "mult", "other")

_BOOKKEEPING = {"$scopeinfo", "BUFG", "IBUF", "OBUF"}


@dataclass
class CellCounts:
    """Cell counts of one synthesised netlist, by class.

    Attributes
    ----------
    lut, lutram, ff, carry, muxf, mult : int
        Counts by class (``lutram`` in device LUTs, see the module docstring).
    bram : float
        Block RAMs in the device's unit (RAMB16 or RAMB36; a RAMB18 is 0.5).
    other : dict of str to int
        Cells of a type no class knows, by type (should stay empty).
    by_type : dict of str to int
        Every cell type of the netlist and its count, bookkeeping cells included.
    """

    lut: int = 0
    lutram: int = 0
    ff: int = 0
    carry: int = 0
    muxf: int = 0
    bram: float = 0
    mult: int = 0
    other: dict = field(default_factory=dict)
    by_type: dict = field(default_factory=dict)

    @property
    def luts_total(self):
        """LUTs occupied: logic LUTs plus LUTs used as RAM or shift registers."""
        return self.lut + self.lutram

    def as_dict(self):
        """Return the counts as a JSON-serialisable dict."""
        return {"lut": self.lut, "lutram": self.lutram, "luts_total": self.luts_total,
                "ff": self.ff, "carry": self.carry, "muxf": self.muxf, "bram": self.bram,
                "mult": self.mult, "other": dict(self.other), "by_type": dict(self.by_type)}


def _cell_class(cell_type, lut_inputs):
    """Return ``(class, amount)`` for one cell of ``cell_type``; class None for bookkeeping."""
    if cell_type in _BOOKKEEPING:
        return None, 0
    if re.fullmatch(r"LUT[1-6](_L|_D)?|INV", cell_type):
        return "lut", 1
    if cell_type in _LUTRAM_LUTS[lut_inputs]:
        return "lutram", _LUTRAM_LUTS[lut_inputs][cell_type]
    if re.fullmatch(r"FD\w*|LD\w*", cell_type):
        return "ff", 1
    if cell_type in ("MUXCY", "MUXCY_L", "MUXCY_D", "XORCY", "MULT_AND", "CARRY4", "CARRY8"):
        return "carry", 1
    if re.fullmatch(r"MUXF[5-9](_L|_D)?", cell_type):
        return "muxf", 1
    if cell_type.startswith("RAMB16") or cell_type in ("RAMB36E1", "RAMB36E2", "FIFO36E1"):
        return "bram", 1
    if cell_type in ("RAMB18E1", "RAMB18E2", "FIFO18E1"):
        return "bram", 0.5
    if cell_type.startswith("MULT18X18") or cell_type.startswith("DSP48"):
        return "mult", 1
    return "other", 1


def classify_cells(cells_by_type, lut_inputs):
    """Sort a ``{cell type: count}`` table into :class:`CellCounts`.

    Parameters
    ----------
    cells_by_type : dict of str to int
        Yosys ``stat -json`` ``num_cells_by_type`` of a flattened module.
    lut_inputs : int
        4 (Virtex-II) or 6 (7-series): sets how many LUTs a LUT-RAM takes.

    Returns
    -------
    CellCounts

    Raises
    ------
    ValueError
        If ``lut_inputs`` is not 4 or 6, or a count is negative.
    """
    if lut_inputs not in _LUTRAM_LUTS:
        raise ValueError(f"lut_inputs must be 4 or 6, got {lut_inputs!r}")
    counts = CellCounts(by_type=dict(sorted(cells_by_type.items())))
    for cell_type, number in cells_by_type.items():
        if not isinstance(number, int) or number < 0:
            raise ValueError(f"count of cell type {cell_type!r} must be a non-negative integer, "
                             f"got {number!r}")
        cls, amount = _cell_class(cell_type, lut_inputs)
        if cls is None:
            continue
        if cls == "other":
            counts.other[cell_type] = counts.other.get(cell_type, 0) + number
        else:
            setattr(counts, cls, getattr(counts, cls) + amount * number)
    return counts

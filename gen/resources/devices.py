"""FPGA devices and the SaarCOR host budget, as data with the source of every figure.

The resource report (:mod:`gen.resources`) divides the synthesised cell counts by
the capacities in :data:`DEVICES`; the host line uses :data:`SAARCOR`.  Nothing
here is computed: each figure is copied from the document named beside it, so a
wrong figure is a one-line fix with a citation.
"""

from __future__ import annotations

from dataclasses import dataclass, field

__all__ = ["Device", "HostUsage", "DEVICES", "SAARCOR", "FAMILIES", "device_for_family", "ECP5_PNR_DEVICE"]


@dataclass(frozen=True)
class Device:
    """Capacity of one FPGA device.

    Parameters
    ----------
    name : str
        Part name, for example ``"XC2V6000"``.
    family : str
        The Yosys ``synth_xilinx -family`` value used for this device.
    lut_inputs : int
        Inputs of the device's native LUT (4 for Virtex-II, 6 for 7-series).
    luts : int
        Number of LUTs (logic and distributed-RAM LUTs together).
    ffs : int
        Number of flip-flops in the logic fabric.
    bram_name : str
        Name of the block-RAM unit the count is expressed in.
    brams : int
        Number of block-RAM units.
    bram_kbit : int
        Capacity of one block-RAM unit in Kbit (parity bits included).
    mult_name : str
        Name of the hard multiplier unit.
    mults : int
        Number of hard multipliers.
    slices : int
        Number of slices.
    per_slice : dict of str to int
        What one slice holds, by cell type (``"LUT"`` for any LUT, ``"FF"`` for
        any flip-flop, else the primitive name): the slice lower bound of the
        report divides each cell count by it.
    sources : dict of str to str
        For each figure (``"luts"``, ``"ffs"``, ``"brams"``, ``"mults"``) the
        document it comes from.
    """

    name: str
    family: str
    lut_inputs: int
    luts: int
    ffs: int
    bram_name: str
    brams: int
    bram_kbit: int
    mult_name: str
    mults: int
    slices: int
    per_slice: dict
    sources: dict = field(default_factory=dict)

    def __post_init__(self):
        for attr in ("lut_inputs", "luts", "ffs", "brams", "bram_kbit", "mults", "slices"):
            value = getattr(self, attr)
            if not isinstance(value, int) or isinstance(value, bool) or value <= 0:
                raise ValueError(f"Device {attr} must be a positive integer, got {value!r}")
        if self.lut_inputs not in (4, 6):
            raise ValueError(f"Device lut_inputs must be 4 or 6, got {self.lut_inputs!r}")

    def as_dict(self):
        """Return the device as a JSON-serialisable dict."""
        return {
            "name": self.name, "family": self.family, "lut_inputs": self.lut_inputs,
            "luts": self.luts, "ffs": self.ffs, "bram_name": self.bram_name,
            "brams": self.brams, "bram_kbit": self.bram_kbit, "mult_name": self.mult_name,
            "mults": self.mults, "slices": self.slices, "per_slice": dict(self.per_slice),
            "sources": dict(self.sources),
        }


@dataclass(frozen=True)
class HostUsage:
    """What an existing design already occupies on its device.

    Parameters
    ----------
    name : str
        Name of the host design.
    device : str
        Part it runs on (a key of :data:`DEVICES` by family).
    logic : float
        Fraction of the device's logic (LUTs) already used, 0..1.
    memory : float
        Fraction of the device's block RAM already used, 0..1.
    clock_mhz : float
        The host's clock, the timing target of a unit added to it.
    source : str
        Where the figures come from.
    """

    name: str
    device: str
    logic: float
    memory: float
    clock_mhz: float
    source: str

    def __post_init__(self):
        for attr in ("logic", "memory"):
            value = getattr(self, attr)
            if not 0.0 <= value <= 1.0:
                raise ValueError(f"HostUsage {attr} must be in 0..1, got {value!r}")
        if self.clock_mhz <= 0:
            raise ValueError(f"HostUsage clock_mhz must be positive, got {self.clock_mhz!r}")

    @property
    def logic_headroom(self):
        """Fraction of LUTs left for the unit (0.44 for SaarCOR)."""
        return round(1.0 - self.logic, 12)

    @property
    def memory_headroom(self):
        """Fraction of block RAM left for the unit (0.22 for SaarCOR)."""
        return round(1.0 - self.memory, 12)

    def as_dict(self):
        """Return the host usage as a JSON-serialisable dict."""
        return {
            "name": self.name, "device": self.device, "logic": self.logic, "memory": self.memory,
            "logic_headroom": self.logic_headroom, "memory_headroom": self.memory_headroom,
            "clock_mhz": self.clock_mhz, "source": self.source,
        }


_DS031 = ("Xilinx DS031, Virtex-II Platform FPGAs: Complete Data Sheet, Module 1, "
          "Table 1 (XC2V6000: 33,792 slices of 2 LUT4 + 2 FF, 144 18x18 multipliers, "
          "144 18-Kbit block RAMs = 2,592 Kbit)")
_DS180 = ("Xilinx DS180, 7 Series FPGAs Data Sheet: Overview, Table 8 Virtex-7 FPGA Feature "
          "Summary (XC7VX485T: 75,900 slices of 4 LUT6 + 8 FF, 2,800 DSP48E1 slices, "
          "1,030 36-Kbit block RAMs = 37,080 Kbit)")

XC2V6000 = Device(
    name="XC2V6000", family="xc2v", lut_inputs=4,
    luts=67_584, ffs=67_584, bram_name="RAMB16", brams=144, bram_kbit=18,
    mult_name="MULT18X18", mults=144, slices=33_792,
    # a Virtex-II slice: 2 LUT4, 2 FF, one MUXF5, one MUXFX (F6/F7/F8), 2 MUXCY, 2 XORCY
    per_slice={"LUT": 2, "FF": 2, "MUXF5": 1, "MUXFX": 1, "MUXCY": 2, "XORCY": 2},
    sources={"luts": _DS031, "ffs": _DS031, "brams": _DS031, "mults": _DS031, "slices": _DS031,
             "per_slice": "Xilinx UG002, Virtex-II Platform FPGA User Guide, CLB overview "
                          "(slice: two function generators, two storage elements, "
                          "F5 and FX multiplexers, carry logic)",
             "cross-check": "paper.md, Introduction (SaarCOR's FPGA: 67,584 LUT4, 144 MULT18X18, "
                            "144 RAMB16)"},
)

XC7VX485T = Device(
    name="XC7VX485T", family="xc7", lut_inputs=6,
    luts=303_600, ffs=607_200, bram_name="RAMB36", brams=1_030, bram_kbit=36,
    mult_name="DSP48E1", mults=2_800, slices=75_900,
    # a 7-series slice: 4 LUT6, 8 FF, 2 MUXF7, 1 MUXF8, 1 CARRY4
    per_slice={"LUT": 4, "FF": 8, "MUXF7": 2, "MUXF8": 1, "CARRY4": 1},
    sources={"luts": _DS180, "ffs": _DS180, "brams": _DS180, "mults": _DS180, "slices": _DS180,
             "per_slice": "Xilinx UG474, 7 Series FPGAs CLB User Guide, chapter 2 (slice: four "
                          "LUT6, eight storage elements, F7AMUX/F7BMUX, F8MUX, CARRY4)"},
)

#: Devices by Yosys family.
DEVICES = {"xc2v": XC2V6000, "xc7": XC7VX485T}

#: Families the report can synthesise for.
FAMILIES = tuple(DEVICES)

#: The paper's host: SaarCOR's use of the XC2V6000.
SAARCOR = HostUsage(
    name="SaarCOR", device="XC2V6000", logic=0.56, memory=0.78, clock_mhz=90.0,
    source=("Barkalov, Malcheva, Younis (2012), abstract and conclusions: SaarCOR used 56% of the "
            "XC2V6000's logic cells and 78% of its memory; clock 90 MHz (Introduction), after "
            "Schmittler et al., 'Realtime ray tracing of dynamic scenes on an FPGA chip', "
            "Graphics Hardware 2004"),
)


def device_for_family(family):
    """Return the :class:`Device` for a Yosys family name.

    Parameters
    ----------
    family : str
        ``"xc2v"`` or ``"xc7"``.

    Returns
    -------
    Device

    Raises
    ------
    ValueError
        If ``family`` is not one of :data:`FAMILIES`.
    """
    try:
        return DEVICES[family]
    except (KeyError, TypeError):
        raise ValueError(f"family must be one of {', '.join(FAMILIES)}, got {family!r}") from None


#: The part the ECP5 place-and-route check (:mod:`gen.resources.ecp5_pnr`) places on:
#: LFE5UM-85F (nextpnr ``--85k``), speed grade 6, CABGA381.
ECP5_PNR_DEVICE = {"name": "LFE5UM-85F", "nextpnr": "--85k", "package": "CABGA381", "speed": 6}

"""Shares of a device and the fit beside SaarCOR on the XC2V6000."""

from __future__ import annotations

import re
from dataclasses import dataclass

from .devices import SAARCOR, HostUsage

__all__ = ["GOAL_LUT_FRACTION", "GOAL_BRAMS", "slice_bound", "DeviceShare", "device_share",
           "HostFit", "host_fit"]

#: Goal (issue 13): the unit takes at most this share of the XC2V6000's LUTs ...
GOAL_LUT_FRACTION = 0.03
#: ... and at most this many RAMB16 (of the 31 SaarCOR leaves): the lean row unit's budget,
#: whose PE entries and queues sit in block RAM (``--tid-bits``); 8 before it, 4 before
#: issue 13, which spends block RAM on rows in flight.
GOAL_BRAMS = 16


def slice_bound(counts, device):
    """Fewest slices the cells could pack into: each slice resource divided by its capacity.

    A Virtex-II slice holds one MUXF5 and one MUXFX, so a design heavy in wide
    multiplexers may need more slices than its LUTs suggest.

    Parameters
    ----------
    counts : CellCounts
    device : Device

    Returns
    -------
    tuple of (int, str)
        The bound and the resource that sets it.
    """
    need = {"LUT": counts.luts_total, "FF": counts.ff}
    for cell_type, number in counts.by_type.items():
        name = re.sub(r"_[LD]$", "", cell_type)
        if name in ("MUXF6", "MUXF7", "MUXF8") and "MUXFX" in device.per_slice:
            name = "MUXFX"
        if name in device.per_slice and name not in ("LUT", "FF"):
            need[name] = need.get(name, 0) + number
    bounds = {k: -(-n // device.per_slice[k]) for k, n in need.items()}
    limit = max(bounds, key=lambda k: (bounds[k], k == "LUT"))
    return bounds[limit], limit


@dataclass
class DeviceShare:
    """Fractions (0..1) of a device that one synthesis result takes."""

    luts: float
    ffs: float
    brams: float
    mults: float
    slices: float = 0.0
    slices_bound: int = 0
    slices_limit: str = "LUT"

    def as_dict(self):
        """Return the shares as a JSON-serialisable dict (fractions)."""
        out = {k: round(getattr(self, k), 8) for k in ("luts", "ffs", "brams", "mults", "slices")}
        out["slices_bound"] = self.slices_bound
        out["slices_limit"] = self.slices_limit
        return out


def device_share(counts, device):
    """Fractions of ``device`` that ``counts`` take.

    Parameters
    ----------
    counts : CellCounts
    device : Device

    Returns
    -------
    DeviceShare
    """
    bound, limit = slice_bound(counts, device)
    return DeviceShare(luts=counts.luts_total / device.luts, ffs=counts.ff / device.ffs,
                       brams=counts.bram / device.brams, mults=counts.mult / device.mults,
                       slices=bound / device.slices, slices_bound=bound, slices_limit=limit)


@dataclass
class HostFit:
    """The unit added to SaarCOR on the XC2V6000.

    Attributes
    ----------
    logic_total, memory_total : float
        Host share plus unit share, of LUTs and of block RAM (fractions).
    logic_margin, memory_margin : float
        What is left after both (fractions; negative when it does not fit).
    fits : bool
        Both totals at most 1, i.e. the unit needs at most the 44% of LUTs and
        22% of block RAM that SaarCOR leaves.
    goal_met : bool
        The goal: at most 3% of the LUTs and at most :data:`GOAL_BRAMS` RAMB16.
    """

    host: HostUsage
    logic_total: float
    memory_total: float
    logic_margin: float
    memory_margin: float
    fits: bool
    goal_met: bool

    def as_dict(self):
        """Return the host line as a JSON-serialisable dict (fractions)."""
        return {"host": self.host.as_dict(), "logic_total": round(self.logic_total, 8),
                "memory_total": round(self.memory_total, 8),
                "logic_margin": round(self.logic_margin, 8),
                "memory_margin": round(self.memory_margin, 8), "fits": self.fits,
                "goal_met": self.goal_met,
                "goal": {"lut_fraction": GOAL_LUT_FRACTION, "brams": GOAL_BRAMS}}


def host_fit(counts, device, host=SAARCOR):
    """Add the unit to the host's use of ``device``.

    Parameters
    ----------
    counts : CellCounts
        The unit's cells (from a synthesis for ``device``).
    device : Device
        Must be the host's device.
    host : HostUsage
        SaarCOR by default.

    Returns
    -------
    HostFit

    Raises
    ------
    ValueError
        If ``device`` is not the host's device.
    """
    if device.name != host.device:
        raise ValueError(f"device must be the host's {host.device}, got {device.name!r}")
    share = device_share(counts, device)
    logic_total = host.logic + share.luts
    memory_total = host.memory + share.brams
    fits = share.luts <= host.logic_headroom + 1e-12 and share.brams <= host.memory_headroom + 1e-12
    goal = share.luts <= GOAL_LUT_FRACTION and counts.bram <= GOAL_BRAMS
    return HostFit(host=host, logic_total=logic_total, memory_total=memory_total,
                   logic_margin=1.0 - logic_total, memory_margin=1.0 - memory_total,
                   fits=fits, goal_met=goal)

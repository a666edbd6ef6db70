"""Calibration of the Virtex-II Fmax estimate of ``gen.resources`` against ECP5 place and route.

The estimate (``python -m gen.resources --family xc2v``) adds assumed Virtex-II delays along
the deepest path of the synthesised netlist; ``python -m gen.resources --family ecp5`` measures the routed
critical path on an LFE5UM-85F with nextpnr. :func:`calibrate` sets the two side by side for
one configuration and gives the factor to apply to the estimate of others.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

__all__ = ["Calibration", "calibrate", "estimate_from_resources", "MEASURED_FACTOR",
           "calibrated_ns"]

#: ECP5 post-route period over the Virtex-II estimate, default configuration (1024x768, s=5,
#: eps port, linear, 4 rows, 64 PE entries; nextpnr seed 1), after the post-route timing work
#: and its lint fix (3f1434f; hdl/ARCHITECTURE.md, "Timing after place and route"):
#: 10.39 ns / 11.68 ns = 0.890 (seed 2: 10.05 ns). At 4d7d527, before the lint fix,
#: 10.10 / 11.68 ns = 0.865; at 769cc27 10.33 / 11.68 ns = 0.884.
#: Before it (0d41b54) the same configuration gave 12.96 / 10.71 ns = 1.210; at the previous
#: default of 2 rows the same flow gave 12.02 / 10.71 ns = 1.123, with ``--pending 32`` 1.028
#: (11.01 / 10.71 ns) and with ``--width 256`` 0.960 (11.37 / 11.85 ns): one factor does not
#: hold to better than about 30 %, because the estimate and the router find different critical
#: paths (here the estimate's is the colour comparator -> test register, the router's the frame-buffer
#: writer's frame_done -> busy; and 64x16 gave 0.942). nextpnr's seed alone moves the Fmax by up
#: to about 10 %: 64x16 gave 96.75 MHz with seed 1 and 84.56 MHz with seed 3.
MEASURED_FACTOR = 0.890


def calibrated_ns(raw_ns, factor=MEASURED_FACTOR):
    """Calibrated critical path (ns) of a Virtex-II estimate: ``factor * raw_ns``."""
    return factor * raw_ns



@dataclass(frozen=True)
class Calibration:
    """The Virtex-II estimate of ``gen.resources`` set against the ECP5 post-route result.

    The proposed calibration is one factor on the estimated period::

        calibrated_ns = factor * raw_ns,   factor = ecp5_ns / raw_ns (same configuration)

    measured on the default configuration and applied to others (:meth:`apply`). The
    decomposition says where the estimate goes wrong: ``depth_ratio`` (LUT4 levels on the
    routed critical path over the LUT levels the estimate's path counts) and the routing per
    logic level, measured against the estimate's assumed ``t_net``.

    Attributes
    ----------
    raw_ns, raw_mhz : float
        The estimate's critical path and Fmax.
    raw_lut_levels : int
        LUTs on the estimate's critical path.
    ecp5_ns, ecp5_mhz : float
        Post-route period and Fmax on the ECP5.
    ecp5_lut_levels, ecp5_logic_levels : int
        LUT4s and cells (LUT4, wide mux, carry) on the routed critical path.
    ecp5_logic_ns, ecp5_routing_ns : float
    t_net, t_lut : float
        The estimate's assumed routed net and LUT delay (ns).
    """

    raw_ns: float
    raw_mhz: float
    raw_lut_levels: int
    ecp5_ns: float
    ecp5_mhz: float
    ecp5_lut_levels: int
    ecp5_logic_levels: int
    ecp5_logic_ns: float
    ecp5_routing_ns: float
    t_net: float
    t_lut: float

    @property
    def factor(self):
        """ECP5 post-route period over the estimated period."""
        return self.ecp5_ns / self.raw_ns

    @property
    def depth_ratio(self):
        """LUT4 levels after routing over the estimate's LUT levels."""
        return self.ecp5_lut_levels / max(1, self.raw_lut_levels)

    @property
    def routing_per_level_ns(self):
        """ECP5 routing delay per LUT4 level of the critical path."""
        return self.ecp5_routing_ns / max(1, self.ecp5_lut_levels)

    @property
    def routing_share(self):
        """Share of the ECP5 critical path spent in routing."""
        return self.ecp5_routing_ns / self.ecp5_ns

    def apply(self, raw_ns, factor=None):
        """Calibrated period (ns) of another estimate: ``(factor or self.factor) * raw_ns``."""
        return (self.factor if factor is None else factor) * raw_ns

    def as_dict(self):
        """Return the calibration as a JSON-serialisable dict."""
        out = {k: (round(v, 3) if isinstance(v, float) else v)
               for k, v in self.__dict__.items()}
        out.update(factor=round(self.factor, 4), depth_ratio=round(self.depth_ratio, 3),
                   routing_per_level_ns=round(self.routing_per_level_ns, 3),
                   routing_share=round(self.routing_share, 3),
                   formula="calibrated_ns = factor * raw_ns; factor = ecp5_ns / raw_ns")
        return out


def estimate_from_resources(path):
    """The Virtex-II depth estimate in a ``resources.json`` of ``python -m gen.resources``.

    Parameters
    ----------
    path : str or Path
        ``resources.json`` written with ``--family xc2v`` (or ``both``).

    Returns
    -------
    dict
        The ``depth`` entry of the ``xc2v`` family (``critical_ns``, ``critical_lut_levels``,
        ``fmax_mhz``, ``model``, ...) with the report's ``config`` under ``"config"``.

    Raises
    ------
    ValueError
        If the file has no Virtex-II depth estimate.
    """
    try:
        data = json.loads(Path(path).read_text())
    except json.JSONDecodeError as exc:
        raise ValueError(f"{path} is not valid JSON ({exc})") from None
    depth = (data.get("families", {}).get("xc2v") or {}).get("depth") if isinstance(data, dict) \
        else None
    if not depth:
        raise ValueError(f"{path} has no xc2v depth estimate: run python -m gen.resources "
                       "--family xc2v (without --no-depth)")
    return {**depth, "config": data.get("config", {})}


def calibrate(estimate, ecp5_result):
    """Set a Virtex-II estimate against the ECP5 post-route result of the same configuration.

    Parameters
    ----------
    estimate : dict or object
        ``gen.resources``' ``LogicDepth`` or its ``as_dict()`` (``critical_ns``,
        ``critical_lut_levels``, ``model`` with ``t_net`` and ``t_lut``).
    ecp5_result : PnrResult

    Returns
    -------
    Calibration

    Raises
    ------
    ValueError
        If the estimate has no critical path or the ECP5 result no critical path.
    """
    est = estimate.as_dict() if hasattr(estimate, "as_dict") else dict(estimate)
    if not est.get("critical_ns"):
        raise ValueError("the estimate has no critical_ns")
    crit = ecp5_result.critical
    if crit is None:
        raise ValueError("the ECP5 result has no critical path")
    model = est.get("model") or {}
    return Calibration(
        raw_ns=float(est["critical_ns"]), raw_mhz=1000.0 / float(est["critical_ns"]),
        raw_lut_levels=int(est.get("critical_lut_levels", 0)),
        ecp5_ns=1000.0 / ecp5_result.fmax_mhz, ecp5_mhz=ecp5_result.fmax_mhz,
        ecp5_lut_levels=crit.lut_levels, ecp5_logic_levels=crit.logic_levels,
        ecp5_logic_ns=crit.logic_ns, ecp5_routing_ns=crit.routing_ns,
        t_net=float(model.get("t_net", 0.0)), t_lut=float(model.get("t_lut", 0.0)))
